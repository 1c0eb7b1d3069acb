#include "services/reasoning/core/wordnet.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace losae::reasoning {

absl::StatusOr<std::unique_ptr<WordNet>> WordNet::Open(const std::string& dir) {
  std::unique_ptr<WordNet> wn(new WordNet());
  std::ifstream index(dir + "/index.noun");
  if (!index) {
    return absl::NotFoundError(
        absl::StrCat("WordNet not found in ", dir, " (install Debian's wordnet-base)"));
  }
  std::string line;
  while (std::getline(index, line)) {
    if (line.empty() || line[0] == ' ') continue;  // licence header
    std::vector<absl::string_view> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
    // lemma pos synset_cnt p_cnt [ptr_symbol...] sense_cnt tagsense_cnt synset_offset...
    if (f.size() < 4) continue;
    int synsets = 0, pointers = 0;
    if (!absl::SimpleAtoi(f[2], &synsets) || !absl::SimpleAtoi(f[3], &pointers)) continue;
    const size_t first = 4 + static_cast<size_t>(pointers) + 2;
    std::vector<uint32_t> offsets;
    for (size_t i = first; i < f.size() && offsets.size() < static_cast<size_t>(synsets); ++i) {
      uint32_t offset = 0;
      if (absl::SimpleAtoi(f[i], &offset)) offsets.push_back(offset);
    }
    wn->index_.emplace(std::string(f[0]), std::move(offsets));
  }
  std::ifstream exceptions(dir + "/noun.exc");
  while (std::getline(exceptions, line)) {
    std::vector<std::string> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
    if (f.size() >= 2) wn->exceptions_.emplace(f[0], f[1]);
  }
  const std::string data_path = dir + "/data.noun";
  const int fd = open(data_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return absl::NotFoundError(absl::StrCat("cannot open ", data_path));
  struct stat info {};
  fstat(fd, &info);
  // Populated now, so the first query after load does not pay for page faults.
  void* map =
      mmap(nullptr, static_cast<size_t>(info.st_size), PROT_READ, MAP_SHARED | MAP_POPULATE, fd, 0);
  close(fd);
  if (map == MAP_FAILED) return absl::InternalError(absl::StrCat("mmap ", data_path, " failed"));
  wn->data_ = static_cast<const char*>(map);
  wn->data_size_ = static_cast<size_t>(info.st_size);
  return wn;
}

WordNet::~WordNet() {
  if (data_ != nullptr) munmap(const_cast<char*>(data_), data_size_);
}

std::vector<std::string> WordNet::Lemmas() const {
  std::vector<std::string> lemmas;
  lemmas.reserve(index_.size());
  for (const auto& [lemma, offsets] : index_) lemmas.push_back(lemma);
  std::sort(lemmas.begin(), lemmas.end());
  return lemmas;
}

std::vector<uint32_t> WordNet::Senses(absl::string_view lemma) const {
  auto found = index_.find(BaseForm(lemma));
  return found == index_.end() ? std::vector<uint32_t>{} : found->second;
}

std::string WordNet::BaseForm(absl::string_view form) const {
  std::string key(form);
  if (index_.count(key) > 0) return key;
  auto exception = exceptions_.find(key);
  if (exception != exceptions_.end() && index_.count(exception->second) > 0) {
    return exception->second;
  }
  // Regular plurals, the detachment rules of WordNet's morphy for nouns.
  for (auto [suffix, replacement] : {std::pair<const char*, const char*>{"ies", "y"},
                                     {"ches", "ch"},
                                     {"shes", "sh"},
                                     {"ses", "s"},
                                     {"xes", "x"},
                                     {"zes", "z"},
                                     {"s", ""}}) {
    const absl::string_view s(suffix);
    if (key.size() > s.size() + 1 && absl::string_view(key).substr(key.size() - s.size()) == s) {
      std::string base = absl::StrCat(key.substr(0, key.size() - s.size()), replacement);
      if (index_.count(base) > 0) return base;
    }
  }
  return key;
}

Synset WordNet::Read(uint32_t offset) const {
  Synset synset;
  synset.offset = offset;
  if (offset >= data_size_) return synset;
  const char* begin = data_ + offset;
  const char* end = static_cast<const char*>(std::memchr(begin, '\n', data_size_ - offset));
  const absl::string_view line(begin, end == nullptr ? data_size_ - offset : end - begin);
  const size_t bar = line.find(" | ");
  if (bar != absl::string_view::npos) synset.gloss = std::string(line.substr(bar + 3));
  std::vector<absl::string_view> f = absl::StrSplit(line.substr(0, bar), ' ', absl::SkipEmpty());
  // offset lex_filenum ss_type w_cnt(hex) [word lex_id]... p_cnt [ptr offset pos st]...
  if (f.size() < 4) return synset;
  int words = 0;
  if (!absl::SimpleHexAtoi(f[3], &words)) return synset;
  size_t at = 4;
  for (int w = 0; w < words && at + 1 < f.size(); ++w, at += 2) {
    synset.words.emplace_back(f[at]);
  }
  int pointers = 0;
  if (at >= f.size() || !absl::SimpleAtoi(f[at], &pointers)) return synset;
  ++at;
  for (int p = 0; p < pointers && at + 3 < f.size(); ++p, at += 4) {
    const absl::string_view symbol = f[at];
    uint32_t target = 0;
    if (!absl::SimpleAtoi(f[at + 1], &target) || f[at + 2] != "n") continue;
    if (symbol == "@" || symbol == "@i") {
      synset.hypernyms.push_back(target);
    } else if (symbol.size() == 2 && (symbol[0] == '#' || symbol[0] == '%')) {
      synset.related.push_back(target);
    } else if (symbol.size() == 2 && symbol[0] == ';') {
      synset.domains.push_back(target);
    }
  }
  return synset;
}

absl::flat_hash_map<uint32_t, int> WordNet::Ancestors(uint32_t offset) const {
  absl::flat_hash_map<uint32_t, int> distance;
  std::deque<uint32_t> queue = {offset};
  distance[offset] = 0;
  while (!queue.empty()) {
    const uint32_t current = queue.front();
    queue.pop_front();
    const int d = distance[current];
    for (uint32_t parent : Read(current).hypernyms) {
      if (distance.emplace(parent, d + 1).second) queue.push_back(parent);
    }
  }
  return distance;
}

int WordNet::Depth(uint32_t offset) const {
  {
    std::lock_guard<std::mutex> lock(depth_mu_);
    auto it = depth_.find(offset);
    if (it != depth_.end()) return it->second;
  }
  // Distance to the root (a synset without hypernyms), counted in nodes.
  int depth = 0;
  for (const auto& [ancestor, d] : Ancestors(offset)) {
    if (Read(ancestor).hypernyms.empty()) depth = std::max(depth, d);
  }
  std::lock_guard<std::mutex> lock(depth_mu_);
  depth_[offset] = depth + 1;
  return depth + 1;
}

double WordNet::WuPalmer(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                         size_t max_senses) const {
  std::vector<AncestorMap> up_a, up_b;
  for (size_t i = 0; i < std::min(a.size(), max_senses); ++i) up_a.push_back(Ancestors(a[i]));
  for (size_t j = 0; j < std::min(b.size(), max_senses); ++j) up_b.push_back(Ancestors(b[j]));
  return WuPalmer(up_a, up_b);
}

double WordNet::WuPalmer(const std::vector<AncestorMap>& a,
                         const std::vector<AncestorMap>& b) const {
  double best = 0;
  for (const AncestorMap& up_a : a) {
    for (const AncestorMap& up_b : b) {
      // The lowest common subsumer: the shared ancestor closest to both; among equally close ones
      // the deepest, then the lowest offset — never the hash map's (per-process) iteration order.
      int best_sum = -1;
      int lcs_depth = 0;
      uint32_t lcs = 0;
      for (const auto& [ancestor, da] : up_a) {
        auto it = up_b.find(ancestor);
        if (it == up_b.end()) continue;
        const int sum = da + it->second;
        if (best_sum >= 0 && sum > best_sum) continue;
        const int depth = Depth(ancestor);
        if (best_sum < 0 || sum < best_sum || depth > lcs_depth ||
            (depth == lcs_depth && ancestor < lcs)) {
          best_sum = sum;
          lcs = ancestor;
          lcs_depth = depth;
        }
      }
      if (best_sum < 0) continue;
      const double depth = lcs_depth;
      best = std::max(best, 2 * depth / (best_sum + 2 * depth));
    }
  }
  return best;
}

}  // namespace losae::reasoning

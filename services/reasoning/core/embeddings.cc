#include "services/reasoning/core/embeddings.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "absl/strings/str_cat.h"

namespace losae::reasoning {
namespace {

constexpr size_t kHeaderSize = 16;

size_t Align4(size_t n) { return (n + 3) & ~size_t{3}; }

}  // namespace

absl::StatusOr<std::unique_ptr<Embeddings>> Embeddings::Open(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return absl::NotFoundError(absl::StrCat(
        "word vectors not found at ", path,
        " (run tools/setup-deps.sh and tools/prepare-data.sh, or set LOSAE_EMBEDDINGS)"));
  }
  struct stat info {};
  if (fstat(fd, &info) != 0 || info.st_size < static_cast<off_t>(kHeaderSize)) {
    close(fd);
    return absl::DataLossError(absl::StrCat(path, ": too short to be a word-vector file"));
  }
  // Populated now, so the first query after load does not pay for page faults.
  void* map =
      mmap(nullptr, static_cast<size_t>(info.st_size), PROT_READ, MAP_SHARED | MAP_POPULATE, fd, 0);
  close(fd);
  if (map == MAP_FAILED) return absl::InternalError(absl::StrCat("mmap ", path, " failed"));
  std::unique_ptr<Embeddings> e(new Embeddings());
  e->map_ = map;
  e->map_size_ = static_cast<size_t>(info.st_size);
  const char* base = static_cast<const char*>(map);
  if (std::memcmp(base, kEmbeddingsMagic, 8) != 0) {
    return absl::DataLossError(absl::StrCat(path, ": not a LOSAE word-vector file (bad magic)"));
  }
  uint32_t dim = 0, count = 0;
  std::memcpy(&dim, base + 8, 4);
  std::memcpy(&count, base + 12, 4);
  e->dim_ = dim;
  e->count_ = count;
  e->record_size_ = sizeof(float) + dim;
  const size_t offsets_bytes = (size_t{count} + 1) * 4;
  if (dim == 0 || dim > 4096 || kHeaderSize + offsets_bytes > e->map_size_) {
    return absl::DataLossError(absl::StrCat(path, ": corrupt header"));
  }
  e->offsets_ = reinterpret_cast<const uint32_t*>(base + kHeaderSize);
  e->strings_ = base + kHeaderSize + offsets_bytes;
  const size_t strings_bytes = e->offsets_[count];
  const size_t records_at = Align4(kHeaderSize + offsets_bytes + strings_bytes);
  if (records_at + size_t{count} * e->record_size_ > e->map_size_) {
    return absl::DataLossError(absl::StrCat(path, ": truncated"));
  }
  e->records_ = base + records_at;
  return e;
}

Embeddings::~Embeddings() {
  if (map_ != nullptr) munmap(map_, map_size_);
}

absl::string_view Embeddings::Word(size_t index) const {
  return absl::string_view(strings_ + offsets_[index], offsets_[index + 1] - offsets_[index]);
}

long Embeddings::Find(absl::string_view word) const {
  size_t lo = 0, hi = count_;
  while (lo < hi) {
    const size_t mid = lo + (hi - lo) / 2;
    const absl::string_view candidate = Word(mid);
    if (candidate < word) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  if (lo < count_ && Word(lo) == word) return static_cast<long>(lo);
  return -1;
}

std::optional<std::vector<float>> Embeddings::Vector(absl::string_view word) const {
  const long index = Find(word);
  if (index < 0) return std::nullopt;
  const char* record = records_ + static_cast<size_t>(index) * record_size_;
  float scale = 0;
  std::memcpy(&scale, record, sizeof(float));
  const auto* q = reinterpret_cast<const int8_t*>(record + sizeof(float));
  std::vector<float> v(dim_);
  for (uint32_t i = 0; i < dim_; ++i) v[i] = static_cast<float>(q[i]) * scale;
  return v;
}

absl::Status WriteEmbeddings(const std::string& path,
                             std::vector<std::pair<std::string, std::vector<float>>> words) {
  if (words.empty()) return absl::InvalidArgumentError("no words to write");
  const size_t dim = words.front().second.size();
  std::sort(words.begin(), words.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  words.erase(std::unique(words.begin(), words.end(),
                          [](const auto& a, const auto& b) { return a.first == b.first; }),
              words.end());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  const uint32_t dim32 = static_cast<uint32_t>(dim);
  const uint32_t count = static_cast<uint32_t>(words.size());
  out.write(kEmbeddingsMagic, 8);
  out.write(reinterpret_cast<const char*>(&dim32), 4);
  out.write(reinterpret_cast<const char*>(&count), 4);
  uint32_t offset = 0;
  for (const auto& [word, vector] : words) {
    out.write(reinterpret_cast<const char*>(&offset), 4);
    offset += static_cast<uint32_t>(word.size());
  }
  out.write(reinterpret_cast<const char*>(&offset), 4);
  for (const auto& [word, vector] : words) out.write(word.data(), static_cast<long>(word.size()));
  const size_t written = kHeaderSize + (size_t{count} + 1) * 4 + offset;
  for (size_t pad = written; pad < Align4(written); ++pad) out.put('\0');
  for (const auto& [word, vector] : words) {
    if (vector.size() != dim) {
      return absl::InvalidArgumentError(
          absl::StrCat("vector of \"", word, "\" has ", vector.size(), " dimensions, not ", dim));
    }
    double norm = 0;
    for (float x : vector) norm += static_cast<double>(x) * x;
    norm = std::sqrt(norm);
    float max_abs = 0;
    for (float x : vector) max_abs = std::max(max_abs, std::abs(x / static_cast<float>(norm)));
    const float scale = max_abs > 0 ? max_abs / 127.0f : 1.0f;
    out.write(reinterpret_cast<const char*>(&scale), sizeof(float));
    for (float x : vector) {
      const float unit = norm > 0 ? x / static_cast<float>(norm) : 0.0f;
      const int q = static_cast<int>(std::lround(unit / scale));
      out.put(static_cast<char>(static_cast<int8_t>(std::clamp(q, -127, 127))));
    }
  }
  if (!out) return absl::DataLossError(absl::StrCat("writing ", path, " failed"));
  return absl::OkStatus();
}

std::string DefaultEmbeddingsPath() {
  if (const char* explicit_path = std::getenv("LOSAE_EMBEDDINGS")) return explicit_path;
  if (const char* dir = std::getenv("LOSAE_DATA_DIR")) return absl::StrCat(dir, "/glove-100d.bin");
  if (const char* cache = std::getenv("XDG_CACHE_HOME")) {
    return absl::StrCat(cache, "/losae/glove-100d.bin");
  }
  const char* home = std::getenv("HOME");
  return absl::StrCat(home == nullptr ? "/tmp" : home, "/.cache/losae/glove-100d.bin");
}

double Cosine(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.empty() || a.size() != b.size()) return 0;
  double dot = 0, na = 0, nb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    dot += static_cast<double>(a[i]) * b[i];
    na += static_cast<double>(a[i]) * a[i];
    nb += static_cast<double>(b[i]) * b[i];
  }
  if (na <= 0 || nb <= 0) return 0;
  return dot / std::sqrt(na * nb);
}

}  // namespace losae::reasoning

// Read-only WordNet 3.0 nouns from Debian's wordnet-base (/usr/share/wordnet): lemma lookup with
// simple morphology, hypernyms, glosses, and Wu-Palmer similarity.
#ifndef LOSAE_SERVICES_REASONING_CORE_WORDNET_H_
#define LOSAE_SERVICES_REASONING_CORE_WORDNET_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace losae::reasoning {

struct Synset {
  uint32_t offset = 0;
  std::vector<std::string> words;
  std::vector<uint32_t> hypernyms;  // @ and @i
  std::vector<uint32_t> related;    // meronyms and holonyms (#m #s #p %m %s %p)
  std::vector<uint32_t> domains;    // topic, region and usage domains (;c ;r ;u)
  std::string gloss;
};

class WordNet {
 public:
  static absl::StatusOr<std::unique_ptr<WordNet>> Open(
      const std::string& dir = "/usr/share/wordnet");
  ~WordNet();
  WordNet(const WordNet&) = delete;
  WordNet& operator=(const WordNet&) = delete;

  // Noun senses, most frequent first, of a lemma ("water_tap"), trying plural → singular forms.
  std::vector<uint32_t> Senses(absl::string_view lemma) const;
  // The lemma Senses() found for a word form ("boxes" → "box", "feet" → "foot"); the form itself
  // when WordNet has no noun for it.
  std::string BaseForm(absl::string_view form) const;
  Synset Read(uint32_t offset) const;
  // Every noun lemma of the index ("water_tap"), sorted.
  std::vector<std::string> Lemmas() const;

  // Ancestors of a synset through hypernyms, with their distance from it (itself at 0).
  using AncestorMap = absl::flat_hash_map<uint32_t, int>;
  AncestorMap Ancestors(uint32_t offset) const;

  // Wu-Palmer similarity of the best pair of senses, in [0, 1], from their ancestor maps.
  double WuPalmer(const std::vector<AncestorMap>& a, const std::vector<AncestorMap>& b) const;
  // The same from senses (the first `max_senses` of each).
  double WuPalmer(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                  size_t max_senses = 3) const;

 private:
  WordNet() = default;
  int Depth(uint32_t offset) const;

  mutable std::mutex depth_mu_;
  mutable absl::flat_hash_map<uint32_t, int> depth_;

  absl::flat_hash_map<std::string, std::vector<uint32_t>> index_;
  absl::flat_hash_map<std::string, std::string> exceptions_;  // "feet" → "foot"
  const char* data_ = nullptr;
  size_t data_size_ = 0;
};

}  // namespace losae::reasoning

#endif  // LOSAE_SERVICES_REASONING_CORE_WORDNET_H_

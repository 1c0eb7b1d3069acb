// FNV-1a, 64 bits: a fingerprint that is the same on every build and machine, for keys that are
// stored (the LLM cache's template and label-set keys) or handed to clients (page tokens). Not for
// anything an adversary may choose to collide.
#ifndef LOSAE_COMMON_HASHING_FNV1A_H_
#define LOSAE_COMMON_HASHING_FNV1A_H_

#include <cstdint>
#include <vector>

#include "absl/strings/string_view.h"

namespace losae::hashing {

inline constexpr uint64_t kFnv1aOffset = 1469598103934665603ULL;

// The bytes of `text` folded into `hash`.
inline uint64_t Fnv1a(absl::string_view text, uint64_t hash = kFnv1aOffset) {
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ULL;
  return hash;
}

// Each part followed by a 0xff byte (which UTF-8 text never holds), so ("ab", "c") and
// ("a", "bc") differ.
template <typename Strings>
uint64_t Fnv1aParts(const Strings& parts) {
  uint64_t hash = kFnv1aOffset;
  for (const auto& part : parts) hash = Fnv1a("\xff", Fnv1a(part, hash));
  return hash;
}

// splitmix64's finaliser: a well-mixed seed from a fingerprint (per world, trial, method...), the
// same whatever order the seeds are drawn in.
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace losae::hashing

#endif  // LOSAE_COMMON_HASHING_FNV1A_H_

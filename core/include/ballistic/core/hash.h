// FNV-1a, 64 bits (Fowler, Noll and Vo): the one non-cryptographic hash of the library, with the
// standard offset basis 14695981039346656037 and prime 1099511628211. It names configs in
// manifests and seeds each participant's streams from the participant id.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ballistic::core {

inline constexpr std::uint64_t kFnv1a64OffsetBasis = 14695981039346656037ULL;
inline constexpr std::uint64_t kFnv1a64Prime = 1099511628211ULL;

// FNV-1a 64 of `bytes`, continuing from `basis` (the standard offset basis unless given).
constexpr std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t basis = kFnv1a64OffsetBasis) {
  std::uint64_t h = basis;
  for (unsigned char c : bytes) h = (h ^ c) * kFnv1a64Prime;
  return h;
}

std::string hex64(std::uint64_t value);  // 16 lower-case hex digits

}  // namespace ballistic::core

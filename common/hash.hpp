#pragma once
/// FNV-1a, 64 bits: the project's one non-cryptographic hash (config hashes, the gains a Result
/// echoes, the checkpoint's checksum). Every single-byte change of the input changes it (each
/// step is a bijection of the state), which is what those uses need; it is not a defence
/// against an adversary who can rewrite the file (DDS Security and file permissions are).

#include <cstdint>
#include <string_view>

namespace dptune {

inline constexpr uint64_t kFnv1a64Offset = 14695981039346656037ull;

/// The hash of bytes, continuing from state (chain calls to hash pieces as one).
inline uint64_t Fnv1a64(std::string_view bytes, uint64_t state = kFnv1a64Offset) {
  for (unsigned char b : bytes) {
    state ^= b;
    state *= 1099511628211ull;
  }
  return state;
}

}  // namespace dptune

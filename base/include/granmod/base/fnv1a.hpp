#pragma once
// The 64-bit FNV-1a hash of a run of bytes: a checksum that is the same on every platform (a
// checkpoint's seal, a list of radii in a sweep's settings), not a cryptographic one.
#include <cstdint>
#include <string_view>

namespace granmod {

inline std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : bytes) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return hash;
}

}  // namespace granmod

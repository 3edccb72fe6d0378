#pragma once
// FNV-1a, 64 bits: a fast checksum against torn or corrupted files, and a compact identity
// for canonical texts (the chance that two of 10^6 distinct texts collide is about 3e-8).
// Not a cryptographic hash.
#include <cstdint>
#include <string_view>

namespace flowarrest {

inline std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace flowarrest

#pragma once

// Small helpers shared inside peduncle_core: whole-file reads and a content hash.

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

namespace peduncle::core::detail {

/// The file's bytes; empty when it cannot be read.
inline std::string readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// 64-bit FNV-1a of `s`, continuing from `h` (chain calls to hash several strings).
inline uint64_t fnv1a64(const std::string& s, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace peduncle::core::detail

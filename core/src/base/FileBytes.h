#pragma once

// Small helpers shared inside peduncle_core: whole-file reads and a content hash.

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

namespace peduncle::core::detail {

/// The file's bytes; empty when it cannot be read.
/// Sized from the file first, so the bytes are held once (no doubling buffer: readers promise
/// at most about twice a file's size in memory).
inline std::string readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    return {};
  const std::streamoff size = in.tellg();
  std::string bytes;
  if (size > 0) {
    in.seekg(0);
    bytes.resize(static_cast<std::size_t>(size));
    in.read(bytes.data(), size);
    bytes.resize(static_cast<std::size_t>(in.gcount()));
    if (in.peek() == std::ifstream::traits_type::eof())
      return bytes;
  } else {
    in.seekg(0);
  }
  // Not a sized file (a pipe, /proc), or it grew: read the rest as it comes.
  bytes.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return bytes;
}

/// The offset basis of standard FNV-1a 64. Note that fnv1a64's default start value below is
/// not it (a digit short): model files and tune caches store hashes made with that value, so
/// it stays; new formats that promise "FNV-1a 64" pass this one.
constexpr uint64_t kFnv1a64OffsetBasis = 14695981039346656037ull;

/// 64-bit FNV-1a of `size` bytes at `data`, continuing from `h` (chain calls to hash several
/// buffers).
inline uint64_t fnv1a64(const void* data, std::size_t size, uint64_t h = 1469598103934665603ull) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= bytes[i];
    h *= 1099511628211ull;
  }
  return h;
}

/// 64-bit FNV-1a of `s`, continuing from `h` (chain calls to hash several strings).
inline uint64_t fnv1a64(const std::string& s, uint64_t h = 1469598103934665603ull) {
  return fnv1a64(s.data(), s.size(), h);
}

}  // namespace peduncle::core::detail

// One libFuzzer target per reader: the reader is chosen at compile time (PEDUNCLE_FUZZ_READER).
// Each input is written to a file (the readers take paths, as the program's do) in a folder of
// its own under TMPDIR, /dev/shm when it exists, and read back through the Release code path.

#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "Readers.h"

namespace {

/// The input's file: input.<the reader's extension> (the in-place label writer's by content).
std::string inputPath(const uint8_t* data, std::size_t size) {
  static const std::string stem = [] {
    namespace fs = std::filesystem;
    const char* tmp = std::getenv("TMPDIR");
    fs::path root = tmp                      ? fs::path(tmp)
                    : fs::exists("/dev/shm") ? fs::path("/dev/shm")
                                             : fs::temp_directory_path();
    const fs::path dir = root / ("peduncle-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return (dir / "input").string();
  }();
  std::string ext;
  for (const auto& r : peduncle::fuzz::readers())
    if (std::string(r.name) == PEDUNCLE_FUZZ_READER)
      ext = r.extension;
  if (ext.empty())
    ext = peduncle::fuzz::patchExtension(data, size);
  return stem + ext;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = inputPath(data, size);
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size)
      std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    std::abort();
  }
  const auto outcome = peduncle::fuzz::runReader(PEDUNCLE_FUZZ_READER, path);
  // A refusal must say which file and why.
  if (!outcome.loaded && (outcome.reason.empty() || outcome.file != path))
    std::abort();
  return 0;
}

#ifdef PEDUNCLE_FUZZ_PNG_MUTATOR
// PNG-aware mutations for the rgbd target. A byte flip almost always breaks a chunk's CRC or
// the image stream's Adler-32, and the reader refuses at once, so random mutation never gets
// past the checks into libpng or the back-projection. Half the mutations here are libFuzzer's
// own on the file's bytes with every CRC recomputed afterwards; the other half inflate the
// image stream, mutate the raw rows (filter bytes included) and deflate them again into one
// IDAT.

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

namespace {

uint32_t readBigEndian(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}
void writeBigEndian(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v >> 24);
  p[1] = uint8_t(v >> 16);
  p[2] = uint8_t(v >> 8);
  p[3] = uint8_t(v);
}

struct Chunk {
  std::size_t at, length;  ///< offset of the length field; body length
};

/// The whole chunks after the signature, in order (a truncated tail is left out).
std::vector<Chunk> chunksOf(const uint8_t* data, std::size_t size) {
  std::vector<Chunk> out;
  for (std::size_t pos = 8; pos + 12 <= size;) {
    const std::size_t length = readBigEndian(data + pos);
    if (length > size - pos - 12)
      break;
    out.push_back({pos, length});
    pos += length + 12;
  }
  return out;
}

void repairCrcs(uint8_t* data, std::size_t size) {
  for (const Chunk& c : chunksOf(data, size)) {
    const uLong crc = crc32(0, data + c.at + 4, uInt(c.length + 4));
    writeBigEndian(data + c.at + 8 + c.length, uint32_t(crc));
  }
}

/// Mutates the inflated image stream; 0 when there is none or the result does not fit.
std::size_t mutateRows(uint8_t* data, std::size_t size, std::size_t maxSize) {
  const std::vector<Chunk> chunks = chunksOf(data, size);
  std::string stream;
  std::size_t first = 0, last = 0;
  for (const Chunk& c : chunks)
    if (std::memcmp(data + c.at + 4, "IDAT", 4) == 0) {
      if (stream.empty())
        first = c.at;
      stream.append(reinterpret_cast<const char*>(data + c.at + 8), c.length);
      last = c.at + c.length + 12;
    }
  if (stream.empty())
    return 0;
  std::vector<uint8_t> rows(std::size_t(1) << 20);
  uLongf rowsSize = uLongf(rows.size());
  if (uncompress(rows.data(), &rowsSize, reinterpret_cast<const Bytef*>(stream.data()),
                 uLong(stream.size())) != Z_OK)
    return 0;
  rows.resize(std::max<std::size_t>(rowsSize + 64, 64));
  rows.resize(LLVMFuzzerMutate(rows.data(), rowsSize, rows.size()));
  std::vector<uint8_t> packed(compressBound(uLong(rows.size())));
  uLongf packedSize = uLongf(packed.size());
  if (compress2(packed.data(), &packedSize, rows.data(), uLong(rows.size()), 6) != Z_OK)
    return 0;
  const std::size_t total = first + 12 + packedSize + (size - last);
  if (total > maxSize)
    return 0;
  std::vector<uint8_t> out(data, data + first);
  out.resize(first + 12 + packedSize);
  writeBigEndian(out.data() + first, uint32_t(packedSize));
  std::memcpy(out.data() + first + 4, "IDAT", 4);
  std::memcpy(out.data() + first + 8, packed.data(), packedSize);
  out.insert(out.end(), data + last, data + size);
  std::memcpy(data, out.data(), out.size());
  repairCrcs(data, out.size());
  return out.size();
}

}  // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize,
                                          unsigned int seed) {
  if (seed % 2 == 0)
    if (const std::size_t n = mutateRows(data, size, maxSize))
      return n;
  const std::size_t n = LLVMFuzzerMutate(data, size, maxSize);
  repairCrcs(data, n);
  return n;
}
#endif

// One libFuzzer target per reader: the reader is chosen at compile time (PEDUNCLE_FUZZ_READER).
// Each input is written to a file (the readers take paths, as the program's do) in a folder of
// its own under TMPDIR, /dev/shm when it exists, and read back through the Release code path.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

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

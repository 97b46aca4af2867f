// Writes N labelled toy scenes (tests/support/ToyPepper.h) into a folder, for the benchmark
// scripts: peduncle_bench_toyclouds DIR N
#include <cstdio>
#include <string>

#include "ToyPepper.h"
#include "peduncle/core/io/CloudIO.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DIR N\n", argv[0]);
    return 1;
  }
  const int n = std::stoi(argv[2]);
  for (int s = 1; s <= n; ++s) {
    const std::string path = std::string(argv[1]) + "/toy" + std::to_string(s) + ".ply";
    auto st = peduncle::core::writeCloud(
        path, peduncle::test::toyPepper(static_cast<uint32_t>(s), s % 3 == 0));
    if (!st.ok()) {
      std::fprintf(stderr, "%s\n", st.error().message().c_str());
      return 2;
    }
    std::printf("%s\n", path.c_str());
  }
  return 0;
}

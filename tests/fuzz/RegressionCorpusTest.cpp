// Every file of the regression corpus (tests/fuzz/regression/<reader>/: crashers, hangs and
// hostile headers found by fuzzing or reported) is read by the Release reader in a child
// process of its own, which must end normally within its time limit with a refusal that names
// the file and gives a reason, and whose peak RSS grows by at most 2x the file's size plus a
// fixed margin (getrusage in the child, from the high-water mark it inherits at fork).

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "Readers.h"
#include "TestSupport.h"

namespace fs = std::filesystem;
using peduncle::fuzz::runReader;

namespace {

constexpr long kMarginKiB = 48 * 1024;    // a fixed margin: allocator arenas, the label schema
constexpr unsigned kSecondsPerFile = 20;  // a hang is a failure too (generous under load)

struct ChildReport {
  bool exited = false;
  int status = 0;
  std::string outcome;  // "loaded" or "refused"
  std::string file, reason;
  long growthKiB = 0;
};

long maxRssKiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

ChildReport readInChild(const std::string& reader, const std::string& path) {
  int fds[2];
  if (pipe(fds) != 0)
    return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    alarm(kSecondsPerFile);
    const long before = maxRssKiB();
    const auto r = runReader(reader, path);
    const long growth = maxRssKiB() - before;
    std::string msg = std::string(r.loaded ? "loaded" : "refused") + "\n" + std::to_string(growth) +
                      "\n" + r.file + "\n" + r.reason;
    const char* p = msg.data();
    std::size_t left = msg.size();
    while (left > 0) {
      const ssize_t n = write(fds[1], p, left);
      if (n <= 0)
        break;
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;)
    text.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  ChildReport rep;
  waitpid(pid, &rep.status, 0);
  rep.exited = WIFEXITED(rep.status) && WEXITSTATUS(rep.status) == 0;
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos)
      break;
    parts.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  if (parts.size() == 3) {
    rep.outcome = parts[0];
    rep.growthKiB = std::stol(parts[1]);
    rep.file = parts[2];
    rep.reason = text.substr(start);
  }
  return rep;
}

std::vector<fs::path> corpus(const std::string& reader) {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(PEDUNCLE_SOURCE_DIR) / "tests/fuzz/regression" / reader;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.')
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

class RegressionCorpus : public ::testing::TestWithParam<const char*> {};

}  // namespace

TEST_P(RegressionCorpus, EveryFileIsRefusedWithAMessageInBoundedMemory) {
  const std::string reader = GetParam();
  const auto files = corpus(reader);
  ASSERT_FALSE(files.empty()) << "no regression files for reader " << reader;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    // The in-place label writer writes into the file it is given: it gets a copy.
    std::string path = f.string();
    if (reader == "patch") {
      path = (fs::temp_directory_path() /
              ("peduncle-patch-" + std::to_string(::getpid()) + "-" + f.filename().string()))
                 .string();
      fs::copy_file(f, path, fs::copy_options::overwrite_existing);
    }
    const auto rep = readInChild(reader, path);
    ASSERT_TRUE(rep.exited) << "the reader did not end normally: "
                            << (WIFSIGNALED(rep.status)
                                    ? std::string("signal ") + strsignal(WTERMSIG(rep.status))
                                    : "exit status " + std::to_string(rep.status));
    EXPECT_EQ(rep.outcome, "refused") << "a hostile file was loaded";
    EXPECT_EQ(rep.file, path);
    EXPECT_FALSE(rep.reason.empty());
    const long sizeKiB = static_cast<long>(fs::file_size(f) / 1024);
    EXPECT_LE(rep.growthKiB, 2 * sizeKiB + kMarginKiB)
        << "peak RSS grew by " << rep.growthKiB << " KiB for a file of " << sizeKiB << " KiB";
    std::printf("  %-8s %-44s +%6ld KiB  %s\n", reader.c_str(), f.filename().string().c_str(),
                rep.growthKiB, rep.reason.substr(0, 110).c_str());
    if (reader == "patch")
      fs::remove(path);
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, RegressionCorpus,
                         ::testing::Values("ply", "pcd", "text", "model", "manifest", "sidecar",
                                           "truth", "rgbd", "intrinsics", "patch"),
                         [](const auto& param) { return std::string(param.param); });

// A large text cloud (generated here, 1,000,000 points in the LAST-Straw layout with four
// decimals, about 30 MB) loads with peak RSS growth of at most 2x the file plus a margin for
// the allocator and the label schema (16 MiB, smaller than the corpus's so that a reader that
// keeps per-point columns besides the cloud, 3x the file, fails).
TEST(TextReaderMemory, ALargeTextCloudLoadsInTwiceItsSize) {
  peduncle::test::TempDir dir;
  const std::string path = dir.file("large.xyz");
  {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    unsigned s = 17;
    auto next = [&s] { return s = s * 1103515245u + 12345u; };
    for (int i = 0; i < 1000000; ++i)
      std::fprintf(f, "%.4f %.4f %.4f %u %u %u %u\n", (next() % 100000) / 1e5,
                   (next() % 100000) / 1e5, (next() % 100000) / 1e5, next() % 256, next() % 256,
                   next() % 256, next() % 3);
    std::fclose(f);
  }
  const auto rep = readInChild("text", path);
  ASSERT_TRUE(rep.exited);
  ASSERT_EQ(rep.outcome, "loaded") << rep.reason;
  const long sizeKiB = static_cast<long>(fs::file_size(path) / 1024);
  std::printf("a text cloud of %ld KiB: peak RSS grew by %ld KiB (%.2fx)\n", sizeKiB, rep.growthKiB,
              double(rep.growthKiB) / double(sizeKiB));
  EXPECT_LE(rep.growthKiB, 2 * sizeKiB + 16 * 1024);
}

// kill -9 in the middle of writing: `peduncle convert` writing a large ascii PCD over an existing
// file is killed at random moments until kills have landed while the temporary file was being
// written; `peduncle predict` writing its scored cloud is killed at random moments while its
// temporary file exists (its scoring takes most of its run). After every kill the target is the
// old file or the new one, whole, never torn.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "KillSupport.h"
#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
namespace fs = std::filesystem;

namespace {

pid_t startCli(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(PEDUNCLE_CLI));
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(PEDUNCLE_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

/// After kill `attempt`: `out` must read as the old cloud or the new one, whole; counts which.
void expectWhole(const std::string& out, std::size_t oldSize, std::size_t newSize, int attempt,
                 int& sawOld, int& sawNew) {
  auto r = core::readCloud(out);
  ASSERT_TRUE(r.ok()) << "after kill " << attempt << ": " << r.error().message();
  const std::size_t n = r.value().cloud.size();
  ASSERT_TRUE(n == oldSize || n == newSize) << "a torn file of " << n << " points";
  (n == newSize ? sawNew : sawOld)++;
}

}  // namespace

TEST(KillMidWrite, ConvertLeavesTheOldFileOrTheNewOneWhole) {
  test::TempDir dir;
  const std::string in = dir.file("big.ply"), out = dir.file("out.pcd");
  constexpr std::size_t kNew = 600000, kOld = 1000;
  ASSERT_TRUE(core::writeCloud(in, test::makeCloud(kNew, false)).ok());
  ASSERT_TRUE(core::writeCloud(out, test::makeCloud(kOld, false)).ok());
  const std::vector<std::string> args = {"convert", in, out, "--ascii"};

  // One run to completion: how long it takes here, now (only to spread the kills over it).
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  waitpid(startCli(args), &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto full =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  ASSERT_EQ(core::readCloud(out).value().cloud.size(), kNew);
  ASSERT_TRUE(core::writeCloud(out, test::makeCloud(kOld, false)).ok());

  std::mt19937 rng(17);
  std::uniform_int_distribution<long> delay(0, full);
  int midWrite = 0, attempts = 0, sawOld = 0, sawNew = 0;
  for (; attempts < 60 && (midWrite < 3 || attempts < 12); ++attempts) {
    const pid_t pid = startCli(args);
    std::this_thread::sleep_for(std::chrono::microseconds(delay(rng)));
    midWrite += test::killMidWrite(pid, out);
    const int newBefore = sawNew;
    ASSERT_NO_FATAL_FAILURE(expectWhole(out, kOld, kNew, attempts, sawOld, sawNew));
    if (sawNew > newBefore) {
      ASSERT_TRUE(core::writeCloud(out, test::makeCloud(kOld, false)).ok());
    }
  }
  std::printf("%d kills, %d mid-write; the target was the old file %d times, the new one %d\n",
              attempts, midWrite, sawOld, sawNew);
  EXPECT_GE(midWrite, 1) << "no kill landed mid-write in " << attempts << " attempts";
}

TEST(KillMidWrite, PredictLeavesTheOldFileOrTheNewOneWhole) {
  test::TempDir dir;
  // A model without downsampling, so that the scored cloud is as large as the input.
  const std::string a = dir.file("a.ply"), b = dir.file("b.ply"), model = dir.file("m.model");
  ASSERT_TRUE(core::writeCloud(a, test::toyPepper(1)).ok());
  ASSERT_TRUE(core::writeCloud(b, test::toyPepper(2, true)).ok());
  int status = 0;
  waitpid(startCli({"train", "--out", model, "--voxel", "0", "--sor", "off", "--max-samples",
                    "1500", a, b}),
          &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // The scene to score: toy peppers side by side, every point kept.
  core::LabeledCloud scene;
  for (uint32_t s = 0; s < 8; ++s) {
    const auto c = test::toyPepper(10 + s);
    for (std::size_t i = 0; i < c.size(); ++i)
      scene.addPoint(c.positions()[i] + Eigen::Vector3f(0.12f * float(s), 0, 0), c.colours()[i],
                     c.labels()[i]);
  }
  const std::string in = dir.file("scene.ply"), out = dir.file("scored.xyz");
  ASSERT_TRUE(core::writeCloud(in, scene).ok());
  constexpr std::size_t kOld = 1000;
  auto writeOld = [&] { ASSERT_TRUE(core::writeCloud(out, test::makeCloud(kOld, true)).ok()); };
  const std::vector<std::string> args = {"predict", "--model", model, "--in", in, "--out", out};

  // One run to completion: the new file's size, and how long its temporary file exists.
  writeOld();
  const long writing = std::max<long>(1000, test::temporaryLifetime(startCli(args), out, status));
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::size_t kNew = core::readCloud(out).value().cloud.size();
  ASSERT_GT(kNew, 10 * kOld);

  std::mt19937 rng(17);
  std::uniform_int_distribution<long> delay(0, writing);
  int midWrite = 0, attempts = 0, sawOld = 0, sawNew = 0;
  for (; attempts < 30 && (midWrite < 3 || attempts < 6); ++attempts) {
    writeOld();
    const pid_t pid = startCli(args);
    if (test::waitForTemporary(pid, out, status)) {  // else it ended before writing: no kill
      std::this_thread::sleep_for(std::chrono::microseconds(delay(rng)));
      midWrite += test::killMidWrite(pid, out);
    }
    ASSERT_NO_FATAL_FAILURE(expectWhole(out, kOld, kNew, attempts, sawOld, sawNew));
  }
  std::printf("predict: %d kills, %d mid-write (writing takes %ld us); old file %d times, new %d\n",
              attempts, midWrite, writing, sawOld, sawNew);
  EXPECT_GE(midWrite, 1) << "no kill landed mid-write in " << attempts << " attempts";
}

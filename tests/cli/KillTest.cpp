// kill -9 in the middle of writing: `peduncle convert` writing a large ascii PCD over an existing
// file is killed at random moments until kills have landed while the temporary file was being
// written; after every kill the target is the old file or the new one, whole, never torn.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "TestSupport.h"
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

/// Hidden temporary files core::writeFileAtomically leaves next to `target` when killed.
std::vector<fs::path> leftovers(const fs::path& target) {
  std::vector<fs::path> found;
  const std::string prefix = "." + target.filename().string() + ".";
  for (const auto& e : fs::directory_iterator(target.parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0)
      found.push_back(e.path());
  return found;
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
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    const auto tmp = leftovers(out);
    if (!tmp.empty())
      ++midWrite;  // the kill landed while the temporary file was being written
    for (const auto& t : tmp)
      fs::remove(t);
    auto r = core::readCloud(out);
    ASSERT_TRUE(r.ok()) << "after kill " << attempts << ": " << r.error().message();
    const std::size_t n = r.value().cloud.size();
    ASSERT_TRUE(n == kOld || n == kNew) << "a torn file of " << n << " points";
    if (n == kNew) {
      ++sawNew;
      ASSERT_TRUE(core::writeCloud(out, test::makeCloud(kOld, false)).ok());
    } else {
      ++sawOld;
    }
  }
  std::printf("%d kills, %d mid-write; the target was the old file %d times, the new one %d\n",
              attempts, midWrite, sawOld, sawNew);
  EXPECT_GE(midWrite, 1) << "no kill landed mid-write in " << attempts << " attempts";
}

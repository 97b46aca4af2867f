#pragma once

// Kill tests: the hidden temporary files core::writeFileAtomically writes before its rename, and
// killing a child process while one of them exists.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace peduncle::test {

/// The hidden temporary files of writes of `target` (".NAME.XXXXXXXX.tmp") that exist now.
inline std::vector<std::filesystem::path> atomicLeftovers(const std::filesystem::path& target) {
  std::vector<std::filesystem::path> found;
  const std::string prefix = "." + target.filename().string() + ".";
  for (const auto& e : std::filesystem::directory_iterator(target.parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0)
      found.push_back(e.path());
  return found;
}

/// Waits (polling every 200 us) until a temporary file of `target` exists or `pid` has ended;
/// returns false in the second case (the child is then reaped, its status in `status`).
inline bool waitForTemporary(pid_t pid, const std::filesystem::path& target, int& status) {
  while (atomicLeftovers(target).empty()) {
    if (waitpid(pid, &status, WNOHANG) != 0)
      return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

/// Kills `pid` with SIGKILL and reaps it. Returns whether the kill landed mid-write (a temporary
/// file of `target` was left behind, which is then removed).
inline bool killMidWrite(pid_t pid, const std::filesystem::path& target) {
  int status = 0;
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  const auto tmp = atomicLeftovers(target);
  for (const auto& t : tmp)
    std::filesystem::remove(t);
  return !tmp.empty();
}

/// How long (microseconds) a temporary file of `target` exists during the run of `pid`, which
/// is waited for; `status` is its exit status. 0 when none was seen.
inline long temporaryLifetime(pid_t pid, const std::filesystem::path& target, int& status) {
  using Clock = std::chrono::steady_clock;
  Clock::time_point appeared{};
  long lived = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    const bool now = !atomicLeftovers(target).empty();
    if (now && appeared == Clock::time_point{})
      appeared = Clock::now();
    if (!now && appeared != Clock::time_point{} && lived == 0)
      lived =
          std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - appeared).count();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (appeared != Clock::time_point{} && lived == 0)
    lived = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - appeared).count();
  return lived;
}

}  // namespace peduncle::test

#pragma once

#include <chrono>
#include <string>

#include "peduncle/core/base/Progress.h"

namespace peduncle::cli {

/// A progress bar on stderr: redrawn in place on a terminal, a line per 10% otherwise.
class CliProgress {
 public:
  explicit CliProgress(bool quiet = false);
  ~CliProgress();
  core::Progress& progress() { return m_progress; }

 private:
  void draw(double fraction, const std::string& message);

  core::Progress m_progress;
  bool m_quiet;
  bool m_tty;
  bool m_drawn = false;
  int m_lastDecile = -1;
  std::chrono::steady_clock::time_point m_lastDraw;
};

}  // namespace peduncle::cli

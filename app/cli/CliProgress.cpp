#include "CliProgress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace peduncle::cli {

CliProgress::CliProgress(bool quiet)
    : m_progress([this](double f, const std::string& m) { draw(f, m); }),
      m_quiet(quiet),
      m_tty(isatty(STDERR_FILENO) != 0) {}

CliProgress::~CliProgress() {
  if (m_drawn && m_tty)
    std::fputc('\n', stderr);
}

void CliProgress::draw(double fraction, const std::string& message) {
  if (m_quiet)
    return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int percent = static_cast<int>(std::lround(fraction * 100.0));
  if (m_tty) {
    const auto now = std::chrono::steady_clock::now();
    if (m_drawn && fraction < 1.0 && now - m_lastDraw < std::chrono::milliseconds(100))
      return;
    m_lastDraw = now;
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, ' ');
    std::fprintf(stderr, "\r[%s] %3d%% %-60.60s", bar.c_str(), percent, message.c_str());
    m_drawn = true;
  } else {
    const int decile = percent / 10;
    if (decile == m_lastDecile)
      return;
    m_lastDecile = decile;
    std::fprintf(stderr, "%3d%% %s\n", percent, message.c_str());
  }
  std::fflush(stderr);
}

}  // namespace peduncle::cli

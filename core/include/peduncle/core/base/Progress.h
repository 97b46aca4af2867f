#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>

namespace peduncle::core {

/// Progress and cancellation for long work, free of any GUI toolkit.
///
/// The worker calls report() with a fraction in [0, 1] and a short message, and polls
/// cancelled(). The sink (a CLI progress bar, a queued Qt signal) is a callback; it may be
/// called from worker threads, so it must be thread-safe (calls are serialised here).
class Progress {
 public:
  using Sink = std::function<void(double fraction, const std::string& message)>;

  Progress() = default;
  explicit Progress(Sink sink, const Progress* parent = nullptr)
      : m_sink(std::move(sink)), m_parent(parent) {}

  void report(double fraction, const std::string& message) {
    if (!m_sink)
      return;
    std::lock_guard<std::mutex> lock(m_mutex);
    m_sink(fraction, message);
  }
  void cancel() { m_cancelled.store(true); }
  /// True once cancel() was called here or on the parent this Progress reports into.
  bool cancelled() const { return m_cancelled.load() || (m_parent && m_parent->cancelled()); }

 private:
  Sink m_sink;
  const Progress* m_parent = nullptr;
  std::mutex m_mutex;
  std::atomic<bool> m_cancelled{false};
};

/// Reports into an optional Progress; a null pointer makes every call a no-op.
inline void reportProgress(Progress* progress, double fraction, const std::string& message) {
  if (progress)
    progress->report(fraction, message);
}
inline bool isCancelled(const Progress* progress) {
  return progress && progress->cancelled();
}

/// Scales a Progress into [begin, end) of a parent's range, for multi-step work. Cancelling the
/// parent cancels the child; get() is null when there is no parent.
class SubProgress {
 public:
  SubProgress(Progress* parent, double begin, double end, std::string prefix = {});
  Progress* get() { return m_parent ? &m_child : nullptr; }

 private:
  Progress* m_parent;
  Progress m_child;
};

}  // namespace peduncle::core

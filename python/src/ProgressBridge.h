#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>

#include "peduncle/core/base/Progress.h"

namespace peduncle::python {

/// A core::Progress for one call from Python. The sink takes the GIL (it may run on worker
/// threads while the calling thread has released it), calls `callback(fraction, message)` when
/// one was given, and cancels the work when the callback returns False, raises, or Ctrl+C is
/// pressed. After the call, rethrow() raises what the callback raised (or KeyboardInterrupt).
class ProgressBridge {
 public:
  explicit ProgressBridge(pybind11::object callback);
  ~ProgressBridge();
  ProgressBridge(const ProgressBridge&) = delete;
  ProgressBridge& operator=(const ProgressBridge&) = delete;

  core::Progress* get() { return &m_progress; }
  /// Call with the GIL held, after the work returned: raises the callback's exception, if any.
  void rethrow();

 private:
  void report(double fraction, const std::string& message);

  pybind11::object m_callback;
  std::mutex m_mutex;
  std::unique_ptr<pybind11::error_already_set> m_error;
  core::Progress m_progress;
};

}  // namespace peduncle::python

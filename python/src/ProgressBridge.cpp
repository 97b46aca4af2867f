#include "ProgressBridge.h"

namespace py = pybind11;

namespace peduncle::python {

ProgressBridge::ProgressBridge(py::object callback)
    : m_callback(std::move(callback)),
      m_progress(
          [this](double fraction, const std::string& message) { report(fraction, message); }) {}

ProgressBridge::~ProgressBridge() {
  // m_callback and m_error hold Python objects: drop them with the GIL held (the destructor runs
  // in the binding after the work, where the GIL is held again).
  std::lock_guard<std::mutex> lock(m_mutex);
  m_error.reset();
}

void ProgressBridge::report(double fraction, const std::string& message) {
  if (m_progress.cancelled())
    return;
  py::gil_scoped_acquire gil;
  try {
    if (PyErr_CheckSignals() != 0)
      throw py::error_already_set();
    if (m_callback && !m_callback.is_none()) {
      py::object answer = m_callback(fraction, message);
      if (!answer.is_none() && !answer.cast<bool>())
        m_progress.cancel();
    }
  } catch (py::error_already_set& e) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (!m_error)
      m_error = std::make_unique<py::error_already_set>(std::move(e));
    m_progress.cancel();
  }
}

void ProgressBridge::rethrow() {
  std::unique_ptr<py::error_already_set> error;
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    error = std::move(m_error);
  }
  if (error)
    throw std::move(*error);
}

}  // namespace peduncle::python

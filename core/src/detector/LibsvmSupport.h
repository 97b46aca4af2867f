#pragma once

// What the model file (Model.cpp) and training (Training.cpp) share about libsvm: its kernel
// ids, a lock for its locale-switching file functions, and temporary files (libsvm reads and
// writes models by file name only).

#include <mutex>
#include <string>

#include "peduncle/core/detector/Model.h"

namespace peduncle::core::detail {

/// libsvm's kernel_type for `kernel`.
int libsvmKernel(Kernel kernel);

/// libsvm's svm_save_model and svm_load_model switch the process locale with setlocale(), which
/// is not thread-safe; parallel training (the tuning grid) must not call them concurrently.
std::mutex& libsvmFileMutex();

/// Routes libsvm's output away from stdout (to the Progress of a trainModel running on the
/// thread, else nowhere). Call before any svm_train.
void installLibsvmPrintHook();

/// A temporary file removed at scope exit.
class TempFile {
 public:
  TempFile();
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return m_path; }
  bool ok() const { return !m_path.empty(); }

 private:
  std::string m_path;
};

}  // namespace peduncle::core::detail

#pragma once

// What the model file (Model.cpp), training (Training.cpp) and the assist model
// (ClassProposer.cpp) share about libsvm: its kernel ids, its sparse rows, svm_train with cancel
// and progress, a lock for its locale-switching file functions, and temporary files (libsvm
// reads and writes models by file name only).

#include <libsvm/svm.h>

#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/detector/Model.h"

namespace peduncle::core::detail {

/// libsvm's kernel_type for `kernel`.
int libsvmKernel(Kernel kernel);

/// libsvm's svm_save_model and svm_load_model switch the process locale with setlocale(), which
/// is not thread-safe; parallel training (the tuning grid) must not call them concurrently.
std::mutex& libsvmFileMutex();

/// Routes libsvm's output away from stdout (to the Progress of a runSvmTrain running on the
/// thread, else nowhere). Call before any svm_train.
void installLibsvmPrintHook();

/// svm_train with progress and cancel: libsvm prints '.' every 1000 solver iterations, and the
/// print hook reports them to `progress` and stops the solver when it is cancelled (within 1000
/// iterations). `what` names the fit in the first message. The caller frees the model.
Result<svm_model*> runSvmTrain(const svm_problem& problem, const svm_parameter& param,
                               const std::string& what, Progress* progress);

/// libsvm's sparse rows (zeros left out), their labels, and the svm_problem over them.
class SparseRows {
 public:
  void reserve(std::size_t rows, std::size_t dimension) {
    m_nodes.reserve(rows * (dimension + 1));
    m_start.reserve(rows);
    m_y.reserve(rows);
  }
  /// A row of `dimension` values, value(k) for k = 0 .. dimension - 1, labelled `label`.
  template <class Value>
  void add(int dimension, Value&& value, double label) {
    m_start.push_back(m_nodes.size());
    for (int k = 0; k < dimension; ++k)
      if (const double v = value(k); v != 0.0)
        m_nodes.push_back({k + 1, v});
    m_nodes.push_back({-1, 0.0});
    m_y.push_back(label);
  }
  /// Points the problem at the rows: call once, after the last add.
  void finish() {
    m_x.clear();
    for (std::size_t s : m_start)
      m_x.push_back(m_nodes.data() + s);
    m_problem.l = static_cast<int>(m_x.size());
    m_problem.y = m_y.data();
    m_problem.x = m_x.data();
  }
  const svm_problem& problem() const { return m_problem; }
  const std::vector<double>& y() const { return m_y; }
  const std::vector<svm_node*>& x() const { return m_x; }
  std::size_t rows() const { return m_x.size(); }

 private:
  std::vector<svm_node> m_nodes;
  std::vector<std::size_t> m_start;
  std::vector<svm_node*> m_x;
  std::vector<double> m_y;
  svm_problem m_problem{};
};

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

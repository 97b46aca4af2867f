#include "detector/LibsvmSupport.h"

#include <libsvm/svm.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace peduncle::core::detail {

namespace {

// libsvm talks through one global print function; route it to the Progress of the training
// running on this thread, and use it to honour cancel (libsvm prints '.' every 1000 solver
// iterations, so cancel lands within 1000 iterations).
//
// Cancel throws out of svm_train, and libsvm frees its working arrays by hand, not in
// destructors: what the solver holds (about 84 bytes per fitted point) is left behind. Found by
// the soak under heaptrack (live retrains cancelled by cloud switches and live toggles, 420 KB
// each at 5,000 points, +106 MiB in 30 minutes). So only a training big enough for a wait to
// matter throws; a smaller one (a live retrain, at most a few seconds) runs to its end, leaks
// nothing and is then dropped as cancelled.
constexpr int kThrowOnCancelAbove = 5000;
struct TrainingCancelled {};
thread_local Progress* t_progress = nullptr;
thread_local std::size_t t_dots = 0;
thread_local bool t_throwOnCancel = false;

void libsvmPrint(const char* text) {
  if (!t_progress)
    return;
  for (const char* p = text; *p; ++p)
    if (*p == '.')
      ++t_dots;
  if (t_progress->cancelled()) {
    if (t_throwOnCancel)
      throw TrainingCancelled{};
    return;
  }
  const double fraction = 0.1 + 0.8 * (1.0 - 1.0 / (1.0 + double(t_dots) / 50.0));
  t_progress->report(fraction, "libsvm: " + std::to_string(t_dots * 1000) + " iterations");
}

}  // namespace

void installLibsvmPrintHook() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&libsvmPrint); });
}

Result<svm_model*> runSvmTrain(const svm_problem& problem, const svm_parameter& param,
                               const std::string& what, Progress* progress) {
  if (const char* why = svm_check_parameter(&problem, &param))
    return Error{"", std::string("libsvm rejects the parameters: ") + why, ErrorKind::Invalid};
  installLibsvmPrintHook();
  reportProgress(progress, 0.05, "Training " + what);
  t_progress = progress;
  t_dots = 0;
  t_throwOnCancel = problem.l > kThrowOnCancelAbove;
  svm_model* trained = nullptr;
  try {
    trained = svm_train(&problem, &param);
  } catch (const TrainingCancelled&) {
    t_progress = nullptr;
    return Error::cancelled();
  }
  t_progress = nullptr;
  if (isCancelled(progress)) {
    svm_free_and_destroy_model(&trained);
    return Error::cancelled();
  }
  if (!trained)
    return Error{"", "libsvm did not train", ErrorKind::Internal};
  return trained;
}

int libsvmKernel(Kernel kernel) {
  switch (kernel) {
    case Kernel::Linear:
      return LINEAR;
    case Kernel::Poly:
      return POLY;
    case Kernel::Rbf:
      return RBF;
    case Kernel::Sigmoid:
      return SIGMOID;
  }
  return RBF;
}

std::mutex& libsvmFileMutex() {
  static std::mutex m;
  return m;
}

TempFile::TempFile() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "peduncle-libsvm-XXXXXX").string();
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  const int fd = mkstemp(buf.data());
  if (fd >= 0) {
    ::close(fd);
    m_path = buf.data();
  }
}

TempFile::~TempFile() {
  if (!m_path.empty())
    std::remove(m_path.c_str());
}

}  // namespace peduncle::core::detail

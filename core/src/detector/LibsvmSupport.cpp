#include "detector/LibsvmSupport.h"

#include <libsvm/svm.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace peduncle::core::detail {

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

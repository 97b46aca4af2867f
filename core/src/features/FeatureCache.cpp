#include "peduncle/core/features/FeatureCache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

#include "base/FileBytes.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::core {

namespace {

constexpr const char* kMagic = "PDFEAT1\n";  // then rows, cols (uint32), values, labels

/// The cache file's features when it is whole and of this configuration's width.
bool readCacheFile(const std::string& path, const FeatureConfig& featureConfig,
                   CloudFeatures& out) {
  const std::string cached = detail::readFileBytes(path);
  if (cached.size() < 16 || cached.compare(0, 8, kMagic) != 0)
    return false;
  uint32_t rows, cols;
  std::memcpy(&rows, cached.data() + 8, 4);
  std::memcpy(&cols, cached.data() + 12, 4);
  const std::size_t need = 16 + std::size_t(rows) * cols * 4 + std::size_t(rows) * 4;
  if (cached.size() != need || static_cast<int>(cols) != featureConfig.dimension())
    return false;
  out.features.values.resize(rows, cols);
  std::memcpy(out.features.values.data(), cached.data() + 16, std::size_t(rows) * cols * 4);
  out.labels.resize(rows);
  std::memcpy(out.labels.data(), cached.data() + 16 + std::size_t(rows) * cols * 4,
              std::size_t(rows) * 4);
  out.features.columns = featureConfig.columnNames();
  return true;
}

/// An exclusive flock(2) on `path` (created when missing) for the object's life. Processes on
/// one machine and, on Linux NFSv4 and the cluster file systems, across machines wait for each
/// other. The holder removes the file before it lets go, so the cache folder keeps only
/// features: whoever gets the lock afterwards finds the features written (or, when the holder
/// failed, computes them itself). When the file cannot be opened (a read-only cache) there is
/// no lock and the caller goes on without one: the rename still keeps every file whole.
class ExclusiveFileLock {
 public:
  explicit ExclusiveFileLock(std::string path)
      : m_path(std::move(path)), m_fd(::open(m_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (m_fd < 0)
      return;
    while (::flock(m_fd, LOCK_EX) != 0)
      if (errno != EINTR) {
        ::close(m_fd);
        m_fd = -1;
        return;
      }
  }
  ~ExclusiveFileLock() {
    if (m_fd >= 0) {
      ::unlink(m_path.c_str());
      ::flock(m_fd, LOCK_UN);
      ::close(m_fd);
    }
  }
  ExclusiveFileLock(const ExclusiveFileLock&) = delete;
  ExclusiveFileLock& operator=(const ExclusiveFileLock&) = delete;

 private:
  std::string m_path;
  int m_fd = -1;
};

}  // namespace

std::string featureCacheDir(const std::string& outDir, const std::string& cacheDir) {
  return cacheDir.empty() ? outDir + "/cache" : cacheDir;
}

Status createFeatureCacheDir(const std::string& cacheDir) {
  std::error_code ec;
  std::filesystem::create_directories(cacheDir, ec);
  if (ec)
    return Error{cacheDir, "cannot create the feature cache folder: " + ec.message(),
                 ErrorKind::Io};
  return {};
}

Result<CloudFeatures> cachedFeatures(const std::string& cloudPath,
                                     const FeatureConfig& featureConfig,
                                     const PreprocessConfig& preprocess,
                                     const std::string& cacheDir, bool* computed,
                                     const ReadOptions& read) {
  if (computed)
    *computed = false;
  const std::string bytes = detail::readFileBytes(cloudPath);
  if (bytes.empty())
    return Error{cloudPath, "cannot read the cloud (missing or empty)", ErrorKind::Io};
  const std::string config = featureConfig.toJson() + "|" + core::describe(preprocess);
  char name[40];
  std::snprintf(name, sizeof(name), "%016llx",
                static_cast<unsigned long long>(detail::fnv1a64(config, detail::fnv1a64(bytes))));
  const std::string path = cacheDir + "/" + name + ".features";
  CloudFeatures out;
  if (readCacheFile(path, featureConfig, out))
    return out;
  // Another process may be computing this cloud: wait for it, then look again.
  ExclusiveFileLock lock(cacheDir + "/." + name + ".lock");
  if (readCacheFile(path, featureConfig, out))
    return out;
  auto p = core::prepareCloud(cloudPath, preprocess, featureConfig, nullptr, read);
  if (!p.ok())
    return p.error();
  out.features = std::move(p.value().features);
  out.labels = p.value().cloud.labels();
  const auto rows = static_cast<uint32_t>(out.features.rows()),
             cols = static_cast<uint32_t>(out.features.cols());
  std::string blob = kMagic;
  blob.append(reinterpret_cast<const char*>(&rows), 4);
  blob.append(reinterpret_cast<const char*>(&cols), 4);
  blob.append(reinterpret_cast<const char*>(out.features.values.data()),
              std::size_t(rows) * cols * 4);
  blob.append(reinterpret_cast<const char*>(out.labels.data()), std::size_t(rows) * 4);
  if (auto st = writeFileAtomically(path, blob); !st.ok())
    return st.error();
  if (computed)
    *computed = true;
  return out;
}

}  // namespace peduncle::core

#include "peduncle/core/features/FeatureCache.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "base/FileBytes.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::core {

namespace {

constexpr const char* kMagic = "PDFEAT1\n";  // then rows, cols (uint32), values, labels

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
                                     const std::string& cacheDir) {
  const std::string bytes = detail::readFileBytes(cloudPath);
  if (bytes.empty())
    return Error{cloudPath, "cannot read the cloud (missing or empty)", ErrorKind::Io};
  const std::string config = featureConfig.toJson() + "|" + core::describe(preprocess);
  char name[40];
  std::snprintf(name, sizeof(name), "%016llx.features",
                static_cast<unsigned long long>(detail::fnv1a64(config, detail::fnv1a64(bytes))));
  const std::string path = cacheDir + "/" + name;
  const std::string cached = detail::readFileBytes(path);
  CloudFeatures out;
  if (cached.size() >= 16 && cached.compare(0, 8, kMagic) == 0) {
    uint32_t rows, cols;
    std::memcpy(&rows, cached.data() + 8, 4);
    std::memcpy(&cols, cached.data() + 12, 4);
    const std::size_t need = 16 + std::size_t(rows) * cols * 4 + std::size_t(rows) * 4;
    if (cached.size() == need && static_cast<int>(cols) == featureConfig.dimension()) {
      out.features.values.resize(rows, cols);
      std::memcpy(out.features.values.data(), cached.data() + 16, std::size_t(rows) * cols * 4);
      out.labels.resize(rows);
      std::memcpy(out.labels.data(), cached.data() + 16 + std::size_t(rows) * cols * 4,
                  std::size_t(rows) * 4);
      out.features.columns = featureConfig.columnNames();
      return out;
    }
  }
  auto p = core::prepareCloud(cloudPath, preprocess, featureConfig);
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
  return out;
}

}  // namespace peduncle::core

#include "peduncle/core/features/PreparedCloud.h"

#include <filesystem>

namespace peduncle::core {

Result<PreparedCloud> prepareCloud(const LabeledCloud& cloud, const std::string& name,
                                   const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress) {
  PreparedCloud out;
  out.name = name;
  out.sourcePoints = cloud.size();
  SubProgress pre(progress, 0.0, 0.3, name + ": ");
  auto cleaned = core::preprocess(cloud, preprocess, pre.get());
  if (!cleaned.ok())
    return cleaned.error().rephrased(name, cleaned.error().reason);
  out.cloud = std::move(cleaned.value().cloud);
  out.sourceToOut = std::move(cleaned.value().sourceToOut);
  if (isCancelled(progress))
    return Error::cancelled(name);
  SubProgress feat(progress, 0.3, 1.0, name + ": ");
  auto f = computeFeatures(out.cloud, features, feat.get());
  if (!f.ok())
    return f.error().rephrased(name, f.error().reason);
  out.features = std::move(f).value();
  return out;
}

Result<PreparedCloud> prepareCloud(const std::string& path, const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress,
                                   const ReadOptions& read) {
  const std::string name = std::filesystem::path(path).filename().string();
  SubProgress reading(progress, 0.0, 0.15, "");
  auto loaded = readCloud(path, read, reading.get());
  if (!loaded.ok())
    return loaded.error();
  SubProgress rest(progress, 0.15, 1.0, "");
  auto prepared = prepareCloud(loaded.value().cloud, name, preprocess, features, rest.get());
  if (!prepared.ok())
    return prepared.error().rephrased(path, prepared.error().reason);
  prepared.value().path = path;
  prepared.value().info = loaded.value().info;
  return prepared;
}

}  // namespace peduncle::core

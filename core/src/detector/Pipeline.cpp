#include "peduncle/core/detector/Pipeline.h"

#include <filesystem>

#include "peduncle/core/cloud/LabelSchema.h"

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
    return Error{name, cleaned.error().reason};
  out.cloud = std::move(cleaned.value().cloud);
  out.sourceToOut = std::move(cleaned.value().sourceToOut);
  if (isCancelled(progress))
    return Error{name, "cancelled"};
  SubProgress feat(progress, 0.3, 1.0, name + ": ");
  auto f = computeFeatures(out.cloud, features, feat.get());
  if (!f.ok())
    return Error{name, f.error().reason};
  out.features = std::move(f).value();
  return out;
}

Result<PreparedCloud> prepareCloud(const std::string& path, const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress) {
  const std::string name = std::filesystem::path(path).filename().string();
  SubProgress reading(progress, 0.0, 0.15, "");
  auto loaded = readCloud(path, {}, reading.get());
  if (!loaded.ok())
    return loaded.error();
  SubProgress rest(progress, 0.15, 1.0, "");
  auto prepared = prepareCloud(loaded.value().cloud, name, preprocess, features, rest.get());
  if (!prepared.ok())
    return Error{path, prepared.error().reason};
  prepared.value().path = path;
  prepared.value().info = loaded.value().info;
  return prepared;
}

void LabelledScores::append(const std::vector<float>& s, const std::vector<uint32_t>& labels) {
  for (std::size_t i = 0; i < s.size() && i < labels.size(); ++i) {
    const uint32_t l = labels[i];
    if (l != kPeduncle && l != kPepper && l != kOtherPlant)
      continue;
    scores.push_back(s[i]);
    positive.push_back(l == kPeduncle ? 1 : 0);
  }
}

Result<EvaluationSummary> summarise(const LabelledScores& scores) {
  if (scores.scores.empty())
    return Error{"",
                 "no labelled points to evaluate (label some points pepper, peduncle or other)"};
  auto curve = precisionRecall(scores.scores, scores.positive);
  if (!curve.ok())
    return curve.error();
  EvaluationSummary s;
  s.curve = std::move(curve).value();
  s.points = s.curve.points;
  s.positives = s.curve.positives;
  return s;
}

SubProgress::SubProgress(Progress* parent, double begin, double end, std::string prefix)
    : m_parent(parent),
      m_child(
          [parent, begin, end, prefix](double f, const std::string& m) {
            parent->report(begin + (end - begin) * f, prefix + m);
          },
          parent) {}

}  // namespace peduncle::core

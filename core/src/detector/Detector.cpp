#include "peduncle/core/detector/Detector.h"

#include <algorithm>
#include <limits>

#include "peduncle/core/detector/BatchPredictor.h"

namespace peduncle::core {

Result<Model> trainDetector(const std::vector<const PreparedCloud*>& clouds,
                            const DetectorConfig& config, Progress* progress) {
  TrainingSet set;
  set.dimension = config.features.dimension();
  for (const PreparedCloud* p : clouds)
    set.append(p->features, p->cloud.labels(), p->name, config.train.roles());
  SubProgress fit(progress, 0.0, 0.9);
  auto model = trainModel(set, config.features, config.preprocess, config.train, fit.get());
  if (!model.ok())
    return model;
  Model& m = model.value();
  BatchPredictor predictor(m);
  LabelledScores scores;
  for (const PreparedCloud* p : clouds)
    scores.append(predictor.decision(p->features), p->cloud.labels(), m.roles());
  if (auto s = summarise(scores); s.ok()) {
    m.training.trainAucPr = s.value().curve.aucPr;
    m.training.trainAveragePrecision = s.value().curve.averagePrecision;
  }
  if (progress)
    progress->report(1.0, "trained");
  return model;
}

std::string evaluationGroup(const std::string& by, const std::string& id, const std::string& colour,
                            int trip) {
  if (by == "cloud")
    return id;
  if (by == "colour")
    return colour;
  if (by == "trip")
    return "trip" + std::to_string(trip);
  return {};
}

Result<ModelEvaluation> evaluateModel(const Model& model,
                                      const std::vector<EvaluationInput>& clouds,
                                      const PreprocessConfig& preprocess, Progress* progress,
                                      const ClassRoles* roles, const ReadOptions& read) {
  const ClassRoles used = roles ? *roles : model.roles();
  BatchPredictor predictor(model);
  ModelEvaluation out;
  std::vector<std::pair<std::string, LabelledScores>> groups;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    SubProgress sub(progress, double(c) / double(clouds.size()),
                    double(c + 1) / double(clouds.size()));
    auto p = prepareCloud(clouds[c].path, preprocess, model.features, sub.get(), read);
    if (!p.ok())
      return p.error();
    if (progress && progress->cancelled())
      return Error::cancelled();
    const auto scores = predictor.decision(p.value().features);
    out.scores.append(scores, p.value().cloud.labels(), used);
    if (clouds[c].group.empty())
      continue;
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.first == clouds[c].group; });
    if (it == groups.end()) {
      groups.emplace_back(clouds[c].group, LabelledScores{});
      it = groups.end() - 1;
    }
    it->second.append(scores, p.value().cloud.labels(), used);
  }
  auto overall = summarise(out.scores);
  if (!overall.ok()) {
    std::string names;
    for (const auto& c : clouds)
      names += (names.empty() ? "" : ", ") + c.path;
    return overall.error().rephrased("", names + ": " + overall.error().reason);
  }
  out.overall = std::move(overall).value();
  for (const auto& [name, scores] : groups) {
    auto s = summarise(scores);
    if (s.ok())  // a group without labelled points has nothing to report
      out.groups.emplace_back(name, std::move(s).value());
  }
  return out;
}

Result<ScoredCloud> scoreCloud(const Model& model, const LabeledCloud& cloud,
                               const std::string& name, Progress* progress) {
  SubProgress prep(progress, 0.0, 0.7);
  auto prepared = prepareCloud(cloud, name, model.preprocess, model.features, prep.get());
  if (!prepared.ok())
    return prepared.error();
  if (progress && progress->cancelled())
    return Error::cancelled();
  ScoredCloud out;
  out.prepared = std::move(prepared).value();
  SubProgress scoring(progress, 0.7, 1.0);
  out.scores = BatchPredictor(model).decision(out.prepared.features, scoring.get());
  const auto& map = out.prepared.sourceToOut;
  out.sourceScores.assign(cloud.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < cloud.size() && i < map.size(); ++i)
    if (map[i] >= 0)
      out.sourceScores[i] = out.scores[static_cast<std::size_t>(map[i])];
  return out;
}

}  // namespace peduncle::core

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "CliProgress.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::cli {

namespace {

struct PredictOptions {
  std::string model, in, out;
  double threshold = 0.0;
  PreprocessFlags pre;
  bool json = false;
};

int runPredict(const PredictOptions& o) {
  CliProgress bar(o.json);
  auto model = core::Model::load(o.model);
  if (!model.ok())
    return failInput(model.error());
  const auto& m = model.value();
  core::PreprocessConfig pre = m.preprocess;  // what the model was trained with
  if (auto why = o.pre.apply(pre); !why.empty()) {
    std::cerr << "peduncle predict: " << why << "\n";
    return kExitUsage;
  }
  const auto t0 = std::chrono::steady_clock::now();
  core::SubProgress prep(&bar.progress(), 0.0, 0.6);
  auto prepared = core::prepareCloud(o.in, pre, m.features, prep.get());
  if (!prepared.ok())
    return failInput(prepared.error());
  auto& p = prepared.value();
  core::SubProgress scoring(&bar.progress(), 0.6, 0.95);
  core::BatchPredictor predictor(m);
  const auto t1 = std::chrono::steady_clock::now();
  const auto scores = predictor.decision(p.features, scoring.get());
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<uint32_t> predicted(scores.size());
  std::size_t positives = 0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    predicted[i] = scores[i] >= o.threshold ? 2u : 0u;
    positives += predicted[i] == 2u;
  }
  p.cloud.setScores(scores);
  core::WriteOptions w;
  w.extraFields = {{"predicted", &predicted}};
  if (auto st = core::writeCloud(o.out, p.cloud, w); !st.ok())
    return failInput(st.error());
  nlohmann::ordered_json j;
  j["points"] = p.cloud.size();
  j["input_points"] = p.sourcePoints;
  j["predicted_peduncle"] = positives;
  j["threshold"] = o.threshold;
  j["predictor"] = predictor.path();
  j["support_vectors"] = m.supportVectors();
  j["seconds_prepare"] = std::chrono::duration<double>(t1 - t0).count();
  j["seconds_scoring"] = std::chrono::duration<double>(t2 - t1).count();
  j["out"] = o.out;
  if (o.json)
    std::cout << j.dump() << "\n";
  else
    std::cout << "scored " << p.cloud.size() << " points (" << p.sourcePoints
              << " before preprocessing): " << positives << " predicted peduncle at threshold "
              << o.threshold << "\nwrote " << o.out << " (fields: label = input label, score, "
              << "predicted = 2 peduncle / 0 not)\n";
  return kExitOk;
}

}  // namespace

void addPredictCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<PredictOptions>();
  auto* sub = app.add_subcommand(
      "predict", "Score every point (after the model's preprocessing) and write the scored cloud");
  sub->add_option("--model", opts->model, "model file from `peduncle train`")->required();
  sub->add_option("--in", opts->in, "cloud to score")->required();
  sub->add_option("--out", opts->out, "scored cloud (.ply, .pcd or .xyz)")->required();
  sub->add_option("--threshold", opts->threshold,
                  "decision value at or above which a point is "
                  "peduncle (default 0)");
  opts->pre.add(sub);
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runPredict(*opts); }; });
}

}  // namespace peduncle::cli

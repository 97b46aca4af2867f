// Batch scoring as a plan: one task per cloud (SweepPlan.h).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "base/FileBytes.h"
#include "base/JsonLimits.h"
#include "eval/PlanFiles.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/features/PreparedCloud.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

constexpr const char* kScoresMagic = "PDSCORE1";  // then count (uint64), floats, uint8 flags

std::string scoresPath(const std::string& dir, std::size_t index) {
  return (fs::path(dir) / "cells" / (std::to_string(index) + ".scores")).string();
}

ordered_json summaryJson(const ScoredCloudSummary& s) {
  ordered_json j;
  j["id"] = s.id;
  j["scored"] = s.scored;
  j["input_points"] = s.inputPoints;
  j["points"] = s.points;
  j["predicted_peduncle"] = s.predictedPeduncle;
  j["labelled"] = s.labelled;
  j["positives"] = s.positives;
  j["auc_pr"] = s.aucPr;
  j["average_precision"] = s.averagePrecision;
  j["seconds"] = s.seconds;
  return j;
}

ScoredCloudSummary summaryFromJson(const nlohmann::json& j) {
  ScoredCloudSummary s;
  s.id = j.at("id").get<std::string>();
  s.scored = j.at("scored").get<std::string>();
  s.inputPoints = detail::jsonInteger<std::size_t>(j.at("input_points"));
  s.points = detail::jsonInteger<std::size_t>(j.at("points"));
  s.predictedPeduncle = detail::jsonInteger<std::size_t>(j.at("predicted_peduncle"));
  s.labelled = detail::jsonInteger<std::size_t>(j.at("labelled"));
  s.positives = detail::jsonInteger<std::size_t>(j.at("positives"));
  s.aucPr = detail::numberOrNan(j.at("auc_pr"));
  s.averagePrecision = detail::numberOrNan(j.at("average_precision"));
  s.seconds = j.at("seconds").get<double>();
  return s;
}

TaskEstimate estimateScoreCell(const ScorePlan& plan) {
  // Preparing a cloud (features) takes about 1 ms a point, scoring far less.
  std::size_t biggest = 0;
  for (const auto& c : plan.clouds) {
    std::error_code ec;
    const auto bytes = fs::file_size(c.path, ec);
    if (!ec)
      biggest = std::max<std::size_t>(biggest, static_cast<std::size_t>(bytes));
  }
  std::error_code ec;
  const auto modelBytes = fs::file_size(plan.model, ec);
  TaskEstimate e;
  const double points = double(biggest) / 20.0;
  e.seconds = 120 + points * 2e-3;
  e.memMb = static_cast<std::size_t>(512 + 8.0 * double(biggest) / 1e6 +
                                     (ec ? 0.0 : 3.0 * double(modelBytes) / 1e6));
  return e;
}

}  // namespace

Status writeScorePlan(const std::string& dirIn, ScorePlan plan) {
  if (plan.clouds.empty())
    return Error{"", "no clouds to score", ErrorKind::Invalid};
  const std::string dir = detail::absolutePath(dirIn);
  auto model = Model::load(plan.model);
  if (!model.ok())
    return model.error();
  if (auto st = detail::preparePlanFolder(dir); !st.ok())
    return st;
  if (auto st = detail::absoluteClouds(plan.clouds); !st.ok())
    return st;
  std::set<std::string> ids;
  for (const auto& c : plan.clouds)
    if (!ids.insert(c.id).second)
      return Error{c.path, "two clouds have the id '" + c.id + "' (their scored files would clash)",
                   ErrorKind::Invalid};
  plan.model = detail::absolutePath(plan.model);
  plan.outDir = detail::absolutePath(plan.outDir.empty() ? dir + "/scored" : plan.outDir);
  std::error_code ec;
  fs::create_directories(plan.outDir, ec);
  if (ec)
    return Error{plan.outDir, "cannot create the output folder: " + ec.message(), ErrorKind::Io};
  plan.slurm.cpusPerTask = std::max(1, plan.slurm.cpusPerTask);
  ordered_json j;
  j["model"] = plan.model;
  j["dataset"] = plan.dataset.empty() ? "" : detail::absolutePath(plan.dataset);
  j["split"] = plan.split;
  j["subset"] = plan.subset;
  j["threshold"] = plan.threshold;
  j["out"] = plan.outDir;
  j["clouds"] = detail::cloudsToJson(plan.clouds);
  return detail::writePlanFiles(dir, "predict", j, plan.clouds.size(), plan.slurm,
                                estimateScoreCell(plan), "cloud");
}

namespace {

Result<ScorePlan> parseScorePlan(const detail::PlanHead& head) {
  ScorePlan plan;
  std::string field;
  try {
    const auto j = nlohmann::json::parse(head.text);
    for (const char* f : {"model", "dataset", "split", "subset", "out"}) {
      field = f;
      (void)j.at(f).get<std::string>();
    }
    plan.model = j.at("model").get<std::string>();
    plan.dataset = j.at("dataset").get<std::string>();
    plan.split = j.at("split").get<std::string>();
    plan.subset = j.at("subset").get<std::string>();
    plan.outDir = j.at("out").get<std::string>();
    field = "threshold";
    plan.threshold = j.at("threshold").get<double>();
    field = "slurm";
    detail::readPlanSlurm(j, plan.slurm);
    field = "clouds";
    plan.clouds = detail::cloudsFromJson(j.at("clouds"));
  } catch (const std::exception& e) {
    return Error{head.file(), "field \"" + field + "\": " + e.what(), ErrorKind::Format};
  }
  if (plan.clouds.empty())
    return Error{head.file(), "field \"clouds\": no clouds", ErrorKind::Format};
  return plan;
}

}  // namespace

Result<ScorePlan> readScorePlan(const std::string& dir) {
  auto loaded = detail::loadPlan(dir, "predict", parseScorePlan);
  if (!loaded.ok())
    return loaded.error();
  return std::move(loaded).value().plan;
}

Result<ScoredCloudSummary> runScorePlanCell(const std::string& dirIn, std::size_t index,
                                            Progress* progress) {
  auto loaded = detail::loadPlan(dirIn, "predict", parseScorePlan);
  if (!loaded.ok())
    return loaded.error();
  const std::string& dir = loaded.value().head.dir;
  const ScorePlan& plan = loaded.value().plan;
  if (auto st = detail::checkTaskIndex(loaded.value().head, index, plan.clouds.size(), "cloud");
      !st.ok())
    return st.error();
  const auto started = std::chrono::steady_clock::now();
  const TuneCloud& cloud = plan.clouds[index];
  detail::TaskCell task(loaded.value().head, "predict", index);
  task.json["id"] = cloud.id;
  auto fail = [&](const Error& e) { return task.fail(e); };
  auto model = Model::load(plan.model);
  if (!model.ok())
    return fail(model.error());
  const Model& m = model.value();
  SubProgress prep(progress, 0.0, 0.6);
  auto prepared = prepareCloud(cloud.path, m.preprocess, m.features, prep.get());
  if (!prepared.ok())
    return fail(prepared.error());
  auto& p = prepared.value();
  SubProgress scoring(progress, 0.6, 0.95);
  BatchPredictor predictor(m);
  predictor.setThreads(detail::taskThreads(plan.slurm.cpusPerTask));
  const auto scores = predictor.decision(p.features, scoring.get());
  if (isCancelled(progress))
    return Error::cancelled();
  ScoredCloudSummary s;
  s.id = cloud.id;
  s.scored = (fs::path(plan.outDir) / (cloud.id + ".ply")).string();
  s.inputPoints = p.sourcePoints;
  s.points = p.cloud.size();
  std::vector<uint32_t> predicted(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) {
    predicted[i] = scores[i] >= plan.threshold ? 2u : 0u;
    s.predictedPeduncle += predicted[i] == 2u;
  }
  LabelledScores labelled;
  labelled.append(scores, p.cloud.labels(), m.positiveLabel);
  s.labelled = labelled.scores.size();
  for (uint8_t v : labelled.positive)
    s.positives += v;
  s.aucPr = s.averagePrecision = std::nan("");
  if (auto sum = summarise(labelled); sum.ok()) {
    s.aucPr = sum.value().curve.aucPr;
    s.averagePrecision = sum.value().curve.averagePrecision;
  }
  p.cloud.setScores(scores);
  WriteOptions w;
  w.extraFields = {{"predicted", &predicted}};
  if (auto st = writeCloud(s.scored, p.cloud, w); !st.ok())
    return fail(st.error());
  // The labelled scores, for collect's AUC over every cloud.
  const uint64_t n = labelled.scores.size();
  std::string blob = kScoresMagic;
  blob.append(reinterpret_cast<const char*>(&n), 8);
  blob.append(reinterpret_cast<const char*>(labelled.scores.data()), n * sizeof(float));
  blob.append(reinterpret_cast<const char*>(labelled.positive.data()), n);
  if (auto st = writeFileAtomically(scoresPath(dir, index), blob); !st.ok())
    return fail(st.error());
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  task.json["cloud"] = summaryJson(s);
  if (auto st = task.finish(); !st.ok())
    return st.error();
  return s;
}

Result<ScoreCollection> collectScorePlan(const std::string& dirIn, ScoreCollection* partial) {
  auto loaded = detail::loadPlan(dirIn, "predict", parseScorePlan);
  if (!loaded.ok())
    return loaded.error();
  const std::string& dir = loaded.value().head.dir;
  ScoreCollection c;
  c.plan = loaded.value().plan;
  LabelledScores all;
  c.status = detail::collectTasks(
      loaded.value().head, c.plan.clouds.size(), "cloud",
      [&](std::size_t i, const nlohmann::json& j) {
        return j.at("id").get<std::string>() == c.plan.clouds[i].id;
      },
      [&](std::size_t i, const nlohmann::json& j) -> std::string {
        auto s = summaryFromJson(j.at("cloud"));
        const std::string blob = detail::readFileBytes(scoresPath(dir, i));
        uint64_t n = 0;
        if (blob.size() >= 16 && blob.compare(0, 8, kScoresMagic) == 0)
          std::memcpy(&n, blob.data() + 8, 8);
        if (blob.size() < 16 || blob.compare(0, 8, kScoresMagic) != 0 || n != s.labelled ||
            blob.size() != 16 + n * (sizeof(float) + 1))
          return "its scores file is missing or damaged";
        const std::size_t before = all.scores.size();
        all.scores.resize(before + n);
        all.positive.resize(before + n);
        std::memcpy(all.scores.data() + before, blob.data() + 16, n * sizeof(float));
        std::memcpy(all.positive.data() + before, blob.data() + 16 + n * sizeof(float), n);
        c.clouds.push_back(s);
        return {};
      });
  c.labelled = all.scores.size();
  for (uint8_t v : all.positive)
    c.positives += v;
  c.aucPr = c.averagePrecision = std::nan("");
  if (auto sum = summarise(all); sum.ok()) {
    c.aucPr = sum.value().curve.aucPr;
    c.averagePrecision = sum.value().curve.averagePrecision;
  }
  if (partial)
    *partial = c;
  if (!c.status.complete())
    return Error{dir, c.status.describe("cloud"), ErrorKind::Invalid};
  ordered_json j;
  j["model"] = c.plan.model;
  j["dataset"] = c.plan.dataset;
  j["split"] = c.plan.split;
  j["subset"] = c.plan.subset;
  j["threshold"] = c.plan.threshold;
  j["clouds"] = c.clouds.size();
  j["labelled"] = c.labelled;
  j["positives"] = c.positives;
  j["auc_pr"] = c.aucPr;
  j["average_precision"] = c.averagePrecision;
  ordered_json list = ordered_json::array();
  for (const auto& s : c.clouds)
    list.push_back(summaryJson(s));
  j["per_cloud"] = list;
  if (auto st = writeFileAtomically(c.plan.outDir + "/summary.json", j.dump(2) + "\n"); !st.ok())
    return st.error();
  auto st = writeFileAtomically(c.plan.outDir + "/summary.csv", [&](std::ostream& o) {
    o << "id,scored,input_points,points,predicted_peduncle,labelled,positives,auc_pr,"
         "average_precision,seconds\n";
    char buf[512];
    for (const auto& s : c.clouds) {
      std::snprintf(buf, sizeof(buf), "%zu,%zu,%zu,%zu,%zu,%.17g,%.17g,%.3f\n", s.inputPoints,
                    s.points, s.predictedPeduncle, s.labelled, s.positives, s.aucPr,
                    s.averagePrecision, s.seconds);
      o << s.id << "," << s.scored << "," << buf;
    }
    return std::string();
  });
  if (!st.ok())
    return st.error();
  return c;
}

}  // namespace peduncle::core

// peduncle cutpose: per pepper, where to cut its peduncle (and, with --truth, how well).

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/pose/CloudCuts.h"
#include "peduncle/core/pose/CutEvaluation.h"

namespace peduncle::cli {

namespace {

struct CutposeOptions {
  std::string model, pepperModel, out, fruit = "auto", detections = "model";
  CloudSelection clouds;
  ClassOptions classes;
  std::optional<double> cutDistance;
  float threshold = core::kDefaultCutThreshold;
  bool json = false, truth = false;
};

nlohmann::ordered_json vec(const Eigen::Vector3f& v) {
  auto r = [](float x) { return std::round(static_cast<double>(x) * 1e6) / 1e6; };
  return {r(v.x()), r(v.y()), r(v.z())};
}

nlohmann::ordered_json summaryJson(const core::CutSummary& s) {
  nlohmann::ordered_json j;
  j["peppers"] = s.peppers;
  j["counted"] = s.counted;
  j["found"] = s.found;
  j["succeeded"] = s.succeeded;
  j["success_rate"] = s.successRate;
  j["median_distance_mm"] = s.medianDistanceMm;
  j["median_axis_error_deg"] = s.medianAxisDegrees;
  j["hidden"] = s.hidden;
  j["hidden_guessed"] = s.hiddenGuessed;
  return j;
}

std::string summaryText(const core::CutSummary& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << 100.0 * s.successRate << " % cut (" << s.succeeded
    << " of " << s.counted << " peppers with a peduncle at least half visible; " << s.found
    << " found), median distance " << s.medianDistanceMm << " mm, median axis error "
    << s.medianAxisDegrees << " deg; " << s.hidden << " hidden peduncles, " << s.hiddenGuessed
    << " of them cut anyway";
  return o.str();
}

int runCutpose(const CutposeOptions& o) {
  auto refs = o.clouds.resolve();
  if (!refs.ok())
    return CloudSelection::fail("cutpose", refs.error());
  CliProgress bar(o.json);
  auto model = core::Model::load(o.model);
  if (!model.ok())
    return failInput(model.error());
  // The stalk is the target class (--target, the dataset's, else peduncle), the fruit the
  // schema's fruit class (LabelSchema::fruitId: "role": "fruit", else pepper or fruit).
  int exitCode = kExitOk;
  const auto classes = o.classes.resolveOrReport("cutpose", o.clouds, exitCode);
  if (!classes)
    return exitCode;
  const auto fruit = classes->fruit();
  if (!fruit.ok()) {
    std::cerr << "peduncle cutpose: " << fruit.error().reason << "\n";
    return kExitUsage;
  }
  if (model.value().positiveLabel != classes->roles.target)
    return failInput(core::Error{o.model,
                                 "finds '" + model.value().className(model.value().positiveLabel) +
                                     "'; --model wants the detector of '" +
                                     classes->schema->nameOf(classes->roles.target) +
                                     "' (a pepper model, the fruit finder, goes in --pepper-model)",
                                 core::ErrorKind::Invalid});
  std::optional<core::Model> pepper;
  if (!o.pepperModel.empty()) {
    auto p = core::Model::load(o.pepperModel);
    if (!p.ok())
      return failInput(p.error());
    pepper = std::move(p).value();
  }
  if (o.fruit == "model" && !pepper) {
    std::cerr << "peduncle cutpose: --fruit model needs --pepper-model\n";
    return kExitUsage;
  }
  core::CutPoseParams params;
  params.cutDistance = o.cutDistance ? *o.cutDistance : o.clouds.cutDistance();
  params.threshold = o.threshold;
  params.peduncleLabel = classes->roles.target;
  params.fruitLabel = fruit.value();
  const auto source = o.fruit == "labels"  ? core::FruitSource::Labels
                      : o.fruit == "model" ? core::FruitSource::Model
                                           : core::FruitSource::Auto;

  nlohmann::ordered_json out;
  out["model"] = o.model;
  out["cut_distance"] = params.cutDistance;
  out["threshold"] = params.threshold;
  out["clouds"] = nlohmann::ordered_json::array();
  std::vector<core::PepperCutResult> allResults;
  std::map<std::string, std::vector<core::PepperCutResult>> byTrip;
  const auto& list = refs.value();
  for (std::size_t c = 0; c < list.size(); ++c) {
    const auto& ref = list[c];
    const auto t0 = std::chrono::steady_clock::now();
    core::SubProgress part(&bar.progress(), double(c) / list.size(), double(c + 1) / list.size());
    auto loaded = core::readCloud(ref.path, classes->read());
    if (!loaded.ok())
      return failInput(loaded.error());
    auto cuts = core::cutPoses(
        model.value(), pepper ? &*pepper : nullptr, loaded.value().cloud, ref.path, params, source,
        o.detections == "labels" ? core::DetectionSource::Labels : core::DetectionSource::Model,
        part.get());
    if (!cuts.ok())
      return failInput(cuts.error().file.empty()
                           ? cuts.error().rephrased(ref.path, cuts.error().reason)
                           : cuts.error());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& cc = cuts.value();
    nlohmann::ordered_json cj;
    cj["file"] = ref.path;
    cj["seconds"] = seconds;
    cj["seconds_scores_to_poses"] = cc.secondsPoses;
    cj["fruit_source"] = cc.fruitSource;
    cj["peppers"] = nlohmann::ordered_json::array();
    for (const auto& p : cc.peppers) {
      nlohmann::ordered_json pj;
      pj["id"] = p.id;
      pj["status"] = core::cutStatusName(p.status);
      pj["reason"] = p.reason;
      const bool ok = p.status == core::CutStatus::Ok;
      pj["cut_point"] = ok ? vec(p.cutPoint) : nlohmann::ordered_json();
      pj["axis"] = ok ? vec(p.axis) : nlohmann::ordered_json();
      pj["approach"] = ok ? vec(p.approach) : nlohmann::ordered_json();
      pj["confidence"] = std::round(p.confidence * 1000.0) / 1000.0;
      pj["support"] = p.support;
      pj["fruit_centre"] = vec(p.fruitCentre);
      pj["fruit_radius"] = std::round(p.fruitRadius * 1e6) / 1e6;
      pj["residual_mm"] = std::round(p.residual * 1e4) / 10.0;
      cj["peppers"].push_back(pj);
    }
    if (o.truth) {
      if (ref.truth.empty())
        return failInput(core::Error{ref.path,
                                     "--truth: there is no truth file for this cloud (expected " +
                                         core::truthPathFor(ref.path) + ")",
                                     core::ErrorKind::Io});
      auto truth = core::readTruth(ref.truth);
      if (!truth.ok())
        return failInput(truth.error());
      core::placeTruthCuts(truth.value(), params.cutDistance);
      const auto results = core::evaluateCuts(cc.peppers, truth.value());
      cj["truth_file"] = ref.truth;
      cj["truth"] = nlohmann::ordered_json::array();
      for (const auto& r : results) {
        nlohmann::ordered_json rj;
        rj["truth_id"] = r.truthId;
        rj["pose_id"] = r.poseId;
        rj["colour"] = r.colour;
        rj["occlusion"] = r.occlusion;
        rj["peduncle_visible"] = r.peduncleVisible;
        rj["status"] = r.poseId ? core::cutStatusName(r.status) : "not_found";
        rj["distance_mm"] = r.distanceMm;
        rj["along_mm"] = r.alongMm;
        rj["stalk_length_mm"] = r.stalkLengthMm;
        rj["axis_error_deg"] = r.axisErrorDegrees;
        rj["success"] = r.success;
        rj["counted"] = r.counted;
        cj["truth"].push_back(rj);
        allResults.push_back(r);
        byTrip["trip" + std::to_string(ref.trip)].push_back(r);
      }
    }
    out["clouds"].push_back(cj);
    if (!o.json) {
      std::cout << ref.path << ": " << cc.peppers.size() << " pepper(s), " << std::fixed
                << std::setprecision(2) << seconds << " s\n";
      for (const auto& p : cc.peppers) {
        std::cout << "  pepper " << p.id << ": " << core::cutStatusName(p.status);
        if (p.status == core::CutStatus::Ok)
          std::cout << std::setprecision(4) << " cut at (" << p.cutPoint.x() << ", "
                    << p.cutPoint.y() << ", " << p.cutPoint.z() << ") axis (" << p.axis.x() << ", "
                    << p.axis.y() << ", " << p.axis.z() << ") confidence " << std::setprecision(2)
                    << p.confidence << ", " << p.support << " detections";
        else
          std::cout << ": " << p.reason;
        std::cout << "\n";
      }
    }
  }
  if (o.truth) {
    nlohmann::ordered_json ev = summaryJson(core::summariseCuts(allResults));
    for (const char* key : {"colour", "occlusion"}) {
      nlohmann::ordered_json g = nlohmann::ordered_json::object();
      for (const auto& [name, s] : core::summariseCutsBy(allResults, key))
        g[name] = summaryJson(s);
      ev[std::string("by_") + key] = g;
    }
    nlohmann::ordered_json trips = nlohmann::ordered_json::object();
    for (const auto& [name, r] : byTrip)
      trips[name] = summaryJson(core::summariseCuts(r));
    ev["by_trip"] = trips;
    out["evaluation"] = ev;
    if (!o.json)
      std::cout << "cut success: " << summaryText(core::summariseCuts(allResults)) << "\n";
  }
  if (!o.out.empty()) {
    if (auto st = core::writeFileAtomically(o.out, out.dump(1) + "\n"); !st.ok())
      return failInput(st.error());
    if (!o.json)
      std::cout << "wrote " << o.out << "\n";
  }
  if (o.json)
    std::cout << out.dump() << "\n";
  return kExitOk;
}

}  // namespace

void addCutposeCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<CutposeOptions>();
  auto* sub = app.add_subcommand(
      "cutpose", "Per pepper, where to cut its peduncle: cut point, axis, approach, confidence");
  sub->add_option("--model", opts->model, "peduncle detector from `peduncle train`")->required();
  sub->add_option("--pepper-model", opts->pepperModel,
                  "fruit finder from `peduncle train --target pepper` (else the cloud's painted "
                  "pepper labels)");
  sub->add_option("--fruit", opts->fruit,
                  "where the fruit comes from: auto (the pepper model if given, else the "
                  "labels), labels or model")
      ->check(CLI::IsMember({"auto", "labels", "model"}));
  sub->add_option("--detections", opts->detections,
                  "where the peduncle points come from: model (the detector's scores, default) "
                  "or labels (the cloud's painted peduncle: the pose of the ground truth)")
      ->check(CLI::IsMember({"model", "labels"}));
  opts->clouds.add(sub, "test");
  opts->classes.add(sub,
                    "the stalk: the detector's class and, with --detections labels, the "
                    "painted one; the fruit is the schema's fruit class",
                    false);
  sub->add_option("--cut-distance", opts->cutDistance,
                  "metres along the stalk from the fruit top (default: the manifest's, else "
                  "0.015)")
      ->check(CLI::Range(0.001, 0.2));
  sub->add_option("--threshold", opts->threshold,
                  "decision value above which a point is a peduncle detection (default -0.8)")
      ->check(finiteNumber());
  sub->add_flag("--truth", opts->truth,
                "compare with the truth files (NAME.truth.json beside each cloud, or the "
                "manifest's): distance to the centreline, axis error, success");
  sub->add_option("--out", opts->out, "also write the JSON to this file (atomically)");
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runCutpose(*opts); }; });
}

}  // namespace peduncle::cli

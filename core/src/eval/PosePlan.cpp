// Cut poses over many clouds, and as a plan: one task per cloud (PosePlan.h).

#include "peduncle/core/eval/PosePlan.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "base/JsonLimits.h"
#include "eval/PlanFiles.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/TruthFile.h"
#include "peduncle/core/pose/CutEvaluation.h"

namespace peduncle::core {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

ordered_json vec(const Eigen::Vector3f& v) {
  auto r = [](float x) { return std::round(static_cast<double>(x) * 1e6) / 1e6; };
  return {r(v.x()), r(v.y()), r(v.z())};
}

ordered_json truthResultJson(const PepperCutResult& r) {
  ordered_json rj;
  rj["truth_id"] = r.truthId;
  rj["pose_id"] = r.poseId;
  rj["colour"] = r.colour;
  rj["occlusion"] = r.occlusion;
  rj["peduncle_visible"] = r.peduncleVisible;
  rj["status"] = r.poseId ? cutStatusName(r.status) : "not_found";
  rj["distance_mm"] = r.distanceMm;
  rj["along_mm"] = r.alongMm;
  rj["stalk_length_mm"] = r.stalkLengthMm;
  rj["axis_error_deg"] = r.axisErrorDegrees;
  rj["success"] = r.success;
  rj["counted"] = r.counted;
  return rj;
}

PepperCutResult truthResultFromJson(const nlohmann::json& j) {
  PepperCutResult r;
  r.truthId = detail::jsonInteger<int>(j.at("truth_id"));
  r.poseId = detail::jsonInteger<int>(j.at("pose_id"));
  r.colour = j.at("colour").get<std::string>();
  r.occlusion = j.at("occlusion").get<std::string>();
  r.peduncleVisible = j.at("peduncle_visible").get<float>();
  const std::string status = j.at("status").get<std::string>();
  bool known = status == "not_found" && r.poseId == 0;
  for (CutStatus s :
       {CutStatus::Ok, CutStatus::NoPeduncle, CutStatus::Occluded, CutStatus::Ambiguous})
    if (status == cutStatusName(s)) {
      r.status = s;
      known = true;
    }
  if (!known)
    throw std::invalid_argument("unknown cut status '" + status + "'");
  r.distanceMm = j.at("distance_mm").get<double>();
  r.alongMm = j.at("along_mm").get<double>();
  r.stalkLengthMm = j.at("stalk_length_mm").get<double>();
  r.axisErrorDegrees = j.at("axis_error_deg").get<double>();
  r.success = j.at("success").get<bool>();
  r.counted = j.at("counted").get<bool>();
  return r;
}

const char* fruitName(FruitSource s) {
  return s == FruitSource::Labels ? "labels" : s == FruitSource::Model ? "model" : "auto";
}

ordered_json poseCloudsToJson(const std::vector<PoseCloud>& clouds) {
  ordered_json a = ordered_json::array();
  for (const auto& c : clouds)
    a.push_back({{"id", c.id}, {"path", c.path}, {"truth", c.truth}, {"trip", c.trip}});
  return a;
}

TaskEstimate estimatePoseCell(const PosePlan& plan) {
  // Like scoring a cloud (features about 1 ms a point), then the poses, far less.
  std::size_t biggest = 0;
  for (const auto& c : plan.clouds) {
    std::error_code ec;
    const auto bytes = fs::file_size(c.path, ec);
    if (!ec)
      biggest = std::max<std::size_t>(biggest, static_cast<std::size_t>(bytes));
  }
  TaskEstimate e;
  e.seconds = 120 + double(biggest) / 20.0 * 2e-3;
  e.memMb = static_cast<std::size_t>(512 + 12.0 * double(biggest) / 1e6);
  return e;
}

Result<PosePlan> parsePosePlan(const detail::PlanHead& head) {
  PosePlan plan;
  auto& s = plan.settings;
  std::string field;
  try {
    const auto j = nlohmann::json::parse(head.text);
    field = "model";
    s.model = j.at("model").get<std::string>();
    field = "pepper_model";
    s.pepperModel = j.at("pepper_model").get<std::string>();
    field = "cut_distance";
    s.params.cutDistance = j.at("cut_distance").get<double>();
    field = "threshold";
    s.params.threshold = j.at("threshold").get<float>();
    field = "fruit";
    const std::string fruit = j.at("fruit").get<std::string>();
    if (fruit != "auto" && fruit != "labels" && fruit != "model")
      throw std::invalid_argument("not auto, labels or model");
    s.fruit = fruit == "labels"  ? FruitSource::Labels
              : fruit == "model" ? FruitSource::Model
                                 : FruitSource::Auto;
    field = "detections";
    const std::string detections = j.at("detections").get<std::string>();
    if (detections != "model" && detections != "labels")
      throw std::invalid_argument("not model or labels");
    s.detections = detections == "labels" ? DetectionSource::Labels : DetectionSource::Model;
    field = "truth";
    s.truth = j.at("truth").get<bool>();
    for (const char* f : {"out", "dataset", "split", "subset"}) {
      field = f;
      (void)j.at(f).get<std::string>();
    }
    plan.out = j.at("out").get<std::string>();
    plan.dataset = j.at("dataset").get<std::string>();
    plan.split = j.at("split").get<std::string>();
    plan.subset = j.at("subset").get<std::string>();
    field = "slurm";
    detail::readPlanSlurm(j, plan.slurm);
    field = "clouds";
    const auto& clouds = j.at("clouds");
    if (!clouds.is_array() || clouds.empty())
      throw std::invalid_argument("no clouds");
    for (const auto& c : clouds)
      plan.clouds.push_back({c.at("id").get<std::string>(), c.at("path").get<std::string>(),
                             c.at("truth").get<std::string>(),
                             detail::jsonInteger<int>(c.at("trip"))});
  } catch (const std::exception& e) {
    return Error{head.file(), "field \"" + field + "\": " + e.what(), ErrorKind::Format};
  }
  return plan;
}

}  // namespace

ordered_json cutSummaryJson(const CutSummary& s) {
  ordered_json j;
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

Result<PoseModels> loadPoseModels(const PoseSettings& settings) {
  auto detector = Model::load(settings.model);
  if (!detector.ok())
    return detector.error();
  PoseModels m{std::move(detector).value(), std::nullopt};
  if (!settings.pepperModel.empty()) {
    auto fruit = Model::load(settings.pepperModel);
    if (!fruit.ok())
      return fruit.error();
    m.fruit = std::move(fruit).value();
  }
  return m;
}

Result<ordered_json> cloudPosesJson(const PoseModels& models, const PoseCloud& cloud,
                                    const PoseSettings& settings, Progress* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (settings.truth && cloud.truth.empty())
    return Error{cloud.path,
                 "--truth: there is no truth file for this cloud (expected " +
                     truthPathFor(cloud.path) + ")",
                 ErrorKind::Io};
  ReadOptions read;
  read.schema = settings.schema.get();
  auto loaded = readCloud(cloud.path, read);
  if (!loaded.ok())
    return loaded.error();
  auto cuts =
      cutPoses(models.detector, models.fruit ? &*models.fruit : nullptr, loaded.value().cloud,
               cloud.path, settings.params, settings.fruit, settings.detections, progress);
  if (!cuts.ok())
    return cuts.error().file.empty() ? cuts.error().rephrased(cloud.path, cuts.error().reason)
                                     : cuts.error();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& cc = cuts.value();
  ordered_json cj;
  cj["file"] = cloud.path;
  cj["seconds"] = seconds;
  cj["seconds_scores_to_poses"] = cc.secondsPoses;
  cj["fruit_source"] = cc.fruitSource;
  cj["peppers"] = ordered_json::array();
  for (const auto& p : cc.peppers) {
    ordered_json pj;
    pj["id"] = p.id;
    pj["status"] = cutStatusName(p.status);
    pj["reason"] = p.reason;
    const bool ok = p.status == CutStatus::Ok;
    pj["cut_point"] = ok ? vec(p.cutPoint) : ordered_json();
    pj["axis"] = ok ? vec(p.axis) : ordered_json();
    pj["approach"] = ok ? vec(p.approach) : ordered_json();
    pj["confidence"] = std::round(p.confidence * 1000.0) / 1000.0;
    pj["support"] = p.support;
    pj["fruit_centre"] = vec(p.fruitCentre);
    pj["fruit_radius"] = std::round(p.fruitRadius * 1e6) / 1e6;
    pj["residual_mm"] = std::round(p.residual * 1e4) / 10.0;
    cj["peppers"].push_back(pj);
  }
  if (settings.truth) {
    auto truth = readTruth(cloud.truth);
    if (!truth.ok())
      return truth.error();
    placeTruthCuts(truth.value(), settings.params.cutDistance);
    cj["truth_file"] = cloud.truth;
    cj["truth"] = ordered_json::array();
    for (const auto& r : evaluateCuts(cc.peppers, truth.value()))
      cj["truth"].push_back(truthResultJson(r));
  }
  return cj;
}

ordered_json posesReport(const PoseSettings& settings, const std::vector<PoseCloud>& clouds,
                         const std::vector<ordered_json>& entries) {
  ordered_json out;
  out["model"] = settings.model;
  out["cut_distance"] = settings.params.cutDistance;
  // The float threshold as the decimal it was given as (not -1.399999976158142).
  out["threshold"] = std::round(static_cast<double>(settings.params.threshold) * 1e6) / 1e6;
  out["clouds"] = entries;
  if (!settings.truth)
    return out;
  std::vector<PepperCutResult> all;
  std::map<std::string, std::vector<PepperCutResult>> byTrip;
  for (std::size_t c = 0; c < entries.size() && c < clouds.size(); ++c)
    for (const auto& rj : entries[c].at("truth")) {
      const auto r = truthResultFromJson(rj);
      all.push_back(r);
      byTrip["trip" + std::to_string(clouds[c].trip)].push_back(r);
    }
  ordered_json ev = cutSummaryJson(summariseCuts(all));
  for (const char* key : {"colour", "occlusion"}) {
    ordered_json g = ordered_json::object();
    for (const auto& [name, s] : summariseCutsBy(all, key))
      g[name] = cutSummaryJson(s);
    ev[std::string("by_") + key] = g;
  }
  ordered_json trips = ordered_json::object();
  for (const auto& [name, r] : byTrip)
    trips[name] = cutSummaryJson(summariseCuts(r));
  ev["by_trip"] = trips;
  out["evaluation"] = ev;
  return out;
}

Status writePosePlan(const std::string& dirIn, PosePlan plan) {
  if (plan.clouds.empty())
    return Error{"", "no clouds to cut", ErrorKind::Invalid};
  const std::string dir = detail::absolutePath(dirIn);
  auto& s = plan.settings;
  if (auto m = loadPoseModels(s); !m.ok())
    return m.error();
  if (auto st = detail::preparePlanFolder(dir); !st.ok())
    return st;
  std::set<std::string> ids;
  for (auto& c : plan.clouds) {
    std::error_code ec;
    if (!fs::is_regular_file(c.path, ec))
      return Error{c.path, "cannot read the cloud (missing)", ErrorKind::Io};
    if (!ids.insert(c.id).second)
      return Error{c.path, "two clouds have the id '" + c.id + "'", ErrorKind::Invalid};
    if (s.truth && c.truth.empty())
      return Error{
          c.path,
          "--truth: there is no truth file for this cloud (expected " + truthPathFor(c.path) + ")",
          ErrorKind::Io};
    c.path = detail::absolutePath(c.path);
    c.truth = detail::absolutePath(c.truth);
  }
  s.model = detail::absolutePath(s.model);
  s.pepperModel = detail::absolutePath(s.pepperModel);
  plan.out = detail::absolutePath(plan.out.empty() ? dir + "/cutpose.json" : plan.out);
  ordered_json j;
  j["model"] = s.model;
  j["pepper_model"] = s.pepperModel;
  j["cut_distance"] = s.params.cutDistance;
  j["threshold"] = s.params.threshold;
  j["fruit"] = fruitName(s.fruit);
  j["detections"] = s.detections == DetectionSource::Labels ? "labels" : "model";
  j["truth"] = s.truth;
  j["out"] = plan.out;
  j["dataset"] = plan.dataset.empty() ? "" : detail::absolutePath(plan.dataset);
  j["split"] = plan.split;
  j["subset"] = plan.subset;
  j["clouds"] = poseCloudsToJson(plan.clouds);
  return detail::writePlanFiles(dir, "cutpose", j, plan.clouds.size(), plan.slurm,
                                estimatePoseCell(plan), "cloud");
}

Result<PosePlan> readPosePlan(const std::string& dir) {
  auto loaded = detail::loadPlan(dir, "cutpose", parsePosePlan);
  if (!loaded.ok())
    return loaded.error();
  return std::move(loaded).value().plan;
}

Result<ordered_json> runPosePlanCell(const std::string& dir, std::size_t index,
                                     Progress* progress) {
  auto loaded = detail::loadPlan(dir, "cutpose", parsePosePlan);
  if (!loaded.ok())
    return loaded.error();
  const auto& head = loaded.value().head;
  const PosePlan& plan = loaded.value().plan;
  if (auto st = detail::checkTaskIndex(head, index, plan.clouds.size(), "cloud"); !st.ok())
    return st.error();
  detail::TaskCell cell(head, "cutpose", index);
  cell.json["id"] = plan.clouds[index].id;
  auto models = loadPoseModels(plan.settings);
  if (!models.ok())
    return cell.fail(models.error());
  auto entry = cloudPosesJson(models.value(), plan.clouds[index], plan.settings, progress);
  if (!entry.ok())
    return cell.fail(entry.error());
  cell.json["cloud"] = entry.value();
  if (auto st = cell.finish(); !st.ok())
    return st.error();
  return entry;
}

Result<ordered_json> collectPosePlan(const std::string& dir, PoseCollection* collection) {
  auto loaded = detail::loadPlan(dir, "cutpose", parsePosePlan);
  if (!loaded.ok())
    return loaded.error();
  PoseCollection c;
  c.plan = loaded.value().plan;
  std::vector<ordered_json> entries(c.plan.clouds.size());
  c.status = detail::collectTasks(
      loaded.value().head, c.plan.clouds.size(), "cloud",
      [&](std::size_t i, const nlohmann::json& j) {
        return j.at("id").get<std::string>() == c.plan.clouds[i].id;
      },
      [&](std::size_t i, const nlohmann::json& j) -> std::string {
        const auto& e = j.at("cloud");
        if (e.at("file").get<std::string>() != c.plan.clouds[i].path)
          return "its file is for another cloud";
        if (c.plan.settings.truth)
          for (const auto& r : e.at("truth"))
            (void)truthResultFromJson(r);  // damaged results count as failed here
        entries[i] = ordered_json::parse(e.dump());
        return {};
      });
  if (collection)
    *collection = c;
  if (!c.status.complete())
    return Error{loaded.value().head.dir, c.status.describe("cloud"), ErrorKind::Invalid};
  ordered_json report = posesReport(c.plan.settings, c.plan.clouds, entries);
  if (auto st = writeFileAtomically(c.plan.out, report.dump(1) + "\n"); !st.ok())
    return st.error();
  return report;
}

}  // namespace peduncle::core

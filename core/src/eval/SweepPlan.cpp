#include "peduncle/core/eval/SweepPlan.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "base/FileBytes.h"
#include "base/JsonLimits.h"
#include "eval/PlanFiles.h"
#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::core {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

// --- shared by every kind of plan ------------------------------------------------------------

std::string arrayRanges(const std::vector<std::size_t>& sortedIndices) {
  std::vector<std::size_t> v = sortedIndices;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::string out;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1)
      ++j;
    if (!out.empty())
      out += ',';
    out += std::to_string(v[i]);
    if (j > i)
      out += "-" + std::to_string(v[j]);
    i = j + 1;
  }
  return out;
}

std::string slurmTime(double seconds) {
  long minutes = static_cast<long>(std::ceil(std::max(0.0, seconds) / 60.0));
  minutes = std::max(10L, minutes);
  const long days = minutes / (24 * 60), hours = (minutes / 60) % 24, mins = minutes % 60;
  char buf[48];
  if (days > 0)
    std::snprintf(buf, sizeof(buf), "%ld-%02ld:%02ld:00", days, hours, mins);
  else
    std::snprintf(buf, sizeof(buf), "%02ld:%02ld:00", hours, mins);
  return buf;
}

std::string currentExecutable() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

std::string PlanStatus::describe(const std::string& noun) const {
  std::string out;
  auto list = [](const std::vector<std::size_t>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i)
      s += (i ? ", " : "") + std::to_string(v[i]);
    return s;
  };
  if (!missing.empty())
    out += "missing " + noun + (missing.size() > 1 ? "s " : " ") + list(missing);
  if (!failed.empty()) {
    if (!out.empty())
      out += "; ";
    out += "failed " + noun + (failed.size() > 1 ? "s " : " ");
    for (std::size_t i = 0; i < failed.size(); ++i)
      out += (i ? ", " : "") + std::to_string(failed[i]) + " (" + failedReasons[i] + ")";
  }
  if (out.empty())
    out = "all " + std::to_string(tasks) + " " + noun + "s done";
  return out;
}

std::string PlanStatus::resubmitCommand(const std::string& script) const {
  std::vector<std::size_t> again = missing;
  again.insert(again.end(), failed.begin(), failed.end());
  if (again.empty())
    return {};
  return "sbatch --array=" + arrayRanges(again) + " " + detail::shellQuote(script);
}

namespace detail {

std::string shellQuote(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' ||
          c == '-' || c == '+' || c == ':' || c == '=' || c == ','))
      plain = false;
  if (plain)
    return s;
  std::string q = "'";
  for (char c : s)
    q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string absolutePath(const std::string& path) {
  if (path.empty())
    return path;
  std::error_code ec;
  auto p = fs::absolute(path, ec);
  return ec ? path : p.lexically_normal().string();
}

uint64_t planFingerprint(const std::string& planText) {
  return fnv1a64(planText, kFnv1a64OffsetBasis);
}

std::string fingerprintText(uint64_t id) {
  char buf[24];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(id));
  return buf;
}

Status preparePlanFolder(const std::string& dir) {
  std::error_code ec;
  for (const char* sub : {"cells", "logs"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec)
      return Error{dir, "cannot create the plan folder: " + ec.message(), ErrorKind::Io};
  }
  return {};
}

void collectTask(const std::string& dir, std::size_t index, const std::string& fingerprint,
                 const std::string& what,
                 const std::function<bool(const nlohmann::json&)>& isThisTask,
                 const std::function<std::string(const nlohmann::json&)>& take,
                 PlanStatus& status) {
  const std::string path = cellPath(dir, index);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    status.missing.push_back(index);
    return;
  }
  auto failed = [&](const std::string& why) {
    status.failed.push_back(index);
    status.failedReasons.push_back(why);
  };
  const std::string text = readFileBytes(path);
  if (jsonNestingDepth(text) > kMaxJsonDepth) {
    failed("its file is nested too deeply");
    return;
  }
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.value("plan", std::string()) != fingerprint) {
      failed("its file belongs to another plan");
      return;
    }
    if (jsonInteger<std::size_t>(j.at("index")) != index || !isThisTask(j)) {
      failed("its file is for another " + what);
      return;
    }
    if (j.at("status").get<std::string>() != "ok") {
      failed(j.value("error", std::string("failed")));
      return;
    }
    const std::string why = take(j);
    if (!why.empty()) {
      failed(why);
      return;
    }
    status.done.push_back(index);
  } catch (const std::exception& e) {
    failed(std::string("its file is damaged: ") + e.what());
  }
}

std::string cellPath(const std::string& dir, std::size_t index) {
  return (fs::path(dir) / "cells" / (std::to_string(index) + ".json")).string();
}

std::string batchScript(const std::string& kind, const std::string& dir, std::size_t tasks,
                        const SlurmOptions& slurm, const TaskEstimate& estimate,
                        const std::string& what) {
  const std::string program = slurm.program.empty() ? currentExecutable() : slurm.program;
  std::ostringstream s;
  s << "#!/bin/bash\n";
  s << "#SBATCH --job-name=" << (slurm.jobName.empty() ? "peduncle-" + kind : slurm.jobName)
    << "\n";
  s << "#SBATCH --array=0-" << (tasks ? tasks - 1 : 0);
  if (slurm.maxParallel > 0)
    s << "%" << slurm.maxParallel;
  s << "\n";
  s << "#SBATCH --ntasks=1\n";
  s << "#SBATCH --cpus-per-task=" << std::max(1, slurm.cpusPerTask) << "\n";
  s << "#SBATCH --time=" << (slurm.time.empty() ? slurmTime(estimate.seconds) : slurm.time) << "\n";
  s << "#SBATCH --mem=" << (slurm.memMb ? slurm.memMb : estimate.memMb) << "M\n";
  s << "#SBATCH --output=" << (fs::path(dir) / "logs" / "%A_%a.out").string() << "\n";
  for (const auto& line : slurm.extra)
    s << "#SBATCH " << line << "\n";
  s << "# Written by `peduncle " << kind << " --plan`: one array task per " << what
    << " of plan.json beside this\n# file; task K writes cells/K.json. Edit the #SBATCH lines "
    << "as your cluster needs.\n# Without Slurm: `peduncle " << kind
    << " --plan DIR --cell K` for each K gives the same files.\n# Then: peduncle " << kind
    << " --collect " << shellQuote(dir) << "\n";
  s << "set -euo pipefail\n";
  s << "PEDUNCLE=\"${PEDUNCLE:-" << program << "}\"\n";
  s << "exec \"$PEDUNCLE\" " << kind << " --plan " << shellQuote(dir)
    << " --cell \"$SLURM_ARRAY_TASK_ID\"\n";
  return s.str();
}

Result<std::string> readPlanText(const std::string& dir, const std::string& kind) {
  const std::string path = (fs::path(dir) / "plan.json").string();
  const std::string text = readFileBytes(path);
  if (text.empty())
    return Error{path, "cannot read the plan (missing or empty)", ErrorKind::Io};
  if (jsonNestingDepth(text) > kMaxJsonDepth)
    return Error{path, "the plan is nested too deeply", ErrorKind::Format};
  try {
    auto j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("kind", std::string()) != kind)
      return Error{path, "not a " + kind + " plan (its \"kind\" is not \"" + kind + "\")",
                   ErrorKind::Format};
    if (jsonInteger<int>(j.at("version")) != 1)
      return Error{path, "unsupported plan version", ErrorKind::Unsupported};
  } catch (const std::exception& e) {
    return Error{path, std::string("not a readable plan: ") + e.what(), ErrorKind::Format};
  }
  return text;
}

Result<PlanHead> readPlanHead(const std::string& dirIn, const std::string& kind) {
  PlanHead head;
  head.dir = absolutePath(dirIn);
  auto text = readPlanText(head.dir, kind);
  if (!text.ok())
    return text.error();
  head.text = std::move(text).value();
  head.fingerprint = fingerprintText(planFingerprint(head.text));
  return head;
}

Status writePlanFiles(const std::string& dir, const std::string& kind, const ordered_json& body,
                      std::size_t tasks, SlurmOptions slurm, const TaskEstimate& estimate,
                      const std::string& what) {
  slurm.cpusPerTask = std::max(1, slurm.cpusPerTask);
  ordered_json j;
  j["version"] = 1;
  j["kind"] = kind;
  for (const auto& [key, value] : body.items())
    j[key] = value;
  ordered_json s;
  s["cpus_per_task"] = slurm.cpusPerTask;
  s["time"] = slurm.time.empty() ? slurmTime(estimate.seconds) : slurm.time;
  s["mem_mb"] = slurm.memMb ? slurm.memMb : estimate.memMb;
  s["estimated_seconds_per_" + what] = estimate.seconds;
  s["estimated_mem_mb_per_" + what] = estimate.memMb;
  j["slurm"] = s;
  if (auto st = writeFileAtomically(dir + "/plan.json", j.dump(2) + "\n"); !st.ok())
    return st;
  return writeFileAtomically(dir + "/" + kind + ".sbatch",
                             batchScript(kind, dir, tasks, slurm, estimate, what));
}

void readPlanSlurm(const nlohmann::json& plan, SlurmOptions& slurm) {
  const auto& s = plan.at("slurm");
  slurm.cpusPerTask = jsonInteger<int>(s.at("cpus_per_task"));
  slurm.time = s.at("time").get<std::string>();
  slurm.memMb = jsonInteger<std::size_t>(s.at("mem_mb"));
}

Status checkTaskIndex(const PlanHead& head, std::size_t index, std::size_t count,
                      const std::string& what) {
  if (index < count)
    return {};
  return Error{head.file(),
               what + " " + std::to_string(index) + " is out of range: the plan has " +
                   std::to_string(count) + " " + what + "s (0-" +
                   std::to_string(count ? count - 1 : 0) + ")",
               ErrorKind::Invalid};
}

TaskCell::TaskCell(const PlanHead& head, const std::string& kind, std::size_t index)
    : path(cellPath(head.dir, index)) {
  json["version"] = 1;
  json["kind"] = kind;
  json["plan"] = head.fingerprint;
  json["index"] = index;
  json["host"] = hostName();
  json["job"] = envOr("SLURM_ARRAY_JOB_ID", envOr("SLURM_JOB_ID", ""));
}

Error TaskCell::fail(const Error& e) {
  if (e.isCancelled())
    return e;
  json["status"] = "failed";
  json["error"] = e.message();
  writeFileAtomically(path, json.dump(2) + "\n");
  return e;
}

Status TaskCell::finish() {
  json["status"] = "ok";
  return writeFileAtomically(path, json.dump(2) + "\n");
}

PlanStatus collectTasks(
    const PlanHead& head, std::size_t count, const std::string& what,
    const std::function<bool(std::size_t, const nlohmann::json&)>& isThisTask,
    const std::function<std::string(std::size_t, const nlohmann::json&)>& take) {
  PlanStatus status;
  status.tasks = count;
  for (std::size_t i = 0; i < count; ++i)
    collectTask(
        head.dir, i, head.fingerprint, what,
        [&](const nlohmann::json& j) { return isThisTask(i, j); },
        [&](const nlohmann::json& j) { return take(i, j); }, status);
  return status;
}

std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof(buf) - 1) != 0)
    return {};
  return buf;
}

std::string envOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

ordered_json cloudsToJson(const std::vector<TuneCloud>& clouds) {
  ordered_json a = ordered_json::array();
  for (const auto& c : clouds)
    a.push_back({{"id", c.id}, {"path", c.path}});
  return a;
}

std::vector<TuneCloud> cloudsFromJson(const nlohmann::json& a) {
  std::vector<TuneCloud> out;
  if (!a.is_array())
    throw std::invalid_argument("not a list of clouds");
  for (const auto& c : a)
    out.push_back({c.at("id").get<std::string>(), c.at("path").get<std::string>()});
  return out;
}

Status absoluteClouds(std::vector<TuneCloud>& clouds) {
  for (auto& c : clouds) {
    std::error_code ec;
    if (!fs::is_regular_file(c.path, ec))
      return Error{c.path, "cannot read the cloud (missing)", ErrorKind::Io};
    c.path = absolutePath(c.path);
  }
  return {};
}

ordered_json cellToJson(const TuneCell& c) {
  ordered_json j;
  j["kernel"] = kernelName(c.kernel);
  j["gamma"] = c.gamma;
  j["C"] = c.C;
  j["degree"] = c.degree;
  return j;
}

TuneCell cellFromJson(const nlohmann::json& j) {
  TuneCell c;
  auto k = kernelFromName(j.at("kernel").get<std::string>());
  if (!k.ok())
    throw std::invalid_argument(k.error().reason);
  c.kernel = k.value();
  c.gamma = j.at("gamma").get<double>();
  c.C = j.at("C").get<double>();
  c.degree = jsonInteger<int>(j.at("degree"));
  return c;
}

ordered_json rowToJson(const TuneRow& r) {
  ordered_json j;
  j["fold"] = r.fold;
  j["auc_pr"] = r.aucPr;
  j["average_precision"] = r.averagePrecision;
  j["fit_seconds"] = r.fitSeconds;
  j["support_vectors"] = r.supportVectors;
  j["max_samples"] = r.maxSamples;
  j["fit_clouds"] = r.fitClouds;
  j["validation_clouds"] = r.validationClouds;
  return j;
}

TuneRow rowFromJson(const nlohmann::json& r, const TuneCell& cell) {
  TuneRow row;
  row.cell = cell;
  row.fold = jsonInteger<int>(r.at("fold"));
  row.aucPr = numberOrNan(r.at("auc_pr"));
  row.averagePrecision = numberOrNan(r.at("average_precision"));
  row.fitSeconds = r.at("fit_seconds").get<double>();
  row.supportVectors = jsonInteger<std::size_t>(r.at("support_vectors"));
  row.maxSamples = r.contains("max_samples") ? jsonInteger<std::size_t>(r.at("max_samples"))
                                             : TuneRow::kAnyCap;  // a cell of an older plan
  row.fitClouds = r.at("fit_clouds").get<std::vector<std::string>>();
  row.validationClouds = r.at("validation_clouds").get<std::vector<std::string>>();
  return row;
}

double numberOrNan(const nlohmann::json& v) {
  return v.is_null() ? std::nan("") : v.get<double>();
}

int taskThreads(int planned) {
  // The script's --cpus-per-task may have been edited: Slurm's own count wins.
  const char* v = std::getenv("SLURM_CPUS_PER_TASK");
  if (v && *v) {
    char* end = nullptr;
    const long n = std::strtol(v, &end, 10);
    if (end && *end == '\0' && n > 0 && n < 4096)
      return static_cast<int>(n);
  }
  return std::max(1, planned);
}

}  // namespace detail

// --- tune --------------------------------------------------------------------------------------

namespace {

ordered_json preprocessToJson(const PreprocessConfig& p) {
  ordered_json j;
  j["sor"] = p.sorEnabled;
  j["sor_mean_k"] = p.sorMeanK;
  j["sor_stddev_mul"] = p.sorStddevMul;
  j["voxel_leaf"] = p.voxelLeaf;
  return j;
}

PreprocessConfig preprocessFromJson(const nlohmann::json& j) {
  PreprocessConfig p;
  p.sorEnabled = j.at("sor").get<bool>();
  p.sorMeanK = detail::jsonInteger<int>(j.at("sor_mean_k"));
  p.sorStddevMul = j.at("sor_stddev_mul").get<double>();
  p.voxelLeaf = j.at("voxel_leaf").get<double>();
  return p;
}

std::size_t estimatedPoints(const std::vector<TuneCloud>& clouds) {
  // Points after a 3 mm voxel grid are far fewer than a file's: a file's bytes / 20 bounds
  // them from above for the binary PLY and PCD layouts we read (ascii is larger still).
  std::size_t points = 0;
  for (const auto& c : clouds) {
    std::error_code ec;
    const auto bytes = fs::file_size(c.path, ec);
    if (!ec)
      points += static_cast<std::size_t>(bytes / 20);
  }
  return points;
}

}  // namespace

TaskEstimate estimateTuneCell(const TuneOptions& o) {
  const int folds = tuneFolds(o);
  std::vector<TuneCloud> all = o.train;
  all.insert(all.end(), o.validation.begin(), o.validation.end());
  const double points = double(estimatedPoints(all));
  double fit = o.validation.empty() ? points * double(folds - 1) / double(std::max(1, folds))
                                    : double(estimatedPoints(o.train));
  if (o.maxSamples > 0)
    fit = std::min(fit, double(o.maxSamples));
  TaskEstimate e;
  // libsvm's SMO grows about as n^2 in the fitting points; 2e-6 s per pair-of-points is a
  // generous bound measured on this project's clouds (a linear kernel with a large C is the
  // slow end). Features: about 1 ms a point when nothing is cached. Folds run one after the
  // other on one core.
  e.seconds = 120 + points * 1e-3 + double(folds) * 2e-6 * fit * fit;
  const double featureBytes = points * (o.features.dimension() + 1) * 4.0;
  e.memMb = static_cast<std::size_t>(512 + 3 * featureBytes / 1e6 + 200 + fit * 300.0 / 1e6);
  return e;
}

Status writeTunePlan(const std::string& dirIn, TunePlan plan) {
  if (plan.options.cells.empty())
    return Error{"", "the grid is empty", ErrorKind::Invalid};
  if (plan.options.train.empty())
    return Error{"", "no clouds to tune on", ErrorKind::Invalid};
  if (plan.options.validation.empty() && plan.options.train.size() < 2)
    return Error{"", "cross-validation grouped by cloud needs at least 2 clouds",
                 ErrorKind::Invalid};
  const std::string dir = detail::absolutePath(dirIn);
  if (auto st = detail::preparePlanFolder(dir); !st.ok())
    return st;
  auto& o = plan.options;
  for (auto* list : {&o.train, &o.validation})
    if (auto st = detail::absoluteClouds(*list); !st.ok())
      return st;
  o.outDir = detail::absolutePath(o.outDir.empty() ? dir : o.outDir);
  o.cacheDir = detail::absolutePath(o.cacheDir.empty() ? dir + "/cache" : o.cacheDir);
  if (auto st = createFeatureCacheDir(o.cacheDir); !st.ok())
    return st;
  plan.slurm.cpusPerTask = std::max(1, plan.slurm.cpusPerTask);
  ordered_json j;
  j["dataset"] = plan.dataset.empty() ? "" : detail::absolutePath(plan.dataset);
  j["split"] = plan.split;
  j["train"] = detail::cloudsToJson(o.train);
  j["validation"] = detail::cloudsToJson(o.validation);
  j["folds"] = o.folds;
  j["effective_folds"] = tuneFolds(o);
  j["features"] = ordered_json::parse(o.features.toJson());
  j["preprocess"] = preprocessToJson(o.preprocess);
  j["standardise"] = o.standardise;
  j["balance"] = o.balance;
  j["max_samples"] = o.maxSamples;
  j["seed"] = o.seed;
  j["out"] = o.outDir;
  j["cache"] = o.cacheDir;
  ordered_json cells = ordered_json::array();
  for (std::size_t i = 0; i < o.cells.size(); ++i) {
    ordered_json c = detail::cellToJson(o.cells[i]);
    c["index"] = i;
    cells.push_back(c);
  }
  j["cells"] = cells;
  return detail::writePlanFiles(dir, "tune", j, o.cells.size(), plan.slurm, estimateTuneCell(o),
                                "cell");
}

namespace {

Result<TunePlan> parseTunePlan(const detail::PlanHead& head) {
  const std::string path = head.file();
  TunePlan plan;
  std::string field;
  try {
    const auto j = nlohmann::json::parse(head.text);
    auto& o = plan.options;
    field = "dataset";
    plan.dataset = j.at("dataset").get<std::string>();
    field = "split";
    plan.split = j.at("split").get<std::string>();
    field = "train";
    o.train = detail::cloudsFromJson(j.at("train"));
    field = "validation";
    o.validation = detail::cloudsFromJson(j.at("validation"));
    field = "folds";
    o.folds = detail::jsonInteger<int>(j.at("folds"));
    field = "features";
    auto f = FeatureConfig::fromJson(j.at("features").dump());
    if (!f.ok())
      return Error{path, "field \"features\": " + f.error().reason, ErrorKind::Format};
    o.features = f.value();
    field = "preprocess";
    o.preprocess = preprocessFromJson(j.at("preprocess"));
    field = "standardise";
    o.standardise = j.at("standardise").get<bool>();
    field = "balance";
    o.balance = j.at("balance").get<bool>();
    field = "max_samples";
    o.maxSamples = detail::jsonInteger<std::size_t>(j.at("max_samples"));
    field = "seed";
    o.seed = detail::jsonInteger<uint32_t>(j.at("seed"));
    field = "out";
    o.outDir = j.at("out").get<std::string>();
    field = "cache";
    o.cacheDir = j.at("cache").get<std::string>();
    field = "slurm";
    detail::readPlanSlurm(j, plan.slurm);
    o.threads = plan.slurm.cpusPerTask;
    field = "cells";
    const auto& cells = j.at("cells");
    if (!cells.is_array() || cells.empty())
      return Error{path, "field \"cells\": no cells", ErrorKind::Format};
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (detail::jsonInteger<std::size_t>(cells[i].at("index")) != i)
        return Error{path, "field \"cells\": entry " + std::to_string(i) + " has another index",
                     ErrorKind::Format};
      o.cells.push_back(detail::cellFromJson(cells[i]));
    }
  } catch (const std::exception& e) {
    return Error{path, "field \"" + field + "\": " + e.what(), ErrorKind::Format};
  }
  if (plan.options.train.empty())
    return Error{path, "field \"train\": no clouds", ErrorKind::Format};
  return plan;
}

}  // namespace

Result<TunePlan> readTunePlan(const std::string& dir) {
  auto loaded = detail::loadPlan(dir, "tune", parseTunePlan);
  if (!loaded.ok())
    return loaded.error();
  return std::move(loaded).value().plan;
}

Result<TuneCellResult> runTunePlanCell(const std::string& dir, std::size_t index,
                                       Progress* progress) {
  auto loaded = detail::loadPlan(dir, "tune", parseTunePlan);
  if (!loaded.ok())
    return loaded.error();
  TuneOptions o = loaded.value().plan.options;
  if (auto st = detail::checkTaskIndex(loaded.value().head, index, o.cells.size(), "cell");
      !st.ok())
    return st.error();
  const auto started = std::chrono::steady_clock::now();
  const TuneCell cell = o.cells[index];
  detail::TaskCell task(loaded.value().head, "tune", index);
  task.json["cell"] = detail::cellToJson(cell);
  auto fail = [&](const Error& e) { return task.fail(e); };

  // The features: the plan's output folder stays untouched until collect.
  TuneOptions inputsOptions = o;
  inputsOptions.outDir = o.cacheDir;
  SubProgress featureProgress(progress, 0.0, 0.3);
  auto inputs = prepareTuneInputs(inputsOptions, featureProgress.get());
  if (!inputs.ok())
    return fail(inputs.error());
  const TuneInputs& in = inputs.value();

  // The folds, on the task's threads.
  const int threads = std::min(detail::taskThreads(o.threads), in.folds);
  std::vector<std::optional<TuneRow>> rows(static_cast<std::size_t>(in.folds));
  std::optional<Error> firstError;
  std::mutex mutex;
  std::atomic<int> next{0}, finished{0};
  auto worker = [&] {
    while (true) {
      const int f = next++;
      if (f >= in.folds || isCancelled(progress))
        return;
      auto row = computeTuneRow(o, in, cell, f);
      std::lock_guard<std::mutex> lock(mutex);
      if (!row.ok()) {
        if (!firstError)
          firstError = row.error();
        continue;
      }
      rows[static_cast<std::size_t>(f)] = row.value();
      const int n = ++finished;
      reportProgress(progress, 0.3 + 0.7 * double(n) / double(in.folds),
                     "Fold " + std::to_string(n) + "/" + std::to_string(in.folds));
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back(worker);
  for (auto& t : pool)
    t.join();
  if (isCancelled(progress))
    return Error::cancelled();
  if (firstError)
    return fail(*firstError);

  TuneCellResult result;
  result.featuresComputed = in.featuresComputed;
  ordered_json jr = ordered_json::array();
  for (auto& r : rows) {
    result.rows.push_back(*r);
    jr.push_back(detail::rowToJson(*r));
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  task.json["rows"] = jr;
  task.json["features_computed"] = in.featuresComputed;
  task.json["seconds"] = result.seconds;
  if (auto st = task.finish(); !st.ok())
    return st.error();
  return result;
}

Result<TuneCollection> readTuneCells(const std::string& dir) {
  auto loaded = detail::loadPlan(dir, "tune", parseTunePlan);
  if (!loaded.ok())
    return loaded.error();
  TuneCollection c;
  c.plan = loaded.value().plan;
  const auto& cells = c.plan.options.cells;
  const int folds = tuneFolds(c.plan.options);
  c.status = detail::collectTasks(
      loaded.value().head, cells.size(), "cell",
      [&](std::size_t i, const nlohmann::json& j) {
        return detail::cellFromJson(j.at("cell")) == cells[i];
      },
      [&](std::size_t i, const nlohmann::json& j) -> std::string {
        std::vector<TuneRow> rows;
        for (const auto& r : j.at("rows"))
          rows.push_back(detail::rowFromJson(r, cells[i]));
        if (rows.size() != static_cast<std::size_t>(folds))
          return "its file has " + std::to_string(rows.size()) + " folds, the plan " +
                 std::to_string(folds);
        c.rows.insert(c.rows.end(), rows.begin(), rows.end());
        return {};
      });
  return c;
}

Result<TuneResult> collectTunePlan(const std::string& dir, TuneCollection* collection,
                                   Progress* progress) {
  auto c = readTuneCells(dir);
  if (!c.ok())
    return c.error();
  if (collection)
    *collection = c.value();
  const auto& status = c.value().status;
  if (!status.complete())
    return Error{detail::absolutePath(dir), status.describe(), ErrorKind::Invalid};
  TuneOptions o = c.value().plan.options;
  SubProgress featureProgress(progress, 0.0, 0.3);
  auto inputs = prepareTuneInputs(o, featureProgress.get());
  if (!inputs.ok())
    return inputs.error();
  SubProgress finishProgress(progress, 0.3, 1.0);
  return finishTune(o, inputs.value(), c.value().rows, finishProgress.get());
}

// --- Slurm -------------------------------------------------------------------------------------

bool onPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path)
    return false;
  std::stringstream ss(path);
  std::string folder;
  while (std::getline(ss, folder, ':')) {
    if (folder.empty())
      continue;
    const std::string candidate = folder + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0)
      return true;
  }
  return false;
}

namespace detail {

CommandOutput runCommand(const std::string& command) {
  CommandOutput out;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) {
    out.status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0)
    if (out.text.size() < (1u << 20))  // a runaway command's output is cut, not held
      out.text.append(buf, n);
  const int status = ::pclose(pipe);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  while (!out.text.empty() && (out.text.back() == '\n' || out.text.back() == ' '))
    out.text.pop_back();
  return out;
}

}  // namespace detail

Result<std::string> submitBatchScript(const std::string& script, const std::string& array) {
  if (!onPath("sbatch"))
    return Error{script, "sbatch is not on the PATH (submit the script on the cluster)",
                 ErrorKind::Unsupported};
  std::string cmd = "sbatch --parsable";
  if (!array.empty())
    cmd += " --array=" + detail::shellQuote(array);
  cmd += " " + detail::shellQuote(script);
  const auto r = detail::runCommand(cmd);
  if (r.status != 0)
    return Error{script, "sbatch failed: " + r.text, ErrorKind::Io};
  // --parsable prints "JOBID" or "JOBID;CLUSTER", perhaps after warnings.
  std::string last =
      r.text.substr(r.text.rfind('\n') == std::string::npos ? 0 : r.text.rfind('\n') + 1);
  last = last.substr(0, last.find(';'));
  if (last.empty() || last.find_first_not_of("0123456789") != std::string::npos)
    return Error{script, "sbatch printed no job id: " + r.text, ErrorKind::Io};
  return last;
}

Result<std::vector<std::string>> waitForJob(const std::string& jobId, double pollSeconds,
                                            Progress* progress) {
  if (jobId.empty() || jobId.find_first_not_of("0123456789_") != std::string::npos)
    return Error{"", "'" + jobId + "' is not a Slurm job id", ErrorKind::Invalid};
  if (!onPath("squeue"))
    return Error{"", "squeue is not on the PATH (wait on the cluster)", ErrorKind::Unsupported};
  while (true) {
    if (isCancelled(progress))
      return Error::cancelled();
    const auto r = detail::runCommand("squeue -h -r -j " + jobId + " -o '%i %T'");
    if (r.status != 0) {
      // A job that left the controller's memory (MinJobAge) is no longer known: done.
      if (r.text.find("Invalid job id") == std::string::npos)
        return Error{"", "squeue failed: " + r.text, ErrorKind::Io};
      break;
    }
    if (r.text.empty())
      break;
    const auto lines = std::count(r.text.begin(), r.text.end(), '\n') + 1;
    reportProgress(progress, 0.0,
                   "Job " + jobId + ": " + std::to_string(lines) + " tasks pending or running");
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(pollSeconds * 1000));
    while (std::chrono::steady_clock::now() < until && !isCancelled(progress))
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::vector<std::string> states;
  if (onPath("sacct")) {
    const auto r = detail::runCommand("sacct -n -P -X -j " + jobId + " -o JobID,State");
    if (r.status == 0) {
      std::stringstream ss(r.text);
      std::string line;
      while (std::getline(ss, line))
        if (!line.empty()) {
          std::replace(line.begin(), line.end(), '|', ' ');
          states.push_back(line);
        }
    }
  }
  return states;
}

}  // namespace peduncle::core

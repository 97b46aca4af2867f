#include "peduncle/core/io/TruthFile.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "base/FileBytes.h"
#include "base/JsonLimits.h"
#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::core {

namespace {

constexpr std::size_t kMaxTruthBytes = 64u << 20;
constexpr std::size_t kMaxPeppers = 10000;
constexpr std::size_t kMaxCentrelinePoints = 100000;
constexpr int kMaxDepth = 16;

/// Micrometres are plenty for positions, and 1e-6 for unit vectors.
double rounded(float v) {
  return std::round(static_cast<double>(v) * 1e6) / 1e6;
}

nlohmann::ordered_json vec(const Eigen::Vector3f& v) {
  return {rounded(v.x()), rounded(v.y()), rounded(v.z())};
}

/// Three finite numbers, or throws with the field's name.
Eigen::Vector3f vecFrom(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3)
    throw std::runtime_error(field + " is not an array of 3 numbers");
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) {
    if (!j[static_cast<std::size_t>(k)].is_number())
      throw std::runtime_error(field + " is not an array of 3 numbers");
    const double d = j[static_cast<std::size_t>(k)].get<double>();
    if (!std::isfinite(d) || std::fabs(d) > 1e30)
      throw std::runtime_error(field + " has a value that is not finite (or beyond 1e30)");
    v[k] = static_cast<float>(d);
  }
  return v;
}

Eigen::Vector3f unitFrom(const nlohmann::json& j, const std::string& field) {
  const Eigen::Vector3f v = vecFrom(j, field);
  if (v.norm() < 1e-6f)
    throw std::runtime_error(field + " is a zero vector");
  return v.normalized();
}

float numberFrom(const nlohmann::json& j, const char* field, float fallback) {
  if (!j.contains(field))
    return fallback;
  if (!j[field].is_number() || !std::isfinite(j[field].get<double>()) ||
      std::fabs(j[field].get<double>()) > 1e30)
    throw std::runtime_error(std::string(field) + " is not a finite number");
  return static_cast<float>(j[field].get<double>());
}

}  // namespace

std::string truthPathFor(const std::string& cloudPath) {
  std::filesystem::path p(cloudPath);
  p.replace_extension();
  return p.string() + ".truth.json";
}

double polylineLength(const std::vector<Eigen::Vector3f>& line) {
  double length = 0;
  for (std::size_t i = 1; i < line.size(); ++i)
    length += (line[i] - line[i - 1]).norm();
  return length;
}

void nearestOnLine(const std::vector<Eigen::Vector3f>& line, const Eigen::Vector3f& p,
                   double& distance, double& along, Eigen::Vector3f& tangent) {
  distance = 1e30;
  along = 0;
  tangent = Eigen::Vector3f::Zero();
  double walked = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector3f d = line[i] - line[i - 1];
    const double len = d.norm();
    if (len <= 0)
      continue;
    const double t =
        std::clamp(static_cast<double>((p - line[i - 1]).dot(d)) / (len * len), 0.0, 1.0);
    const double dist = (line[i - 1] + static_cast<float>(t) * d - p).norm();
    if (dist < distance) {
      distance = dist;
      along = walked + t * len;
      tangent = d / static_cast<float>(len);
    }
    walked += len;
  }
}

void pointAlong(const std::vector<Eigen::Vector3f>& line, double distance, Eigen::Vector3f& point,
                Eigen::Vector3f& tangent) {
  point = line.empty() ? Eigen::Vector3f::Zero() : line.front();
  tangent = Eigen::Vector3f::Zero();
  if (line.size() < 2)
    return;
  double walked = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector3f d = line[i] - line[i - 1];
    const double len = d.norm();
    if (len <= 0)
      continue;
    tangent = d / static_cast<float>(len);
    if (walked + len >= distance || i + 1 == line.size()) {
      const double t = std::clamp((distance - walked) / len, 0.0, 1.0);
      point = line[i - 1] + static_cast<float>(t) * d;
      return;
    }
    walked += len;
  }
}

void placeTruthCuts(CloudTruth& truth, double cutDistance) {
  truth.cutDistance = cutDistance;
  for (auto& p : truth.peppers)
    if (p.centreline.size() >= 2)
      pointAlong(p.centreline, cutDistance, p.cutPoint, p.cutAxis);
}

Result<CloudTruth> readTruth(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return Error{path, "no such file", ErrorKind::Io};
  const auto size = std::filesystem::file_size(path, ec);
  if (ec)
    return Error{path, "cannot read the truth file: " + ec.message(), ErrorKind::Io};
  if (size > kMaxTruthBytes)
    return Error{path,
                 "the truth file is " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(kMaxTruthBytes) + " a truth file may have",
                 ErrorKind::Format};
  const std::string text = detail::readFileBytes(path);
  if (text.empty())
    return Error{path, "the truth file is empty", ErrorKind::Format};
  if (detail::jsonNestingDepth(text, kMaxDepth) > kMaxDepth)
    return Error{path, "the truth file nests deeper than " + std::to_string(kMaxDepth) + " levels",
                 ErrorKind::Format};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return Error{path, std::string("the truth file is not valid JSON (") + e.what() + ")",
                 ErrorKind::Format};
  }
  CloudTruth t;
  std::string where = "the top level";
  try {
    if (!j.is_object())
      throw std::runtime_error("it is not a JSON object");
    t.version = j.contains("version") ? detail::jsonInteger<int>(j["version"]) : 1;
    if (t.version != 1)
      return Error{path,
                   "truth file version " + std::to_string(t.version) + " is not supported (1)",
                   ErrorKind::Unsupported};
    if (j.contains("up"))
      t.up = unitFrom(j["up"], "up");
    if (j.contains("cut_distance")) {
      if (!j["cut_distance"].is_number() || !std::isfinite(j["cut_distance"].get<double>()))
        throw std::runtime_error("cut_distance is not a finite number");
      t.cutDistance = j["cut_distance"].get<double>();
    }
    if (t.cutDistance <= 0)
      throw std::runtime_error("cut_distance is not positive");
    const auto& peppers = j.at("peppers");
    if (!peppers.is_array())
      throw std::runtime_error("peppers is not an array");
    if (peppers.size() > kMaxPeppers)
      throw std::runtime_error("more than " + std::to_string(kMaxPeppers) + " peppers");
    for (std::size_t k = 0; k < peppers.size(); ++k) {
      const auto& pj = peppers[k];
      where = "pepper " + std::to_string(k + 1);
      if (!pj.is_object())
        throw std::runtime_error("it is not a JSON object");
      PepperTruth p;
      p.id = pj.contains("id") ? detail::jsonInteger<int>(pj["id"]) : static_cast<int>(k + 1);
      where = "pepper " + std::to_string(p.id);
      p.colour = pj.value("colour", std::string("red"));
      if (p.colour != "red" && p.colour != "green" && p.colour != "mixed")
        throw std::runtime_error("colour '" + p.colour + "' is not red, green or mixed");
      p.fruitCentre = vecFrom(pj.at("fruit_centre"), "fruit_centre");
      if (pj.contains("fruit_up"))
        p.fruitUp = unitFrom(pj["fruit_up"], "fruit_up");
      p.fruitRadius = numberFrom(pj, "fruit_radius", 0);
      if (pj.contains("centreline")) {
        const auto& line = pj["centreline"];
        if (!line.is_array())
          throw std::runtime_error("centreline is not an array");
        if (line.size() > kMaxCentrelinePoints)
          throw std::runtime_error("centreline has more than " +
                                   std::to_string(kMaxCentrelinePoints) + " points");
        for (const auto& q : line)
          p.centreline.push_back(vecFrom(q, "a centreline point"));
        if (p.centreline.size() == 1)
          throw std::runtime_error("centreline has a single point (none, or 2 and more)");
      }
      p.stalkRadius = numberFrom(pj, "stalk_radius", 0);
      if (p.stalkRadius < 0)
        throw std::runtime_error("stalk_radius is negative");
      p.cutPoint = vecFrom(pj.at("cut_point"), "cut_point");
      p.cutAxis = unitFrom(pj.at("cut_axis"), "cut_axis");
      p.peduncleVisible = numberFrom(pj, "peduncle_visible", -1);
      p.fruitVisible = numberFrom(pj, "fruit_visible", -1);
      t.peppers.push_back(std::move(p));
    }
  } catch (const std::exception& e) {
    return Error{path, "truth file: missing or bad field in " + where + " (" + e.what() + ")",
                 ErrorKind::Format};
  }
  return t;
}

Status writeTruth(const std::string& path, const CloudTruth& truth) {
  // One line per pepper: readable, and small enough to diff.
  std::string text =
      "{\"version\":" + std::to_string(truth.version) + ",\"up\":" + vec(truth.up).dump() +
      ",\"cut_distance\":" + nlohmann::json(truth.cutDistance).dump() + ",\"peppers\":[";
  bool first = true;
  for (const auto& p : truth.peppers) {
    nlohmann::ordered_json pj;
    pj["id"] = p.id;
    pj["colour"] = p.colour;
    pj["fruit_centre"] = vec(p.fruitCentre);
    pj["fruit_up"] = vec(p.fruitUp);
    pj["fruit_radius"] = rounded(p.fruitRadius);
    pj["centreline"] = nlohmann::ordered_json::array();
    for (const auto& q : p.centreline)
      pj["centreline"].push_back(vec(q));
    pj["stalk_radius"] = rounded(p.stalkRadius);
    pj["cut_point"] = vec(p.cutPoint);
    pj["cut_axis"] = vec(p.cutAxis);
    pj["peduncle_visible"] = rounded(p.peduncleVisible);
    pj["fruit_visible"] = rounded(p.fruitVisible);
    text += (first ? "\n " : ",\n ") + pj.dump();
    first = false;
  }
  text += "\n]}\n";
  return writeFileAtomically(path, text);
}

}  // namespace peduncle::core

#include "peduncle/core/io/Dataset.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "base/FileBytes.h"
#include "base/JsonLimits.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

const DatasetCloud* Dataset::find(const std::string& id) const {
  for (const auto& c : clouds)
    if (c.id == id)
      return &c;
  return nullptr;
}

std::vector<std::string> Dataset::splitNames() const {
  std::vector<std::string> names;
  for (const auto& [n, s] : splits)
    names.push_back(n);
  return names;
}

Result<std::vector<const DatasetCloud*>> Dataset::subset(const std::string& split,
                                                         const std::string& which) const {
  auto it = splits.find(split);
  if (it == splits.end()) {
    std::string known;
    for (const auto& n : splitNames())
      known += (known.empty() ? "" : ", ") + n;
    return Error{manifestPath,
                 "unknown split '" + split +
                     "' (the manifest has: " + (known.empty() ? "none" : known) + ")",
                 ErrorKind::Invalid};
  }
  if (which != "train" && which != "test")
    return Error{manifestPath, "unknown subset '" + which + "' (train or test)",
                 ErrorKind::Invalid};
  std::vector<const DatasetCloud*> out;
  for (const auto& id : which == "train" ? it->second.train : it->second.test)
    out.push_back(find(id));
  return out;
}

namespace {
/// A manifest lists clouds; a million of them fit in far less.
constexpr std::uintmax_t kMaxManifestBytes = 64u << 20;
}  // namespace

Result<Dataset> loadManifest(const std::string& path, bool checkFiles) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    return Error{path, "no such file", ErrorKind::Io};
  if (!fs::is_regular_file(path, ec))  // a folder, a FIFO or a device (which would block)
    return Error{path, "is not a regular file, not a manifest", ErrorKind::Io};
  const auto bytes = fs::file_size(path, ec);
  if (!ec && bytes > kMaxManifestBytes)
    return Error{path,
                 "the manifest is " + std::to_string(bytes) + " bytes, more than the " +
                     std::to_string(kMaxManifestBytes) + " a manifest may have",
                 ErrorKind::Format};
  const std::string text = detail::readFileBytes(path);
  if (text.empty())
    return Error{path, "the manifest is empty", ErrorKind::Format};
  if (detail::jsonNestingDepth(text) > detail::kMaxJsonDepth)
    return Error{
        path, "the manifest nests deeper than " + std::to_string(detail::kMaxJsonDepth) + " levels",
        ErrorKind::Format};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return Error{path, std::string("the manifest is not valid JSON (") + e.what() + ")",
                 ErrorKind::Format};
  }
  Dataset d;
  d.manifestPath = path;
  const fs::path folder = fs::path(path).parent_path();
  std::string where = "version";
  try {
    d.version = detail::jsonInteger<int>(j.at("version"));
    if (d.version != 1)
      return Error{path, "manifest version " + std::to_string(d.version) + " is not supported (1)",
                   ErrorKind::Unsupported};
    d.name = j.value("name", std::string());
    where = "cut_distance";
    d.cutDistance = j.value("cut_distance", 0.015);
    if (!(d.cutDistance > 0 && d.cutDistance < 1))
      return Error{path,
                   "cut_distance " + std::to_string(d.cutDistance) +
                       " is not a distance in metres between 0 and 1",
                   ErrorKind::Invalid};
    // The dataset's own label schema and roles.
    where = "labels";
    if (j.contains("labels")) {
      d.labelsJson = j["labels"].dump();
      auto schema = LabelSchema::fromJson(d.labelsJson, path);
      if (!schema.ok())
        return schema.error();
      d.schema = std::make_shared<const LabelSchema>(std::move(schema).value());
    }
    where = "target";
    d.target = j.value("target", std::string());
    where = "ignore";
    if (j.contains("ignore"))
      d.ignore = j["ignore"].get<std::vector<std::string>>();
    if (auto roles = d.labelSchema().roles(d.target, d.ignore); !roles.ok())
      return Error{path, "manifest: " + roles.error().reason, ErrorKind::Invalid};
    where = "clouds";
    std::set<std::string> ids;
    for (const auto& c : j.at("clouds")) {
      DatasetCloud dc;
      dc.id = c.at("id").get<std::string>();
      where = "cloud '" + dc.id + "'";
      if (dc.id.empty())
        return Error{path, "a cloud has an empty id", ErrorKind::Invalid};
      if (!ids.insert(dc.id).second)
        return Error{path, "duplicate cloud id '" + dc.id + "'", ErrorKind::Invalid};
      dc.path = c.at("path").get<std::string>();
      dc.resolvedPath = (folder / dc.path).string();
      dc.trip = c.contains("trip") ? detail::jsonInteger<int>(c["trip"]) : 0;
      dc.colour = c.value("colour", std::string("red"));
      if (dc.colour != "red" && dc.colour != "green" && dc.colour != "mixed")
        return Error{
            path,
            "cloud '" + dc.id + "' has colour '" + dc.colour + "' (expected red, green or mixed)",
            ErrorKind::Invalid};
      dc.redFraction = c.value("red_fraction", dc.colour == "green" ? 0.0 : 1.0);
      dc.seed = c.contains("seed") ? detail::jsonInteger<uint64_t>(c["seed"]) : 0;
      dc.truth = c.value("truth", std::string());
      if (!dc.truth.empty())
        dc.resolvedTruth = (folder / dc.truth).string();
      if (c.contains("scale")) {
        where = "cloud '" + dc.id + "' scale";
        if (!c["scale"].is_number())
          throw std::invalid_argument("scale is not a number");
        dc.scale = c["scale"].get<double>();
        if (!validInputScale(dc.scale))
          return Error{path,
                       "cloud '" + dc.id + "' has scale " + std::to_string(dc.scale) +
                           " (expected a factor to metres above 0 and at most 1e6, for example "
                           "0.001 for millimetres)",
                       ErrorKind::Invalid};
        dc.hasScale = true;
      }
      nlohmann::json extra = nlohmann::json::object();
      for (auto it = c.begin(); it != c.end(); ++it)
        if (it.key() != "id" && it.key() != "path" && it.key() != "trip" && it.key() != "colour" &&
            it.key() != "red_fraction" && it.key() != "seed" && it.key() != "truth" &&
            it.key() != "scale")
          extra[it.key()] = it.value();
      dc.extraJson = extra.dump();
      if (checkFiles && !fs::exists(dc.resolvedPath, ec))
        return Error{path, "cloud '" + dc.id + "': file '" + dc.path + "' is missing",
                     ErrorKind::Io};
      d.clouds.push_back(std::move(dc));
      where = "clouds";
    }
    where = "splits";
    if (j.contains("splits")) {
      for (auto it = j["splits"].begin(); it != j["splits"].end(); ++it) {
        DatasetSplit s;
        s.train = it.value().value("train", std::vector<std::string>{});
        s.test = it.value().value("test", std::vector<std::string>{});
        std::set<std::string> train(s.train.begin(), s.train.end());
        for (const auto* list : {&s.train, &s.test})
          for (const auto& id : *list)
            if (!ids.count(id))
              return Error{path, "split '" + it.key() + "' names unknown cloud '" + id + "'",
                           ErrorKind::Invalid};
        for (const auto& id : s.test)
          if (train.count(id))
            return Error{path,
                         "split '" + it.key() + "' has cloud '" + id + "' in both train and test",
                         ErrorKind::Invalid};
        d.splits[it.key()] = std::move(s);
      }
    }
  } catch (const std::exception& e) {
    return Error{path, "manifest: missing or bad field in " + where + " (" + e.what() + ")",
                 ErrorKind::Format};
  }
  // Every reader of these clouds (CLI, app, Python) applies the manifest's units.
  for (const auto& c : d.clouds)
    if (c.hasScale)
      setInputScale(c.resolvedPath, c.scale);
  return d;
}

Status writeManifest(const std::string& path, const Dataset& d) {
  nlohmann::ordered_json j;
  j["version"] = d.version;
  j["name"] = d.name;
  j["cut_distance"] = d.cutDistance;
  if (!d.labelsJson.empty())
    j["labels"] = nlohmann::ordered_json::parse(d.labelsJson);
  if (!d.target.empty())
    j["target"] = d.target;
  if (!d.ignore.empty())
    j["ignore"] = d.ignore;
  j["clouds"] = nlohmann::ordered_json::array();
  for (const auto& c : d.clouds) {
    nlohmann::ordered_json e;
    e["id"] = c.id;
    e["path"] = c.path;
    e["trip"] = c.trip;
    e["colour"] = c.colour;
    e["red_fraction"] = c.redFraction;
    e["seed"] = c.seed;
    if (!c.truth.empty())
      e["truth"] = c.truth;
    if (c.hasScale)
      e["scale"] = c.scale;
    if (!c.extraJson.empty()) {
      const auto extra = nlohmann::json::parse(c.extraJson, nullptr, false);
      if (extra.is_object())
        for (auto it = extra.begin(); it != extra.end(); ++it)
          e[it.key()] = it.value();
    }
    j["clouds"].push_back(e);
  }
  j["splits"] = nlohmann::ordered_json::object();
  for (const auto& [name, s] : d.splits)
    j["splits"][name] = {{"train", s.train}, {"test", s.test}};
  return writeFileAtomically(path, j.dump(2) + "\n");
}

}  // namespace peduncle::core

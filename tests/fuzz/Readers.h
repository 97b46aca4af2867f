#pragma once

// The readers the fuzz targets and the regression corpus exercise, by name. Each takes a path
// (as every reader of the program does) and reports whether the file loaded and, if it did
// not, the refusal's file and reason.

#include <string>
#include <vector>

#include "peduncle/core/detector/Model.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/io/LabelSidecar.h"
#include "peduncle/core/io/TruthFile.h"

namespace peduncle::fuzz {

struct ReaderOutcome {
  bool loaded = false;
  std::string file;    ///< the refusal's file
  std::string reason;  ///< the refusal's reason
};

/// The readers, with the file extension each expects (the text reader goes by it).
struct Reader {
  const char* name;
  const char* extension;
};
inline const std::vector<Reader>& readers() {
  static const std::vector<Reader> all = {
      {"ply", ".ply"},       {"pcd", ".pcd"},        {"text", ".xyz"},        {"model", ".model"},
      {"manifest", ".json"}, {"sidecar", ".labels"}, {"truth", ".truth.json"}};
  return all;
}

template <typename T>
ReaderOutcome outcomeOf(const core::Result<T>& r) {
  if (r.ok())
    return {true, {}, {}};
  return {false, r.error().file, r.error().reason};
}

/// Runs reader `name` on `path`.
inline ReaderOutcome runReader(const std::string& name, const std::string& path) {
  if (name == "ply" || name == "pcd" || name == "text")
    return outcomeOf(core::readCloud(path));
  if (name == "model")
    return outcomeOf(core::Model::load(path));
  if (name == "manifest")
    return outcomeOf(core::loadManifest(path, false));
  if (name == "sidecar")
    return outcomeOf(core::readSidecar(path));
  if (name == "truth")
    return outcomeOf(core::readTruth(path));
  return {false, path, "no reader named '" + name + "'"};
}

}  // namespace peduncle::fuzz

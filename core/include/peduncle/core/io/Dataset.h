#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

/// One cloud of a dataset manifest (`manifest.json`, see datasets/README.md). Paths are relative to
/// the manifest's folder.
struct DatasetCloud {
  std::string id;
  std::string path;          ///< as written in the manifest
  std::string resolvedPath;  ///< manifest folder + path
  int trip = 0;
  std::string colour;  ///< red, green or mixed
  double redFraction = 1.0;
  uint64_t seed = 0;
  std::string truth;          ///< the cut's truth file as written in the manifest; may be empty
  std::string resolvedTruth;  ///< manifest folder + truth (empty when there is none)
  /// `scale`: the factor that turns the file's coordinates into metres (0.001 for a cloud in
  /// millimetres). loadManifest registers it for the file (setInputScale), so every reader of
  /// the cloud applies it.
  double scale = 1.0;
  bool hasScale = false;
  std::string extraJson;  ///< other keys of the entry, kept as they were ("{}" when none)
};

struct DatasetSplit {
  std::vector<std::string> train, test;
};

struct Dataset {
  int version = 1;
  std::string name;
  std::string manifestPath;
  double cutDistance = 0.015;  ///< `cut_distance`: where the truth files' cuts are, metres
  std::vector<DatasetCloud> clouds;
  std::map<std::string, DatasetSplit> splits;
  /// The dataset's own classes (`labels`), when it declares them; else the paper's schema.
  std::shared_ptr<const LabelSchema> schema;
  std::string labelsJson;  ///< the `labels` value as written ("" when none)
  /// The detection target (`target`, a class name; "" = the schema's default) and the classes
  /// training and evaluation skip (`ignore`).
  std::string target;
  std::vector<std::string> ignore;
  /// The schema the clouds' ids are checked against: the dataset's, else the paper's.
  const LabelSchema& labelSchema() const { return schema ? *schema : LabelSchema::instance(); }

  const DatasetCloud* find(const std::string& id) const;
  /// The clouds of a split's subset ("train" or "test"), in manifest order of the split.
  Result<std::vector<const DatasetCloud*>> subset(const std::string& split,
                                                  const std::string& which) const;
  std::vector<std::string> splitNames() const;
};

/// Reads and validates a manifest: version, unique non-empty ids, colours, files that exist,
/// splits that name known ids and never put a cloud in both train and test.
Result<Dataset> loadManifest(const std::string& path, bool checkFiles = true);
/// Writes the manifest atomically (paths relative, extra keys kept).
Status writeManifest(const std::string& path, const Dataset& dataset);

}  // namespace peduncle::core

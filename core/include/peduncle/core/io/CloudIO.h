#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

class LabelSchema;

enum class CloudFormat { Unknown, Ply, Pcd, Text };

/// Format from a file name's extension (.ply, .pcd, .xyz, .txt, .pts); Unknown otherwise.
CloudFormat formatFromExtension(const std::string& path);
const char* formatName(CloudFormat format);

struct ReadOptions {
  /// Refuse label ids outside the LabelSchema (naming them). Off for `convert`, which may
  /// remap foreign ids, and for `info`, which reports them.
  bool validateLabels = true;
  /// Multiplies every position (and the sensor origin) on reading: the factor from the file's
  /// units to metres (0.001 for millimetres). 0 = the scale set for this file with
  /// setInputScale (a manifest's `scale`), else the default (setDefaultInputScale: `--scale`),
  /// else 1.
  double scale = 0.0;
  /// The schema label ids are checked against (a dataset's or a cloud's labels.json); nullptr =
  /// the paper's compiled-in schema. Not owned; must outlive the read.
  const LabelSchema* schema = nullptr;
};

/// A scale is a finite factor above 0 and at most 1e6.
bool validInputScale(double scale);
/// The units of the clouds this process reads, applied by readCloud: a factor for one file
/// (keyed by its absolute path) and a default for every other file. Thread-safe.
void setInputScale(const std::string& path, double scale);
void setDefaultInputScale(double scale);
/// The scale readCloud applies to `path` when its options leave the scale at 0.
double inputScaleFor(const std::string& path);
/// Forgets every scale set (the default back to 1).
void clearInputScales();

/// What a file held besides the points kept.
struct CloudFileInfo {
  CloudFormat format = CloudFormat::Unknown;
  std::string encoding;               ///< "ascii", "binary_little_endian", "binary_compressed", ...
  std::vector<std::string> fields;    ///< per-point fields as named in the file
  std::size_t pointsInFile = 0;       ///< points the file declares (width*height for organized)
  std::size_t dropped = 0;            ///< points dropped because a coordinate was NaN/Inf
  std::size_t width = 0, height = 1;  ///< organized layout as stored (flattened on read)
  std::string labelField;             ///< which field the labels came from ("" = none)
  /// PLY elements besides vertex and camera (faces of a mesh, ...): not kept by the readers.
  std::vector<std::string> otherElements;
  bool hasColour = false;
  bool hasScores = false;
  bool hasSensorPose = false;
  double scale = 1.0;  ///< the factor the positions were multiplied by on reading
};

struct LoadedCloud {
  LabeledCloud cloud;
  CloudFileInfo info;
};

/// Reads PLY (ascii, binary little/big endian), PCD (ascii, binary, binary_compressed) or
/// whitespace text (X Y Z R G B [class [instance]]). The format comes from the content when it
/// can be recognised, else from the extension. Organized clouds are flattened and non-finite
/// points dropped (counted in info.dropped). Never throws; every failure names the file and
/// the reason.
Result<LoadedCloud> readCloud(const std::string& path, const ReadOptions& options = {},
                              Progress* progress = nullptr);

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };

struct WriteOptions {
  /// Unknown = from the extension of the path (.ply, .pcd, .xyz/.txt).
  CloudFormat format = CloudFormat::Unknown;
  /// PLY: ascii instead of binary little endian; PCD: ascii instead of `pcdEncoding`.
  bool ascii = false;
  PcdEncoding pcdEncoding = PcdEncoding::Binary;
  /// Write the score field when the cloud has scores.
  bool writeScores = true;
  /// Extra per-point unsigned fields written after the score (for example `predicted` and
  /// `truth` from `peduncle predict`); each vector must have one value per point.
  struct ExtraField {
    std::string name;
    const std::vector<uint32_t>* values = nullptr;
  };
  std::vector<ExtraField> extraFields;
};

/// Writes x y z colour label [score] atomically (temporary file in the same folder, then
/// rename). PLY stores colour as red/green/blue uchar, PCD as packed rgb.
Status writeCloud(const std::string& path, const LabeledCloud& cloud,
                  const WriteOptions& options = {});

}  // namespace peduncle::core

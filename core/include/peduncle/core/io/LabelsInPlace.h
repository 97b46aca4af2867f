#pragma once

// Writing edited labels back into the cloud file they came from, changing nothing else.

#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// Writes the labels of `cloud` (as readCloud read it from `path`) into the file's own label
/// field, keeping that field's name and type (a CloudCompare float `scalar_Classification` stays
/// one) and every other byte: binary PLY and PCD get only the label bytes of each point
/// replaced, ascii PLY and PCD only the label token of each point (unchanged labels keep their
/// text), a binary_compressed PCD is decompressed, patched in the label column and compressed
/// again (every other column's values stay bit for bit), a text cloud (.xyz/.txt/.pts/.asc with
/// a class column) only its class tokens. Coordinates, colours, alpha, normals,
/// other fields, other elements (faces, cameras), the organized layout and points with NaN
/// coordinates (which readCloud dropped; they keep their labels) all stay as they are.
///
/// The file is read again first and each point's coordinates compared with the cloud's: when
/// they differ (the file changed since it was read) nothing is written (ErrorKind::Invalid).
/// When the file cannot hold the labels losslessly (no label field, a label field that is a
/// list or has several values, an id the field's type cannot store, such as 300 in a uchar
/// field, or a text cloud without a class column) nothing is written either
/// (ErrorKind::Unsupported, the reason saying why): the caller writes a sidecar instead. The write
/// is atomic.
///
/// `scale` is the factor readCloud multiplied the file's coordinates by (LoadedCloud's
/// info.scale, `--scale` or a manifest's `scale`): the check compares the file's coordinates
/// times the scale with the cloud's, so a cloud read in millimetres and shown in metres still
/// saves in place (the file's coordinates are never rewritten).
Status writeLabelsInPlace(const std::string& path, const LabeledCloud& cloud, double scale = 1.0);

}  // namespace peduncle::core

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
/// again (every other column's values stay bit for bit). Coordinates, colours, alpha, normals,
/// other fields, other elements (faces, cameras), the organized layout and points with NaN
/// coordinates (which readCloud dropped; they keep their labels) all stay as they are.
///
/// The file is read again first and each point's coordinates compared with the cloud's: when
/// they differ (the file changed since it was read) nothing is written (ErrorKind::Invalid).
/// When the file cannot hold the labels losslessly (no label field, a label field that is a
/// list or has several values, an id the field's type cannot store, such as 300 in a uchar
/// field, or a text cloud) nothing is written either (ErrorKind::Unsupported, the reason
/// saying why): the caller writes a sidecar instead. The write is atomic.
Status writeLabelsInPlace(const std::string& path, const LabeledCloud& cloud);

}  // namespace peduncle::core

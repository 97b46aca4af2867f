#pragma once

// Labels kept in a file next to a cloud whose format cannot hold them (.xyz without a class
// column, a foreign PCD), or as a crash-recovery copy of the labels being edited.
//
// The file is text: a header, then one label per line, in the cloud's point order.
//
//   peduncle-labels 1
//   points 6285
//   checksum 0123456789abcdef
//   source /abs/path/cloud.xyz
//   labels
//   0
//   2
//   ...
//
// `points` is the cloud's point count and `checksum` positionsChecksum() of the cloud the labels
// were made for (16 lowercase hexadecimal digits), so labels are never assigned to a cloud that
// changed since. `source` is the cloud file as the writer named it (informative only; may be
// empty). Lines end in '\n' ("\r\n" is accepted when reading).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// Checksum of a cloud's positions (FNV-1a 64 over the xyz floats' bytes, in order). Standard
/// FNV-1a 64 (offset basis 0xcbf29ce484222325), so other tools can check it; the bytes are the
/// floats as held in memory (IEEE 754, little endian on every platform we build for).
uint64_t positionsChecksum(const LabeledCloud& cloud);

/// The sidecar path for a cloud: "<cloud path>.labels" (e.g. scan.xyz -> scan.xyz.labels).
std::string sidecarPath(const std::string& cloudPath);

struct SidecarContents {
  std::size_t points = 0;
  uint64_t checksum = 0;
  std::string source;  ///< the cloud file it belongs to (as written; may be empty)
  std::vector<uint32_t> labels;
};

/// Writes the cloud's labels atomically (core AtomicFile): an existing file is replaced whole or
/// left untouched. Refuses labels outside the LabelSchema and a source containing a line break.
Status writeSidecar(const std::string& path, const LabeledCloud& cloud, const std::string& source);
/// The same from contents gathered earlier (a snapshot of the labels, the positions' checksum),
/// so that the write can run while the cloud's labels go on changing.
Status writeSidecar(const std::string& path, const SidecarContents& contents);

/// Reads and validates the file on its own (magic, version, header, count of label lines equals
/// `points`, every label a number and in the LabelSchema). Every error names the file and the
/// reason (with the line number when one line is at fault).
Result<SidecarContents> readSidecar(const std::string& path);

/// Reads the sidecar and checks it belongs to `cloud`: point count and positions checksum must
/// match, else an error such as "labels.xyz.labels: made for 6285 points, the cloud has 6284;
/// refusing to assign labels". On success returns the labels (one per point of `cloud`).
Result<std::vector<uint32_t>> readSidecarFor(const std::string& path, const LabeledCloud& cloud);

}  // namespace peduncle::core

#pragma once

#include <functional>
#include <ostream>
#include <string>

#include "peduncle/core/base/Error.h"

namespace peduncle::core {

/// Age after which a leftover temporary file of writeFileAtomically is removed.
constexpr int kStaleTemporaryMinutes = 15;

/// Writes a file atomically: the writer fills a temporary file in the destination's folder,
/// which is flushed, synced and renamed over the destination only when the writer succeeded.
/// The writer returns an empty string on success or a reason for failure. A failed write leaves
/// any existing file untouched and no temporary file behind. Every failure, the writer's
/// included, is an ErrorKind::Io error.
///
/// A process killed mid-write leaves its hidden temporary file (`.NAME.XXXXXXXX.tmp`, eight hex
/// digits) next to the target. The next write of that target removes those of exactly this
/// pattern that have not been modified for kStaleTemporaryMinutes (a write still in progress
/// elsewhere keeps touching its own); other files are never touched.
Status writeFileAtomically(const std::string& path,
                           const std::function<std::string(std::ostream&)>& writer);

/// Convenience for whole-buffer contents.
Status writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace peduncle::core

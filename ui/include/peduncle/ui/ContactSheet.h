#pragma once

#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"

namespace peduncle::ui {

struct ContactSheetEntry {
  std::string path;
  std::string caption;
};

/// Renders each cloud offscreen with VTK from its first view (core::firstViewOf: the sensor's,
/// or one framing a cloud without a pose; RGB on the left half of a tile,
/// labels on the right) and writes a captioned grid as one PNG (atomically). Needs an OpenGL
/// context: a display, or Xvfb.
core::Status renderContactSheet(const std::string& outPng,
                                const std::vector<ContactSheetEntry>& clouds, int columns = 4,
                                int tile = 260);

}  // namespace peduncle::ui

#pragma once

#include <string>

#include "peduncle/core/base/Error.h"

class QImage;

namespace peduncle::plot::detail {

/// Painting text needs a QGuiApplication; command-line tools have none, so this makes an
/// offscreen one on first use (it lives until the process ends). A no-op inside an app.
void ensureGuiApplication();

/// Encodes `image` as PNG and writes it to `path` atomically.
core::Status savePng(const std::string& path, const QImage& image);

}  // namespace peduncle::plot::detail

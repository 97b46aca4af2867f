#pragma once

// Internal to peduncle_ui: a small square icon of one colour (class and outcome legends).

#include <QColor>
#include <QIcon>
#include <QPixmap>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::ui::detail {

inline QIcon swatch(const core::Rgb& c, int size = 14) {
  QPixmap p(size, size);
  p.fill(QColor(c[0], c[1], c[2]));
  return QIcon(p);
}

}  // namespace peduncle::ui::detail

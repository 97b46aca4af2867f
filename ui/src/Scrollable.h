#pragma once

// Internal to peduncle_ui.

#include <QScrollArea>

namespace peduncle::ui::detail {

/// `panel` in a frameless scroll area, so that a tall dock never forces the window's height.
inline QWidget* scrollable(QWidget* panel) {
  auto* area = new QScrollArea;
  area->setWidget(panel);
  area->setWidgetResizable(true);
  area->setFrameShape(QFrame::NoFrame);
  area->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  return area;
}

}  // namespace peduncle::ui::detail

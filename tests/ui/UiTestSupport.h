#pragma once

// Shared by the GUI tests: a clean application state per test and mouse strokes.

#include <QApplication>
#include <QDir>
#include <QSettings>
#include <QtTest/QtTest>
#include <vector>

#include "peduncle/ui/LabelDocument.h"

namespace peduncle::test {

/// Forgets the settings and recovery files an earlier test left (QStandardPaths test mode).
inline void resetAppState() {
  QSettings().clear();
  QDir(ui::LabelDocument::recoveryFolder()).removeRecursively();
}

/// Moves the mouse over `widget` to `pos` with `held` buttons down, delivered before this
/// returns. QTest::mouseMove moves the X cursor instead: under load its motion events can
/// arrive after a release that QTest sends at once, and a stroke then ends early.
inline void moveMouse(QWidget* widget, QPoint pos, Qt::MouseButtons held = Qt::NoButton) {
  QMouseEvent move(QEvent::MouseMove, pos, widget->mapToGlobal(pos), Qt::NoButton, held,
                   Qt::NoModifier);
  QApplication::sendEvent(widget, &move);
}

/// A drag with `button` through `points` with real mouse events, each delivered in order.
inline void drag(QWidget* view, Qt::MouseButton button, const std::vector<QPoint>& points) {
  QTest::mousePress(view, button, {}, points.front());
  for (std::size_t i = 1; i < points.size(); ++i)
    moveMouse(view, points[i], button);
  QTest::mouseRelease(view, button, {}, points.back());
}

/// A left-button drag through `points`.
inline void stroke(QWidget* view, const std::vector<QPoint>& points) {
  drag(view, Qt::LeftButton, points);
}

}  // namespace peduncle::test

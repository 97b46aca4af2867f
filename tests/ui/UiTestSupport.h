#pragma once

// Shared by the GUI tests: a clean application state per test and mouse strokes.

#include <QApplication>
#include <QDir>
#include <QSettings>
#include <QSignalSpy>
#include <QtTest/QtTest>
#include <vector>

#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

namespace peduncle::test {

/// Forgets the settings and recovery files an earlier test left (QStandardPaths test mode).
inline void resetAppState() {
  QSettings().clear();
  QDir(ui::LabelDocument::recoveryFolder()).removeRecursively();
}

/// Shows `window` (at `size`, when valid) and waits until it is on screen.
inline bool showWindow(QWidget& window, QSize size) {
  if (size.isValid())
    window.resize(size);
  window.show();
  return QTest::qWaitForWindowExposed(&window);
}

/// Opens `path` in `window` and waits up to `ms` for it to be loaded.
inline bool openCloud(ui::MainWindow& window, const QString& path, int ms = 60000) {
  QSignalSpy loaded(&window, &ui::MainWindow::cloudLoaded);
  window.openFile(path);
  return loaded.count() > 0 || loaded.wait(ms);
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

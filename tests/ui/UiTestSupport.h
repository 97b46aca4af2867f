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

/// A left-button drag through `points` with real mouse events.
inline void stroke(QWidget* view, const std::vector<QPoint>& points) {
  QTest::mousePress(view, Qt::LeftButton, {}, points.front());
  for (std::size_t i = 1; i < points.size(); ++i)
    QTest::mouseMove(view, points[i]);
  QTest::mouseRelease(view, Qt::LeftButton, {}, points.back());
}

}  // namespace peduncle::test

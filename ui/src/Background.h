#pragma once

// Internal to peduncle_ui: run work on a worker thread with a core::Progress whose reports and
// result come back as queued calls on the owner's (GUI) thread. The worker never touches a
// widget; a result arriving after the owner died is dropped.

#include <QMetaObject>
#include <QPointer>
#include <QScrollArea>
#include <QtConcurrent/QtConcurrent>
#include <functional>
#include <memory>

#include "peduncle/core/base/Progress.h"

namespace peduncle::ui::detail {

/// Progress for a worker: reports are posted to `onProgress` on the owner's thread.
template <typename Owner>
std::shared_ptr<core::Progress> postingProgress(Owner* owner,
                                                std::function<void(double, QString)> onProgress) {
  QPointer<Owner> self(owner);
  return std::make_shared<core::Progress>([self, onProgress](double f, const std::string& m) {
    const QString message = QString::fromStdString(m);
    if (!self)
      return;
    QMetaObject::invokeMethod(
        self.data(),
        [self, onProgress, f, message] {
          if (self && onProgress)
            onProgress(f, message);
        },
        Qt::QueuedConnection);
  });
}

/// Runs `work()` on the global pool and `done(result)` on the owner's thread afterwards.
template <typename Owner, typename Work, typename Done>
QFuture<void> runInBackground(Owner* owner, Work work, Done done) {
  QPointer<Owner> self(owner);
  return QtConcurrent::run([self, work = std::move(work), done = std::move(done)]() mutable {
    auto result = std::make_shared<decltype(work())>(work());
    if (!self)
      return;
    QMetaObject::invokeMethod(
        self.data(),
        [self, result, done] {
          if (self)
            done(std::move(*result));
        },
        Qt::QueuedConnection);
  });
}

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

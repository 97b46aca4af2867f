#pragma once

#include <QObject>
#include <QPointer>
#include <QString>
#include <memory>

#include "peduncle/core/detector/LiveTrainer.h"

class QTimer;

namespace peduncle::ui {

class JobRunner;
class LabelDocument;

/// Live mode: the open cloud's features computed once (on a worker, core::LiveTrainer), then
/// after strokes (debounced) a retrain on the painted points and a re-score of every point, on
/// a worker. At most one retrain runs; strokes during it ask for one more after it (coalesced).
/// No widgets: results come out as retrained().
class LiveController : public QObject {
  Q_OBJECT
 public:
  explicit LiveController(QObject* parent = nullptr);
  ~LiveController() override;  ///< cancels and waits for its workers

  /// Live mode on for `document` (its cloud as it is now; its labels at each retrain) with
  /// core::LiveTrainer::liveConfig(config). Replaces an earlier start (a new cloud).
  void start(const LabelDocument* document, const core::DetectorConfig& config);
  /// Live mode off: features dropped, running work cancelled and its results dropped.
  void stop();
  bool isActive() const { return m_document != nullptr; }
  bool isReady() const { return m_trainer != nullptr; }
  /// The labels changed: retrain after a short pause (a burst of strokes retrains once).
  void requestRetrain();

 signals:
  void preparing();
  void ready();
  /// The features could not be computed (the message is meant for a person).
  void failed(const QString& message);
  /// A retrain ended (trained or not: result.message says). `first` marks the first trained
  /// result since live mode was switched on (a start() after stop() or at first).
  void retrained(std::shared_ptr<const peduncle::core::LiveTrainer::Result> result, bool first);

 private:
  void retrain();

  QPointer<const LabelDocument> m_document;
  std::shared_ptr<const core::LiveTrainer> m_trainer;
  bool m_pending = false;  ///< strokes came in while a retrain ran
  bool m_first = true;
  QTimer* m_debounce = nullptr;
  JobRunner* m_build = nullptr;
  JobRunner* m_retrain = nullptr;
};

}  // namespace peduncle::ui

Q_DECLARE_METATYPE(std::shared_ptr<const peduncle::core::LiveTrainer::Result>)

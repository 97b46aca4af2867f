#include "peduncle/ui/LiveController.h"

#include <QTimer>

#include "JobRunner.h"
#include "peduncle/ui/LabelDocument.h"

namespace peduncle::ui {

LiveController::LiveController(QObject* parent)
    : QObject(parent),
      m_debounce(new QTimer(this)),
      m_build(new JobRunner(this)),
      m_retrain(new JobRunner(this)) {
  qRegisterMetaType<std::shared_ptr<const core::LiveTrainer::Result>>();
  m_debounce->setSingleShot(true);
  m_debounce->setInterval(300);
  connect(m_debounce, &QTimer::timeout, this, &LiveController::retrain);
}

LiveController::~LiveController() {
  m_retrain->shutdown();
  m_build->shutdown();
}

void LiveController::start(const LabelDocument* document, const core::DetectorConfig& config) {
  const bool wasActive = isActive();
  stop();
  if (!wasActive)
    m_first = true;  // live mode switched on (not a new cloud while it is on)
  if (!document)
    return;
  m_document = document;
  // A snapshot: painting goes on while the features are computed.
  auto cloud = std::make_shared<const core::LabeledCloud>(document->cloud());
  const core::DetectorConfig live = core::LiveTrainer::liveConfig(config);
  emit preparing();
  m_build->start(
      [cloud, live](JobRunner::Context& job) {
        return std::make_shared<const core::LiveTrainer>(*cloud, live, job.progress());
      },
      [this](std::shared_ptr<const core::LiveTrainer> trainer) {
        if (!trainer->ready()) {
          if (!trainer->cancelled())
            emit failed(QString::fromStdString(trainer->error()));
          return;
        }
        m_trainer = std::move(trainer);
        emit ready();
        retrain();
      });
}

void LiveController::stop() {
  m_debounce->stop();
  m_build->abandon();
  m_retrain->abandon();
  m_trainer.reset();
  m_document = nullptr;
  m_pending = false;
}

void LiveController::requestRetrain() {
  if (isActive())
    m_debounce->start();
}

void LiveController::retrain() {
  if (!m_trainer || !m_document)
    return;
  if (m_retrain->isRunning()) {
    m_pending = true;
    return;
  }
  m_pending = false;
  auto trainer = m_trainer;
  std::vector<uint32_t> labels = m_document->cloud().labels();
  m_retrain->start(
      [trainer, labels = std::move(labels)](JobRunner::Context& job) {
        return std::make_shared<const core::LiveTrainer::Result>(
            trainer->retrain(labels, core::LiveTrainer::kDefaultMaxSamples, job.progress()));
      },
      [this](std::shared_ptr<const core::LiveTrainer::Result> result) {
        if (!result->cancelled) {
          const bool first = m_first && result->trained;
          if (result->trained)
            m_first = false;
          emit retrained(result, first);
        }
        if (m_pending)
          retrain();
      });
}

}  // namespace peduncle::ui

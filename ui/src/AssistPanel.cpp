#include "peduncle/ui/AssistPanel.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>

namespace peduncle::ui {

AssistPanel::AssistPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  m_propose = new QCheckBox("Propose labels (P)");
  m_propose->setObjectName("assistPropose");
  m_propose->setToolTip(
      "Learns pepper, peduncle and other from what is labelled (this cloud and the session's "
      "earlier clouds) and proposes them for the unlabelled points, in a lighter tint");
  connect(m_propose, &QCheckBox::toggled, this, &AssistPanel::proposingChanged);
  layout->addWidget(m_propose);
  auto* buttons = new QHBoxLayout;
  m_accept = new QPushButton("Accept all (A)");
  m_accept->setObjectName("assistAcceptAll");
  connect(m_accept, &QPushButton::clicked, this, &AssistPanel::acceptAllRequested);
  m_reject = new QPushButton("Reject (N)");
  m_reject->setObjectName("assistReject");
  connect(m_reject, &QPushButton::clicked, this, &AssistPanel::rejectRequested);
  buttons->addWidget(m_accept);
  buttons->addWidget(m_reject);
  layout->addLayout(buttons);
  m_summary = new QLabel;
  m_summary->setObjectName("assistSummary");
  m_summary->setWordWrap(true);
  layout->addWidget(m_summary);
  auto* busy = new QHBoxLayout;
  m_progress = new QProgressBar;
  m_progress->setRange(0, 100);
  m_progress->setVisible(false);
  m_cancel = new QPushButton("Cancel");
  m_cancel->setObjectName("assistCancel");
  m_cancel->setVisible(false);
  connect(m_cancel, &QPushButton::clicked, this, &AssistPanel::cancelRequested);
  busy->addWidget(m_progress);
  busy->addWidget(m_cancel);
  layout->addLayout(busy);
  auto* keys = new QLabel(
      "One click: point at a pepper and press U to label its fruit; at a stalk and press J to "
      "label the peduncle. Shift+A accepts the proposed cluster under the pointer.");
  keys->setWordWrap(true);
  layout->addWidget(keys);
  layout->addStretch(1);
}

void AssistPanel::setProposing(bool on) {
  m_propose->setChecked(on);
}

bool AssistPanel::isProposing() const {
  return m_propose->isChecked();
}

void AssistPanel::setSummary(const QString& text) {
  m_summary->setText(text);
}

void AssistPanel::setBusy(bool busy) {
  m_progress->setVisible(busy);
  m_cancel->setVisible(busy);
  if (!busy)
    m_progress->setValue(0);
}

void AssistPanel::setProgress(double fraction, const QString& message) {
  m_progress->setValue(int(fraction * 100));
  m_progress->setFormat(message + " %p%");
}

}  // namespace peduncle::ui

#include "LoadProgress.h"

#include <QHBoxLayout>

namespace peduncle::ui {

LoadProgress::LoadProgress(QWidget* parent) : QWidget(parent), m_bar(new QProgressBar(this)) {
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  m_bar->setRange(0, 1000);
  m_bar->setMaximumWidth(220);
  auto* cancel = new QPushButton("Cancel", this);
  connect(cancel, &QPushButton::clicked, this, &LoadProgress::cancelRequested);
  layout->addWidget(m_bar);
  layout->addWidget(cancel);
  setVisible(false);
}

void LoadProgress::begin() {
  m_bar->setValue(0);
  setVisible(true);
}

void LoadProgress::setProgress(double fraction, const QString& message) {
  m_bar->setValue(static_cast<int>(fraction * 1000));
  m_bar->setFormat(QString("%p%"));
  m_bar->setToolTip(message);
}

void LoadProgress::end() {
  setVisible(false);
}

}  // namespace peduncle::ui

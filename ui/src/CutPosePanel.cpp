#include "peduncle/ui/CutPosePanel.h"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>

namespace peduncle::ui {

namespace {
enum Column { kId, kStatus, kConfidence, kSupport, kTruth, kColumns };

QTableWidgetItem* cell(const QString& text, int id) {
  auto* item = new QTableWidgetItem(text);
  item->setData(Qt::UserRole, id);
  item->setFlags(Qt::ItemIsSelectable | Qt::ItemIsEnabled);
  return item;
}
}  // namespace

CutPosePanel::CutPosePanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  m_cutDistance = new QDoubleSpinBox;
  m_cutDistance->setObjectName("cutDistance");
  m_cutDistance->setRange(1.0, 80.0);
  m_cutDistance->setDecimals(1);
  m_cutDistance->setSuffix(" mm");
  m_cutDistance->setValue(core::kDefaultCutDistance * 1000.0);
  m_cutDistance->setToolTip("Where to cut: this far along the stalk from the fruit top");
  form->addRow("Cut distance", m_cutDistance);
  m_threshold = new QDoubleSpinBox;
  m_threshold->setObjectName("cutThreshold");
  m_threshold->setRange(-5.0, 5.0);
  m_threshold->setSingleStep(0.1);
  m_threshold->setDecimals(2);
  m_threshold->setValue(core::kDefaultCutThreshold);
  m_threshold->setToolTip("A point is a peduncle detection when its score is above this");
  form->addRow("Threshold", m_threshold);
  layout->addLayout(form);

  auto* fruitRow = new QHBoxLayout;
  m_fruit = new QLabel("Fruit: painted pepper labels");
  m_fruit->setObjectName("fruitSource");
  m_fruit->setWordWrap(true);
  fruitRow->addWidget(m_fruit, 1);
  auto* loadPepper = new QPushButton("Load pepper model...");
  loadPepper->setObjectName("loadPepperModelButton");
  loadPepper->setToolTip(
      "A model trained with train --target pepper finds the fruit; without "
      "one the painted pepper labels are used");
  fruitRow->addWidget(loadPepper);
  layout->addLayout(fruitRow);

  auto* runRow = new QHBoxLayout;
  m_find = new QPushButton("Find cuts");
  m_find->setObjectName("findCutsButton");
  m_cancel = new QPushButton("Cancel");
  m_cancel->setObjectName("cancelCutsButton");
  m_cancel->setEnabled(false);
  runRow->addWidget(m_find, 1);
  runRow->addWidget(m_cancel);
  layout->addLayout(runRow);
  m_progress = new QProgressBar;
  m_progress->setRange(0, 1000);
  m_progress->setVisible(false);
  layout->addWidget(m_progress);
  m_result = new QLabel("Load or train a detector, then Find cuts.");
  m_result->setObjectName("cutResult");
  m_result->setWordWrap(true);
  layout->addWidget(m_result);

  m_list = new QTableWidget(0, kColumns);
  m_list->setObjectName("cutList");
  m_list->setHorizontalHeaderLabels({"Pepper", "Status", "Conf.", "Support", "Truth"});
  m_list->horizontalHeader()->setStretchLastSection(true);
  m_list->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  m_list->verticalHeader()->setVisible(false);
  m_list->setSelectionBehavior(QAbstractItemView::SelectRows);
  m_list->setSelectionMode(QAbstractItemView::SingleSelection);
  m_list->setEditTriggers(QAbstractItemView::NoEditTriggers);
  m_list->setMinimumHeight(160);
  layout->addWidget(m_list, 1);

  auto* annotateBox = new QGroupBox("Ground truth");
  auto* annotateLayout = new QVBoxLayout(annotateBox);
  auto* buttons = new QHBoxLayout;
  m_annotate = new QPushButton("Annotate cut");
  m_annotate->setObjectName("annotateCutButton");
  m_annotate->setCheckable(true);
  m_annotate->setToolTip(
      "Click on the stalk twice: first the cut point, then a point further along the stalk "
      "(the axis). Esc cancels a first click. Drag a green disc to move a cut along the "
      "cloud; Ctrl+Z undoes a placement or a move.");
  m_undo = new QPushButton("Undo placement");
  m_undo->setObjectName("undoCutButton");
  m_undo->setEnabled(false);
  m_save = new QPushButton("Save truth");
  m_save->setObjectName("saveTruthButton");
  m_save->setEnabled(false);
  m_save->setToolTip("Writes NAME.truth.json beside the cloud (Ctrl+S saves it too)");
  buttons->addWidget(m_annotate);
  buttons->addWidget(m_undo);
  buttons->addWidget(m_save);
  annotateLayout->addLayout(buttons);
  m_truth = new QLabel("No truth file beside this cloud.");
  m_truth->setObjectName("truthState");
  m_truth->setWordWrap(true);
  annotateLayout->addWidget(m_truth);
  layout->addWidget(annotateBox);

  connect(m_find, &QPushButton::clicked, this, &CutPosePanel::findRequested);
  connect(m_cancel, &QPushButton::clicked, this, &CutPosePanel::cancelRequested);
  connect(loadPepper, &QPushButton::clicked, this, &CutPosePanel::loadPepperModelRequested);
  connect(m_annotate, &QPushButton::toggled, this, &CutPosePanel::annotateToggled);
  connect(m_undo, &QPushButton::clicked, this, &CutPosePanel::undoPlacementRequested);
  connect(m_save, &QPushButton::clicked, this, &CutPosePanel::saveTruthRequested);
  connect(m_list, &QTableWidget::itemSelectionChanged, this, [this] {
    const int id = selectedPepper();
    if (id != 0)
      emit pepperSelected(id);
  });
  // A click on the selected row flies there again.
  connect(m_list, &QTableWidget::cellClicked, this, [this](int row, int) {
    if (auto* item = m_list->item(row, kId);
        item && item->data(Qt::UserRole).toInt() != 0 && m_list->currentRow() == row)
      emit pepperSelected(item->data(Qt::UserRole).toInt());
  });
}

core::CutPoseParams CutPosePanel::params() const {
  core::CutPoseParams p;
  p.cutDistance = m_cutDistance->value() / 1000.0;
  p.threshold = static_cast<float>(m_threshold->value());
  return p;
}

void CutPosePanel::setCutDistanceMm(double mm) {
  m_cutDistance->setValue(mm);
}

void CutPosePanel::setThreshold(double threshold) {
  m_threshold->setValue(threshold);
}

void CutPosePanel::setRunning(bool running) {
  m_find->setEnabled(!running);
  m_cancel->setEnabled(running);
  m_progress->setVisible(running);
  if (running)
    m_progress->setValue(0);
}

void CutPosePanel::setProgress(double fraction, const QString& message) {
  m_progress->setValue(static_cast<int>(fraction * 1000.0));
  m_progress->setFormat(message.isEmpty() ? QString("%p%") : message + " %p%");
}

void CutPosePanel::setResult(const QString& text) {
  m_result->setText(text);
}

QString CutPosePanel::resultText() const {
  return m_result->text();
}

void CutPosePanel::setFruitSource(const QString& text) {
  m_fruit->setText(text);
}

void CutPosePanel::setPoses(const std::vector<core::PepperPose>& poses,
                            const std::vector<core::PepperCutResult>& evaluation) {
  QSignalBlocker block(m_list);
  m_list->clearContents();
  m_list->setRowCount(0);
  auto addRow = [this](const std::vector<QTableWidgetItem*>& items, const QString& tip) {
    const int row = m_list->rowCount();
    m_list->insertRow(row);
    for (int c = 0; c < kColumns; ++c) {
      items[static_cast<std::size_t>(c)]->setToolTip(tip);
      m_list->setItem(row, c, items[static_cast<std::size_t>(c)]);
    }
  };
  for (const auto& p : poses) {
    QString truth;
    QString tip = QString::fromStdString(p.reason);
    for (const auto& r : evaluation)
      if (r.poseId == p.id) {
        if (r.distanceMm >= 0)
          truth = QString("%1 %2 mm, %3 deg")
                      .arg(r.success ? "ok" : "miss")
                      .arg(r.distanceMm, 0, 'f', 1)
                      .arg(r.axisErrorDegrees, 0, 'f', 1);
        else
          truth = QString("true pepper %1").arg(r.truthId);
        tip += QString("\nTruth: pepper %1, peduncle %2")
                   .arg(r.truthId)
                   .arg(QString::fromStdString(r.occlusion));
      }
    if (!evaluation.empty() && truth.isEmpty())
      truth = "no true pepper";
    const bool ok = p.status == core::CutStatus::Ok;
    addRow({cell(QString::number(p.id), p.id), cell(core::cutStatusName(p.status), p.id),
            cell(QString::number(p.confidence, 'f', 2), p.id),
            cell(QString::number(static_cast<qulonglong>(p.support)), p.id), cell(truth, p.id)},
           tip.isEmpty() && ok ? QString("cut found") : tip);
  }
  for (const auto& r : evaluation)
    if (r.poseId == 0)
      addRow({cell(QString("T%1").arg(r.truthId), 0), cell("not found", 0), cell("", 0),
              cell("", 0), cell("miss", 0)},
             QString("True pepper %1 (peduncle %2): no estimated pepper matches it")
                 .arg(r.truthId)
                 .arg(QString::fromStdString(r.occlusion)));
}

int CutPosePanel::rowCount() const {
  return m_list->rowCount();
}

void CutPosePanel::selectPepper(int id) {
  QSignalBlocker block(m_list);
  for (int row = 0; row < m_list->rowCount(); ++row)
    if (m_list->item(row, kId)->data(Qt::UserRole).toInt() == id && id != 0) {
      m_list->selectRow(row);
      m_list->scrollToItem(m_list->item(row, kId));
      return;
    }
  m_list->clearSelection();
}

int CutPosePanel::selectedPepper() const {
  const auto rows = m_list->selectionModel()->selectedRows();
  if (rows.isEmpty())
    return 0;
  auto* item = m_list->item(rows.first().row(), kId);
  return item ? item->data(Qt::UserRole).toInt() : 0;
}

void CutPosePanel::setAnnotating(bool on) {
  QSignalBlocker block(m_annotate);
  m_annotate->setChecked(on);
}

bool CutPosePanel::isAnnotating() const {
  return m_annotate->isChecked();
}

void CutPosePanel::setTruthState(const QString& text, bool canUndo, bool dirty) {
  m_truth->setText(text);
  m_undo->setEnabled(canUndo);
  m_save->setEnabled(dirty);
}

}  // namespace peduncle::ui

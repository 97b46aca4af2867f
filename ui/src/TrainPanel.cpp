#include "peduncle/ui/TrainPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QVBoxLayout>

namespace peduncle::ui {

namespace {
QDoubleSpinBox* spin(double lo, double hi, int decimals, const QString& suffix = {}) {
  auto* s = new QDoubleSpinBox;
  s->setRange(lo, hi);
  s->setDecimals(decimals);
  s->setSuffix(suffix);
  return s;
}
}  // namespace

TrainPanel::TrainPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QFormLayout;
  m_preset = new QComboBox;
  m_preset->setObjectName("trainPreset");
  m_preset->addItems({"paper", "best", "custom"});
  top->addRow("Configuration", m_preset);
  layout->addLayout(top);

  auto* featBox = new QGroupBox("Features");
  auto* feat = new QFormLayout(featBox);
  m_colour = new QComboBox;
  m_colour->addItem("HSV", "hsv");
  m_colour->addItem("circular hue (hue2)", "hue2");
  m_geometry = new QComboBox;
  m_geometry->addItem("FPFH-33", "fpfh");
  m_geometry->addItem("PFH-125", "pfh");
  m_geometry->addItem("multi-scale FPFH", "fpfh-ms");
  m_context = new QCheckBox("fruit context (sphere fit)");
  m_rn = spin(1, 50, 1, " mm");
  m_ri = spin(1, 50, 1, " mm");
  feat->addRow("Colour", m_colour);
  feat->addRow("Geometry", m_geometry);
  feat->addRow(m_context);
  feat->addRow("Normal radius r_N", m_rn);
  feat->addRow("Feature radius r_I", m_ri);
  layout->addWidget(featBox);

  auto* preBox = new QGroupBox("Preprocessing");
  auto* pre = new QFormLayout(preBox);
  m_sor = new QCheckBox("statistical outlier removal");
  m_sorK = new QSpinBox;
  m_sorK->setRange(2, 500);
  m_sorStd = spin(0.1, 10, 2);
  m_voxel = spin(0, 50, 1, " mm");
  m_voxel->setSpecialValueText("off");
  pre->addRow(m_sor);
  pre->addRow("SOR neighbours / std", [&] {
    auto* row = new QWidget;
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(0, 0, 0, 0);
    h->addWidget(m_sorK);
    h->addWidget(m_sorStd);
    return row;
  }());
  pre->addRow("Voxel leaf", m_voxel);
  layout->addWidget(preBox);

  auto* svmBox = new QGroupBox("SVM");
  auto* svm = new QFormLayout(svmBox);
  m_kernel = new QComboBox;
  m_kernel->setObjectName("trainKernel");
  for (const char* k : {"rbf", "linear", "poly", "sigmoid"})
    m_kernel->addItem(k);
  m_gamma = spin(1e-6, 100, 6);
  m_gamma->setObjectName("trainGamma");
  m_C = spin(1e-4, 1e6, 4);
  m_C->setObjectName("trainC");
  m_balance = new QCheckBox("balance classes");
  m_standardise = new QCheckBox("standardise features");
  m_maxSamples = new QSpinBox;
  m_maxSamples->setObjectName("trainMaxSamples");
  m_maxSamples->setRange(0, 10'000'000);
  m_maxSamples->setSingleStep(1000);
  m_maxSamples->setSpecialValueText("all");
  svm->addRow("Kernel", m_kernel);
  svm->addRow("gamma", m_gamma);
  svm->addRow("C", m_C);
  svm->addRow(m_balance);
  svm->addRow(m_standardise);
  svm->addRow("Training cap", m_maxSamples);
  layout->addWidget(svmBox);

  auto* runBox = new QGroupBox("Train on");
  auto* run = new QFormLayout(runBox);
  m_source = new QComboBox;
  m_source->setObjectName("trainSource");
  m_source->addItem("painted labels of the open cloud");
  m_source->addItem("labelled clouds of the session");
  m_source->addItem("dataset split (train clouds)");
  m_split = new QComboBox;
  m_split->setObjectName("trainSplit");
  run->addRow(m_source);
  run->addRow("Split", m_split);
  auto* buttons = new QHBoxLayout;
  m_train = new QPushButton("Train");
  m_train->setObjectName("trainButton");
  m_cancel = new QPushButton("Cancel");
  m_cancel->setObjectName("trainCancel");
  buttons->addWidget(m_train);
  buttons->addWidget(m_cancel);
  run->addRow(buttons);
  m_progress = new QProgressBar;
  m_progress->setRange(0, 1000);
  run->addRow(m_progress);
  m_result = new QLabel;
  m_result->setObjectName("trainResult");
  m_result->setWordWrap(true);
  run->addRow(m_result);
  m_live = new QCheckBox("Live: retrain and re-score after each stroke");
  m_live->setObjectName("liveMode");
  run->addRow(m_live);
  layout->addWidget(runBox);

  auto* modelBox = new QGroupBox("Model");
  auto* model = new QVBoxLayout(modelBox);
  m_modelInfo = new QLabel("No model");
  m_modelInfo->setObjectName("modelInfo");
  m_modelInfo->setWordWrap(true);
  model->addWidget(m_modelInfo);
  auto* io = new QHBoxLayout;
  auto* save = new QPushButton("Save model...");
  save->setObjectName("saveModel");
  auto* load = new QPushButton("Load model...");
  load->setObjectName("loadModel");
  io->addWidget(save);
  io->addWidget(load);
  model->addLayout(io);
  layout->addWidget(modelBox);
  layout->addStretch(1);

  connect(m_preset, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    if (name != "custom")
      setPreset(name);
  });
  connect(m_train, &QPushButton::clicked, this, &TrainPanel::trainRequested);
  connect(m_cancel, &QPushButton::clicked, this, &TrainPanel::cancelRequested);
  connect(save, &QPushButton::clicked, this, &TrainPanel::saveModelRequested);
  connect(load, &QPushButton::clicked, this, &TrainPanel::loadModelRequested);
  connect(m_live, &QCheckBox::toggled, this, &TrainPanel::liveModeToggled);
  connect(m_source, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { m_split->setEnabled(i == 2); });
  // Any edit turns the preset into "custom".
  for (QComboBox* c : {m_colour, m_geometry, m_kernel})
    connect(c, qOverload<int>(&QComboBox::currentIndexChanged), this, &TrainPanel::markCustom);
  for (QCheckBox* c : {m_context, m_sor, m_balance, m_standardise})
    connect(c, &QCheckBox::toggled, this, &TrainPanel::markCustom);
  for (QDoubleSpinBox* s : {m_rn, m_ri, m_sorStd, m_voxel, m_gamma, m_C})
    connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &TrainPanel::markCustom);
  for (QSpinBox* s : {m_sorK, m_maxSamples})
    connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &TrainPanel::markCustom);
  setPreset("paper");
  setSplits({});
  setRunning(false);
}

void TrainPanel::markCustom() {
  if (m_loading)
    return;
  const QSignalBlocker block(m_preset);
  m_preset->setCurrentText("custom");
  emit configEdited();
}

void TrainPanel::setPreset(const QString& name) {
  auto c = core::namedConfig(name.toStdString());
  if (!c.ok())
    return;
  setConfig(c.value());
  const QSignalBlocker block(m_preset);
  m_preset->setCurrentText(name);
}

void TrainPanel::setConfig(const core::DetectorConfig& c) {
  m_loading = true;
  m_colour->setCurrentIndex(c.features.colour == core::ColourFeature::CircularHue ? 1 : 0);
  m_geometry->setCurrentIndex(c.features.geometry == core::GeometryFeature::Pfh125           ? 1
                              : c.features.geometry == core::GeometryFeature::FpfhMultiScale ? 2
                                                                                             : 0);
  m_context->setChecked(c.features.context);
  m_rn->setValue(c.features.normalRadius * 1000.0);
  m_ri->setValue(c.features.featureRadius * 1000.0);
  m_sor->setChecked(c.preprocess.sorEnabled);
  m_sorK->setValue(c.preprocess.sorMeanK);
  m_sorStd->setValue(c.preprocess.sorStddevMul);
  m_voxel->setValue(c.preprocess.voxelLeaf * 1000.0);
  m_kernel->setCurrentText(core::kernelName(c.train.svm.kernel));
  m_gamma->setValue(c.train.svm.gamma);
  m_C->setValue(c.train.svm.C);
  m_balance->setChecked(c.train.svm.balance);
  m_standardise->setChecked(c.train.standardise);
  m_maxSamples->setValue(static_cast<int>(c.train.maxSamples));
  m_loading = false;
  const QSignalBlocker block(m_preset);
  m_preset->setCurrentText("custom");
  emit configEdited();
}

void TrainPanel::setSvm(core::Kernel kernel, double gamma, double C) {
  m_kernel->setCurrentText(core::kernelName(kernel));
  m_gamma->setValue(gamma);
  m_C->setValue(C);
}

core::DetectorConfig TrainPanel::config() const {
  core::DetectorConfig c;
  c.features.colour =
      m_colour->currentIndex() == 1 ? core::ColourFeature::CircularHue : core::ColourFeature::Hsv;
  c.features.geometry = m_geometry->currentIndex() == 1   ? core::GeometryFeature::Pfh125
                        : m_geometry->currentIndex() == 2 ? core::GeometryFeature::FpfhMultiScale
                                                          : core::GeometryFeature::Fpfh33;
  c.features.context = m_context->isChecked();
  c.features.normalRadius = m_rn->value() / 1000.0;
  c.features.featureRadius = m_ri->value() / 1000.0;
  c.preprocess.sorEnabled = m_sor->isChecked();
  c.preprocess.sorMeanK = m_sorK->value();
  c.preprocess.sorStddevMul = m_sorStd->value();
  c.preprocess.voxelLeaf = m_voxel->value() / 1000.0;
  if (auto k = core::kernelFromName(m_kernel->currentText().toStdString()); k.ok())
    c.train.svm.kernel = k.value();
  c.train.svm.gamma = m_gamma->value();
  c.train.svm.C = m_C->value();
  c.train.svm.balance = m_balance->isChecked();
  c.train.standardise = m_standardise->isChecked();
  c.train.maxSamples = static_cast<std::size_t>(m_maxSamples->value());
  return c;
}

TrainPanel::Source TrainPanel::source() const {
  return static_cast<Source>(m_source->currentIndex());
}

void TrainPanel::setSource(Source source) {
  m_source->setCurrentIndex(static_cast<int>(source));
}

void TrainPanel::setSplits(const QStringList& splits) {
  m_split->clear();
  m_split->addItems(splits);
  m_split->setEnabled(!splits.isEmpty() && source() == Source::DatasetSplit);
  if (splits.isEmpty() && source() == Source::DatasetSplit)
    setSource(Source::OpenCloud);
}

QString TrainPanel::split() const {
  return m_split->currentText();
}

void TrainPanel::setSplit(const QString& name) {
  const int i = m_split->findText(name);
  if (i >= 0)
    m_split->setCurrentIndex(i);
}

void TrainPanel::setRunning(bool running) {
  m_train->setEnabled(!running);
  m_cancel->setEnabled(running);
  m_progress->setVisible(running);
  if (running)
    m_progress->setValue(0);
}

void TrainPanel::setProgress(double fraction, const QString& message) {
  m_progress->setValue(static_cast<int>(fraction * 1000));
  m_progress->setToolTip(message);
}

void TrainPanel::setResult(const QString& text) {
  m_result->setText(text);
}

QString TrainPanel::resultText() const {
  return m_result->text();
}

void TrainPanel::setModelInfo(const QString& text) {
  m_modelInfo->setText(text);
}

bool TrainPanel::liveMode() const {
  return m_live->isChecked();
}

void TrainPanel::setLiveMode(bool on) {
  m_live->setChecked(on);
}

}  // namespace peduncle::ui

#include "peduncle/ui/ReviewPanel.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPixmap>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QStandardItemModel>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>

#include "Swatch.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/PrChartView.h"

namespace peduncle::ui {

namespace {
constexpr int kSliderSteps = 1000;
}  // namespace

ReviewPanel::ReviewPanel(QWidget* parent) : QWidget(parent) {
  m_labelsTimer = new QTimer(this);
  m_labelsTimer->setSingleShot(true);
  m_labelsTimer->setInterval(300);
  connect(m_labelsTimer, &QTimer::timeout, this, &ReviewPanel::updateOutcomes);
  auto* layout = new QVBoxLayout(this);
  auto* top = new QFormLayout;
  m_set = new QComboBox;
  m_set->setObjectName("reviewSet");
  m_set->addItems({"open cloud", "dataset: test clouds of the split",
                   "dataset: train clouds of the split", "dataset: all clouds"});
  m_group = new QComboBox;
  m_group->setObjectName("reviewGroup");
  m_group->addItems({"none", "colour", "trip", "cloud"});
  auto* evaluate = new QPushButton("Evaluate");
  evaluate->setObjectName("reviewEvaluate");
  top->addRow("Evaluate on", m_set);
  top->addRow("Curves per", m_group);
  top->addRow(evaluate);
  layout->addLayout(top);
  connect(evaluate, &QPushButton::clicked, this, &ReviewPanel::evaluateRequested);
  // One cloud has no colours, trips or clouds to split by.
  m_group->setEnabled(false);
  connect(m_set, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { m_group->setEnabled(i != 0); });

  m_chart = new PrChartView;
  m_chart->setObjectName("prChart");
  m_chart->setMinimumHeight(260);
  layout->addWidget(m_chart, 1);
  connect(m_chart, &PrChartView::thresholdPicked, this, &ReviewPanel::setThreshold);

  auto* thresholdRow = new QHBoxLayout;
  m_slider = new QSlider(Qt::Horizontal);
  m_slider->setObjectName("thresholdSlider");
  m_slider->setRange(0, kSliderSteps);
  m_thresholdSpin = new QDoubleSpinBox;
  m_thresholdSpin->setObjectName("thresholdSpin");
  m_thresholdSpin->setDecimals(4);
  m_thresholdSpin->setRange(-1e6, 1e6);
  m_thresholdSpin->setSingleStep(0.05);
  thresholdRow->addWidget(new QLabel("Threshold"));
  thresholdRow->addWidget(m_slider, 1);
  thresholdRow->addWidget(m_thresholdSpin);
  layout->addLayout(thresholdRow);
  connect(m_slider, &QSlider::valueChanged, this, [this](int v) {
    if (m_settingSlider)
      return;
    setThreshold(m_sliderLow + (m_sliderHigh - m_sliderLow) * double(v) / kSliderSteps);
  });
  connect(m_thresholdSpin, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          [this](double v) {
            if (!m_settingSlider)
              setThreshold(v);
          });
  m_counts = new QLabel;
  m_counts->setObjectName("reviewCounts");
  m_counts->setWordWrap(true);
  layout->addWidget(m_counts);

  auto* outcomeRow = new QHBoxLayout;
  const std::pair<uint8_t, const char*> codes[] = {
      {kTruePositive, "TP"}, {kFalsePositive, "FP"}, {kFalseNegative, "FN"}, {kTrueNegative, "TN"}};
  for (const auto& [code, name] : codes) {
    auto* box = new QCheckBox(name);
    box->setObjectName(QString("show%1").arg(name));
    box->setIcon(detail::swatch(CloudView::outcomeColour(code)));
    box->setChecked(true);
    const uint8_t c = code;
    connect(box, &QCheckBox::toggled, this,
            [this, c](bool on) { emit outcomeShownChanged(c, on); });
    outcomeRow->addWidget(box);
  }
  auto* showButton = new QPushButton("Colour the view");
  showButton->setObjectName("showOutcomes");
  connect(showButton, &QPushButton::clicked, this, &ReviewPanel::showOutcomesRequested);
  outcomeRow->addWidget(showButton);
  layout->addLayout(outcomeRow);

  auto* browser = new QGroupBox("Clusters in the open cloud");
  auto* b = new QVBoxLayout(browser);
  auto* which = new QHBoxLayout;
  m_browseFp = new QRadioButton("false positives");
  m_browseFp->setObjectName("browseFp");
  m_browseFn = new QRadioButton("false negatives");
  m_browseFn->setObjectName("browseFn");
  m_browseFp->setChecked(true);
  which->addWidget(m_browseFp);
  which->addWidget(m_browseFn);
  b->addLayout(which);
  auto* params = new QHBoxLayout;
  m_order = new QComboBox;
  m_order->setObjectName("clusterOrder");
  m_order->addItems({"by size", "by mean score"});
  m_tolerance = new QDoubleSpinBox;
  m_tolerance->setObjectName("clusterTolerance");
  m_tolerance->setRange(0.5, 100);
  m_tolerance->setDecimals(1);
  m_tolerance->setSuffix(" mm");
  m_tolerance->setValue(core::ClusterParams{}.tolerance * 1000.0);
  m_minPoints = new QSpinBox;
  m_minPoints->setObjectName("clusterMinPoints");
  m_minPoints->setRange(1, 100000);
  m_minPoints->setValue(static_cast<int>(core::ClusterParams{}.minPoints));
  m_minPoints->setPrefix("min ");
  params->addWidget(m_order);
  params->addWidget(m_tolerance);
  params->addWidget(m_minPoints);
  b->addLayout(params);
  m_list = new QListWidget;
  m_list->setObjectName("clusterList");
  b->addWidget(m_list, 1);
  auto* nav = new QHBoxLayout;
  auto* prev = new QPushButton("Previous (,)");
  auto* next = new QPushButton("Next (.)");
  m_relabel = new QComboBox;
  m_relabel->setObjectName("relabelClass");
  auto* relabel = new QPushButton("Relabel as");
  relabel->setObjectName("relabelCluster");
  nav->addWidget(prev);
  nav->addWidget(next);
  nav->addStretch(1);
  nav->addWidget(relabel);
  nav->addWidget(m_relabel);
  b->addLayout(nav);
  layout->addWidget(browser, 1);
  connect(prev, &QPushButton::clicked, this, [this] { stepCluster(-1); });
  connect(next, &QPushButton::clicked, this, [this] { stepCluster(1); });
  connect(m_list, &QListWidget::currentRowChanged, this, [this](int row) {
    if (row >= 0 && row < static_cast<int>(m_clusters.size()))
      emit clusterChosen(m_clusters[static_cast<std::size_t>(row)]);
  });
  connect(relabel, &QPushButton::clicked, this, [this] {
    const int row = selectedCluster();
    if (row >= 0)
      emit relabelRequested(m_clusters[static_cast<std::size_t>(row)].indices,
                            m_relabel->currentData().toUInt());
  });
  auto refresh = [this] {
    chooseRelabelDefault();
    updateClusters();
  };
  connect(m_browseFp, &QRadioButton::toggled, this, refresh);
  connect(m_order, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { updateClusters(); });
  connect(m_tolerance, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          [this] { updateClusters(); });
  connect(m_minPoints, qOverload<int>(&QSpinBox::valueChanged), this, [this] { updateClusters(); });

  auto* exports = new QHBoxLayout;
  const std::pair<const char*, void (ReviewPanel::*)()> buttons[] = {
      {"Export scored cloud...", &ReviewPanel::exportScoredRequested},
      {"Export PR CSV...", &ReviewPanel::exportCsvRequested},
      {"Export chart PNG...", &ReviewPanel::exportPngRequested}};
  for (const auto& [text, signal] : buttons) {
    auto* button = new QPushButton(text);
    connect(button, &QPushButton::clicked, this, signal);
    exports->addWidget(button);
  }
  layout->addLayout(exports);
  setClasses(m_schema, m_roles);
}

void ReviewPanel::setClasses(std::shared_ptr<const core::LabelSchema> schema,
                             const core::ClassRoles& roles) {
  m_schema = std::move(schema);
  m_roles = roles;
  {
    const QSignalBlocker block(m_relabel);
    m_relabel->clear();
    for (const auto& c : m_schema->classes())
      m_relabel->addItem(QString::fromStdString(c.display), c.id);
  }
  chooseRelabelDefault();
  updateCounts();
  updateOutcomes();
}

void ReviewPanel::chooseRelabelDefault() {
  // A false positive relabelled is usually the target; a false negative is usually not: the
  // last negative class (the paper's "other plant"), else unlabelled.
  uint32_t id = m_roles.target;
  if (!m_browseFp->isChecked())
    id = m_roles.negatives.empty() ? uint32_t(core::kUnlabelled) : m_roles.negatives.back();
  m_relabel->setCurrentIndex(std::max(0, m_relabel->findData(id)));
}

uint32_t ReviewPanel::relabelClass() const {
  return m_relabel->currentData().toUInt();
}

std::vector<uint32_t> ReviewPanel::relabelChoices() const {
  std::vector<uint32_t> out;
  for (int i = 0; i < m_relabel->count(); ++i)
    out.push_back(m_relabel->itemData(i).toUInt());
  return out;
}

ReviewPanel::EvaluationSet ReviewPanel::evaluationSet() const {
  return static_cast<EvaluationSet>(m_set->currentIndex());
}

void ReviewPanel::setEvaluationSet(EvaluationSet set) {
  m_set->setCurrentIndex(static_cast<int>(set));
}

QString ReviewPanel::groupBy() const {
  return m_group->currentText();
}

void ReviewPanel::setDatasetAvailable(bool available) {
  for (int i = 1; i < m_set->count(); ++i)
    if (auto* item = qobject_cast<QStandardItemModel*>(m_set->model()))
      item->item(i)->setEnabled(available);
  if (!available)
    m_set->setCurrentIndex(0);
}

void ReviewPanel::setEvaluation(std::shared_ptr<const core::ModelEvaluation> evaluation) {
  m_eval = std::move(evaluation);
  if (!m_eval) {
    m_chart->clear();
    updateCounts();
    return;
  }
  std::vector<PrChartView::Curve> curves{{"all", m_eval->overall.curve}};
  for (const auto& [name, s] : m_eval->groups)
    curves.push_back({QString::fromStdString(name), s.curve});
  m_chart->setCurves(curves);
  fitSliderTo(m_eval->scores.scores);
  setThreshold(m_eval->overall.curve.thresholdAtBestF1);
}

void ReviewPanel::setOpenCloud(std::shared_ptr<const core::LabeledCloud> cloud,
                               std::vector<float> scores) {
  m_cloud = std::move(cloud);
  m_scores = std::move(scores);
  if (!m_eval)
    fitSliderTo(m_scores);
  updateOutcomes();
}

void ReviewPanel::fitSliderTo(const std::vector<float>& scores) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float s : scores)
    if (std::isfinite(s)) {
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  if (lo > hi)
    return;  // nothing scored: keep the range
  m_sliderLow = lo;
  m_sliderHigh = hi > lo ? hi : lo + 1.0;
}

void ReviewPanel::clearOpenCloud() {
  m_cloud.reset();
  m_scores.clear();
  updateOutcomes();
}

void ReviewPanel::labelsChanged() {
  m_labelsTimer->start();
}

void ReviewPanel::setThreshold(double threshold) {
  m_threshold = threshold;
  updateSlider();
  updateCounts();
  updateOutcomes();
}

void ReviewPanel::updateSlider() {
  m_settingSlider = true;
  const double f = (m_threshold - m_sliderLow) / (m_sliderHigh - m_sliderLow);
  m_slider->setValue(static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * kSliderSteps)));
  m_thresholdSpin->setValue(m_threshold);
  m_settingSlider = false;
}

core::Confusion ReviewPanel::counts() const {
  if (!m_eval)
    return {};
  return core::confusionAt(m_eval->scores.scores, m_eval->scores.positive, m_threshold);
}

QString ReviewPanel::countsText() const {
  return m_counts->text();
}

void ReviewPanel::updateCounts() {
  if (!m_eval) {
    m_counts->setText("Train or load a model, then Evaluate.");
    return;
  }
  const core::Confusion c = counts();
  m_counts->setText(QString("TP %1   FP %2   FN %3   TN %4   precision %5  recall %6  F1 %7  at "
                            "threshold %8  (%9 labelled points; positive: %10)")
                        .arg(c.tp)
                        .arg(c.fp)
                        .arg(c.fn)
                        .arg(c.tn)
                        .arg(c.precision(), 0, 'f', 3)
                        .arg(c.recall(), 0, 'f', 3)
                        .arg(c.f1(), 0, 'f', 3)
                        .arg(m_threshold, 0, 'f', 4)
                        .arg(m_eval->overall.points)
                        .arg(QString::fromStdString([this] {
                          const core::LabelClass* target = m_schema->find(m_roles.target);
                          return target ? target->display : std::to_string(m_roles.target);
                        }())));
  m_chart->setOperatingPoint(m_threshold, c);
}

void ReviewPanel::updateOutcomes() {
  m_outcomes.clear();
  if (m_cloud && m_scores.size() == m_cloud->size()) {
    m_outcomes = core::outcomesAt(*m_cloud, m_scores, m_threshold, m_roles);
    for (std::size_t i = 0; i < m_outcomes.size(); ++i)
      if (!std::isfinite(m_scores[i]))
        m_outcomes[i] = core::Outcome::Unlabelled;  // dropped by the model's preprocessing
  }
  std::vector<uint8_t> codes(m_outcomes.size());
  for (std::size_t i = 0; i < codes.size(); ++i)
    codes[i] = static_cast<uint8_t>(m_outcomes[i]);
  emit outcomesChanged(codes);
  updateClusters();
}

core::Outcome ReviewPanel::browsedOutcome() const {
  return m_browseFp->isChecked() ? core::Outcome::FalsePositive : core::Outcome::FalseNegative;
}

void ReviewPanel::setBrowsedOutcome(core::Outcome which) {
  (which == core::Outcome::FalseNegative ? m_browseFn : m_browseFp)->setChecked(true);
}

core::ClusterParams ReviewPanel::clusterParams() const {
  core::ClusterParams p;
  p.tolerance = static_cast<float>(m_tolerance->value() / 1000.0);
  p.minPoints = static_cast<std::size_t>(m_minPoints->value());
  p.order =
      m_order->currentIndex() == 1 ? core::ClusterOrder::ByMeanScore : core::ClusterOrder::BySize;
  return p;
}

void ReviewPanel::updateClusters() {
  const QSignalBlocker block(m_list);
  m_list->clear();
  m_clusters.clear();
  if (!m_cloud || m_outcomes.empty())
    return;
  m_clusters =
      core::clusterOutcomes(*m_cloud, m_scores, m_outcomes, browsedOutcome(), clusterParams());
  for (std::size_t k = 0; k < m_clusters.size(); ++k) {
    const auto& c = m_clusters[k];
    m_list->addItem(QString("#%1   %2 points   mean score %3   at (%4, %5, %6)")
                        .arg(k + 1)
                        .arg(c.indices.size())
                        .arg(c.meanScore, 0, 'f', 3)
                        .arg(c.centroid.x(), 0, 'f', 3)
                        .arg(c.centroid.y(), 0, 'f', 3)
                        .arg(c.centroid.z(), 0, 'f', 3));
  }
}

int ReviewPanel::selectedCluster() const {
  return m_list->currentRow();
}

void ReviewPanel::selectCluster(int row) {
  if (row >= 0 && row < m_list->count())
    m_list->setCurrentRow(row);
}

void ReviewPanel::stepCluster(int step) {
  if (m_list->count() == 0)
    return;
  const int row = m_list->currentRow() < 0 ? 0 : m_list->currentRow() + step;
  selectCluster(std::clamp(row, 0, m_list->count() - 1));
}

}  // namespace peduncle::ui

#include "peduncle/ui/LabelPanel.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPixmap>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>

#include "Swatch.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::ui {

LabelPanel::LabelPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);

  auto* classBox = new QGroupBox("Classes");
  m_classGrid = new QGridLayout(classBox);
  m_classes = new QButtonGroup(this);
  m_classes->setExclusive(true);
  connect(m_classes, &QButtonGroup::idClicked, this, [this](int id) {
    m_current = static_cast<uint32_t>(id);
    emit currentClassChanged(m_current);
  });
  m_fill = new QPushButton("Fill unlabelled with this class");
  m_fill->setObjectName("fillUnlabelled");
  connect(m_fill, &QPushButton::clicked, this, &LabelPanel::fillRequested);
  setSchema(core::LabelSchema::instance());
  layout->addWidget(classBox);

  auto* brushBox = new QGroupBox("Brush and lasso");
  auto* form = new QFormLayout(brushBox);
  m_brush = new QSpinBox;
  m_brush->setObjectName("brushRadius");
  m_brush->setRange(1, 400);
  m_brush->setSuffix(" px");
  m_brush->setValue(20);
  connect(m_brush, qOverload<int>(&QSpinBox::valueChanged), this, &LabelPanel::brushRadiusChanged);
  form->addRow("Radius ([ ])", m_brush);
  m_through = new QCheckBox("Paint through (X)");
  m_through->setObjectName("paintThrough");
  m_through->setToolTip("Also label points hidden behind the visible surface");
  connect(m_through, &QCheckBox::toggled, this, &LabelPanel::paintThroughChanged);
  form->addRow(m_through);
  m_opacity = new QSlider(Qt::Horizontal);
  m_opacity->setObjectName("labelOpacity");
  m_opacity->setRange(0, 100);
  m_opacity->setValue(60);
  connect(m_opacity, &QSlider::valueChanged, this,
          [this](int v) { emit opacityChanged(float(v) / 100.0f); });
  form->addRow("Label opacity", m_opacity);
  layout->addWidget(brushBox);

  auto* growBox = new QGroupBox("Region grow (W)");
  auto* growForm = new QFormLayout(growBox);
  const core::RegionGrowParams defaults;
  m_angle = new QSlider(Qt::Horizontal);
  m_angle->setObjectName("growAngle");
  m_angle->setRange(1, 90);
  m_angle->setValue(static_cast<int>(defaults.maxNormalAngleDeg));
  m_angleText = new QLabel;
  m_colour = new QSlider(Qt::Horizontal);
  m_colour->setObjectName("growColour");
  m_colour->setRange(0, 200);
  m_colour->setValue(static_cast<int>(defaults.maxColourDistance));
  m_colourText = new QLabel;
  m_radius = new QDoubleSpinBox;
  m_radius->setObjectName("growRadius");
  m_radius->setRange(0.5, 50.0);
  m_radius->setDecimals(1);
  m_radius->setSuffix(" mm");
  m_radius->setValue(defaults.neighbourRadius * 1000.0);
  auto angleRow = new QHBoxLayout;
  angleRow->addWidget(m_angle);
  angleRow->addWidget(m_angleText);
  auto colourRow = new QHBoxLayout;
  colourRow->addWidget(m_colour);
  colourRow->addWidget(m_colourText);
  growForm->addRow("Normal angle", angleRow);
  growForm->addRow("Colour distance", colourRow);
  growForm->addRow("Neighbour radius", m_radius);
  auto updateTexts = [this] {
    m_angleText->setText(QString("%1°").arg(m_angle->value()));
    m_colourText->setText(QString::number(m_colour->value()));
  };
  updateTexts();
  for (QSlider* s : {m_angle, m_colour})
    connect(s, &QSlider::valueChanged, this, [this, updateTexts] {
      updateTexts();
      emit regionParamsChanged();
    });
  connect(m_radius, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          &LabelPanel::regionParamsChanged);
  m_preview = new QLabel;
  m_preview->setObjectName("growPreview");
  growForm->addRow(m_preview);
  auto* buttons = new QHBoxLayout;
  m_apply = new QPushButton("Apply (Enter)");
  m_apply->setObjectName("growApply");
  m_cancel = new QPushButton("Cancel (Esc)");
  m_cancel->setObjectName("growCancel");
  buttons->addWidget(m_apply);
  buttons->addWidget(m_cancel);
  growForm->addRow(buttons);
  connect(m_apply, &QPushButton::clicked, this, &LabelPanel::applyRegionRequested);
  connect(m_cancel, &QPushButton::clicked, this, &LabelPanel::cancelRegionRequested);
  setRegionPreview(-1);
  layout->addWidget(growBox);

  auto* saveBox = new QGroupBox("Autosave");
  auto* saveForm = new QFormLayout(saveBox);
  m_autosave = new QSpinBox;
  m_autosave->setObjectName("autosaveSeconds");
  m_autosave->setRange(5, 3600);
  m_autosave->setSuffix(" s");
  m_autosave->setValue(30);
  m_autosave->setToolTip("Unsaved labels are written to a recovery file this often");
  connect(m_autosave, qOverload<int>(&QSpinBox::valueChanged), this,
          &LabelPanel::autosaveSecondsChanged);
  saveForm->addRow("Recovery every", m_autosave);
  layout->addWidget(saveBox);
  layout->addStretch(1);
}

void LabelPanel::setSchema(const core::LabelSchema& schema) {
  // Rebuilt from scratch: a lock or a hidden class of the old schema does not carry over.
  const bool hadLocks = !lockedClasses().empty();
  std::vector<uint32_t> hidden;
  for (const auto& [id, box] : m_visible)
    if (!box->isChecked())
      hidden.push_back(id);
  while (QLayoutItem* item = m_classGrid->takeAt(0)) {
    if (QWidget* w = item->widget(); w && w != m_fill)
      delete w;  // now, not later: a test or a shortcut must not find the old class's widgets
    delete item;
  }
  for (QAbstractButton* b : m_classes->buttons())
    m_classes->removeButton(b);
  m_locks.clear();
  m_visible.clear();
  m_counts.clear();
  m_classGrid->addWidget(new QLabel("Paint"), 0, 0);
  m_classGrid->addWidget(new QLabel("Points"), 0, 1);
  m_classGrid->addWidget(new QLabel("Lock"), 0, 2);
  m_classGrid->addWidget(new QLabel("Show"), 0, 3);
  int row = 1;
  for (const auto& c : schema.classes()) {
    auto* button = new QToolButton;
    const QString name = QString::fromStdString(c.display);
    const QString key = c.key.empty() ? QString("   ") : QString::fromStdString(c.key);
    button->setText(c.id == core::kUnlabelled ? QString("%1  Eraser (%2)").arg(key, name)
                                              : QString("%1  %2").arg(key, name));
    button->setToolTip(c.declared
                           ? QString("id %1, %2").arg(c.id).arg(QString::fromStdString(c.name))
                           : QString("id %1: the cloud holds it, its schema does not "
                                     "declare it")
                                 .arg(c.id));
    button->setIcon(detail::swatch(c.colour));
    button->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    button->setCheckable(true);
    button->setObjectName(QString("paint_%1").arg(QString::fromStdString(c.name)));
    button->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    m_classes->addButton(button, static_cast<int>(c.id));
    m_classGrid->addWidget(button, row, 0);
    auto* count = new QLabel("0");
    count->setObjectName(QString("count_%1").arg(QString::fromStdString(c.name)));
    count->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
    m_counts[c.id] = count;
    m_classGrid->addWidget(count, row, 1);
    auto* lock = new QCheckBox;
    lock->setObjectName(QString("lock_%1").arg(QString::fromStdString(c.name)));
    lock->setToolTip("Lock: no stroke changes points of this class");
    m_locks[c.id] = lock;
    m_classGrid->addWidget(lock, row, 2);
    auto* show = new QCheckBox;
    show->setChecked(true);
    show->setObjectName(QString("show_%1").arg(QString::fromStdString(c.name)));
    m_visible[c.id] = show;
    m_classGrid->addWidget(show, row, 3);
    connect(lock, &QCheckBox::toggled, this, [this] { emit lockedChanged(lockedClasses()); });
    const uint32_t id = c.id;
    connect(show, &QCheckBox::toggled, this,
            [this, id](bool on) { emit visibilityChanged(id, on); });
    ++row;
  }
  m_classGrid->addWidget(m_fill, row, 0, 1, 4);
  if (hadLocks)
    emit lockedChanged({});
  for (uint32_t id : hidden)
    emit visibilityChanged(id, true);
  // The class painted stays when the new schema has it; else the schema's first class.
  uint32_t current = m_current;
  if (!schema.contains(current))
    current = schema.classes().size() > 1 ? schema.classes()[1].id : core::kUnlabelled;
  if (auto* b = m_classes->button(static_cast<int>(current)))
    b->setChecked(true);
  if (current != m_current) {
    m_current = current;
    emit currentClassChanged(current);
  }
}

void LabelPanel::setCounts(const std::map<uint32_t, std::size_t>& counts) {
  for (const auto& [id, label] : m_counts) {
    const auto it = counts.find(id);
    label->setText(QString::number(it == counts.end() ? 0 : it->second));
  }
}

QString LabelPanel::countText(uint32_t id) const {
  const auto it = m_counts.find(id);
  return it == m_counts.end() ? QString() : it->second->text();
}

void LabelPanel::setCurrentClass(uint32_t id) {
  if (auto* b = m_classes->button(static_cast<int>(id))) {
    b->setChecked(true);
    if (id != m_current) {
      m_current = id;
      emit currentClassChanged(id);
    }
  }
}

std::set<uint32_t> LabelPanel::lockedClasses() const {
  std::set<uint32_t> out;
  for (const auto& [id, box] : m_locks)
    if (box->isChecked())
      out.insert(id);
  return out;
}

void LabelPanel::setLocked(uint32_t id, bool locked) {
  auto it = m_locks.find(id);
  if (it != m_locks.end())
    it->second->setChecked(locked);
}

int LabelPanel::brushRadius() const {
  return m_brush->value();
}
void LabelPanel::setBrushRadius(int pixels) {
  m_brush->setValue(pixels);
}
bool LabelPanel::paintThrough() const {
  return m_through->isChecked();
}
void LabelPanel::setPaintThrough(bool on) {
  m_through->setChecked(on);
}
float LabelPanel::opacity() const {
  return float(m_opacity->value()) / 100.0f;
}
void LabelPanel::setOpacity(float opacity) {
  m_opacity->setValue(static_cast<int>(std::lround(opacity * 100.0f)));
}
int LabelPanel::autosaveSeconds() const {
  return m_autosave->value();
}
void LabelPanel::setAutosaveSeconds(int seconds) {
  m_autosave->setValue(seconds);
}

core::RegionGrowParams LabelPanel::regionParams() const {
  core::RegionGrowParams p;
  p.maxNormalAngleDeg = static_cast<float>(m_angle->value());
  p.maxColourDistance = static_cast<float>(m_colour->value());
  p.neighbourRadius = static_cast<float>(m_radius->value() / 1000.0);
  return p;
}

void LabelPanel::setRegionPreview(long long points) {
  const bool on = points >= 0;
  m_preview->setText(on ? QString("Preview: %1 points").arg(points) : "Click a point to grow from");
  m_apply->setEnabled(on);
  m_cancel->setEnabled(on);
}

}  // namespace peduncle::ui

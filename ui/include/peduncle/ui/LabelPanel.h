#pragma once

#include <QWidget>
#include <map>
#include <set>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/label/RegionGrow.h"

class QButtonGroup;
class QCheckBox;
class QDoubleSpinBox;
class QGridLayout;
class QGroupBox;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;

namespace peduncle::ui {

/// The labelling controls: the class to paint (the open cloud's schema: its dataset's `labels`,
/// a labels.json beside it, else the paper's; ids it does not declare by number), the points
/// per class, per-class lock and visibility, label opacity over RGB, brush size and paint-through,
/// fill, and the region-grow tolerances with apply/cancel of its preview. Only widgets and signals:
/// the window acts.
class LabelPanel : public QWidget {
  Q_OBJECT
 public:
  explicit LabelPanel(QWidget* parent = nullptr);

  /// Shows `schema`'s classes (names, colours, keys); locks and hidden classes are cleared. The
  /// class painted stays if the schema has it, else becomes its first class.
  void setSchema(const core::LabelSchema& schema);
  /// The points per class of the open cloud.
  void setCounts(const std::map<uint32_t, std::size_t>& counts);
  QString countText(uint32_t id) const;
  uint32_t currentClass() const { return m_current; }
  void setCurrentClass(uint32_t id);
  std::set<uint32_t> lockedClasses() const;
  void setLocked(uint32_t id, bool locked);
  int brushRadius() const;
  void setBrushRadius(int pixels);
  bool paintThrough() const;
  void setPaintThrough(bool on);
  float opacity() const;
  void setOpacity(float opacity);
  core::RegionGrowParams regionParams() const;
  /// -1 hides the preview line; otherwise shows the number of points the preview covers.
  void setRegionPreview(long long points);
  int autosaveSeconds() const;
  void setAutosaveSeconds(int seconds);

 signals:
  void currentClassChanged(uint32_t id);
  void lockedChanged(const std::set<uint32_t>& locked);
  void visibilityChanged(uint32_t id, bool visible);
  void opacityChanged(float opacity);
  void brushRadiusChanged(int pixels);
  void paintThroughChanged(bool on);
  void fillRequested();
  void regionParamsChanged();
  void applyRegionRequested();
  void cancelRegionRequested();
  void autosaveSecondsChanged(int seconds);

 private:
  uint32_t m_current = 1;
  QButtonGroup* m_classes = nullptr;
  QGridLayout* m_classGrid = nullptr;
  QPushButton* m_fill = nullptr;
  std::map<uint32_t, QLabel*> m_counts;
  std::map<uint32_t, QCheckBox*> m_locks;
  std::map<uint32_t, QCheckBox*> m_visible;
  QSlider* m_opacity = nullptr;
  QSpinBox* m_brush = nullptr;
  QCheckBox* m_through = nullptr;
  QSlider* m_angle = nullptr;
  QSlider* m_colour = nullptr;
  QDoubleSpinBox* m_radius = nullptr;
  QLabel* m_angleText = nullptr;
  QLabel* m_colourText = nullptr;
  QLabel* m_preview = nullptr;
  QPushButton* m_apply = nullptr;
  QPushButton* m_cancel = nullptr;
  QSpinBox* m_autosave = nullptr;
};

}  // namespace peduncle::ui

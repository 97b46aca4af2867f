#pragma once

#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Core>
#include <memory>

#include "peduncle/core/LabeledCloud.h"

namespace peduncle::ui {

enum class ColourMode { Rgb, Labels };

/// The 3D view of one LabeledCloud: points with per-point colours, a camera that starts at the
/// sensor origin, and colour updates in place (no scene rebuild) when only colours change.
class CloudView : public QVTKOpenGLNativeWidget {
  Q_OBJECT
 public:
  explicit CloudView(QWidget* parent = nullptr);
  ~CloudView() override;

  /// Shows `cloud` (shared with the caller, who keeps it alive and may change its labels).
  void setCloud(std::shared_ptr<const core::LabeledCloud> cloud);
  const core::LabeledCloud* cloud() const { return m_cloud.get(); }

  ColourMode colourMode() const { return m_mode; }
  void setColourMode(ColourMode mode);
  /// Recomputes the colour array in place from the cloud (after a label change).
  void refreshColours();

  float pointSize() const { return m_pointSize; }
  void setPointSize(float size);

  /// The view a capturing camera had: from the sensor origin, looking along the sensor's +z,
  /// with its -y up (identity pose: from (0,0,0) along +z with -y up, as pcl_viewer does).
  void resetToSensorView();

  /// Camera state, for tests and the status bar.
  Eigen::Vector3d cameraPosition() const;
  Eigen::Vector3d cameraDirection() const;
  Eigen::Vector3d cameraViewUp() const;

  vtkRenderer* renderer() const { return m_renderer; }

 signals:
  void colourModeChanged(peduncle::ui::ColourMode mode);

 private:
  void render();

  std::shared_ptr<const core::LabeledCloud> m_cloud;
  vtkSmartPointer<vtkRenderer> m_renderer;
  vtkSmartPointer<vtkActor> m_actor;
  vtkSmartPointer<vtkPolyData> m_polyData;
  vtkSmartPointer<vtkUnsignedCharArray> m_colours;
  ColourMode m_mode = ColourMode::Rgb;
  float m_pointSize = 2.0f;
};

}  // namespace peduncle::ui

#pragma once

#include <Eigen/Core>
#include <QImage>
#include <QPoint>
#include <QSurfaceFormat>
#include <QVector>
#include <QWidget>
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "peduncle/core/cloud/FirstView.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/io/TruthFile.h"
#include "peduncle/core/label/ScreenSelector.h"
#include "peduncle/core/pose/CutPose.h"

class QTimer;

namespace peduncle::ui {

/// How points are coloured. LabelsOverRgb blends the class colour of labelled points over
/// their RGB (with labelOpacity()); unlabelled points keep their RGB. Score needs scores (the
/// cloud's own, or a model's set with setScoreOverlay); Outcome shows true/false positives and
/// negatives at the review threshold (setOutcomes).
enum class ColourMode { Rgb, LabelsOverRgb, Labels, Score, Outcome };
/// Per-point outcome codes for ColourMode::Outcome (values of core::Outcome).
enum OutcomeCode : uint8_t {
  kOutcomeNone = 0,
  kTruePositive,
  kFalsePositive,
  kFalseNegative,
  kTrueNegative
};
/// The active tool: with Brush, Lasso or RegionGrow the left button labels (or picks a seed),
/// with AnnotateCut it picks points on the stalk (cutPointPicked); the right button rotates,
/// the middle button pans and the wheel zooms.
enum class Tool { Navigate, Brush, Lasso, RegionGrow, AnnotateCut };
enum class StandardView { Front, Top, Side };

class BrushOverlay;

/// The 3D view of one LabeledCloud: points with per-point colours, a camera that starts at the
/// cloud's first view (its sensor's, or one framing it), colour updates in place (no scene rebuild)
/// when only labels change, and the screen-space labelling tools (brush, lasso, region-grow seed)
/// over the visible surface.
///
/// The view never changes labels itself: a finished stroke is reported with strokeFinished()
/// and the owner applies it (with undo) and calls refreshColours().
///
/// Rendering is VTK's (an OpenGL widget inside the view); no VTK type appears here, so users of
/// the view need no VTK headers.
class CloudView : public QWidget {
  Q_OBJECT
 public:
  explicit CloudView(QWidget* parent = nullptr);
  ~CloudView() override;

  /// The OpenGL surface format the view renders with; set it as the application's default
  /// (QSurfaceFormat::setDefaultFormat) before the QApplication is created.
  static QSurfaceFormat defaultSurfaceFormat();

  /// Shows `cloud` (shared with the caller, who keeps it alive and may change its labels).
  void setCloud(std::shared_ptr<const core::LabeledCloud> cloud);
  const core::LabeledCloud* cloud() const { return m_cloud.get(); }
  /// The classes' colours (the open cloud's schema; the paper's until set). Recolours.
  void setSchema(std::shared_ptr<const core::LabelSchema> schema);
  const core::LabelSchema& schema() const { return *m_schema; }

  ColourMode colourMode() const { return m_mode; }
  void setColourMode(ColourMode mode);
  float labelOpacity() const { return m_opacity; }
  void setLabelOpacity(float opacity);
  /// Shows or hides the points of one class (hidden points are not drawn, picked or painted).
  void setClassVisible(uint32_t label, bool visible);
  bool isClassVisible(uint32_t label) const { return m_hidden.count(label) == 0; }
  /// Recomputes every colour from the cloud (after the labels changed wholesale).
  void refreshColours();
  /// Recomputes the colours of `indices` only (after a stroke, undo or redo).
  void refreshColours(const std::vector<uint32_t>& indices);
  /// Shows `indices` in `colour` until the next refresh of those points (region-grow preview).
  void showPreview(const std::vector<uint32_t>& indices, const core::Rgb& colour);
  /// Shows `indices` in `colour` as the highlight (a review cluster); the previous highlight's
  /// points get their colours back. Empty clears; a new cloud clears it too.
  void setHighlight(std::vector<uint32_t> indices, const core::Rgb& colour);
  const std::vector<uint32_t>& highlight() const { return m_highlight; }

  /// Scores from a model for every point (NaN where the model's preprocessing dropped the
  /// point); used by ColourMode::Score instead of the cloud's own. Empty clears.
  void setScoreOverlay(std::vector<float> scores);
  bool hasScores() const;
  /// Outcome per point (OutcomeCode) for ColourMode::Outcome; `shown` switches codes on or off
  /// (an outcome switched off shows the point's RGB, dimmed).
  void setOutcomes(std::vector<uint8_t> outcomes);
  void setOutcomeShown(uint8_t code, bool shown);
  bool isOutcomeShown(uint8_t code) const { return m_outcomeShown[code & 7]; }
  static core::Rgb outcomeColour(uint8_t code);
  /// Flies the camera to show `box` (a cluster) from the current direction.
  void flyTo(const Eigen::AlignedBox3f& box);

  float pointSize() const { return m_pointSize; }
  void setPointSize(float size);

  /// Cut poses drawn over the cloud: per pepper with status ok a disc across the stalk at the
  /// cut point (normal = axis), an arrow along the approach ending at the cut point and the
  /// traced centreline; other peppers a small marker at the fruit centre. Empty clears; a new
  /// cloud clears them too.
  void setCutPoses(const std::vector<core::PepperPose>& poses);
  /// The true cuts beside the prediction (centreline and cut disc, in their own colour). With
  /// Annotate cut, a disc can be dragged along the cloud's points (truthCutDragged).
  void setTruthCuts(const std::vector<core::PepperTruth>& truth);
  /// The true pepper whose cut disc is under widget position `pos` (its centre within a few
  /// pixels, or inside the disc as drawn), or 0.
  int truthCutAt(const QPoint& pos) const;
  /// Draws the selected pepper's shapes thicker and brighter (0 = none).
  void setSelectedPepper(int id);
  int selectedPepper() const { return m_selectedPepper; }
  /// Flies the camera to the pepper `id` of the poses (its fruit and cut); false if unknown.
  bool flyToPepper(int id);
  /// The pepper whose cut point or marker is nearest widget position `pos` (within a few
  /// pixels), or 0.
  int pepperAt(const QPoint& pos) const;
  /// Actors the view draws for the poses and for the truth (tests, status).
  int poseActorCount() const;
  int truthActorCount() const;
  /// The first click of a cut annotation, marked until cleared (nullopt).
  void setAnnotationMarker(std::optional<Eigen::Vector3f> point);
  bool hasAnnotationMarker() const;
  /// Colours of the cut overlays (distinct from the label colours).
  static core::Rgb cutColour();
  static core::Rgb truthColour();

  /// The first view (core::firstViewOf): the capturing camera's when the cloud has a sensor
  /// pose and its points lie in front of it (from the sensor origin along its +z, its -y up),
  /// else a view that frames the whole cloud. setCloud starts there; `R` returns to it.
  void resetToFirstView();
  /// Which first view the open cloud has, and why (for the status bar).
  const core::FirstView& firstView() const { return m_firstView; }
  /// Front (along the sensor's +z), top (down the sensor's +y) or side (along its -x) view of
  /// the whole cloud.
  void setStandardView(StandardView view);
  /// Centres the view on point `index` at its current depth (double-click).
  void focusOnPoint(uint32_t index);
  /// Depth shading: points darken with depth, a cue that separates overlapping surfaces
  /// (useful on flat label colours). Done in the fragment shader, free while navigating.
  void setEyeDomeLighting(bool on);
  bool eyeDomeLighting() const { return m_edl; }

  Tool tool() const { return m_tool; }
  void setTool(Tool tool);
  int brushRadius() const { return m_brushRadius; }
  void setBrushRadius(int pixels);
  bool paintThrough() const { return m_paintThrough; }
  void setPaintThrough(bool on) { m_paintThrough = on; }
  /// The label the brush and lasso preview in (the owner applies it).
  void setPaintLabel(uint32_t label) { m_paintLabel = label; }
  uint32_t paintLabel() const { return m_paintLabel; }
  /// Points with these labels are left out of strokes.
  void setLockedLabels(const std::set<uint32_t>& locked) { m_locked = locked; }
  /// Cancels a stroke in progress (Esc); returns whether there was one.
  bool cancelStroke();
  bool isStroking() const { return m_stroking; }

  /// The visible point under widget position `pos` within a few pixels, or -1.
  int64_t pointAt(const QPoint& pos);
  /// The selection over the current camera (recomputed when the camera or the size changed).
  const core::ScreenSelector& selector();
  /// Points a brush at `pos` would take now (visible only unless paint-through), before locks.
  std::vector<uint32_t> brushSelection(const QPoint& pos);

  /// Camera state, for tests and the status bar.
  Eigen::Vector3d cameraPosition() const;
  Eigen::Vector3d cameraDirection() const;
  Eigen::Vector3d cameraViewUp() const;
  /// Widget position of a cloud point (for tests and the review panel), (-1, -1) if off screen.
  QPoint projectPoint(const Eigen::Vector3f& p) const;

  /// Rotates the camera about the focal point, around the view-up axis; shown by the next
  /// renderNow() or change (benchmarks).
  void orbit(double degrees);
  /// Renders now (tests and benchmarks); normally renders are coalesced on the event loop.
  void renderNow();

  /// Big clouds. Up to kFullDrawLimit points every point is drawn. Above it a frame draws
  /// kMovingPoints of them (a fixed uniform sample) and the last still frame's points while the
  /// camera moves, and, once it
  /// has stood still for kSettleMs, the points the whole cloud would show (one visible point
  /// per point-sized cell of the screen, ScreenSelector::visiblePoints), found on a worker with
  /// the brush's projection of that pose, so the tools are ready when it arrives.
  static constexpr std::size_t kFullDrawLimit = 2'000'000;
  static constexpr std::size_t kMovingPoints = 250'000;
  static constexpr int kSettleMs = 200;
  /// Other limits than kFullDrawLimit and kMovingPoints (tests); applies from the next setCloud.
  void setDrawLimits(std::size_t fullDraw, std::size_t moving) {
    m_fullDrawLimit = fullDraw;
    m_movingPoints = std::max<std::size_t>(1, moving);
  }
  /// Points in the frame now.
  std::size_t drawnPoints() const;
  /// True when the frame shows the visible points of the camera's pose (always true for a
  /// cloud drawn whole).
  bool showsVisiblePoints() const;
  /// Benchmarks and tests: starts the visible points of this pose now (not after kSettleMs),
  /// waits for them and shows them; renders.
  void settleNow();
  /// Benchmarks and tests: blocks until the surface spacing of the open cloud (computed on a
  /// worker from setCloud on) is there and in use.
  void waitForSurfaceSpacing();
  /// The last rendered frame.
  QImage grabFramebuffer();

 signals:
  void colourModeChanged(peduncle::ui::ColourMode mode);
  void toolChanged(peduncle::ui::Tool tool);
  void brushRadiusChanged(int pixels);
  /// A brush or lasso stroke ended: the points it covered, sorted, locked classes left out.
  void strokeFinished(const std::vector<uint32_t>& indices);
  /// Region grow: the user clicked on point `index`.
  void seedPicked(uint32_t index);
  /// The point under the cursor changed (-1 = none).
  void hoveredPoint(int64_t index);
  /// Navigation: a click (no drag) on a pepper's cut or marker.
  void pepperClicked(int id);
  /// Annotate cut: the user clicked on point `index`.
  void cutPointPicked(uint32_t index);
  /// Annotate cut: the user dragged the cut disc of true pepper `truthId` onto point `index`.
  void truthCutDragged(int truthId, uint32_t index);

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  class RenderWidget;
  struct Impl;
  // The tools' side of the mouse events, after VTK's interactor saw them.
  void toolPress(QMouseEvent* event);
  void toolMove(QMouseEvent* event);
  void toolRelease(QMouseEvent* event);
  void toolDoubleClick(QMouseEvent* event);
  void toolLeave();
  void viewResized();
  core::Rgb colourFor(std::size_t i, uint32_t label) const;
  void writeColour(std::size_t i, const core::Rgb& c);
  void updateScoreRange();
  void rebuildVisibility();
  void scheduleRender();
  void brushAt(const QPoint& pos);
  void brushAlong(const QPoint& from, const QPoint& to);
  void takeIntoStroke(const std::vector<uint32_t>& indices);
  bool toolUsesLeftButton() const;
  Eigen::Matrix4f viewProjection() const;
  void restyleCutActors();
  void rebuildTruthActors();
  bool isBig() const;
  /// The selector's z-buffer splat (widget pixels) and depth tolerance for this view.
  int splatRadius() const;
  float depthTolerance() const;
  /// A worker is finding the visible points of `pose` with today's visibility.
  bool visiblePointsOnTheirWay(const std::array<double, 15>& pose) const;
  /// What a frame's picture depends on besides the cloud: camera, viewport, point size.
  std::array<double, 15> poseKey() const;
  /// Draws only `indices` (ascending) of a big cloud; `still`: the visible points of the pose.
  void setDisplay(std::vector<uint32_t> indices, bool still);
  core::Rgb strokeColour(std::size_t i) const;
  void writeSlot(std::size_t k, const core::Rgb& c);
  void onRenderStart();
  void startVisiblePoints();
  void takeVisiblePoints();

  std::unique_ptr<Impl> m_impl;  ///< the VTK side: widget, renderer, actor, geometry
  std::shared_ptr<const core::LabeledCloud> m_cloud;
  core::FirstView m_firstView;
  ColourMode m_mode = ColourMode::Rgb;
  float m_opacity = 0.6f;
  float m_pointSize = 2.0f;
  float m_scoreScale = 1.0f;  ///< |score| drawn at full colour (98th percentile)
  std::vector<float> m_scoreOverlay;
  std::vector<uint8_t> m_outcomes;
  std::vector<uint32_t> m_highlight;
  core::Rgb m_highlightColour{};
  bool m_outcomeShown[8] = {true, true, true, true, true, true, true, true};
  std::set<uint32_t> m_hidden;
  std::shared_ptr<const core::LabelSchema> m_schema = core::LabelSchema::paperShared();
  std::vector<uint8_t> m_shown;  ///< per point when a class is hidden, else empty
  bool m_edl = false;
  bool m_renderPending = false;

  Tool m_tool = Tool::Navigate;
  int m_brushRadius = 20;
  bool m_paintThrough = false;
  uint32_t m_paintLabel = 1;
  std::set<uint32_t> m_locked;
  bool m_stroking = false;
  QPoint m_lastPos;
  std::vector<uint8_t> m_strokeMark;
  std::vector<uint32_t> m_strokeIndices;
  QVector<QPoint> m_lasso;
  int64_t m_hovered = -1;
  QPoint m_pressPos;
  bool m_navigatePress = false;

  /// Where each drawn pepper can be clicked: its cut point (ok) or fruit centre.
  struct PepperAnchor {
    int id;
    Eigen::Vector3f point;
    Eigen::AlignedBox3f box;
  };
  std::vector<PepperAnchor> m_anchors;
  int m_selectedPepper = 0;
  std::vector<core::PepperTruth> m_truthCuts;  ///< as drawn (a dragged disc where it is now)
  int m_cutDrag = 0;                           ///< the true pepper whose disc is being dragged
  int64_t m_cutDragPoint = -1;                 ///< the point it is on, once it moved

  void startSurfaceSpacing();
  void takeSurfaceSpacing();
  const core::ScreenSelector& updatedSelector(bool waitForSpacing);

  core::ScreenSelector m_selector;
  QSize m_selectorSize;
  bool m_selectorDirty = true;

  // Big clouds (isBig()): what is drawn, and for which pose.
  std::size_t m_fullDrawLimit = kFullDrawLimit, m_movingPoints = kMovingPoints;
  std::vector<uint32_t> m_display;       ///< cloud points drawn (ascending); empty: all of them
  std::vector<int32_t> m_slot;           ///< per cloud point its place in m_display, or -1
  std::vector<uint32_t> m_movingSample;  ///< what a moving camera draws
  bool m_displayStill = false;           ///< m_display is the visible points of m_displayPose
  std::array<double, 15> m_displayPose{};
  std::array<double, 15> m_selectorPose{};  ///< the pose m_selector projected
  uint64_t m_viewGeneration = 0;            ///< bumped by what changes visibility besides the pose
  uint64_t m_displayGeneration = 0;         ///< m_viewGeneration when the still points were found
  QTimer* m_settle = nullptr;
  BrushOverlay* m_overlay = nullptr;
};

}  // namespace peduncle::ui

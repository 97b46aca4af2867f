#pragma once

#include <Eigen/Core>
#include <QObject>
#include <QString>
#include <memory>
#include <optional>
#include <vector>

#include "peduncle/core/detector/Model.h"
#include "peduncle/core/io/TruthFile.h"
#include "peduncle/core/pose/CloudCuts.h"
#include "peduncle/core/pose/CutEvaluation.h"

namespace peduncle::ui {

class JobRunner;

/// The cut poses of the open cloud and their ground truth: finding the cuts in the background
/// (core::cutPoses with the app's detector and, as fruit source, a pepper model or the painted
/// pepper labels), the truth file beside the cloud (read, evaluated against the cuts, edited
/// by the "annotate cut" tool with undo, saved atomically).
class CutPoseController : public QObject {
  Q_OBJECT
 public:
  explicit CutPoseController(QObject* parent = nullptr);
  ~CutPoseController() override;

  /// A pepper model (`train --target pepper`) as the fruit source; false + error on a bad file
  /// or a model of another target.
  bool loadPepperModel(const QString& path, QString* error);
  std::shared_ptr<const core::Model> pepperModel() const { return m_pepperModel; }

  /// A new open cloud: drops the cuts and the annotation in progress and reads the truth file
  /// beside it when there is one (false + error when it exists but cannot be read).
  bool setCloud(const QString& cloudPath, QString* error);
  QString truthPath() const { return m_truthPath; }

  /// Finds the cuts of `cloud` in the background (emits cutsFound, or failed with a message).
  /// With no pepper model, the fruit comes from the painted pepper labels.
  void findCuts(std::shared_ptr<const core::Model> detector,
                std::shared_ptr<const core::LabeledCloud> cloud, const QString& name,
                const core::CutPoseParams& params);
  void cancel();
  bool isRunning() const;
  void waitForJobs();  ///< tests
  /// The newest cuts (null before the first or after a cloud change).
  std::shared_ptr<const core::CloudCuts> cuts() const { return m_cuts; }
  const core::CutPoseParams& params() const { return m_params; }

  bool hasTruth() const { return m_truth.has_value(); }
  const core::CloudTruth* truth() const { return m_truth ? &*m_truth : nullptr; }
  /// The truth with every traced stalk's cut placed at the current cut distance (what is drawn
  /// and evaluated; hand-annotated cuts as placed).
  std::optional<core::CloudTruth> placedTruth() const;
  /// The cuts against the truth, per true pepper (empty without both).
  std::vector<core::PepperCutResult> evaluation() const;

  // Annotate cut: the first point is the cut, the second a point further along the stalk.
  /// Takes one clicked point; returns true when it completed a cut (a placement).
  bool addAnnotationPoint(const Eigen::Vector3f& point);
  std::optional<Eigen::Vector3f> pendingPoint() const { return m_pending; }
  /// Moves the cut of true pepper `truthId` to `point` (a dragged disc), its axis along the
  /// traced centreline there if it has one, else as it was: one undoable placement. False if
  /// there is no such cut.
  bool moveCut(int truthId, const Eigen::Vector3f& point);
  void cancelAnnotation();
  bool canUndoPlacement() const { return !m_undo.empty(); }
  void undoPlacement();
  bool isTruthDirty() const { return m_truthDirty; }
  /// Writes the truth file (atomically); false + error on failure.
  bool saveTruth(QString* error);
  /// Forgets the unsaved edits (reads the file again, or no truth).
  void discardTruthEdits();
  /// The id of the true pepper the last placement went to.
  int lastPlacedId() const { return m_lastPlaced; }

  /// A hand-annotated stalk's radius (the success rule's tolerance builds on it), metres.
  static constexpr float kAnnotatedStalkRadius = 0.004f;

 signals:
  void progress(double fraction, const QString& message);
  void cutsFound(std::shared_ptr<const peduncle::core::CloudCuts> cuts);
  void failed(const QString& message);
  void truthChanged();
  void dirtyChanged(bool dirty);

 private:
  void setDirty(bool dirty);
  void pushUndo();  ///< the truth as it is, before a placement changes it
  /// Places `target`'s cut by hand (its centreline dropped), marks the truth edited.
  void place(core::PepperTruth& target, const Eigen::Vector3f& cut, const Eigen::Vector3f& axis);
  std::shared_ptr<const core::Model> m_pepperModel;
  std::shared_ptr<const core::CloudCuts> m_cuts;
  core::CutPoseParams m_params;
  QString m_cloudPath, m_truthPath;
  std::optional<core::CloudTruth> m_truth;
  std::vector<std::optional<core::CloudTruth>> m_undo;
  std::optional<Eigen::Vector3f> m_pending;
  std::size_t m_savedDepth = 0;  ///< undo depth of what the file holds
  bool m_truthDirty = false;
  int m_lastPlaced = 0;
  JobRunner* m_runner = nullptr;
};

}  // namespace peduncle::ui

Q_DECLARE_METATYPE(std::shared_ptr<const peduncle::core::CloudCuts>)

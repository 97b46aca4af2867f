#pragma once

#include <QObject>
#include <QPointer>
#include <QString>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "peduncle/core/detector/ClassProposer.h"

class QTimer;

namespace peduncle::ui {

class JobRunner;
class LabelDocument;

/// Assisted annotation for the open cloud (issue 12), no widgets:
/// - proposals: a three-class model (core::ClassProposer: pepper, peduncle, other) trained on
///   the open cloud's labelled points and a sample of every cloud labelled earlier in the
///   session, proposing a class for each unlabelled point. Features are computed once per
///   cloud; after the labels change (debounced) the model is refitted and the unlabelled
///   points re-proposed, on a worker. acceptAll() labels the proposed points, one undo step
///   (acceptCluster() one connected cluster of one class);
///   a painted label is never overwritten (only points still unlabelled take a proposal).
///   reject() drops the proposal until the labels change again. Before two classes are
///   labelled anywhere (no model), the proposal is core::proposeByShape's: the fruits found by
///   their shape, their stalks, the rest other plant.
/// - a new cloud (PageDown) is pre-proposed with the model of everything labelled so far as
///   soon as its features are ready; with a dataset open, its labelled clouds count too.
/// - one-click fruit and one-click peduncle (core::pickFruit, core::pickStalk) on a worker;
///   their points are labelled as one undo step (locked classes kept).
class AssistController : public QObject {
  Q_OBJECT
 public:
  explicit AssistController(QObject* parent = nullptr);
  ~AssistController() override;  ///< cancels and waits for its workers

  /// Proposals on or off (off: running work cancelled, proposal cleared; the session's
  /// samples are kept).
  void setEnabled(bool on);
  bool isEnabled() const { return m_enabled; }
  /// The open cloud (null: none). What the previous cloud taught stays for the next.
  void setDocument(LabelDocument* document);
  /// The clouds of the open dataset: while proposals are on, the labelled ones not opened yet
  /// are read, their features computed and a sample of their labels learnt from, on a
  /// worker, once per cloud (a cloud opened and labelled in the session counts as the user
  /// left it instead).
  void setDatasetClouds(std::vector<QString> paths);
  /// Dataset clouds learnt from so far (not opened in the session).
  std::size_t datasetCloudsLearnt() const { return m_datasetLearnt; }
  /// The labels changed: re-propose after a short pause.
  void labelsChanged();

  /// The proposed class per point (0 where none), empty when there is no proposal.
  const std::vector<uint32_t>& proposal() const { return m_proposal; }
  std::size_t proposedPoints() const { return m_proposedPoints; }
  /// Labels every proposed point that is still unlabelled with its proposal; one undo step.
  /// Returns the points labelled.
  std::size_t acceptAll();
  /// Labels one cluster of the proposal: the points proposed the class of `seed` that are
  /// linked to it (core::proposalCluster), the rest of the proposal staying; one undo step.
  /// Returns the points labelled (0 when `seed` has no proposal).
  std::size_t acceptCluster(uint32_t seed);
  /// Clears the proposal (until the labels change again).
  void reject();
  /// One-click fruit / peduncle at point `seed` (on a worker; picked() when applied).
  void pickFruit(uint32_t seed, const std::set<uint32_t>& locked);
  void pickStalk(uint32_t seed, const std::set<uint32_t>& locked);
  /// Work in flight (features, a proposal, a pick).
  bool isBusy() const;
  /// Nothing in flight and no re-proposal waiting for its pause (tests, the scripted
  /// annotator).
  bool isIdle() const;
  /// The last proposal's figures for the status line.
  QString summary() const { return m_summary; }
  /// Cancels the running proposal (its features stay).
  void cancel();

 signals:
  /// The proposal on display changed; `previous` lists the points it had before.
  void proposalChanged(const std::vector<uint32_t>& previous);
  void progress(double fraction, const QString& message);
  void busyChanged(bool busy);
  /// A one-click pick labelled `points` points (0: nothing found under the click).
  void picked(int points);
  void failed(const QString& message);

 private:
  void buildFeatures();
  void propose();
  void setProposal(std::vector<uint32_t> proposal);
  void rememberOpenCloud();
  std::vector<std::shared_ptr<const core::LabelledRows>> sessionRows() const;
  void startPick(uint32_t seed, bool fruit, const std::set<uint32_t>& locked);
  void learnDataset();

  bool m_enabled = false;
  QPointer<LabelDocument> m_document;
  QString m_path;
  std::shared_ptr<const core::FeatureMatrix> m_features;
  /// Labelled rows of earlier clouds of the session, by path.
  std::map<QString, std::shared_ptr<const core::LabelledRows>> m_session;
  std::vector<uint32_t> m_proposal;
  std::size_t m_proposedPoints = 0;
  QString m_summary;
  bool m_pending = false;
  QTimer* m_debounce = nullptr;
  JobRunner* m_build = nullptr;
  JobRunner* m_fit = nullptr;
  JobRunner* m_pick = nullptr;
  JobRunner* m_dataset = nullptr;
  std::vector<QString> m_datasetPaths;
  std::set<QString> m_datasetRead;  ///< dataset clouds read (learnt from or without labels)
  std::size_t m_datasetLearnt = 0;
};

}  // namespace peduncle::ui

#pragma once

#include <QObject>
#include <QString>
#include <memory>
#include <vector>

#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/eval/Tune.h"

class QTemporaryDir;

namespace peduncle::ui {

class JobRunner;

/// One grid search at a time through core::runTune (as `peduncle tune` runs it) on a worker.
/// Each finished fit comes back to the GUI thread as rowAdded(); rows() keeps them in grid
/// order. cancel() keeps the finished rows. No widgets: the tuning panel is its view.
class TuningController : public QObject {
  Q_OBJECT
 public:
  explicit TuningController(QObject* parent = nullptr);
  ~TuningController() override;  ///< cancels a run and waits for it

  /// Starts a run (options.outDir is replaced by a fresh temporary folder removed with the run,
  /// so nothing resumes from a different dataset). False with `error` set when it cannot
  /// start; nothing happens (false, no error) while a run is going.
  bool start(core::TuneOptions options, QString* error);
  /// Shows the cells of a plan run elsewhere (`peduncle tune --plan DIR`, cells computed on a
  /// cluster): its grid, folds and every finished cell's rows (core::readTuneCells), with
  /// `status` saying which cells are missing or failed, and `plan` (when given) the plan read.
  /// False with `error` set when DIR holds no readable plan, or while a run is going.
  bool loadCollected(const QString& planDir, core::PlanStatus* status, QString* error,
                     core::TunePlan* plan = nullptr);
  /// Asks the run to stop; it ends with finished(true) and keeps the finished rows.
  void cancel();
  bool isRunning() const;
  bool isCancelling() const;

  /// The grid of the current (or last) run, its folds and the fits finished so far, one
  /// core::TuneRow per cell and fold, in grid order. With screening (TuneOptions::
  /// screenSamples) a cell's screening row is replaced by its full one when it is refitted.
  const std::vector<core::TuneCell>& cells() const { return m_cells; }
  int runFolds() const { return m_runFolds; }
  const std::vector<core::TuneRow>& rows() const { return m_rows; }
  /// Mean validation AUC per cell of cells() (NaN until all its folds are in).
  std::vector<double> cellMeans() const;
  /// cellMeans() of the cells fitted on the run's full sample, NaN for the others (a
  /// screened-out cell's rows are of the screening sample): the best is chosen from these.
  std::vector<double> candidateMeans() const;
  /// The best finished cell (of candidateMeans()); false when none has finished.
  bool bestCell(core::TuneCell* cell, double* meanAuc) const;

 signals:
  void progress(double fraction, const QString& message);
  /// A fit finished: `row` is in rows() now; `cell` is its index in cells().
  void rowAdded(const peduncle::core::TuneRow& row, int cell);
  /// The run ended: completed, cancelled (finished rows kept) or failed (`error` set).
  void finished(bool cancelled, const QString& error);

 private:
  void addRow(const core::TuneRow& row);
  std::size_t m_maxSamples = 0;  ///< the run's cap: rows of a smaller one are screening rows

  std::vector<core::TuneCell> m_cells;
  int m_runFolds = 0;
  std::vector<core::TuneRow> m_rows;
  std::shared_ptr<QTemporaryDir> m_outDir;
  JobRunner* m_runner = nullptr;
};

}  // namespace peduncle::ui

#include "peduncle/ui/TuningController.h"

#include <QDir>
#include <QTemporaryDir>
#include <algorithm>
#include <cmath>

#include "JobRunner.h"

namespace peduncle::ui {

TuningController::TuningController(QObject* parent)
    : QObject(parent), m_runner(new JobRunner(this)) {
  connect(m_runner, &JobRunner::progress, this, &TuningController::progress);
}

TuningController::~TuningController() {
  m_runner->shutdown();
}

bool TuningController::isRunning() const {
  return m_runner->isRunning();
}

bool TuningController::isCancelling() const {
  return m_runner->isCancelling();
}

bool TuningController::start(core::TuneOptions options, QString* error) {
  if (isRunning())
    return false;
  auto outDir = std::make_shared<QTemporaryDir>(QDir::tempPath() + "/peduncle-tune-XXXXXX");
  if (!outDir->isValid()) {
    if (error)
      *error = tr("Cannot create a working folder: %1").arg(outDir->errorString());
    return false;
  }
  options.outDir = outDir->path().toStdString();
  m_outDir = outDir;
  m_cells = options.cells;
  m_maxSamples = options.maxSamples;
  m_runFolds = core::tuneFolds(options);
  m_rows.clear();
  struct Outcome {
    bool cancelled = false;
    QString error;
  };
  m_runner->start(
      [this, options](JobRunner::Context& job) {
        // The row callback runs on worker threads: it only posts to the GUI thread, where the
        // post is dropped if the run was abandoned meanwhile.
        auto result = core::runTune(
            options, job.progress(),
            [this, &job](const core::TuneRow& row) { job.post([this, row] { addRow(row); }); });
        Outcome out;
        // A cancel that came after the last fit does not undo a finished run.
        out.cancelled = !result.ok() && (result.error().isCancelled() || job.cancelled());
        if (!result.ok() && !out.cancelled)
          out.error = QString::fromStdString(result.error().message());
        return out;
      },
      [this](Outcome out) {
        m_outDir.reset();
        emit finished(out.cancelled, out.error);
      });
  return true;
}

bool TuningController::loadCollected(const QString& planDir, core::PlanStatus* status,
                                     QString* error, core::TunePlan* plan) {
  if (isRunning()) {
    if (error)
      *error = tr("A grid search is running: cancel it first.");
    return false;
  }
  auto collection = core::readTuneCells(planDir.toStdString());
  if (!collection.ok()) {
    if (error)
      *error = QString::fromStdString(collection.error().message());
    return false;
  }
  auto& c = collection.value();
  m_cells = c.plan.options.cells;
  m_maxSamples = c.plan.options.maxSamples;
  m_runFolds = core::tuneFolds(c.plan.options);
  m_rows.clear();
  for (const auto& row : c.rows)
    addRow(row);
  if (status)
    *status = c.status;
  if (plan)
    *plan = c.plan;
  return true;
}

void TuningController::cancel() {
  m_runner->cancel();
}

void TuningController::addRow(const core::TuneRow& row) {
  const auto cell = std::find(m_cells.begin(), m_cells.end(), row.cell);
  if (cell == m_cells.end())
    return;
  // Kept in grid order (cell, then fold), as core's result lists them.
  const auto index = cell - m_cells.begin();
  auto position = [&](const core::TuneRow& r) {
    return std::make_pair(std::find(m_cells.begin(), m_cells.end(), r.cell) - m_cells.begin(),
                          r.fold);
  };
  const auto key = std::make_pair(index, row.fold);
  const auto at =
      std::upper_bound(m_rows.begin(), m_rows.end(), key,
                       [&](const auto& k, const core::TuneRow& r) { return k < position(r); });
  if (at != m_rows.begin() && position(*(at - 1)) == key)
    *(at - 1) = row;  // the cell refitted after screening: its full row replaces the other
  else
    m_rows.insert(at, row);
  emit rowAdded(row, static_cast<int>(index));
}

std::vector<double> TuningController::cellMeans() const {
  // Only cells with every fold in count; the mean is core's, over the rows in fold order.
  std::vector<int> count(m_cells.size(), 0);
  for (const auto& r : m_rows)
    for (std::size_t c = 0; c < m_cells.size(); ++c)
      if (m_cells[c] == r.cell) {
        ++count[c];
        break;
      }
  auto means = core::meanAucPerCell(m_cells, m_rows);
  for (std::size_t c = 0; c < means.size(); ++c)
    if (count[c] < m_runFolds)
      means[c] = std::nan("");
  return means;
}

std::vector<double> TuningController::candidateMeans() const {
  auto means = cellMeans();
  for (const auto& r : m_rows)  // a screening row's cell is not a candidate
    if (r.maxSamples != m_maxSamples && r.maxSamples != core::TuneRow::kAnyCap)
      for (std::size_t c = 0; c < m_cells.size(); ++c)
        if (m_cells[c] == r.cell)
          means[c] = std::nan("");
  return means;
}

bool TuningController::bestCell(core::TuneCell* cell, double* meanAuc) const {
  const auto means = candidateMeans();
  const auto best = core::bestMeanIndex(means);
  if (best < 0)
    return false;
  if (cell)
    *cell = m_cells[static_cast<std::size_t>(best)];
  if (meanAuc)
    *meanAuc = means[static_cast<std::size_t>(best)];
  return true;
}

}  // namespace peduncle::ui

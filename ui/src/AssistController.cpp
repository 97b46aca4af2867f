#include "peduncle/ui/AssistController.h"

#include <QFileInfo>
#include <QTimer>
#include <algorithm>
#include <chrono>
#include <set>

#include "JobRunner.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/ui/LabelDocument.h"

namespace peduncle::ui {

namespace {

const std::vector<uint32_t> kClasses{core::kPepper, core::kPeduncle, core::kOtherPlant};
/// Rows per class the open cloud and the earlier clouds (together) give the model: bounds
/// its support vectors, so a re-proposal costs the same late in a session as early.
constexpr std::size_t kOpenPerClass = 200;
constexpr std::size_t kSessionPerClass = 200;

struct Proposed {
  std::vector<uint32_t> proposal;  ///< per point, 0 = none
  std::size_t points = 0, supportVectors = 0, trainRows = 0;
  int fruits = 0;  ///< proposed fruits refined by the one-click tools
  /// No model could be trained (why): the proposal is the fruits found by their shape.
  QString noModel;
  double seconds = 0;
  QString error;
  bool cancelled = false;
};

/// Every `step`-th row of the earlier clouds' rows, so they add at most `perClass` a class.
core::LabelledRows mergeSession(const std::vector<std::shared_ptr<const core::LabelledRows>>& rows,
                                std::size_t perClass) {
  core::LabelledRows all;
  std::map<uint32_t, std::size_t> count;
  Eigen::Index d = 0, n = 0;
  for (const auto& r : rows) {
    d = r->values.cols();
    n += Eigen::Index(r->rows());
    for (uint32_t l : r->labels)
      ++count[l];
  }
  all.values.resize(n, d);
  std::map<uint32_t, std::size_t> seen;
  Eigen::Index out = 0;
  for (const auto& r : rows)
    for (std::size_t k = 0; k < r->rows(); ++k) {
      const uint32_t l = r->labels[k];
      const std::size_t total = count[l], i = seen[l]++;
      // Keep row i of `total` when it starts a new one of perClass evenly spaced slots.
      if (total > perClass && (i * perClass) / total == ((i + 1) * perClass) / total)
        continue;
      all.values.row(out++) = r->values.row(Eigen::Index(k));
      all.labels.push_back(l);
    }
  all.values.conservativeResize(out, d);
  return all;
}

}  // namespace

AssistController::AssistController(QObject* parent)
    : QObject(parent),
      m_debounce(new QTimer(this)),
      m_build(new JobRunner(this)),
      m_fit(new JobRunner(this)),
      m_pick(new JobRunner(this)),
      m_dataset(new JobRunner(this)) {
  m_debounce->setSingleShot(true);
  m_debounce->setInterval(150);
  connect(m_debounce, &QTimer::timeout, this, &AssistController::propose);
  for (JobRunner* r : {m_build, m_fit, m_dataset})
    connect(r, &JobRunner::progress, this, &AssistController::progress);
}

AssistController::~AssistController() {
  m_dataset->shutdown();
  m_pick->shutdown();
  m_fit->shutdown();
  m_build->shutdown();
}

bool AssistController::isBusy() const {
  return m_build->isRunning() || m_fit->isRunning() || m_pick->isRunning() ||
         m_dataset->isRunning();
}

bool AssistController::isIdle() const {
  return !isBusy() && !m_debounce->isActive();
}

void AssistController::setEnabled(bool on) {
  if (on == m_enabled)
    return;
  m_enabled = on;
  if (!on) {
    m_debounce->stop();
    m_fit->abandon();
    m_dataset->abandon();
    setProposal({});
    emit busyChanged(isBusy());
    return;
  }
  learnDataset();
  if (!m_features)
    buildFeatures();
  else
    propose();
}

void AssistController::setDocument(LabelDocument* document) {
  rememberOpenCloud();
  m_debounce->stop();
  m_build->abandon();
  m_fit->abandon();
  m_pick->abandon();
  m_features.reset();
  m_proposal.clear();
  m_proposedPoints = 0;
  m_document = document;
  m_path = document ? document->path() : QString();
  if (m_enabled && document)
    buildFeatures();
}

void AssistController::setDatasetClouds(std::vector<QString> paths) {
  m_dataset->abandon();
  m_datasetPaths = std::move(paths);
  if (m_enabled)
    learnDataset();
}

void AssistController::learnDataset() {
  std::vector<QString> todo;
  for (const QString& p : m_datasetPaths)
    if (!m_datasetRead.count(p) && !m_session.count(p) && p != m_path)
      todo.push_back(p);
  if (todo.empty() || m_dataset->isRunning())
    return;
  using Learnt = std::vector<std::pair<QString, std::shared_ptr<const core::LabelledRows>>>;
  m_dataset->start(
      [todo](JobRunner::Context& job) {
        Learnt out;
        for (std::size_t k = 0; k < todo.size() && !job.cancelled(); ++k) {
          core::reportProgress(
              job.progress(), double(k) / double(todo.size()),
              "Assist: learning from " + QFileInfo(todo[k]).fileName().toStdString());
          std::shared_ptr<const core::LabelledRows> rows;
          auto loaded = core::readCloud(todo[k].toStdString());
          if (loaded.ok()) {
            const auto& cloud = loaded.value().cloud;
            const auto counts = cloud.labelCounts();
            int present = 0;
            for (uint32_t c : kClasses)
              present += counts.count(c) && counts.at(c) > 0;
            // A cloud with one class or none teaches the model nothing it can use.
            if (present >= 2) {
              auto f = core::computeFeatures(cloud, core::ProposerOptions::features());
              if (f.ok())
                rows = std::make_shared<const core::LabelledRows>(
                    core::sampleLabelledRows(f.value(), cloud.labels(), kClasses, kOpenPerClass));
            }
          }
          out.emplace_back(todo[k], std::move(rows));  // unreadable: not tried again either
        }
        return out;
      },
      [this](Learnt learnt) {
        bool added = false;
        for (auto& [path, rows] : learnt) {
          m_datasetRead.insert(path);
          // Opened meanwhile: the session's rows (as the user left it) win.
          if (rows && rows->rows() > 0 && !m_session.count(path) && path != m_path) {
            m_session[path] = std::move(rows);
            ++m_datasetLearnt;
            added = true;
          }
        }
        if (added && m_enabled && m_features)
          propose();
        emit busyChanged(isBusy());
        learnDataset();  // paths added while this ran
      });
  emit busyChanged(isBusy());
}

void AssistController::rememberOpenCloud() {
  if (!m_document || !m_features)
    return;
  auto rows = std::make_shared<core::LabelledRows>(
      core::sampleLabelledRows(*m_features, m_document->cloud().labels(), kClasses, kOpenPerClass));
  if (rows->rows() > 0)
    m_session[m_path] = std::move(rows);
  else
    m_session.erase(m_path);
}

std::vector<std::shared_ptr<const core::LabelledRows>> AssistController::sessionRows() const {
  std::vector<std::shared_ptr<const core::LabelledRows>> rows;
  for (const auto& [path, r] : m_session)
    if (path != m_path)
      rows.push_back(r);
  return rows;
}

void AssistController::buildFeatures() {
  if (!m_document)
    return;
  // A snapshot of the geometry and colours; painting goes on meanwhile.
  auto cloud = std::make_shared<const core::LabeledCloud>(m_document->cloud());
  m_build->start(
      [cloud](JobRunner::Context& job) -> std::shared_ptr<const core::FeatureMatrix> {
        auto f = core::computeFeatures(*cloud, core::ProposerOptions::features(), job.progress());
        if (!f.ok())
          return nullptr;
        return std::make_shared<const core::FeatureMatrix>(std::move(f).value());
      },
      [this](std::shared_ptr<const core::FeatureMatrix> features) {
        if (!features) {
          emit failed("the assist features could not be computed for this cloud");
          emit busyChanged(isBusy());
          return;
        }
        m_features = std::move(features);
        propose();  // with the session's model: the pre-proposal of a new cloud
      });
  emit busyChanged(true);
}

void AssistController::labelsChanged() {
  if (m_enabled && m_features)
    m_debounce->start();
}

void AssistController::cancel() {
  m_fit->cancel();
}

void AssistController::propose() {
  if (!m_enabled || !m_features || !m_document)
    return;
  if (m_fit->isRunning()) {
    m_pending = true;
    return;
  }
  m_pending = false;
  auto features = m_features;
  auto snapshot = std::make_shared<const core::LabeledCloud>(m_document->cloud());
  auto session = sessionRows();
  m_fit->start(
      [features, snapshot, session](JobRunner::Context& job) {
        const auto start = std::chrono::steady_clock::now();
        const std::vector<uint32_t>& labels = snapshot->labels();
        Proposed out;
        const core::LabelledRows open =
            core::sampleLabelledRows(*features, labels, kClasses, kOpenPerClass);
        const core::LabelledRows earlier = mergeSession(session, kSessionPerClass);
        auto model = core::ClassProposer::train({&open, &earlier}, {}, job.progress());
        if (!model.ok()) {
          out.cancelled = model.error().isCancelled();
          out.error = QString::fromStdString(model.error().message());
          std::set<uint32_t> classes(open.labels.begin(), open.labels.end());
          classes.insert(earlier.labels.begin(), earlier.labels.end());
          if (out.cancelled || classes.size() >= 2)
            return out;  // a real failure, not the lack of a second class
          // No model yet (nothing labelled of two classes): the fruits found by their shape.
          out.fruits = core::proposeByShape(*snapshot, out.proposal);
          out.cancelled = job.cancelled();
          if (out.fruits > 0) {
            out.noModel = std::move(out.error);
            out.error.clear();
            out.points = std::size_t(std::count_if(out.proposal.begin(), out.proposal.end(),
                                                   [](uint32_t c) { return c != 0; }));
            out.seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          }
          return out;
        }
        // Re-score only what may take a proposal: the unlabelled points.
        std::vector<uint32_t> rows;
        for (std::size_t i = 0; i < labels.size(); ++i)
          if (labels[i] == core::kUnlabelled)
            rows.push_back(uint32_t(i));
        const auto classes = model.value().propose(*features, rows, job.progress());
        if (job.cancelled()) {
          out.cancelled = true;
          return out;
        }
        out.proposal.assign(labels.size(), 0);
        for (std::size_t k = 0; k < rows.size(); ++k)
          out.proposal[rows[k]] = classes[k];
        // What the one-click tools would make of each proposed fruit and its stalk.
        out.fruits = core::refineProposal(*snapshot, out.proposal);
        if (job.cancelled()) {
          out.cancelled = true;
          return out;
        }
        out.points = rows.size();
        out.supportVectors = model.value().supportVectors();
        out.trainRows = model.value().trainRows();
        out.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return out;
      },
      [this](Proposed result) {
        if (!result.cancelled) {
          if (!result.noModel.isEmpty()) {
            m_summary = QString(
                            "No model yet: %1. %2 fruit(s) found by their shape, their stalks "
                            "by the one-click tool, the rest proposed other plant (%3 ms)")
                            .arg(result.noModel)
                            .arg(result.fruits)
                            .arg(int(result.seconds * 1000));
            setProposal(std::move(result.proposal));
          } else if (result.error.isEmpty()) {
            m_summary = QString(
                            "%1 points proposed (%2 fitted, %3 support vectors, %4 fruit(s) shaped "
                            "by the one-click tools, %5 ms)")
                            .arg(result.points)
                            .arg(result.trainRows)
                            .arg(result.supportVectors)
                            .arg(result.fruits)
                            .arg(int(result.seconds * 1000));
            if (m_datasetLearnt > 0)
              m_summary += QString("; learnt from %1 cloud(s) of the dataset").arg(m_datasetLearnt);
            setProposal(std::move(result.proposal));
          } else {
            m_summary = result.error;
            setProposal({});
          }
        }
        if (m_pending)
          propose();
        emit busyChanged(isBusy());
      });
  emit busyChanged(true);
}

void AssistController::setProposal(std::vector<uint32_t> proposal) {
  std::vector<uint32_t> previous;
  for (std::size_t i = 0; i < m_proposal.size(); ++i)
    if (m_proposal[i])
      previous.push_back(uint32_t(i));
  m_proposal = std::move(proposal);
  // A point labelled meanwhile keeps its label: no proposal for it.
  m_proposedPoints = 0;
  if (m_document)
    for (std::size_t i = 0; i < m_proposal.size(); ++i) {
      if (m_document->cloud().labels()[i] != core::kUnlabelled)
        m_proposal[i] = 0;
      m_proposedPoints += m_proposal[i] != 0;
    }
  emit proposalChanged(previous);
}

std::size_t AssistController::acceptAll() {
  if (!m_document || m_proposal.empty())
    return 0;
  std::vector<uint32_t> indices, labels;
  const auto& current = m_document->cloud().labels();
  for (std::size_t i = 0; i < m_proposal.size() && i < current.size(); ++i)
    if (m_proposal[i] && current[i] == core::kUnlabelled) {
      indices.push_back(uint32_t(i));
      labels.push_back(m_proposal[i]);
    }
  setProposal({});
  return m_document->applyEach(indices, labels);
}

std::size_t AssistController::acceptCluster(uint32_t seed) {
  if (!m_document || seed >= m_proposal.size() || m_proposal[seed] == 0)
    return 0;
  const auto& cloud = m_document->cloud();
  const auto cluster = core::proposalCluster(cloud.positions(), m_proposal, seed);
  std::vector<uint32_t> indices, labels;
  std::vector<uint32_t> rest = m_proposal;
  for (uint32_t i : cluster) {
    if (cloud.labels()[i] == core::kUnlabelled) {
      indices.push_back(i);
      labels.push_back(m_proposal[i]);
    }
    rest[i] = 0;
  }
  setProposal(std::move(rest));  // the rest of the proposal stays on display
  return m_document->applyEach(indices, labels);
}

void AssistController::reject() {
  m_debounce->stop();
  m_fit->abandon();
  setProposal({});
}

void AssistController::pickFruit(uint32_t seed, const std::set<uint32_t>& locked) {
  startPick(seed, true, locked);
}

void AssistController::pickStalk(uint32_t seed, const std::set<uint32_t>& locked) {
  startPick(seed, false, locked);
}

void AssistController::startPick(uint32_t seed, bool fruit, const std::set<uint32_t>& locked) {
  if (!m_document)
    return;
  auto cloud = m_document->sharedCloud();
  auto snapshot = std::make_shared<const core::LabeledCloud>(*cloud);
  m_pick->start(
      [snapshot, seed, fruit](JobRunner::Context&) {
        return fruit ? core::pickFruit(*snapshot, seed).points : core::pickStalk(*snapshot, seed);
      },
      [this, fruit, locked](std::vector<uint32_t> points) {
        std::size_t n = 0;
        if (m_document && !points.empty())
          n = m_document->apply(points, fruit ? core::kPepper : core::kPeduncle, locked);
        emit picked(int(n));
        emit busyChanged(isBusy());
      });
  emit busyChanged(true);
}

}  // namespace peduncle::ui

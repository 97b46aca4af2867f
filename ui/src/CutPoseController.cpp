#include "peduncle/ui/CutPoseController.h"

#include <QFileInfo>
#include <algorithm>
#include <limits>

#include "JobRunner.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::ui {

namespace {
/// A click on the stalk belongs to a fruit whose centre is within its radius and this much.
constexpr float kFruitReach = 0.05f;
/// A fruit nobody estimated: a typical sweet pepper's half-width, the centre below the cut.
constexpr float kGuessedFruitRadius = 0.035f;
constexpr std::size_t kNotReachable = std::numeric_limits<std::size_t>::max();
}  // namespace

CutPoseController::CutPoseController(QObject* parent)
    : QObject(parent), m_runner(new JobRunner(this)) {
  qRegisterMetaType<std::shared_ptr<const core::CloudCuts>>();
  connect(m_runner, &JobRunner::progress, this, &CutPoseController::progress);
}

CutPoseController::~CutPoseController() {
  m_runner->shutdown();
}

bool CutPoseController::loadPepperModel(const QString& path, QString* error) {
  auto model = core::Model::load(path.toStdString());
  if (!model.ok()) {
    if (error)
      *error = QString::fromStdString(model.error().message());
    return false;
  }
  if (model.value().positiveLabel == core::kPeduncle && model.value().labelNames.empty()) {
    if (error)
      *error = QFileInfo(path).fileName() +
               " detects peduncles, not peppers: load it as the detector (Train > Load model) "
               "and give a model trained with --target pepper here";
    return false;
  }
  m_pepperModel = std::make_shared<const core::Model>(std::move(model).value());
  return true;
}

bool CutPoseController::setCloud(const QString& cloudPath, QString* error) {
  m_runner->abandon();
  m_cuts.reset();
  m_pending.reset();
  m_undo.clear();
  m_savedDepth = 0;
  m_cloudPath = cloudPath;
  m_truthPath = QString::fromStdString(core::truthPathFor(cloudPath.toStdString()));
  m_truth.reset();
  bool ok = true;
  if (QFileInfo::exists(m_truthPath)) {
    auto truth = core::readTruth(m_truthPath.toStdString());
    if (truth.ok()) {
      m_truth = std::move(truth).value();
    } else {
      ok = false;
      if (error)
        *error = QString::fromStdString(truth.error().message());
    }
  }
  setDirty(false);
  emit truthChanged();
  return ok;
}

void CutPoseController::findCuts(std::shared_ptr<const core::Model> detector,
                                 std::shared_ptr<const core::LabeledCloud> cloud,
                                 const QString& name, const core::CutPoseParams& params) {
  if (!detector || !cloud)
    return;
  m_params = params;
  auto fruit = m_pepperModel;
  m_runner->start(
      [detector, fruit, cloud, name, params](JobRunner::Context& job) {
        return core::cutPoses(*detector, fruit.get(), *cloud, name.toStdString(), params,
                              fruit ? core::FruitSource::Model : core::FruitSource::Labels,
                              core::DetectionSource::Model, job.progress());
      },
      [this, name](core::Result<core::CloudCuts> r) {
        if (!r.ok()) {
          if (!r.error().isCancelled())
            emit failed(QString::fromStdString(r.error().file.empty()
                                                   ? name.toStdString() + ": " + r.error().reason
                                                   : r.error().message()));
          return;
        }
        m_cuts = std::make_shared<const core::CloudCuts>(std::move(r).value());
        emit cutsFound(m_cuts);
      });
}

void CutPoseController::cancel() {
  m_runner->cancel();
}

bool CutPoseController::isRunning() const {
  return m_runner->isRunning();
}

void CutPoseController::waitForJobs() {
  m_runner->wait();
}

std::optional<core::CloudTruth> CutPoseController::placedTruth() const {
  if (!m_truth)
    return std::nullopt;
  core::CloudTruth t = *m_truth;
  core::placeTruthCuts(t, m_params.cutDistance);  // as `cutpose --truth`: at the same distance
  return t;
}

std::vector<core::PepperCutResult> CutPoseController::evaluation() const {
  const auto truth = placedTruth();
  if (!truth || !m_cuts)
    return {};
  return core::evaluateCuts(m_cuts->peppers, *truth);
}

bool CutPoseController::addAnnotationPoint(const Eigen::Vector3f& point) {
  if (!m_pending) {
    m_pending = point;
    return false;
  }
  const Eigen::Vector3f cut = *m_pending;
  const Eigen::Vector3f along = point - cut;
  if (along.norm() < 1e-3f)
    return false;  // the same spot twice: still waiting for a point along the stalk
  m_pending.reset();
  const Eigen::Vector3f axis = along.normalized();
  pushUndo();
  if (!m_truth) {
    m_truth = core::CloudTruth{};
    m_truth->cutDistance = m_params.cutDistance;
  }
  auto& peppers = m_truth->peppers;
  // The true pepper the cut belongs to, else an estimated fruit, else a new fruit below it.
  core::PepperTruth* target = nullptr;
  float best = std::numeric_limits<float>::max();
  for (auto& p : peppers) {
    const float d = (p.fruitCentre - cut).norm();
    if (d < p.fruitRadius + kFruitReach && d < best) {
      best = d;
      target = &p;
    }
  }
  if (!target) {
    core::PepperTruth fresh;
    int id = 0;
    for (const auto& p : peppers)
      id = std::max(id, p.id);
    fresh.id = id + 1;
    fresh.fruitUp = m_truth->up;
    const core::PepperPose* estimate = nullptr;
    if (m_cuts)
      for (const auto& p : m_cuts->peppers) {
        const float d = (p.fruitCentre - cut).norm();
        if (d < p.fruitRadius + kFruitReach && d < best) {
          best = d;
          estimate = &p;
        }
      }
    if (estimate) {
      fresh.fruitCentre = estimate->fruitCentre;
      fresh.fruitRadius = estimate->fruitRadius;
    } else {
      fresh.fruitRadius = kGuessedFruitRadius;
      fresh.fruitCentre =
          cut - axis * static_cast<float>(m_truth->cutDistance + kGuessedFruitRadius);
    }
    peppers.push_back(fresh);
    target = &peppers.back();
  }
  place(*target, cut, axis);
  return true;
}

void CutPoseController::place(core::PepperTruth& target, const Eigen::Vector3f& cut,
                              const Eigen::Vector3f& axis) {
  // A hand-placed cut is the truth of this pepper: a traced centreline would overrule it.
  target.centreline.clear();
  target.cutPoint = cut;
  target.cutAxis = axis;
  if (target.stalkRadius <= 0)
    target.stalkRadius = kAnnotatedStalkRadius;
  target.peduncleVisible = -1;
  m_lastPlaced = target.id;
  setDirty(true);
  emit truthChanged();
}

bool CutPoseController::moveCut(int truthId, const Eigen::Vector3f& point) {
  const auto placed = placedTruth();
  if (!placed)
    return false;
  const auto find = [truthId](auto& peppers) {
    auto it = std::find_if(peppers.begin(), peppers.end(),
                           [truthId](const auto& p) { return p.id == truthId; });
    return it == peppers.end() ? nullptr : &*it;
  };
  const core::PepperTruth* drawn = find(placed->peppers);
  if (!drawn || drawn->cutAxis.norm() < 1e-6f)
    return false;
  // The axis where the disc lands: along a traced centreline, the direction of its segment
  // nearest the new point; else the disc's own.
  Eigen::Vector3f axis = drawn->cutAxis.normalized();
  double distance = 0, along = 0;
  Eigen::Vector3f tangent;
  core::nearestOnLine(drawn->centreline, point, distance, along, tangent);
  if (tangent.norm() > 0.5f)
    axis = tangent;
  m_pending.reset();
  pushUndo();
  place(*find(m_truth->peppers), point, axis);
  return true;
}

void CutPoseController::pushUndo() {
  if (m_undo.size() < m_savedDepth)
    m_savedDepth = kNotReachable;
  m_undo.push_back(m_truth);
}

void CutPoseController::cancelAnnotation() {
  m_pending.reset();
}

void CutPoseController::undoPlacement() {
  if (m_undo.empty())
    return;
  m_pending.reset();
  m_truth = std::move(m_undo.back());
  m_undo.pop_back();
  setDirty(m_undo.size() != m_savedDepth);
  emit truthChanged();
}

bool CutPoseController::saveTruth(QString* error) {
  if (!m_truth) {
    if (error)
      *error = "no cut annotated: use Annotate cut and click on a stalk twice first";
    return false;
  }
  if (m_truthPath.isEmpty()) {
    if (error)
      *error = "no cloud is open";
    return false;
  }
  auto st = core::writeTruth(m_truthPath.toStdString(), *m_truth);
  if (!st.ok()) {
    if (error)
      *error = QString::fromStdString(st.error().message());
    return false;
  }
  m_savedDepth = m_undo.size();
  setDirty(false);
  return true;
}

void CutPoseController::discardTruthEdits() {
  auto cuts = m_cuts;
  auto params = m_params;
  setCloud(m_cloudPath, nullptr);
  m_cuts = std::move(cuts);
  m_params = params;
}

void CutPoseController::setDirty(bool dirty) {
  if (dirty == m_truthDirty)
    return;
  m_truthDirty = dirty;
  emit dirtyChanged(dirty);
}

}  // namespace peduncle::ui

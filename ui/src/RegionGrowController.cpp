#include "peduncle/ui/RegionGrowController.h"

#include <exception>

#include "JobRunner.h"

namespace peduncle::ui {

RegionGrowController::RegionGrowController(QObject* parent)
    : QObject(parent), m_build(new JobRunner(this)), m_grow(new JobRunner(this)) {}

RegionGrowController::~RegionGrowController() {
  m_grow->shutdown();
  m_build->shutdown();
}

void RegionGrowController::setCloud(std::shared_ptr<const core::LoadedCloud> cloud) {
  cancel();
  m_build->abandon();
  m_grower.reset();
  m_cloud = std::move(cloud);
}

void RegionGrowController::prepare() {
  if (!m_cloud || m_grower || m_build->isRunning())
    return;
  emit preparing();
  auto cloud = m_cloud;
  m_build->start(
      [cloud](JobRunner::Context& job) -> std::shared_ptr<const core::RegionGrower> {
        // Positions and colours do not change while labelling, so reading them here is safe.
        try {
          auto grower =
              std::make_shared<const core::RegionGrower>(cloud->cloud, 0.01f, job.progress());
          return grower->cancelled() ? nullptr : grower;
        } catch (const std::exception&) {
          return nullptr;  // reported as "unavailable"
        }
      },
      [this](std::shared_ptr<const core::RegionGrower> grower) {
        if (!grower) {
          emit unavailable();
          return;
        }
        m_grower = std::move(grower);
        emit ready();
      });
}

void RegionGrowController::growFrom(uint32_t seed, const core::RegionGrowParams& params,
                                    std::vector<bool> blocked) {
  m_seed = seed;
  if (!m_grower) {
    prepare();
    return;
  }
  regrow(params, std::move(blocked));
}

void RegionGrowController::regrow(const core::RegionGrowParams& params, std::vector<bool> blocked) {
  if (!m_grower || m_seed < 0)
    return;
  auto grower = m_grower;
  const auto seed = static_cast<uint32_t>(m_seed);
  m_grow->start(
      [grower, seed, params, blocked = std::move(blocked)](JobRunner::Context&) {
        return grower->grow(seed, params, blocked.size() == grower->size() ? &blocked : nullptr);
      },
      [this](std::vector<uint32_t> region) {
        std::vector<uint32_t> previous = std::move(m_preview);
        m_preview = std::move(region);
        emit previewChanged(previous);
      });
}

std::vector<uint32_t> RegionGrowController::cancel() {
  m_seed = -1;
  m_grow->abandon();
  std::vector<uint32_t> previous = std::move(m_preview);
  m_preview.clear();
  return previous;
}

}  // namespace peduncle::ui

#pragma once

#include <QObject>
#include <cstdint>
#include <memory>
#include <vector>

#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/label/RegionGrow.h"

namespace peduncle::ui {

class JobRunner;

/// The region-grow tool's state for the open cloud: the grower (kd-tree and normals, built once
/// per cloud on a worker), the seed, and the preview of the newest grow (each grow runs on a
/// worker too; a newer grow or a cancel drops an older one's result). No widgets: the window
/// shows the preview and applies it to the document.
class RegionGrowController : public QObject {
  Q_OBJECT
 public:
  explicit RegionGrowController(QObject* parent = nullptr);
  ~RegionGrowController() override;  ///< cancels and waits for its workers

  /// A new cloud (null = none): the grower, seed and preview of the previous one are dropped.
  void setCloud(std::shared_ptr<const core::LoadedCloud> cloud);
  /// Builds the grower in the background unless it exists or is being built (emits preparing,
  /// then ready or unavailable).
  void prepare();
  bool isReady() const { return m_grower != nullptr; }

  /// Grows from `seed`; without a grower yet, keeps the seed and prepares (the owner regrows on
  /// ready()). `blocked` marks points growth never enters (one per point, or empty).
  void growFrom(uint32_t seed, const core::RegionGrowParams& params, std::vector<bool> blocked);
  /// Grows again from the current seed (parameters or labels changed); nothing without a seed
  /// or a grower.
  void regrow(const core::RegionGrowParams& params, std::vector<bool> blocked);
  bool hasSeed() const { return m_seed >= 0; }

  /// The newest grow's points, sorted (empty when none).
  const std::vector<uint32_t>& preview() const { return m_preview; }
  /// Forgets the seed and a pending grow; returns the preview that was on display.
  std::vector<uint32_t> cancel();
  /// The preview, to be applied; the seed is forgotten as with cancel().
  std::vector<uint32_t> takePreview() { return cancel(); }

 signals:
  void preparing();
  void ready();
  /// The grower could not be built for this cloud.
  void unavailable();
  /// A grow finished: preview() holds its points; `previous` is the preview it replaced.
  void previewChanged(const std::vector<uint32_t>& previous);

 private:
  std::shared_ptr<const core::LoadedCloud> m_cloud;
  std::shared_ptr<const core::RegionGrower> m_grower;
  int64_t m_seed = -1;
  std::vector<uint32_t> m_preview;
  JobRunner* m_build = nullptr;
  JobRunner* m_grow = nullptr;
};

}  // namespace peduncle::ui

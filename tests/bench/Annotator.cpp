#include "Annotator.h"

#include <Eigen/Eigenvalues>
#include <QApplication>
#include <QPushButton>
#include <QSignalSpy>
#include <QtTest/QtTest>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>

#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/core/label/RegionGrow.h"
#include "peduncle/core/synth/SynthDataset.h"
#include "peduncle/ui/AssistController.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/LabelPanel.h"
#include "peduncle/ui/MainWindow.h"

namespace peduncle::bench {

const char* policyName(Policy policy) {
  switch (policy) {
    case Policy::Brush:
      return "brush";
    case Policy::Tools:
      return "tools";
    case Policy::Assist:
      return "assist";
  }
  return "?";
}

std::optional<Policy> parsePolicy(const std::string& name) {
  for (Policy p : {Policy::Brush, Policy::Tools, Policy::Assist})
    if (name == policyName(p))
      return p;
  return std::nullopt;
}

double median(std::vector<double> values) {
  if (values.empty())
    return 0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double percentile90(std::vector<double> values) {
  if (values.empty())
    return 0;
  std::sort(values.begin(), values.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.9 * double(values.size())));
  return values[std::max<std::size_t>(rank, 1) - 1];
}

std::vector<AnnotationCloud> writeAnnotationClouds(const std::string& folder, int paperClouds,
                                                   int sceneClouds) {
  std::vector<AnnotationCloud> out;
  const std::pair<core::SynthDatasetSpec, int> sets[] = {{core::paperPreset(), paperClouds},
                                                         {core::scenesPreset(), sceneClouds}};
  for (const auto& [spec, wanted] : sets) {
    const auto& test = spec.splits.at("50-50").test;
    int taken = 0;
    for (const auto& cloudSpec : spec.clouds) {
      if (taken >= wanted)
        break;
      if (std::find(test.begin(), test.end(), cloudSpec.id) == test.end())
        continue;
      ++taken;
      core::CloudTruth cuts;
      core::LabeledCloud cloud = core::generateCloud(cloudSpec.params, &cuts);
      AnnotationCloud a;
      a.id = spec.name + "/" + cloudSpec.id;
      a.path = folder + "/" + spec.name + "_" + cloudSpec.id + ".ply";
      a.truth = cloud.labels();
      a.peppers = std::max<int>(1, int(cuts.peppers.size()));
      std::fill(cloud.labels().begin(), cloud.labels().end(), core::kUnlabelled);
      if (!core::writeCloud(a.path, cloud).ok())
        return {};
      out.push_back(std::move(a));
    }
  }
  return out;
}

namespace {

constexpr uint32_t kClasses[] = {core::kPepper, core::kPeduncle, core::kOtherPlant};
constexpr int kCell = 8;             ///< pixels per cell when finding wrong regions on screen
constexpr int kRegionsPerClass = 2;  ///< the largest wrong regions of each class tried per step
/// An action must bring the classes this much closer to their targets (sum of IoU changes,
/// see gainOf) or a camera move is tried first; the annotator stops when no view offers one.
constexpr double kMinGain = 1e-4;

enum class Kind { Brush, Lasso, Grow, Fill, AcceptAll, AcceptCluster, Fruit, Stalk };

/// One action the policy may take now, with the points it would fix (its gain).
struct Candidate {
  Kind kind = Kind::Brush;
  uint32_t cls = 0;
  int radiusSteps = 0;       ///< `]` (+) or `[` (-) presses before a brush stroke
  std::vector<QPoint> path;  ///< brush or lasso drag
  QPoint at;                 ///< region-grow click
  double gain = 0;           ///< progress towards the targets (see Impl::progressOf)
};

/// A wrong region on screen: visible points of one class labelled otherwise.
struct Region {
  std::vector<uint32_t> points;
  std::vector<Eigen::Vector2f> pixels;
};

/// The radius after `steps` presses of `]` (positive) or `[` (negative), as MainWindow does.
int radiusAfter(int radius, int steps) {
  for (int s = 0; s < std::abs(steps); ++s)
    radius = steps > 0 ? std::min(400, std::max(radius + 1, radius * 5 / 4))
                       : std::max(1, std::min(radius - 1, radius * 4 / 5));
  return radius;
}

std::vector<QPoint> convexHull(std::vector<QPoint> p) {
  std::sort(p.begin(), p.end(), [](const QPoint& a, const QPoint& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3)
    return p;
  auto cross = [](const QPoint& o, const QPoint& a, const QPoint& b) {
    return long(a.x() - o.x()) * (b.y() - o.y()) - long(a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<QPoint> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0)
      --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0)
      --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

struct Annotator::Impl {
  Annotator& a;
  ui::MainWindow& w;
  ui::CloudView* view;
  const std::vector<uint32_t>& truth;
  CloudOutcome out;
  std::shared_ptr<const core::RegionGrower> grower;

  Impl(Annotator& owner, const std::vector<uint32_t>& t)
      : a(owner), w(owner.m_window), view(owner.m_window.view()), truth(t) {}

  const std::vector<uint32_t>& labels() const { return w.document()->cloud().labels(); }

  void count(const char* kind, double seconds) {
    ++out.actions;
    ++out.byKind[kind];
    out.seconds += seconds;
  }

  // ---- the user's hands: real key and mouse events -------------------------------------------

  void pressKey(Qt::Key k, Qt::KeyboardModifiers m = Qt::NoModifier) {
    QApplication::setActiveWindow(&w);
    view->setFocus();
    QTest::keyClick(view, k, m);
  }
  void key(Qt::Key k, Qt::KeyboardModifiers m = Qt::NoModifier) {
    pressKey(k, m);
    count("key", a.m_costs.key);
  }
  void drag(Qt::MouseButton button, const std::vector<QPoint>& path) {
    test::drag(view, button, path);
  }
  void useTool(ui::Tool tool) {
    if (view->tool() == tool)
      return;
    key(tool == ui::Tool::Brush ? Qt::Key_B : tool == ui::Tool::Lasso ? Qt::Key_L : Qt::Key_W);
  }
  void useClass(uint32_t cls) {
    if (w.labelPanel()->currentClass() != cls)
      key(static_cast<Qt::Key>(Qt::Key_0 + int(cls)));
  }

  // ---- what the user sees ----------------------------------------------------------------------

  std::vector<uint32_t> visiblePoints() {
    const float wd = float(view->width()), ht = float(view->height());
    return view->selector().selectPolygon({{0, 0}, {wd, 0}, {wd, ht}, {0, ht}});
  }

  /// Per class, the points labelled it and truly it, and in either (the IoU's terms).
  std::map<uint32_t, std::pair<long, long>> m_iouTerms;
  void updateTerms() {
    m_iouTerms.clear();
    const auto& l = labels();
    for (uint32_t c : kClasses)
      m_iouTerms[c] = {0, 0};
    for (std::size_t i = 0; i < l.size(); ++i)
      for (uint32_t c : kClasses) {
        m_iouTerms[c].first += l[i] == c && truth[i] == c;
        m_iouTerms[c].second += l[i] == c || truth[i] == c;
      }
  }
  double target(uint32_t c) const {
    return c == core::kPepper     ? a.m_targets.pepper
           : c == core::kPeduncle ? a.m_targets.peduncle
                                  : a.m_targets.other;
  }
  /// The action's gain: how much closer labelling `selection` as `cls` brings the classes to
  /// their targets, sum over classes of the change of min(IoU, target). Fixing a point of a
  /// small class that is short of its target counts more than one of a large or finished one.
  double gainOf(const std::vector<uint32_t>& selection, uint32_t cls) const {
    return gainOfEach(selection, [cls](std::size_t) { return cls; });
  }
  /// The same with a class per point (`classOf(k)` for selection[k]).
  template <typename ClassOf>
  double gainOfEach(const std::vector<uint32_t>& selection, ClassOf&& classOf) const {
    const auto& l = labels();
    std::map<uint32_t, std::pair<long, long>> d;
    for (std::size_t k = 0; k < selection.size(); ++k) {
      const uint32_t i = selection[k], cls = classOf(k);
      const uint32_t old = l[i], t = truth[i];
      if (old == cls)
        continue;
      if (m_iouTerms.count(old)) {
        d[old].first -= t == old;
        d[old].second -= t != old;
      }
      if (m_iouTerms.count(cls)) {
        d[cls].first += t == cls;
        d[cls].second += t != cls;
      }
    }
    double gain = 0;
    for (const auto& [c, delta] : d) {
      const auto& [inter, uni] = m_iouTerms.at(c);
      auto capped = [&](long in, long un) {
        return std::min(target(c), un ? double(in) / double(un) : 1.0);
      };
      gain += capped(inter + delta.first, uni + delta.second) - capped(inter, uni);
    }
    return gain;
  }

  long wrongPoints() const {
    const auto& l = labels();
    long wrong = 0;
    for (std::size_t i = 0; i < l.size(); ++i)
      wrong += l[i] != truth[i];
    return wrong;
  }

  double iou(uint32_t cls) const {
    const auto& l = labels();
    std::size_t inter = 0, uni = 0;
    for (std::size_t i = 0; i < l.size(); ++i) {
      inter += l[i] == cls && truth[i] == cls;
      uni += l[i] == cls || truth[i] == cls;
    }
    return uni ? double(inter) / double(uni) : 1.0;
  }

  bool reached() const {
    return iou(core::kPepper) >= a.m_targets.pepper &&
           iou(core::kPeduncle) >= a.m_targets.peduncle &&
           iou(core::kOtherPlant) >= a.m_targets.other;
  }

  /// The largest wrong regions of `cls` on screen (cells of kCell pixels, 8-connected).
  std::vector<Region> wrongRegions(const std::vector<uint32_t>& visible, uint32_t cls) {
    const auto& l = labels();
    const int cw = view->width() / kCell + 1, ch = view->height() / kCell + 1;
    std::vector<std::vector<uint32_t>> cells(std::size_t(cw) * ch);
    std::vector<Eigen::Vector2f> pixel(l.size());
    for (uint32_t i : visible) {
      if (truth[i] != cls || l[i] == cls)
        continue;
      const QPoint p = view->projectPoint(w.document()->cloud().positions()[i]);
      if (p.x() < 0)
        continue;
      pixel[i] = Eigen::Vector2f(float(p.x()), float(p.y()));
      cells[std::size_t(p.y() / kCell) * cw + p.x() / kCell].push_back(i);
    }
    std::vector<char> seen(cells.size(), 0);
    std::vector<Region> regions;
    for (std::size_t start = 0; start < cells.size(); ++start) {
      if (seen[start] || cells[start].empty())
        continue;
      Region r;
      std::vector<std::size_t> queue{start};
      seen[start] = 1;
      while (!queue.empty()) {
        const std::size_t c = queue.back();
        queue.pop_back();
        for (uint32_t i : cells[c]) {
          r.points.push_back(i);
          r.pixels.push_back(pixel[i]);
        }
        const int cx = int(c % cw), cy = int(c / cw);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cx + dx, y = cy + dy;
            if (x < 0 || y < 0 || x >= cw || y >= ch)
              continue;
            const std::size_t n = std::size_t(y) * cw + x;
            if (!seen[n] && !cells[n].empty()) {
              seen[n] = 1;
              queue.push_back(n);
            }
          }
      }
      regions.push_back(std::move(r));
    }
    std::stable_sort(regions.begin(), regions.end(), [](const Region& x, const Region& y) {
      return x.points.size() > y.points.size();
    });
    if (regions.size() > std::size_t(kRegionsPerClass))
      regions.resize(kRegionsPerClass);
    return regions;
  }

  // ---- candidate actions -----------------------------------------------------------------------

  /// The points a brush drag along `path` with `radius` takes, stamped as CloudView does.
  std::vector<uint32_t> brushCover(const std::vector<QPoint>& path, int radius) {
    const auto& sel = view->selector();
    std::vector<uint32_t> all;
    auto stamp = [&](const QPoint& p) {
      auto s = sel.selectCircle(float(p.x()) + 0.5f, float(p.y()) + 0.5f, float(radius));
      all.insert(all.end(), s.begin(), s.end());
    };
    stamp(path.front());
    for (std::size_t k = 1; k < path.size(); ++k) {
      const QPoint d = path[k] - path[k - 1];
      const double length = std::hypot(d.x(), d.y());
      const int steps = std::max(1, int(std::ceil(length / std::max(1.0, radius * 0.5))));
      for (int s = 1; s <= steps; ++s)
        stamp(path[k - 1] + d * (double(s) / steps));
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    return all;
  }

  void brushCandidates(const Region& r, uint32_t cls, std::vector<Candidate>& list) {
    // A straight drag along the region's long axis, its ends a little inside the region.
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    for (const auto& p : r.pixels)
      mean += p;
    mean /= float(r.pixels.size());
    Eigen::Matrix2f cov = Eigen::Matrix2f::Zero();
    for (const auto& p : r.pixels)
      cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2f> eig(cov);
    const Eigen::Vector2f axis = eig.eigenvectors().col(1);
    float lo = 0, hi = 0;
    for (const auto& p : r.pixels) {
      lo = std::min(lo, (p - mean).dot(axis));
      hi = std::max(hi, (p - mean).dot(axis));
    }
    float across = 0;
    const Eigen::Vector2f side(-axis.y(), axis.x());
    for (const auto& p : r.pixels)
      across = std::max(across, std::abs((p - mean).dot(side)));
    const int current = view->brushRadius();
    for (int steps = -4; steps <= 4; ++steps) {
      const int radius = radiusAfter(current, steps);
      if (steps != 0 && radius == radiusAfter(current, steps > 0 ? steps - 1 : steps + 1))
        continue;  // at a limit
      float from = lo + 0.6f * radius, to = hi - 0.6f * radius;
      if (from > to)
        from = to = 0.5f * (lo + hi);
      // Parallel passes across a region wider than the brush: each one a candidate drag.
      const int passes = std::min(2, int(across / (1.6f * radius)));
      for (int pass = -passes; pass <= passes; ++pass) {
        Candidate c;
        c.kind = Kind::Brush;
        c.cls = cls;
        c.radiusSteps = steps;
        const Eigen::Vector2f offset = side * (1.6f * radius * float(pass));
        const float length = to - from;
        const int pieces = std::max(1, int(std::ceil(length / std::max(2.0f, radius * 0.5f))));
        for (int k = 0; k <= pieces; ++k) {
          const Eigen::Vector2f p =
              mean + offset + axis * (from + (to - from) * float(k) / float(pieces));
          c.path.emplace_back(int(std::lround(p.x())), int(std::lround(p.y())));
        }
        c.gain = gainOf(brushCover(c.path, radius), cls);
        list.push_back(std::move(c));
      }
    }
  }

  std::vector<Eigen::Vector2f> lassoPolygon(const std::vector<QPoint>& path) const {
    // As CloudView records it: a point when the pointer moved 2 or more pixels (Manhattan).
    std::vector<QPoint> kept{path.front()};
    for (std::size_t i = 1; i < path.size(); ++i)
      if ((path[i] - kept.back()).manhattanLength() >= 2)
        kept.push_back(path[i]);
    std::vector<Eigen::Vector2f> poly;
    for (const QPoint& p : kept)
      poly.emplace_back(float(p.x()) + 0.5f, float(p.y()) + 0.5f);
    return poly;
  }

  void lassoCandidate(const Region& r, uint32_t cls, std::vector<Candidate>& list) {
    if (r.points.size() < 3)
      return;
    std::vector<QPoint> pts;
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    for (const auto& p : r.pixels)
      mean += p;
    mean /= float(r.pixels.size());
    for (const auto& p : r.pixels) {
      const Eigen::Vector2f q = p + (p - mean).normalized() * 3.0f;  // a little outside
      pts.emplace_back(int(std::lround(q.x())), int(std::lround(q.y())));
    }
    const auto hull = convexHull(pts);
    if (hull.size() < 3)
      return;
    Candidate c;
    c.kind = Kind::Lasso;
    c.cls = cls;
    // Round the hull with moves every few pixels, back to the start.
    for (std::size_t k = 0; k <= hull.size(); ++k) {
      const QPoint from = hull[k % hull.size()], to = hull[(k + 1) % hull.size()];
      if (k == hull.size()) {
        c.path.push_back(from);
        break;
      }
      const int n = std::max(1, (to - from).manhattanLength() / 6);
      for (int s = 0; s < n; ++s)
        c.path.push_back(from + (to - from) * (double(s) / n));
    }
    c.gain = gainOf(view->selector().selectPolygon(lassoPolygon(c.path)), cls);
    list.push_back(std::move(c));
  }

  void growCandidates(const Region& r, uint32_t cls, std::vector<Candidate>& list) {
    if (!grower)
      return;
    const core::RegionGrowParams params = w.labelPanel()->regionParams();
    for (const auto& [at, seed] : seedsIn(r)) {
      Candidate c;
      c.kind = Kind::Grow;
      c.cls = cls;
      c.at = at;
      c.gain = gainOf(grower->grow(seed, params), cls);
      list.push_back(std::move(c));
    }
  }

  void fillCandidate(uint32_t cls, std::vector<Candidate>& list) {
    const auto& l = labels();
    Candidate c;
    c.kind = Kind::Fill;
    c.cls = cls;
    std::vector<uint32_t> unlabelled;
    for (std::size_t i = 0; i < l.size(); ++i)
      if (l[i] == core::kUnlabelled)
        unlabelled.push_back(uint32_t(i));
    c.gain = gainOf(unlabelled, cls);
    list.push_back(std::move(c));
  }

  /// Seeds in a region: its middle point on screen and three spread through it, as the
  /// visible points a click there picks.
  std::vector<std::pair<QPoint, uint32_t>> seedsIn(const Region& r) {
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    for (const auto& p : r.pixels)
      mean += p;
    mean /= float(r.pixels.size());
    std::size_t middle = 0;
    for (std::size_t k = 0; k < r.pixels.size(); ++k)
      if ((r.pixels[k] - mean).squaredNorm() < (r.pixels[middle] - mean).squaredNorm())
        middle = k;
    std::vector<std::size_t> picks{middle};
    for (int q = 1; q <= 3; ++q)
      picks.push_back(r.pixels.size() * std::size_t(q) / 4);
    std::vector<std::pair<QPoint, uint32_t>> seeds;
    for (std::size_t k : picks) {
      const QPoint at(int(r.pixels[k].x()), int(r.pixels[k].y()));
      const int64_t seed = view->pointAt(at);
      if (seed < 0)
        continue;
      if (std::none_of(seeds.begin(), seeds.end(),
                       [&](const auto& s) { return s.second == uint32_t(seed); }))
        seeds.emplace_back(at, uint32_t(seed));
    }
    return seeds;
  }

  void assistCandidates(const std::vector<Region>& regions, uint32_t cls,
                        std::vector<Candidate>& list) {
    const auto& cloud = w.document()->cloud();
    for (const Region& r : regions)
      for (const auto& [at, seed] : seedsIn(r)) {
        Candidate c;
        c.cls = cls;
        c.at = at;
        if (cls == core::kPepper) {
          c.kind = Kind::Fruit;
          c.gain = gainOf(core::pickFruit(cloud, seed).points, cls);
        } else if (cls == core::kPeduncle) {
          c.kind = Kind::Stalk;
          c.gain = gainOf(core::pickStalk(cloud, seed), cls);
        } else {
          continue;
        }
        list.push_back(std::move(c));
      }
  }

  void acceptCandidate(std::vector<Candidate>& list) {
    const auto& proposal = w.assist()->proposal();
    const auto& l = labels();
    std::vector<uint32_t> points;
    for (std::size_t i = 0; i < proposal.size() && i < l.size(); ++i)
      if (proposal[i] && l[i] == core::kUnlabelled)
        points.push_back(uint32_t(i));
    if (points.empty())
      return;
    Candidate c;
    c.kind = Kind::AcceptAll;
    c.cls = w.labelPanel()->currentClass();  // needs no class key
    c.gain = gainOfEach(points, [&](std::size_t k) { return proposal[points[k]]; });
    list.push_back(std::move(c));
  }

  /// Accept one cluster (Shift+A over a proposed point): the proposal's clusters under a few
  /// visible proposed points of each class, each as it would be accepted from there.
  void acceptClusterCandidates(const std::vector<uint32_t>& visible, std::vector<Candidate>& list) {
    const auto& proposal = w.assist()->proposal();
    if (proposal.empty())
      return;
    const auto& cloud = w.document()->cloud();
    const auto& l = labels();
    std::vector<uint8_t> done(proposal.size(), 0);
    std::map<uint32_t, int> tried;
    for (std::size_t k = 0; k < visible.size(); k += 7) {
      const uint32_t i = visible[k];
      if (i >= proposal.size() || !proposal[i] || l[i] != core::kUnlabelled || done[i] ||
          tried[proposal[i]] >= 6)
        continue;
      const QPoint at = view->projectPoint(cloud.positions()[i]);
      const int64_t under = at.x() >= 0 ? view->pointAt(at) : -1;
      if (under < 0 || !proposal[std::size_t(under)])
        continue;
      ++tried[proposal[i]];
      const auto cluster = core::proposalCluster(cloud.positions(), proposal, uint32_t(under));
      std::vector<uint32_t> points;
      for (uint32_t m : cluster) {
        done[m] = 1;
        if (l[m] == core::kUnlabelled)
          points.push_back(m);
      }
      if (points.empty())
        continue;
      Candidate c;
      c.kind = Kind::AcceptCluster;
      c.cls = w.labelPanel()->currentClass();  // needs no class key
      c.at = at;
      c.gain = gainOfEach(points, [&](std::size_t j) { return proposal[points[j]]; });
      list.push_back(std::move(c));
    }
  }

  /// Until the proposal is current: on a loaded machine a refit can take tens of seconds, and
  /// choosing from a stale proposal would make the counts depend on the machine.
  void waitForAssist() {
    for (int k = 0; k < 60000 && !w.assist()->isIdle(); ++k)
      QTest::qWait(10);
    if (!w.assist()->isIdle())
      std::fprintf(stderr, "annotator: the assist was still busy after 600 s\n");
  }

  std::vector<Candidate> candidates() {
    updateTerms();
    std::vector<Candidate> all;
    const auto visible = visiblePoints();
    const bool tools = a.m_policy != Policy::Brush;
    const bool assist = a.m_policy == Policy::Assist;
    if (assist) {
      waitForAssist();
      acceptCandidate(all);
      acceptClusterCandidates(visible, all);
    }
    for (uint32_t cls : kClasses) {
      const auto regions = wrongRegions(visible, cls);
      for (const Region& r : regions) {
        brushCandidates(r, cls, all);
        lassoCandidate(r, cls, all);
        if (tools)
          growCandidates(r, cls, all);
      }
      if (assist)
        assistCandidates(regions, cls, all);
      if (tools)
        fillCandidate(cls, all);
    }
    return all;
  }

  /// Setup actions (tool, class, radius keys) a candidate needs before its own action.
  int setupCost(const Candidate& c) const {
    if (c.kind == Kind::AcceptAll || c.kind == Kind::AcceptCluster || c.kind == Kind::Fruit ||
        c.kind == Kind::Stalk)
      return 0;
    int n = 0;
    if (w.labelPanel()->currentClass() != c.cls)
      ++n;
    const ui::Tool tool = c.kind == Kind::Brush   ? ui::Tool::Brush
                          : c.kind == Kind::Lasso ? ui::Tool::Lasso
                          : c.kind == Kind::Grow  ? ui::Tool::RegionGrow
                                                  : view->tool();
    n += view->tool() != tool;
    return n + std::abs(c.radiusSteps);
  }

  // ---- doing it --------------------------------------------------------------------------------

  void perform(const Candidate& c) {
    switch (c.kind) {
      case Kind::Brush:
        useTool(ui::Tool::Brush);
        useClass(c.cls);
        for (int s = 0; s < std::abs(c.radiusSteps); ++s)
          key(c.radiusSteps > 0 ? Qt::Key_BracketRight : Qt::Key_BracketLeft);
        drag(Qt::LeftButton, c.path);
        count(c.path.size() > 1 ? "drag" : "click",
              c.path.size() > 1 ? a.m_costs.drag : a.m_costs.click);
        break;
      case Kind::Lasso:
        useTool(ui::Tool::Lasso);
        useClass(c.cls);
        drag(Qt::LeftButton, c.path);
        count("lasso", a.m_costs.lasso);
        break;
      case Kind::Grow: {
        useTool(ui::Tool::RegionGrow);
        useClass(c.cls);
        QSignalSpy preview(&w, &ui::MainWindow::regionPreviewChanged);
        QTest::mouseClick(view, Qt::LeftButton, {}, c.at);
        count("click", a.m_costs.click);
        if (preview.count() == 0)
          preview.wait(30000);
        key(Qt::Key_Return);
        break;
      }
      case Kind::AcceptAll:
        key(Qt::Key_A);
        waitForAssist();
        break;
      case Kind::AcceptCluster:
        // Point at it (hover) and press Shift+A: aimed like a click.
        test::moveMouse(view, c.at);
        pressKey(Qt::Key_A, Qt::ShiftModifier);
        count("click", a.m_costs.click);
        waitForAssist();
        break;
      case Kind::Fruit:
      case Kind::Stalk: {
        // Point at it (hover) and press the one-click key: aimed like a click.
        QSignalSpy picked(w.assist(), &ui::AssistController::picked);
        test::moveMouse(view, c.at);
        pressKey(c.kind == Kind::Fruit ? Qt::Key_U : Qt::Key_J);
        count("click", a.m_costs.click);
        if (picked.count() == 0)
          picked.wait(30000);
        break;
      }
      case Kind::Fill: {
        useClass(c.cls);
        auto* fill = w.labelPanel()->findChild<QPushButton*>("fillUnlabelled");
        QTest::mouseClick(fill, Qt::LeftButton);
        count("click", a.m_costs.click);
        break;
      }
    }
  }

  /// Camera moves: a view key (R first view, F front, T top, S side), optionally followed by a
  /// right-drag orbit. Tried without counting (the user looking), the chosen one counted.
  struct CameraMove {
    Qt::Key key;
    int orbit;  ///< horizontal right-drag in pixels (0 none)
  };
  std::vector<CameraMove> cameraMoves() const {
    std::vector<CameraMove> moves;
    for (Qt::Key k : {Qt::Key_R, Qt::Key_T, Qt::Key_S})
      for (int orbit : {0, 1, -1, 2})
        moves.push_back({k, orbit * view->width() / 4});
    return moves;
  }
  void doCamera(const CameraMove& m, bool counted) {
    pressKey(m.key);
    if (counted)
      count("key", a.m_costs.key);
    if (m.orbit != 0) {
      const QPoint from(view->width() / 2 - m.orbit / 2, view->height() / 2);
      std::vector<QPoint> path;
      for (int s = 0; s <= 8; ++s)
        path.push_back(from + QPoint(m.orbit * s / 8, 0));
      drag(Qt::RightButton, path);
      if (counted)
        count("camera", a.m_costs.camera);
    }
    view->renderNow();
  }
  /// What a view offers: its wrong points, each weighted by 1 / its class's IoU union, for
  /// classes short of their target.
  double visibleWrong() {
    updateTerms();
    const auto& l = labels();
    double n = 0;
    for (uint32_t i : visiblePoints())
      if (l[i] != truth[i] && m_iouTerms.count(truth[i])) {
        const auto& [inter, uni] = m_iouTerms.at(truth[i]);
        if (double(inter) / double(std::max(1L, uni)) < target(truth[i]))
          n += 1.0 / double(std::max(1L, uni));
      }
    return n;
  }
};

Annotator::Annotator(ui::MainWindow& window, Policy policy, int capPerPepper, bool verbose)
    : m_window(window), m_policy(policy), m_cap(capPerPepper), m_verbose(verbose) {}

void Annotator::nextCloud() {
  QApplication::setActiveWindow(&m_window);
  m_window.view()->setFocus();
  QTest::keyClick(m_window.view(), Qt::Key_PageDown);
}

CloudOutcome Annotator::annotate(const std::string& id, const std::vector<uint32_t>& truth,
                                 int peppers) {
  Impl s(*this, truth);
  s.out.id = id;
  s.out.peppers = std::max(1, peppers);
  const int cap = m_cap * s.out.peppers;
  if (m_policy != Policy::Brush)
    s.grower = std::make_shared<const core::RegionGrower>(m_window.document()->cloud(), 0.01f);
  if (m_policy == Policy::Assist && !m_window.assist()->isEnabled())
    s.key(Qt::Key_P);             // proposals on, once per session
  std::vector<int> triedCameras;  // since the last labelling action
  const auto moves = s.cameraMoves();
  while (!s.reached() && s.out.actions < cap) {
    auto all = s.candidates();
    const Candidate* best = nullptr;
    for (const auto& c : all)
      if (!best || c.gain > best->gain ||
          (c.gain == best->gain && s.setupCost(c) < s.setupCost(*best)))
        best = &c;
    if (best && best->gain >= kMinGain) {
      if (m_verbose) {
        double acceptAll = -1;
        for (const auto& c : all)
          if (c.kind == Kind::AcceptAll)
            acceptAll = c.gain;
        if (acceptAll >= 0) {  // the proposal against the truth, and the dock's summary
          const auto& proposal = m_window.assist()->proposal();
          long in[4] = {0, 0, 0, 0}, un[4] = {0, 0, 0, 0};
          for (std::size_t i = 0; i < proposal.size(); ++i)
            for (uint32_t c = 1; c <= 3; ++c) {
              in[c] += proposal[i] == c && truth[i] == c;
              un[c] += proposal[i] == c || truth[i] == c;
            }
          std::fprintf(stderr, "  proposal IoU %.3f %.3f %.3f; %s\n",
                       double(in[1]) / std::max(1L, un[1]), double(in[2]) / std::max(1L, un[2]),
                       double(in[3]) / std::max(1L, un[3]),
                       m_window.assist()->summary().toStdString().c_str());
        }
        std::fprintf(stderr,
                     "  %s step %d: kind %d class %u gain %.4f (wrong %ld) r %d %+d; accept-all "
                     "%.4f\n",
                     id.c_str(), s.out.actions, int(best->kind), best->cls, best->gain,
                     s.wrongPoints(), m_window.view()->brushRadius(), best->radiusSteps, acceptAll);
      }
      s.perform(*best);
      if (m_verbose)
        std::fprintf(stderr, "    -> wrong %ld (path %zu, tool %d)\n", s.wrongPoints(),
                     best->path.size(), int(m_window.view()->tool()));
      triedCameras.clear();
      continue;
    }
    // Nothing on screen worth an action: the camera move that shows the most wrong points.
    int bestMove = -1;
    double bestWrong = -1;
    for (int k = 0; k < int(moves.size()); ++k) {
      if (std::find(triedCameras.begin(), triedCameras.end(), k) != triedCameras.end())
        continue;
      s.doCamera(moves[k], false);
      const double wrong = s.visibleWrong();
      if (wrong > bestWrong) {
        bestWrong = wrong;
        bestMove = k;
      }
    }
    if (bestMove < 0)
      break;  // every view tried since the last label change: stuck
    triedCameras.push_back(bestMove);
    s.doCamera(moves[bestMove], true);
  }
  if (m_verbose) {
    std::map<std::pair<uint32_t, uint32_t>, int> wrong;
    const auto& l = s.labels();
    for (std::size_t i = 0; i < l.size(); ++i)
      if (l[i] != truth[i])
        ++wrong[{truth[i], l[i]}];
    for (const auto& [k, n] : wrong)
      std::fprintf(stderr, "  left wrong: truth %u labelled %u: %d\n", k.first, k.second, n);
  }
  s.out.iouPepper = s.iou(core::kPepper);
  s.out.iouPeduncle = s.iou(core::kPeduncle);
  s.out.iouOther = s.iou(core::kOtherPlant);
  s.out.reached = s.reached();
  return s.out;
}

}  // namespace peduncle::bench

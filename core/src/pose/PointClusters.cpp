#include "PointClusters.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace peduncle::core {

namespace {

using Vec3 = Eigen::Vector3f;

void sortClusters(std::vector<std::vector<uint32_t>>& clusters, bool eachSorted = false) {
  if (!eachSorted)
    for (auto& c : clusters)
      std::sort(c.begin(), c.end());
  std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
}

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b)
      parent[std::max(a, b)] = std::min(a, b);
  }
};

/// Packed cell keys -> cell numbers, open addressing with linear probing.
class CellTable {
 public:
  explicit CellTable(std::size_t expected) {
    std::size_t cap = 16;
    while (cap < 2 * expected)
      cap *= 2;
    keys_.assign(cap, kEmpty);
    values_.assign(cap, 0);
    mask_ = cap - 1;
    while ((std::size_t{1} << (64 - shift_)) < cap)
      --shift_;
  }
  /// The cell's number, inserting it as `next` when it is new.
  uint32_t insert(uint64_t key, uint32_t next, bool& inserted) {
    std::size_t h = slot(key);
    while (keys_[h] != kEmpty && keys_[h] != key)
      h = (h + 1) & mask_;
    inserted = keys_[h] == kEmpty;
    if (inserted) {
      keys_[h] = key;
      values_[h] = next;
    }
    return values_[h];
  }
  /// The cell's number, or -1.
  int64_t find(uint64_t key) const {
    std::size_t h = slot(key);
    while (keys_[h] != kEmpty) {
      if (keys_[h] == key)
        return values_[h];
      h = (h + 1) & mask_;
    }
    return -1;
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  std::size_t slot(uint64_t key) const {
    // Fibonacci hashing: the product's top bits depend on all of the key's bits.
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  std::size_t mask_ = 0;
  int shift_ = 63;
};

constexpr int kBits = 21;
constexpr int kPad = 1;  // room for the +-1 neighbour offsets
constexpr int64_t kMaxCell = (int64_t{1} << kBits) - 2 * kPad - 1;

uint64_t pack(int64_t x, int64_t y, int64_t z) {
  return (static_cast<uint64_t>(x) << (2 * kBits)) | (static_cast<uint64_t>(y) << kBits) |
         static_cast<uint64_t>(z);
}

}  // namespace

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Vec3>& all,
                                          const std::vector<uint32_t>& indices) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const Vec3& p = all[indices[i]];
    (*cloud)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  return cloud;
}

namespace {

/// The points `all[indices[k]]` sorted into cells one tolerance wide (points closer than the
/// tolerance are in the same or neighbouring cells): a number per occupied cell, its integer
/// coordinates, and its points contiguous by slot, with their positions copied beside them.
class CellGrid {
 public:
  CellGrid(const std::vector<Vec3>& all, const std::vector<uint32_t>& indices, float cell)
      : table_(indices.size()) {
    Vec3 lo = all[indices[0]];
    Vec3 hi = lo;
    for (uint32_t i : indices) {
      lo = lo.cwiseMin(all[i]);
      hi = hi.cwiseMax(all[i]);
    }
    if (!lo.allFinite() || !hi.allFinite() || ((hi - lo) / cell).maxCoeff() >= float(kMaxCell))
      return;  // too many cells for the packed keys
    ok_ = true;
    lo_ = lo;
    cell_ = cell;
    const std::size_t n = indices.size();
    std::vector<uint32_t> cellOf(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 q = (all[indices[k]] - lo) / cell;
      const Eigen::Vector3i c(static_cast<int>(q.x()) + kPad, static_cast<int>(q.y()) + kPad,
                              static_cast<int>(q.z()) + kPad);
      bool inserted = false;
      cellOf[k] =
          table_.insert(pack(c.x(), c.y(), c.z()), static_cast<uint32_t>(coords_.size()), inserted);
      if (inserted)
        coords_.push_back(c);
    }
    start_.assign(coords_.size() + 1, 0);
    for (uint32_t c : cellOf)
      ++start_[c + 1];
    for (std::size_t c = 0; c < coords_.size(); ++c)
      start_[c + 1] += start_[c];
    member_.resize(n);
    pos_.resize(n);
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) {
      const uint32_t slot = fill[cellOf[k]]++;
      member_[slot] = static_cast<uint32_t>(k);
      pos_[slot] = all[indices[k]];
    }
  }

  bool ok() const { return ok_; }
  std::size_t cells() const { return coords_.size(); }
  uint32_t begin(std::size_t c) const { return start_[c]; }
  uint32_t end(std::size_t c) const { return start_[c + 1]; }
  uint32_t member(uint32_t slot) const { return member_[slot]; }
  const Vec3& pos(uint32_t slot) const { return pos_[slot]; }

  /// The slot ranges of cell `a`'s 13 forward neighbour cells (each unordered pair of
  /// neighbouring cells once) that are occupied.
  void forwardNeighbours(std::size_t a, std::vector<std::pair<uint32_t, uint32_t>>& ranges,
                         std::vector<uint32_t>* cells = nullptr) const {
    const Eigen::Vector3i& ca = coords_[a];
    ranges.clear();
    if (cells)
      cells->clear();
    for (int dx = 0; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0)))
            continue;
          const int64_t b = table_.find(pack(ca.x() + dx, ca.y() + dy, ca.z() + dz));
          if (b >= 0) {
            ranges.emplace_back(start_[static_cast<std::size_t>(b)],
                                start_[static_cast<std::size_t>(b) + 1]);
            if (cells)
              cells->push_back(static_cast<uint32_t>(b));
          }
        }
  }

  /// Calls `visit(slot)` for the points of the 27 cells around the one `q` falls in.
  template <class Visit>
  void forEachNear(const Vec3& q, Visit&& visit) const {
    const Vec3 f = (q - lo_) / cell_;
    if (!f.allFinite() || f.minCoeff() < -2.0f || f.maxCoeff() > float(kMaxCell) + 1.0f)
      return;  // no point of the grid within one cell of q
    const Eigen::Vector3i c(static_cast<int>(std::floor(f.x())) + kPad,
                            static_cast<int>(std::floor(f.y())) + kPad,
                            static_cast<int>(std::floor(f.z())) + kPad);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3i b = c + Eigen::Vector3i(dx, dy, dz);
          if (b.minCoeff() < 0)
            continue;
          const int64_t cellNo = table_.find(pack(b.x(), b.y(), b.z()));
          if (cellNo < 0)
            continue;
          for (uint32_t s = start_[static_cast<std::size_t>(cellNo)];
               s < start_[static_cast<std::size_t>(cellNo) + 1]; ++s)
            visit(s);
        }
  }

  /// Calls `linked(i, j, d2)` once for every pair of slots i < j (within a cell) or i in a cell
  /// and j in a forward neighbour whose points are d2 <= `tol2` apart (squared).
  template <class Linked>
  void forEachPair(float tol2, Linked&& linked) const {
    std::vector<std::pair<uint32_t, uint32_t>> ranges;
    for (std::size_t a = 0; a < cells(); ++a) {
      forwardNeighbours(a, ranges);
      for (uint32_t i = begin(a); i < end(a); ++i) {
        const Vec3& p = pos_[i];
        for (uint32_t j = i + 1; j < end(a); ++j)
          if (const float d2 = (pos_[j] - p).squaredNorm(); d2 <= tol2)
            linked(i, j, d2);
        for (const auto& [b0, b1] : ranges)
          for (uint32_t j = b0; j < b1; ++j)
            if (const float d2 = (pos_[j] - p).squaredNorm(); d2 <= tol2)
              linked(i, j, d2);
      }
    }
  }

 private:
  CellTable table_;
  bool ok_ = false;
  std::vector<Eigen::Vector3i> coords_;
  std::vector<uint32_t> start_, member_;
  std::vector<Vec3> pos_;
  Vec3 lo_ = Vec3::Zero();
  float cell_ = 1;
};

}  // namespace

std::vector<std::vector<uint32_t>> euclideanClustersKdTree(const std::vector<Vec3>& all,
                                                           const std::vector<uint32_t>& indices,
                                                           float tolerance, std::size_t minSize) {
  std::vector<std::vector<uint32_t>> out;
  if (indices.empty() || indices.size() < minSize)
    return out;
  const auto cloud = toPcl(all, indices);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<uint8_t> done(indices.size(), 0);
  std::vector<int> nbr;
  std::vector<float> nbrD;
  for (std::size_t s = 0; s < indices.size(); ++s) {
    if (done[s])
      continue;
    std::vector<uint32_t> cluster;
    std::vector<std::size_t> stack{s};
    done[s] = 1;
    while (!stack.empty()) {
      const std::size_t cur = stack.back();
      stack.pop_back();
      cluster.push_back(indices[cur]);
      tree.radiusSearch((*cloud)[cur], tolerance, nbr, nbrD);
      for (int m : nbr)
        if (!done[static_cast<std::size_t>(m)]) {
          done[static_cast<std::size_t>(m)] = 1;
          stack.push_back(static_cast<std::size_t>(m));
        }
    }
    if (cluster.size() >= std::max<std::size_t>(minSize, 1))
      out.push_back(std::move(cluster));
  }
  sortClusters(out);
  return out;
}

std::vector<std::vector<uint32_t>> euclideanClusters(const std::vector<Vec3>& all,
                                                     const std::vector<uint32_t>& indices,
                                                     float tolerance, std::size_t minSize) {
  std::vector<std::vector<uint32_t>> out;
  if (indices.empty() || indices.size() < minSize || !(tolerance > 0))
    return out;
  const CellGrid grid(all, indices, tolerance);
  if (!grid.ok())
    return euclideanClustersKdTree(all, indices, tolerance, minSize);
  const std::size_t n = indices.size();
  const float tol2 = tolerance * tolerance;
  UnionFind sets(n);
  // The pairs within each cell first; then, between two neighbouring cells whose points are
  // each one set already, one linked pair is all that can matter (and none when the two are
  // one set by now): on a dense surface most neighbouring cells are such pairs, so most of the
  // pairwise checks are skipped and the clusters are those of every pair.
  // Within a cell, a point within the tolerance of the cell's first point is linked to it and
  // needs no other check (any point linked to it is either linked to the first point too, or
  // checks every point of the cell itself).
  std::vector<uint8_t> whole(grid.cells(), 1);
  std::vector<uint32_t> far;
  for (std::size_t a = 0; a < grid.cells(); ++a) {
    const uint32_t hub = grid.begin(a);
    far.clear();
    for (uint32_t i = hub + 1; i < grid.end(a); ++i) {
      if ((grid.pos(i) - grid.pos(hub)).squaredNorm() <= tol2)
        sets.unite(hub, i);
      else
        far.push_back(i);
    }
    for (uint32_t i : far)
      for (uint32_t j = hub + 1; j < grid.end(a); ++j)
        if (j != i && (grid.pos(j) - grid.pos(i)).squaredNorm() <= tol2)
          sets.unite(i, j);
    const uint32_t root = sets.find(grid.begin(a));
    for (uint32_t i = grid.begin(a) + 1; i < grid.end(a) && whole[a]; ++i)
      whole[a] = sets.find(i) == root;
  }
  std::vector<std::pair<uint32_t, uint32_t>> ranges;
  std::vector<uint32_t> cells;
  for (std::size_t a = 0; a < grid.cells(); ++a) {
    grid.forwardNeighbours(a, ranges, &cells);
    for (std::size_t r = 0; r < ranges.size(); ++r) {
      const auto [b0, b1] = ranges[r];
      const bool once = whole[a] && whole[cells[r]];
      if (once && sets.find(grid.begin(a)) == sets.find(b0))
        continue;
      bool linked = false;
      for (uint32_t i = grid.begin(a); i < grid.end(a) && !(once && linked); ++i)
        for (uint32_t j = b0; j < b1; ++j)
          if ((grid.pos(j) - grid.pos(i)).squaredNorm() <= tol2) {
            sets.unite(i, j);
            linked = true;
            if (once)
              break;
          }
    }
  }

  // The clusters in the order of the points (so each comes out ascending when `indices` is).
  std::vector<uint32_t> slotOf(n);
  for (uint32_t slot = 0; slot < n; ++slot)
    slotOf[grid.member(slot)] = slot;
  std::vector<int64_t> clusterOfRoot(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const uint32_t root = sets.find(slotOf[k]);
    if (clusterOfRoot[root] < 0) {
      clusterOfRoot[root] = static_cast<int64_t>(out.size());
      out.emplace_back();
    }
    out[static_cast<std::size_t>(clusterOfRoot[root])].push_back(indices[k]);
  }
  const std::size_t keep = std::max<std::size_t>(minSize, 1);
  out.erase(std::remove_if(out.begin(), out.end(), [&](const auto& c) { return c.size() < keep; }),
            out.end());
  sortClusters(out, std::is_sorted(indices.begin(), indices.end()));
  return out;
}

NeighbourGraph neighbourGraph(const std::vector<Vec3>& all, const std::vector<uint32_t>& indices,
                              float tolerance) {
  NeighbourGraph g;
  const std::size_t n = indices.size();
  g.start.assign(n + 1, 0);
  if (n == 0 || !(tolerance > 0))
    return g;
  const CellGrid grid(all, indices, tolerance);
  if (grid.ok()) {  // two passes over the pairs: the degrees, then the lists
    const float tol2 = tolerance * tolerance;
    grid.forEachPair(tol2, [&](uint32_t i, uint32_t j, float) {
      ++g.start[grid.member(i) + 1];
      ++g.start[grid.member(j) + 1];
    });
    for (std::size_t k = 0; k < n; ++k)
      g.start[k + 1] += g.start[k];
    g.next.resize(g.start[n]);
    g.length.resize(g.start[n]);
    std::vector<uint32_t> fill(g.start.begin(), g.start.end() - 1);
    grid.forEachPair(tol2, [&](uint32_t i, uint32_t j, float d2) {
      const uint32_t a = grid.member(i), b = grid.member(j);
      const float length = std::sqrt(d2);
      g.next[fill[a]] = b;
      g.length[fill[a]++] = length;
      g.next[fill[b]] = a;
      g.length[fill[b]++] = length;
    });
    return g;
  }
  // Too wide for the grid: a kd-tree.
  const auto cloud = toPcl(all, indices);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> nbr;
  std::vector<float> nbrD;
  for (std::size_t k = 0; k < n; ++k) {
    tree.radiusSearch((*cloud)[k], tolerance, nbr, nbrD);
    for (std::size_t r = 0; r < nbr.size(); ++r)
      if (static_cast<std::size_t>(nbr[r]) != k) {
        g.next.push_back(static_cast<uint32_t>(nbr[r]));
        g.length.push_back(std::sqrt(nbrD[r]));
      }
    g.start[k + 1] = static_cast<uint32_t>(g.next.size());
  }
  return g;
}

struct PointsNear::Grid {
  CellGrid cells;
};

PointsNear::PointsNear(const std::vector<Vec3>& all, const std::vector<uint32_t>& indices,
                       float radius)
    : all_(&all), indices_(&indices), radius_(radius) {
  if (!indices.empty() && radius > 0)
    grid_ = std::make_unique<Grid>(Grid{CellGrid(all, indices, radius)});
}

PointsNear::~PointsNear() = default;
PointsNear::PointsNear(PointsNear&&) noexcept = default;
PointsNear& PointsNear::operator=(PointsNear&&) noexcept = default;

std::vector<uint32_t> PointsNear::within(const Vec3& q) const {
  std::vector<uint32_t> out;
  if (!grid_)
    return out;
  const float r2 = radius_ * radius_;
  const CellGrid& grid = grid_->cells;
  if (grid.ok()) {
    grid.forEachNear(q, [&](uint32_t slot) {
      if ((grid.pos(slot) - q).squaredNorm() < r2)
        out.push_back(grid.member(slot));
    });
    std::sort(out.begin(), out.end());
    return out;
  }
  for (std::size_t k = 0; k < indices_->size(); ++k)  // too wide for the grid: every point
    if (((*all_)[(*indices_)[k]] - q).squaredNorm() < r2)
      out.push_back(static_cast<uint32_t>(k));
  return out;
}

}  // namespace peduncle::core

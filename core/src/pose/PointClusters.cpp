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

/// Each cluster ascending (unless `eachSorted` says they are), then the clusters in `order`.
/// Clusters made in the order of their first point of sorted indices are in ByFirstPoint
/// order already (`inPointOrder`).
void sortClusters(std::vector<std::vector<uint32_t>>& clusters, ClusterOrder order,
                  bool eachSorted = false, bool inPointOrder = false) {
  if (!eachSorted)
    for (auto& c : clusters)
      std::sort(c.begin(), c.end());
  if (order == ClusterOrder::LargestFirst)
    std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
      return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
  else if (!inPointOrder)
    std::sort(clusters.begin(), clusters.end(),
              [](const auto& a, const auto& b) { return a.front() < b.front(); });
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

/// No grid spans more cells than this along an axis (its cell numbers stay in 63 bits).
constexpr int64_t kMaxCells = int64_t{1} << 20;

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
/// tolerance are in the same or neighbouring cells). The occupied cells are numbered in the
/// order of their coordinates (x, then y, then z), their points contiguous by slot with their
/// positions copied beside them: finding a cell's neighbours walks the sorted cell keys
/// forwards (no hashing, memory read in order), which on a dense surface is most of the work.
class CellGrid {
 public:
  CellGrid(const std::vector<Vec3>& all, const std::vector<uint32_t>& indices, float cell) {
    Vec3 lo = all[indices[0]];
    Vec3 hi = lo;
    for (uint32_t i : indices) {
      lo = lo.cwiseMin(all[i]);
      hi = hi.cwiseMax(all[i]);
    }
    if (!lo.allFinite() || !hi.allFinite() || ((hi - lo) / cell).maxCoeff() >= float(kMaxCells))
      return;  // too many cells for 63-bit cell keys
    ok_ = true;
    lo_ = lo;
    cell_ = cell;
    const Vec3 span = (hi - lo) / cell;
    for (int d = 0; d < 3; ++d)
      size_[d] = static_cast<int64_t>(span[d]) + 1;
    const std::size_t n = indices.size();
    std::vector<Keyed> keyed(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 q = (all[indices[k]] - lo) / cell;
      int64_t c[3];
      for (int d = 0; d < 3; ++d)
        c[d] = std::min(static_cast<int64_t>(q[d]), size_[d] - 1);
      keyed[k] = {key(c[0], c[1], c[2]), static_cast<uint32_t>(k)};
    }
    sortByKey(keyed);
    member_.resize(n);
    pos_.resize(n);
    keys_.reserve(n);
    start_.reserve(n + 1);
    for (std::size_t s = 0; s < n; ++s) {
      if (s == 0 || keyed[s].key != keyed[s - 1].key) {
        keys_.push_back(keyed[s].key);
        start_.push_back(static_cast<uint32_t>(s));
      }
      member_[s] = keyed[s].k;
      pos_[s] = all[indices[keyed[s].k]];
    }
    start_.push_back(static_cast<uint32_t>(n));
  }

  bool ok() const { return ok_; }
  std::size_t cells() const { return keys_.size(); }
  uint32_t begin(std::size_t c) const { return start_[c]; }
  uint32_t end(std::size_t c) const { return start_[c + 1]; }
  uint32_t member(uint32_t slot) const { return member_[slot]; }
  const Vec3& pos(uint32_t slot) const { return pos_[slot]; }

  /// Where forwardNeighbours has got to in each of the rows of cells it reads.
  struct Sweep {
    std::size_t at[5] = {0, 0, 0, 0, 0};
  };

  /// The occupied ones of cell `a`'s 13 forward neighbour cells (each unordered pair of
  /// neighbouring cells once). Successive calls with one Sweep must come in increasing `a`.
  void forwardNeighbours(std::size_t a, Sweep& sweep, std::vector<uint32_t>& cells) const {
    // The forward neighbours lie in five rows of cells along z: (x, y) itself above z, and
    // (x, y + 1), (x + 1, y - 1), (x + 1, y), (x + 1, y + 1) from z - 1 to z + 1.
    static constexpr int kRow[5][2] = {{0, 0}, {0, 1}, {1, -1}, {1, 0}, {1, 1}};
    cells.clear();
    const uint64_t k = keys_[a];
    const auto z = static_cast<int64_t>(k % static_cast<uint64_t>(size_[2]));
    const auto xy = static_cast<int64_t>(k / static_cast<uint64_t>(size_[2]));
    const int64_t x = xy / size_[1], y = xy % size_[1];
    for (int r = 0; r < 5; ++r) {
      const int64_t bx = x + kRow[r][0], by = y + kRow[r][1];
      if (bx >= size_[0] || by < 0 || by >= size_[1])
        continue;
      const int64_t z0 = r == 0 ? z + 1 : std::max<int64_t>(z - 1, 0);
      const int64_t z1 = std::min(z + 1, size_[2] - 1);
      if (z0 > z1)
        continue;
      // The low end only grows with `a` (by z, its row or its plane), so the row's cursor
      // moves forwards only.
      const uint64_t low = key(bx, by, z0), high = key(bx, by, z1);
      std::size_t& c = sweep.at[r];
      while (c < keys_.size() && keys_[c] < low)
        ++c;
      for (std::size_t b = c; b < keys_.size() && keys_[b] <= high; ++b)
        cells.push_back(static_cast<uint32_t>(b));
    }
  }

  /// Calls `visit(slot)` for the points of the cells within `reach` cells of the one `q` falls
  /// in (along each axis).
  template <class Visit>
  void forEachNear(const Vec3& q, int reach, Visit&& visit) const {
    const Vec3 f = (q - lo_) / cell_;
    const auto m = static_cast<float>(reach);
    if (!f.allFinite() || f.minCoeff() < -m - 1.0f || f.maxCoeff() > float(kMaxCells) + m)
      return;  // no point of the grid within reach of q
    int64_t c[3];
    for (int d = 0; d < 3; ++d)
      c[d] = static_cast<int64_t>(std::floor(f[d]));
    const int64_t z0 = std::max<int64_t>(c[2] - reach, 0);
    const int64_t z1 = std::min(c[2] + reach, size_[2] - 1);
    if (z0 > z1)
      return;
    for (int64_t x = c[0] - reach; x <= c[0] + reach; ++x)
      for (int64_t y = c[1] - reach; y <= c[1] + reach; ++y) {
        if (x < 0 || x >= size_[0] || y < 0 || y >= size_[1])
          continue;
        const uint64_t high = key(x, y, z1);
        for (auto b = std::lower_bound(keys_.begin(), keys_.end(), key(x, y, z0));
             b != keys_.end() && *b <= high; ++b) {
          const auto cellNo = static_cast<std::size_t>(b - keys_.begin());
          for (uint32_t s = start_[cellNo]; s < start_[cellNo + 1]; ++s)
            visit(s);
        }
      }
  }

  /// Calls `linked(i, j, d2)` once for every pair of slots i < j (within a cell) or i in a cell
  /// and j in a forward neighbour whose points are d2 <= `tol2` apart (squared).
  template <class Linked>
  void forEachPair(float tol2, Linked&& linked) const {
    Sweep sweep;
    std::vector<uint32_t> near;
    for (std::size_t a = 0; a < cells(); ++a) {
      forwardNeighbours(a, sweep, near);
      for (uint32_t i = begin(a); i < end(a); ++i) {
        const Vec3& p = pos_[i];
        for (uint32_t j = i + 1; j < end(a); ++j)
          if (const float d2 = (pos_[j] - p).squaredNorm(); d2 <= tol2)
            linked(i, j, d2);
        for (uint32_t b : near)
          for (uint32_t j = begin(b); j < end(b); ++j)
            if (const float d2 = (pos_[j] - p).squaredNorm(); d2 <= tol2)
              linked(i, j, d2);
      }
    }
  }

 private:
  struct Keyed {
    uint64_t key;
    uint32_t k;
  };
  uint64_t key(int64_t x, int64_t y, int64_t z) const {
    return static_cast<uint64_t>((x * size_[1] + y) * size_[2] + z);
  }
  /// By key, then by k (the order they come in): a radix sort over the bits the keys use
  /// (stable), in as few passes as digits of at most 12 bits allow (4,096 counters: they stay
  /// in L1), 8 for a few points (so the counters do not outnumber them).
  void sortByKey(std::vector<Keyed>& keyed) const {
    const uint64_t top = key(size_[0] - 1, size_[1] - 1, size_[2] - 1);
    int bits = 0;
    while (bits < 64 && (top >> bits) != 0)
      ++bits;
    const int widest = keyed.size() < 4096 ? 8 : 12;
    const int passes = std::max(1, (bits + widest - 1) / widest);
    const int digit = (bits + passes - 1) / passes;
    std::vector<Keyed> other(keyed.size());
    std::vector<uint32_t> count(std::size_t{1} << digit);
    for (int shift = 0; shift < bits; shift += digit) {
      std::fill(count.begin(), count.end(), 0u);
      const uint64_t mask = (uint64_t{1} << digit) - 1;
      for (const Keyed& e : keyed)
        ++count[(e.key >> shift) & mask];
      uint32_t sum = 0;
      for (uint32_t& c : count) {
        const uint32_t here = c;
        c = sum;
        sum += here;
      }
      for (const Keyed& e : keyed)
        other[count[(e.key >> shift) & mask]++] = e;
      keyed.swap(other);
    }
  }

  bool ok_ = false;
  int64_t size_[3] = {1, 1, 1};
  std::vector<uint64_t> keys_;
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
  sortClusters(out, ClusterOrder::LargestFirst);
  return out;
}

std::vector<std::vector<uint32_t>> euclideanClusters(const std::vector<Vec3>& all,
                                                     const std::vector<uint32_t>& indices,
                                                     float tolerance, std::size_t minSize,
                                                     ClusterOrder order) {
  std::vector<std::vector<uint32_t>> out;
  if (indices.empty() || indices.size() < minSize || !(tolerance > 0))
    return out;
  const CellGrid grid(all, indices, tolerance);
  if (!grid.ok()) {
    out = euclideanClustersKdTree(all, indices, tolerance, minSize);
    sortClusters(out, order, true);
    return out;
  }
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

  CellGrid::Sweep sweep;
  std::vector<uint32_t> cells;
  for (std::size_t a = 0; a < grid.cells(); ++a) {
    grid.forwardNeighbours(a, sweep, cells);
    for (uint32_t cell : cells) {
      const uint32_t b0 = grid.begin(cell), b1 = grid.end(cell);
      const bool once = whole[a] && whole[cell];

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
  const bool sorted = std::is_sorted(indices.begin(), indices.end());
  sortClusters(out, order, sorted, sorted);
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
  if (grid.ok()) {  // one pass over the pairs, then the lists by counting
    const float tol2 = tolerance * tolerance;
    struct Edge {
      uint32_t a, b;
      float length;
    };
    std::vector<Edge> edges;
    edges.reserve(8 * n);
    grid.forEachPair(tol2, [&](uint32_t i, uint32_t j, float d2) {
      const uint32_t a = grid.member(i), b = grid.member(j);
      edges.push_back({a, b, std::sqrt(d2)});
      ++g.start[a + 1];
      ++g.start[b + 1];
    });
    for (std::size_t k = 0; k < n; ++k)
      g.start[k + 1] += g.start[k];
    g.next.resize(g.start[n]);
    g.length.resize(g.start[n]);
    std::vector<uint32_t> fill(g.start.begin(), g.start.end() - 1);
    for (const Edge& e : edges) {
      g.next[fill[e.a]] = e.b;
      g.length[fill[e.a]++] = e.length;
      g.next[fill[e.b]] = e.a;
      g.length[fill[e.b]++] = e.length;
    }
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

/// PointsNear's cells are half its radius wide: a query reads a cube 2.5 radii wide where
/// cells a radius wide make it 3 (1.7 times the points to check; a third of the radius was
/// slower again on the bench frame, more rows to look up than points saved).
constexpr int kNearSplit = 2;

struct PointsNear::Grid {
  CellGrid cells;
  /// When the points span too many cells: a kd-tree over them (the grid's own fallback).
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

PointsNear::PointsNear(const std::vector<Vec3>& all, const std::vector<uint32_t>& indices,
                       float radius)
    : all_(&all), indices_(&indices), radius_(radius) {
  if (indices.empty() || !(radius > 0))
    return;
  grid_ = std::make_unique<Grid>(Grid{CellGrid(all, indices, radius / kNearSplit), {}});
  if (!grid_->cells.ok())
    grid_->tree.setInputCloud(toPcl(all, indices));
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
    grid.forEachNear(q, kNearSplit, [&](uint32_t slot) {
      if ((grid.pos(slot) - q).squaredNorm() < r2)
        out.push_back(grid.member(slot));
    });
    std::sort(out.begin(), out.end());
    return out;
  }
  if (!q.allFinite())
    return out;
  // Too wide for the grid: the kd-tree, searched a little wider and held to the same test.
  std::vector<int> found;
  std::vector<float> d2;
  grid_->tree.radiusSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1.001 * radius_, found, d2);
  for (int k : found)
    if (((*all_)[(*indices_)[static_cast<std::size_t>(k)]] - q).squaredNorm() < r2)
      out.push_back(static_cast<uint32_t>(k));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace peduncle::core

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The voxel grid every stage works on (SPEC §1.3): one cell key, the grid of
// a cloud with the map back to its input points, and the one neighbour index
// over a set of its voxels. Templated on the cloud type: anything with size()
// and operator[] giving points with x, y, z (a pcl::PointCloud<PointT>, a
// std::vector of such points); no PCL header. Non-finite points are skipped in
// place: the cloud is never copied.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

namespace finst {

/// The 64-bit key of an integer voxel cell, in the order the voxel grid sorts
/// its voxels by: 21 bits per axis (z, y, x from the top), each offset by 2^20.
/// Cells within ±2^20 of the origin have distinct keys.
inline std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto b = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffff; };
  return (b(z) << 42) | (b(y) << 21) | b(x);
}
inline std::uint64_t cell_key(const Eigen::Vector3i& c) { return cell_key(c.x(), c.y(), c.z()); }

/// The cell of a key made by cell_key.
inline Eigen::Vector3i cell_of_key(std::uint64_t key) {
  const auto axis = [&](int at) { return static_cast<int>(static_cast<std::int64_t>((key >> at) & 0x1fffff) - (1 << 20)); };
  return Eigen::Vector3i(axis(0), axis(21), axis(42));
}

/// The variance a voxel grid adds to a Gaussian of voxel centroids: that of a
/// uniform distribution over one voxel's width, leaf²/12 per axis (SPEC §2).
/// Every Gaussian and GMM fitted to voxels is regularized by it. The leaf is
/// taken as the decimal it was written as (the shortest that reads back to
/// the same float): 0.01f holds 0.00999999977648, whose square differs from
/// 10 mm's 1e-4 in the eighth digit — a difference that means nothing for
/// the grid, but that EM's iterations amplify into different object models.
inline double voxel_variance(float leaf) {
  char text[32];
  const auto written = std::to_chars(text, text + sizeof text, leaf);
  double l = static_cast<double>(leaf);
  if (written.ec == std::errc()) std::from_chars(text, written.ptr, l);
  return l * l / 12.0;
}

namespace detail {
template <typename P>
bool finite_xyz(const P& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

/// floor(v) for finite |v| < 2^31, without a libm call (baseline x86-64 has
/// no floor instruction); exactly std::floor in that range.
inline float fast_floor(float v) {
  const float t = static_cast<float>(static_cast<std::int64_t>(v));
  return t > v ? t - 1.0f : t;
}

/// An open-addressing hash table from cell keys to ids (linear probing,
/// multiplicative hash), at most half full, grown by doubling. clear()
/// empties only the slots used, so one table serves frame after frame.
class CellTable {
 public:
  explicit CellTable(std::size_t min_capacity = 1 << 12) { reserve(min_capacity); }

  /// The id of `key`, or −1.
  int find(std::uint64_t key) const {
    const Slot& s = slots_[slot_of(key)];
    return s.key == kEmpty ? -1 : s.id;
  }
  /// The id of `key`; `id_if_new` when the key was not there (it is added).
  int insert(std::uint64_t key, int id_if_new) {
    std::size_t slot = slot_of(key);
    if (slots_[slot].key != kEmpty) return slots_[slot].id;
    slots_[slot] = {key, id_if_new};
    used_.push_back(slot);
    if (2 * used_.size() > slots_.size()) grow();
    return id_if_new;
  }
  std::size_t size() const { return used_.size(); }
  void clear() {
    for (const std::size_t slot : used_) slots_[slot].key = kEmpty;
    used_.clear();
  }
  /// At least `capacity` slots (a power of two); drops the contents.
  void reserve(std::size_t capacity) {
    std::size_t cap = 16;
    while (cap < capacity) cap <<= 1;
    if (cap == slots_.size()) return clear();
    slots_.assign(cap, {kEmpty, 0});
    used_.clear();
    shift_ = 64;
    for (std::size_t c = cap; c > 1; c >>= 1) --shift_;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  struct Slot {
    std::uint64_t key;
    int id;
  };
  std::size_t slot_of(std::uint64_t key) const {
    std::size_t slot = static_cast<std::size_t>((key * 0x9e3779b97f4a7c15ull) >> shift_);
    while (slots_[slot].key != kEmpty && slots_[slot].key != key) slot = (slot + 1) & (slots_.size() - 1);
    return slot;
  }
  void grow() {
    std::vector<std::pair<std::uint64_t, int>> held;
    held.reserve(used_.size());
    for (const std::size_t slot : used_) held.emplace_back(slots_[slot].key, slots_[slot].id);
    reserve(2 * slots_.size());
    for (const auto& [k, id] : held) insert(k, id);
  }
  std::vector<Slot> slots_;
  std::vector<std::size_t> used_;
  int shift_ = 64;
};

/// Reusable buffers of voxelize(): keep one per stream so that a frame's voxel
/// grid allocates no hash table.
struct VoxelScratch {
  CellTable table;  ///< empty between calls
  /// A dense voxel id per cell of the workspace's bounding box of cells (all
  /// −1 between calls; at most kMaxDenseCells): where the points are known to
  /// lie in a small box, a cell's voxel is one load from it, with the
  /// locality of the image, instead of a hash probe.
  std::vector<int> dense;
  std::vector<std::size_t> dense_used;
  std::vector<std::uint64_t> voxel_keys;
  std::vector<int> point_voxel;
  struct Sum {
    float x, y, z;
    int n;
  };
  std::vector<Sum> sums;  ///< per voxel: its points' coordinate sums and count (one cache line access)
  void clear_tables() {
    table.clear();
    for (const std::size_t cell : dense_used) dense[cell] = -1;
    dense_used.clear();
  }
};
}  // namespace detail

/// A voxel grid of the selected points: one centroid per occupied voxel and,
/// for every voxelized input point, the voxel it fell into — the map that
/// takes a voxel's label back to every input point.
struct VoxelGrid {
  float leaf = 0.01f;
  std::vector<Eigen::Vector3f> centroids;
  std::vector<Eigen::Vector3i> cells;  ///< integer voxel coordinates floor(p / leaf)
  std::vector<int> counts;             ///< points per voxel
  std::vector<int> points;             ///< the input indices voxelized, as given
  std::vector<int> voxel_of;           ///< per entry of `points`: its voxel
  std::size_t size() const { return centroids.size(); }
  std::size_t count(std::size_t v) const { return static_cast<std::size_t>(counts[v]); }
  /// The centroids of the voxels `voxels`, in that order.
  std::vector<Eigen::Vector3f> centroids_of(const std::vector<int>& voxels) const {
    std::vector<Eigen::Vector3f> out;
    out.reserve(voxels.size());
    for (const int v : voxels) out.push_back(centroids[static_cast<std::size_t>(v)]);
    return out;
  }
  /// Per part, the input indices of the voxels `part_of(v)` gives it (a
  /// part below `parts`, or −1: none), in input order.
  template <typename PartOf>
  std::vector<std::vector<int>> points_of_parts(PartOf&& part_of, std::size_t parts) const {
    std::vector<std::vector<int>> out(parts);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const int q = part_of(static_cast<std::size_t>(voxel_of[k]));
      if (q >= 0) out[static_cast<std::size_t>(q)].push_back(points[k]);
    }
    return out;
  }
  /// Per voxel, its input indices in input order (built on demand).
  std::vector<std::vector<int>> members() const {
    std::vector<std::vector<int>> m(size());
    for (std::size_t k = 0; k < points.size(); ++k) m[static_cast<std::size_t>(voxel_of[k])].push_back(points[k]);
    return m;
  }
  /// Per input point of a cloud of `n` points, its voxel, or −1.
  std::vector<int> voxel_of_points(std::size_t n) const {
    std::vector<int> out(n, -1);
    for (std::size_t k = 0; k < points.size(); ++k) out[static_cast<std::size_t>(points[k])] = voxel_of[k];
    return out;
  }
};

/// The neighbour index over a set of a grid's voxels: which of them lie in a
/// cell, and in the cube of cells around one. The one place cells are looked
/// up by their neighbours (band recovery, leftover voxels, fragments).
class VoxelNeighbours {
 public:
  /// The voxels v of `grid` for which `include(v)` holds.
  template <typename Include>
  VoxelNeighbours(const VoxelGrid& grid, Include&& include) {
    std::vector<int> chosen;
    for (std::size_t v = 0; v < grid.size(); ++v)
      if (include(v)) chosen.push_back(static_cast<int>(v));
    build(grid, chosen);
  }
  /// The voxels of the list `voxels` for which `include(v)` holds.
  template <typename Include>
  VoxelNeighbours(const VoxelGrid& grid, const std::vector<int>& voxels, Include&& include) {
    std::vector<int> chosen;
    for (const int v : voxels)
      if (include(static_cast<std::size_t>(v))) chosen.push_back(v);
    build(grid, chosen);
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  /// The indexed voxel in `cell`, or −1.
  int at(const Eigen::Vector3i& cell) const {
    if (!dense_.empty()) {
      const Eigen::Vector3i c = cell - lo_;
      if ((c.array() < 0).any() || (c.array() >= extent_).any()) return -1;
      return dense_[static_cast<std::size_t>((c.z() * extent_.y() + c.y()) * extent_.x() + c.x())];
    }
    return table_.find(cell_key(cell));
  }
  /// Calls `visit(v)` for every indexed voxel v in the cube of cells within
  /// `reach` of `cell` on every axis (z, then y, then x outermost first).
  template <typename Visit>
  void for_each_neighbour(const Eigen::Vector3i& cell, int reach, Visit&& visit) const {
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const int u = at(cell + Eigen::Vector3i(dx, dy, dz));
          if (u >= 0) visit(u);
        }
  }
  /// Whether an indexed voxel lies within `reach` cells of `cell`.
  bool any_neighbour(const Eigen::Vector3i& cell, int reach) const {
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx)
          if (at(cell + Eigen::Vector3i(dx, dy, dz)) >= 0) return true;
    return false;
  }

 private:
  /// Boxes of at most this many cells are indexed densely (one load per
  /// look-up, 8 MB at most); larger ones through the hash table. (Dense
  /// boxes as sparse as 1 voxel in 64 cells still beat the hash table per
  /// frame of the convex front end: measured.)
  static constexpr std::int64_t kMaxDenseCells = std::int64_t{1} << 21;
  void build(const VoxelGrid& grid, const std::vector<int>& chosen) {
    size_ = chosen.size();
    if (chosen.empty()) return;
    Eigen::Vector3i lo = grid.cells[static_cast<std::size_t>(chosen.front())], hi = lo;
    for (const int v : chosen) {
      lo = lo.cwiseMin(grid.cells[static_cast<std::size_t>(v)]);
      hi = hi.cwiseMax(grid.cells[static_cast<std::size_t>(v)]);
    }
    const Eigen::Array<std::int64_t, 3, 1> extent = (hi - lo).cast<std::int64_t>().array() + 1;
    if (extent.prod() <= kMaxDenseCells) {
      lo_ = lo;
      extent_ = extent.cast<int>();
      dense_.assign(static_cast<std::size_t>(extent.prod()), -1);
      for (const int v : chosen) {
        const Eigen::Vector3i c = grid.cells[static_cast<std::size_t>(v)] - lo_;
        dense_[static_cast<std::size_t>((c.z() * extent_.y() + c.y()) * extent_.x() + c.x())] = v;
      }
      return;
    }
    table_.reserve(2 * chosen.size());
    for (const int v : chosen) table_.insert(cell_key(grid.cells[static_cast<std::size_t>(v)]), v);
  }
  std::size_t size_ = 0;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero();
  Eigen::Array3i extent_ = Eigen::Array3i::Zero();
  std::vector<int> dense_;  // per cell of the box [lo_, lo_ + extent_): its voxel, or −1
  detail::CellTable table_{16};
};

/// How many cells a distance `tolerance` spans on a grid of `leaf`.
inline int cells_within(float tolerance, float leaf) { return static_cast<int>(std::ceil(tolerance / leaf)); }

namespace detail {

/// A box of integer cells, inclusive, that the selected points lie in (a
/// point outside it still works: it takes the hash table).
struct CellBox {
  Eigen::Vector3i lo, hi;
};
constexpr std::int64_t kMaxDenseCells = std::int64_t{1} << 21;  // 8 MiB of ids

/// The cells of an axis-aligned box [lo, hi] of space, one cell of margin
/// for rounding; empty when the box is not small enough for a dense table.
inline std::optional<CellBox> dense_cells(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float leaf) {
  const float inv = 1.0f / leaf;
  const Eigen::Array3f a = lo.array() * inv - 1.0f, b = hi.array() * inv + 1.0f;
  if (!((a.abs() < float(1 << 20)).all() && (b.abs() < float(1 << 20)).all())) return std::nullopt;
  CellBox box{Eigen::Vector3i(int(fast_floor(a.x())), int(fast_floor(a.y())), int(fast_floor(a.z()))),
              Eigen::Vector3i(int(fast_floor(b.x())), int(fast_floor(b.y())), int(fast_floor(b.z())))};
  const Eigen::Array3i extent = (box.hi - box.lo).array() + 1;
  if (std::int64_t{extent.x()} * extent.y() * extent.z() > kMaxDenseCells) return std::nullopt;
  return box;
}

/// The dense cell → voxel id table over a CellBox (x fastest, as the image's
/// rows run), held in a VoxelScratch.
class DenseCells {
 public:
  DenseCells(const std::optional<CellBox>& box, VoxelScratch& s) : s_(s), on_(box.has_value()) {
    if (!on_) return;
    lo_ = box->lo;
    extent_ = box->hi - box->lo + Eigen::Vector3i::Ones();
    const std::size_t cells = static_cast<std::size_t>(extent_.x()) * static_cast<std::size_t>(extent_.y()) * static_cast<std::size_t>(extent_.z());
    if (s.dense.size() < cells) s.dense.assign(cells, -1);
  }
  bool on() const { return on_; }
  /// The table's slot of cell (x, y, z), or nullptr outside the box.
  int* slot(int x, int y, int z) {
    if (!on_) return nullptr;
    const unsigned ux = static_cast<unsigned>(x - lo_.x()), uy = static_cast<unsigned>(y - lo_.y()), uz = static_cast<unsigned>(z - lo_.z());
    if (!(ux < static_cast<unsigned>(extent_.x()) && uy < static_cast<unsigned>(extent_.y()) && uz < static_cast<unsigned>(extent_.z())))
      return nullptr;
    const std::size_t cell = ux + static_cast<std::size_t>(extent_.x()) * (uy + static_cast<std::size_t>(extent_.y()) * uz);
    if (s_.dense[cell] < 0) s_.dense_used.push_back(cell);
    return &s_.dense[cell];
  }

 private:
  VoxelScratch& s_;
  bool on_;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), extent_ = Eigen::Vector3i::Zero();
};

/// The voxels' order of a grid as (key, voxel id) in (z, y, x) cell order, as
/// pcl::VoxelGrid orders them. When every voxel is in the dense box its cell
/// index (x fastest) orders the voxels as their keys do: two counting-sort
/// passes of 11 bits instead of a sort.
inline std::vector<std::pair<std::uint64_t, int>> voxel_order(const VoxelScratch& s, bool all_dense) {
  const std::size_t m = s.voxel_keys.size();
  std::vector<std::pair<std::uint64_t, int>> order(m);
  if (!all_dense) {
    for (std::size_t v = 0; v < m; ++v) order[v] = {s.voxel_keys[v], static_cast<int>(v)};
    std::sort(order.begin(), order.end());
    return order;
  }
  static_assert(kMaxDenseCells <= (std::int64_t{1} << 22), "two passes of 11 bits");
  std::vector<int> ids(m), next(m);
  for (std::size_t v = 0; v < m; ++v) ids[v] = static_cast<int>(v);
  for (const int shift : {0, 11}) {
    std::array<std::size_t, 2049> start{};
    for (const int v : ids) ++start[((s.dense_used[static_cast<std::size_t>(v)] >> shift) & 2047) + 1];
    for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
    for (const int v : ids) next[start[(s.dense_used[static_cast<std::size_t>(v)] >> shift) & 2047]++] = v;
    ids.swap(next);
  }
  for (std::size_t r = 0; r < m; ++r) order[r] = {s.voxel_keys[static_cast<std::size_t>(ids[r])], ids[r]};
  return order;
}

/// The grid's voxels from the scratch's sums, in `order`, and each point's voxel by rank.
inline void fill_grid(const VoxelScratch& s, const std::vector<std::pair<std::uint64_t, int>>& order, VoxelGrid& grid) {
  const std::size_t m = order.size();
  std::vector<int> rank(m);
  grid.centroids.resize(m);
  grid.cells.resize(m);
  grid.counts.resize(m);
  for (std::size_t r = 0; r < m; ++r) {
    const std::size_t v = static_cast<std::size_t>(order[r].second);
    rank[v] = static_cast<int>(r);
    const auto& a = s.sums[v];
    grid.centroids[r] = Eigen::Vector3f(a.x, a.y, a.z) / static_cast<float>(a.n);
    grid.counts[r] = a.n;
    grid.cells[r] = cell_of_key(order[r].first);
  }
  grid.voxel_of.resize(s.point_voxel.size());
  for (std::size_t k = 0; k < s.point_voxel.size(); ++k) grid.voxel_of[k] = rank[static_cast<std::size_t>(s.point_voxel[k])];
}

/// The voxel grid of the points `cloud[i]` for which `select(i)` holds, i in
/// [0, n) visited in order; the core of voxelize() and voxelize_workspace().
/// One pass over the points: each point's cell; its voxel id from the dense
/// table when `box` is given and holds the cell, otherwise through the last
/// two keys seen (noise makes neighbouring points alternate between two
/// voxels) or the scratch's hash table.
template <typename Cloud, typename Select>
VoxelGrid voxelize_selected(const Cloud& cloud, std::size_t n, Select&& select, float leaf, VoxelScratch& s,
                            const std::optional<CellBox>& box = std::nullopt) {
  if (!(leaf > 0) || !std::isfinite(leaf)) throw std::invalid_argument("finst::voxelize: leaf must be > 0");
  VoxelGrid grid;
  grid.leaf = leaf;
  const float inv = 1.0f / leaf;
  constexpr float kLimit = 1 << 20;
  constexpr std::uint64_t kNone = ~std::uint64_t{0};
  s.clear_tables();
  s.voxel_keys.clear();
  s.sums.clear();
  s.point_voxel.clear();
  s.point_voxel.reserve(n);
  grid.points.reserve(n);
  DenseCells dense(box, s);
  const auto new_voxel = [&](std::uint64_t key) {
    s.voxel_keys.push_back(key);
    s.sums.push_back({0.0f, 0.0f, 0.0f, 0});
    return static_cast<int>(s.voxel_keys.size() - 1);
  };
  std::uint64_t key0 = kNone, key1 = kNone;
  int id0 = -1, id1 = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (!select(i)) continue;
    const auto& p = cloud[i];
    const float fx = p.x * inv, fy = p.y * inv, fz = p.z * inv;
    if (!(std::abs(fx) < kLimit && std::abs(fy) < kLimit && std::abs(fz) < kLimit)) {
      s.clear_tables();
      throw std::invalid_argument("finst::voxelize: a point lies beyond 2^20 voxels from the origin");
    }
    const int cx = static_cast<int>(fast_floor(fx)), cy = static_cast<int>(fast_floor(fy)), cz = static_cast<int>(fast_floor(fz));
    int id;
    if (int* slot = dense.slot(cx, cy, cz)) {
      if (*slot < 0) *slot = new_voxel(cell_key(cx, cy, cz));
      id = *slot;
    } else {
      const std::uint64_t key = cell_key(cx, cy, cz);
      if (key == key0) {
        id = id0;
      } else if (key == key1) {
        id = id1;
        std::swap(key0, key1), std::swap(id0, id1);
      } else {
        const int fresh = static_cast<int>(s.voxel_keys.size());
        id = s.table.insert(key, fresh);
        if (id == fresh) new_voxel(key);
        key1 = key0, id1 = id0;
        key0 = key, id0 = id;
      }
    }
    auto& a = s.sums[static_cast<std::size_t>(id)];
    a.x += p.x;
    a.y += p.y;
    a.z += p.z;
    ++a.n;
    s.point_voxel.push_back(id);
    grid.points.push_back(static_cast<int>(i));
  }
  const auto order = voxel_order(s, dense.on() && s.table.size() == 0);
  s.clear_tables();
  fill_grid(s, order, grid);
  return grid;
}

}  // namespace detail

/// The voxel grid of `cloud[indices]` with cubic voxels of `leaf` metres,
/// the same grid as pcl::VoxelGrid: a point p falls into voxel
/// floor(p·(1/leaf)) per axis (float arithmetic, as PCL), the centroid is the
/// mean of its points, voxels ordered by (z, y, x) cell. Cell coordinates are
/// 64-bit internally (PCL's 32-bit voxel index overflows on large extents and
/// only warns). `indices` must point at finite points, ascending (as
/// crop_to_workspace and finite_indices give them). `scratch` keeps the hash
/// table between calls. Throws std::invalid_argument for leaf ≤ 0 or a
/// coordinate beyond ±2^20 leaves (±10 km at 10 mm).
template <typename Cloud>
VoxelGrid voxelize(const Cloud& cloud, const std::vector<int>& indices, float leaf, detail::VoxelScratch& scratch) {
  for (std::size_t k = 0; k < indices.size(); ++k)
    if (indices[k] < 0 || static_cast<std::size_t>(indices[k]) >= cloud.size() || (k > 0 && indices[k] <= indices[k - 1]))
      throw std::invalid_argument("finst::voxelize: indices must be ascending, unique and inside the cloud");
  std::size_t next = 0;
  const std::size_t end = indices.empty() ? 0 : static_cast<std::size_t>(indices.back()) + 1;
  return detail::voxelize_selected(
      cloud, end,
      [&](std::size_t i) {
        if (next < indices.size() && static_cast<std::size_t>(indices[next]) == i) return ++next, true;
        return false;
      },
      leaf, scratch);
}

/// The same with temporary buffers.
template <typename Cloud>
VoxelGrid voxelize(const Cloud& cloud, const std::vector<int>& indices, float leaf) {
  detail::VoxelScratch scratch;
  return voxelize(cloud, indices, leaf, scratch);
}

}  // namespace finst

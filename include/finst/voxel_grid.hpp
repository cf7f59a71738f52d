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

#include "finst/uninitialized.hpp"

#include <Eigen/Core>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <new>
#include <memory>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <type_traits>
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

/// Whether a point keeps x y z as the first three of a `float data[4]`, as
/// PCL's point types do (one 16-byte load reads them).
template <typename P, typename = void>
struct has_xyz4 : std::false_type {};
template <typename P>
struct has_xyz4<P, std::enable_if_t<std::is_same_v<decltype(P::data), float[4]>>> : std::true_type {};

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

/// A table of ints that are all 0 between uses, taken zeroed from the
/// allocator (calloc: the system's fresh pages are zero already). Whoever
/// writes into it sets the entries back to 0.
class ZeroedTable {
 public:
  /// At least `n` entries, all 0 (the contents are dropped when it grows).
  void ensure(std::size_t n) {
    if (n <= size_) return;
    data_.reset();
    int* p = static_cast<int*>(std::calloc(n, sizeof(int)));
    if (!p) throw std::bad_alloc();
    data_.reset(p);
    size_ = n;
  }
  std::size_t size() const { return size_; }
  int* data() { return data_.get(); }
  const int* begin() const { return data_.get(); }
  const int* end() const { return data_.get() + size_; }

 private:
  struct Free {
    void operator()(int* p) const { std::free(p); }
  };
  std::unique_ptr<int, Free> data_;
  std::size_t size_ = 0;
};

/// The same table over a box of cells, stored in blocks of 32 × 4 × 4 cells
/// (x, along an image row, the longest) taken from a pool as the points reach
/// them: a frame touches the memory of the blocks its surfaces cross (a few
/// hundred kilobytes), not that of the whole box (the workspace sphere's
/// cube: 103³ cells, 4.4 MB at 10 mm). A look-up costs one more load than in
/// a flat table. All entries are 0 between uses: clear() zeroes the blocks
/// taken.
class BlockedCellTable {
 public:
  static constexpr int kShiftX = 4, kShiftY = 2, kShiftZ = 3;
  static constexpr unsigned kMaskX = (1u << kShiftX) - 1, kMaskY = (1u << kShiftY) - 1, kMaskZ = (1u << kShiftZ) - 1;
  static constexpr std::size_t kBlock = std::size_t{1} << (kShiftX + kShiftY + kShiftZ);
  /// Where cell (x, y, z) lies in its block.
  static unsigned within_block(unsigned x, unsigned y, unsigned z) { return (x & kMaskX) | (y & kMaskY) << kShiftX | (z & kMaskZ) << (kShiftX + kShiftY); }
  /// Prepares for a box of ex × ey × ez cells.
  void shape(unsigned ex, unsigned ey, unsigned ez) {
    clear();
    bx_ = (ex + kMaskX) >> kShiftX;
    by_ = (ey + kMaskY) >> kShiftY;
    const std::size_t blocks = std::size_t{bx_} * by_ * ((ez + kMaskZ) >> kShiftZ);
    if (top_.size() < blocks) top_.assign(blocks, 0);
  }
  /// The entry of cell (x, y, z) of the box (its block taken if new): a
  /// reference valid until the next call. Consecutive look-ups mostly stay in
  /// one block: its entries' address is kept.
  int& at(unsigned x, unsigned y, unsigned z) {
    const std::size_t b = (x >> kShiftX) + std::size_t{bx_} * ((y >> kShiftY) + std::size_t{by_} * (z >> kShiftZ));
    if (b != last_block_) {
      int& t = top_[b];
      if (t == 0) {
        if (pool_.size() < (used_.size() + 1) * kBlock) pool_.resize(std::max(2 * pool_.size(), 64 * kBlock), 0);
        used_.push_back(static_cast<unsigned>(b));
        t = static_cast<int>(used_.size());
      }
      last_block_ = b;
      last_entries_ = pool_.data() + static_cast<std::size_t>(t - 1) * kBlock;
    }
    return last_entries_[within_block(x, y, z)];
  }
  /// Every entry 0 again.
  void clear() {
    last_block_ = kNoBlock;
    std::fill(pool_.begin(), pool_.begin() + static_cast<std::ptrdiff_t>(used_.size() * kBlock), 0);
    for (const unsigned b : used_) top_[b] = 0;
    used_.clear();
  }
  /// Whether every entry is 0.
  bool empty() const {
    return std::all_of(pool_.begin(), pool_.end(), [](int v) { return v == 0; }) &&
           std::all_of(top_.begin(), top_.end(), [](int v) { return v == 0; });
  }

 private:
  unsigned bx_ = 0, by_ = 0;
  std::vector<int> top_;        // per block of the box: its place in the pool + 1, or 0
  std::vector<int> pool_;       // the blocks' entries
  std::vector<unsigned> used_;  // the blocks taken, in pool order
  static constexpr std::size_t kNoBlock = ~std::size_t{0};
  std::size_t last_block_ = kNoBlock;  // the block looked up last, and its entries
  int* last_entries_ = nullptr;
};

/// The same blocks for a box of any size (cells below 2^21 per axis): the
/// blocks found through a hash table of their coordinates, which consecutive
/// look-ups mostly skip (the last block's entries are kept). At most
/// kMaxBlocks blocks (4 MiB of entries; a frame's central cone takes ~100–160):
/// a look-up past them sets overflowed() and answers with a spare entry, and
/// the caller starts again another way — points scattered one per block must
/// not cost 2 KiB each.
class SparseCellTable {
 public:
  static constexpr std::size_t kMaxBlocks = 2048;
  static constexpr int kShiftX = BlockedCellTable::kShiftX, kShiftY = BlockedCellTable::kShiftY,
                       kShiftZ = BlockedCellTable::kShiftZ;
  static constexpr std::size_t kBlock = BlockedCellTable::kBlock;
  /// The entry of cell (x, y, z) (its block taken if new): a reference valid
  /// until the next call.
  int& at(unsigned x, unsigned y, unsigned z) {
    const std::uint64_t b = std::uint64_t{x >> kShiftX} | std::uint64_t{y >> kShiftY} << 21 | std::uint64_t{z >> kShiftZ} << 42;
    if (b != last_block_) {
      const int fresh = static_cast<int>(blocks_.size());
      if (fresh == static_cast<int>(kMaxBlocks) && blocks_.find(b) < 0) {
        overflowed_ = true;
        return spare_;
      }
      const int t = blocks_.insert(b, fresh);
      if (t == fresh && pool_.size() < (blocks_.size()) * kBlock)
        pool_.resize(std::min(std::max(2 * pool_.size(), 64 * kBlock), kMaxBlocks * kBlock), 0);
      last_block_ = b;
      last_entries_ = pool_.data() + static_cast<std::size_t>(t) * kBlock;
    }
    return last_entries_[BlockedCellTable::within_block(x, y, z)];
  }
  /// Every entry 0 again.
  void clear() {
    last_block_ = kNoBlock;
    std::fill(pool_.begin(), pool_.begin() + static_cast<std::ptrdiff_t>(blocks_.size() * kBlock), 0);
    blocks_.clear();
    overflowed_ = false;
    spare_ = 0;
  }
  bool empty() const { return blocks_.size() == 0 && std::all_of(pool_.begin(), pool_.end(), [](int v) { return v == 0; }); }
  /// Whether a look-up since the last clear() found no room.
  bool overflowed() const { return overflowed_; }
  /// Entries held, all blocks (bounded by kMaxBlocks · kBlock).
  std::size_t capacity() const { return pool_.size(); }

 private:
  static constexpr std::uint64_t kNoBlock = ~std::uint64_t{0};
  CellTable blocks_{64};       // block coordinates → place in the pool
  std::vector<int> pool_;      // the blocks' entries: voxel id + 1, or 0
  std::uint64_t last_block_ = kNoBlock;
  int* last_entries_ = nullptr;
  bool overflowed_ = false;
  int spare_ = 0;  // the entry of every cell past kMaxBlocks
};

/// Reusable buffers of voxelize(): keep one per stream so that a frame's voxel
/// grid allocates nothing once the buffers have grown to the frames' size.
struct VoxelScratch {
  CellTable table;  ///< empty between calls
  /// A voxel id + 1 per cell of the workspace's bounding box of cells (all 0
  /// between calls; at most kMaxDenseCells): where the points are known to
  /// lie in a small box, a cell's voxel is one load from it, with the
  /// locality of the image, instead of a hash probe. A scratch's first dense
  /// frame uses the blocked table, which touches only the memory its points
  /// reach; later frames the flat one, one load cheaper, whose pages the
  /// first of them faults in once for the stream.
  ZeroedTable dense;
  BlockedCellTable first_dense;
  SparseCellTable sparse;  ///< the hash path's cells (a point's block through the hash table)
  std::size_t dense_frames = 0;  ///< frames voxelized by the dense path
  std::vector<int> dense_used;  ///< the dense path: per voxel id, its dense cell
  std::vector<std::uint64_t> voxel_keys;  ///< the hash path: per voxel id, its key
  UninitializedVector<int> point_voxel;  ///< per selected point: its voxel id (ids by first appearance)
  UninitializedVector<int> point_index;  ///< the dense path: the selected points' input indices (grown, never shrunk)
  std::vector<int> order, order_tmp;  ///< the dense path: voxel ids in cell order, and the sort's second buffer
  std::vector<int> rank;  ///< per voxel id: its place in cell order, the grid's voxel
  struct Sum {
    float x, y, z;
    int n;
  };
  std::vector<Sum> sums;  ///< per voxel: its points' coordinate sums and count (one cache line access)
  /// The dense path's sums as it adds them: the count a float (exact: that
  /// path takes fewer than 2^24 points), so that a point is one 4-lane add.
  struct Sum4 {
    float x, y, z, n;
  };
  std::vector<Sum4> sums4;
  void clear_tables() {
    table.clear();
    if (dense.size() > 0)
      for (const int cell : dense_used) dense.data()[static_cast<std::size_t>(cell)] = 0;
    first_dense.clear();
    sparse.clear();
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
  /// No voxels (the buffers kept).
  void clear() {
    centroids.clear();
    cells.clear();
    counts.clear();
    points.clear();
    voxel_of.clear();
  }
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
    visit_until(cell, reach, [&](int u) {
      visit(u);
      return false;
    });
  }
  /// Calls `visit(v)` for every indexed voxel v in the 13 cells of the
  /// 3×3×3 cube around `cell` that for_each_neighbour visits after `cell`
  /// itself: over the voxels of one set, every pair of neighbours once.
  template <typename Visit>
  void for_each_later_neighbour(const Eigen::Vector3i& cell, Visit&& visit) const {
    if (const int* first = cube(cell, 1)) {  // rows of the dense table, unchecked
      const int* centre = first + plane_ + extent_.x() + 1;
      if (centre[1] >= 0) visit(centre[1]);
      for (const int* row = centre + extent_.x() - 1, *end = row + 3; row != end; ++row)
        if (*row >= 0) visit(*row);
      const int* next = first + 2 * plane_;
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx)
          if (const int u = next[dy * extent_.x() + dx]; u >= 0) visit(u);
      return;
    }
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = dz ? -1 : 0; dy <= 1; ++dy)
        for (int dx = dz || dy ? -1 : 1; dx <= 1; ++dx)
          if (const int u = at(cell + Eigen::Vector3i(dx, dy, dz)); u >= 0) visit(u);
  }
  /// Whether an indexed voxel lies within `reach` cells of `cell`.
  bool any_neighbour(const Eigen::Vector3i& cell, int reach) const {
    return visit_until(cell, reach, [](int) { return true; });
  }

 private:
  /// Boxes of at most this many cells are indexed densely (one load per
  /// look-up, 8 MB at most); larger ones through the hash table. (Dense
  /// boxes as sparse as 1 voxel in 64 cells still beat the hash table per
  /// frame of the convex front end: measured.)
  static constexpr std::int64_t kMaxDenseCells = std::int64_t{1} << 21;
  /// Empty cells around the voxels' box in the dense table: a cube of cells
  /// within this reach of an indexed voxel's cell is all inside the table,
  /// and is read row by row without a bounds test per cell.
  static constexpr int kPad = 2;
  /// Visits the indexed voxels of the cube in for_each_neighbour's order
  /// until `stop(v)` says so; whether it did.
  template <typename Stop>
  bool visit_until(const Eigen::Vector3i& cell, int reach, Stop&& stop) const {
    if (const int* first = cube(cell, reach)) {  // rows of the dense table, unchecked
      const int side = 2 * reach + 1;
      for (int dz = 0; dz < side; ++dz, first += plane_)
        for (int dy = 0; dy < side; ++dy) {
          const int* row = first + dy * extent_.x();
          for (int dx = 0; dx < side; ++dx)
            if (row[dx] >= 0 && stop(row[dx])) return true;
        }
      return false;
    }
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const int u = at(cell + Eigen::Vector3i(dx, dy, dz));
          if (u >= 0 && stop(u)) return true;
        }
    return false;
  }
  /// The table entry of the cube's first cell (−reach on every axis) when
  /// the whole cube lies inside the dense table; nullptr otherwise.
  const int* cube(const Eigen::Vector3i& cell, int reach) const {
    if (dense_.empty()) return nullptr;
    const Eigen::Array3i c = (cell - lo_).array();
    if (!((c - reach >= 0).all() && (c + reach < extent_).all())) return nullptr;
    return dense_.data() + (static_cast<std::size_t>(c.z() - reach) * static_cast<std::size_t>(extent_.y()) + static_cast<std::size_t>(c.y() - reach)) *
                               static_cast<std::size_t>(extent_.x()) +
           static_cast<std::size_t>(c.x() - reach);
  }
  void build(const VoxelGrid& grid, const std::vector<int>& chosen) {
    size_ = chosen.size();
    if (chosen.empty()) return;
    Eigen::Vector3i lo = grid.cells[static_cast<std::size_t>(chosen.front())], hi = lo;
    for (const int v : chosen) {
      lo = lo.cwiseMin(grid.cells[static_cast<std::size_t>(v)]);
      hi = hi.cwiseMax(grid.cells[static_cast<std::size_t>(v)]);
    }
    lo.array() -= kPad;
    hi.array() += kPad;
    const Eigen::Array<std::int64_t, 3, 1> extent = (hi - lo).cast<std::int64_t>().array() + 1;
    if (extent.prod() <= kMaxDenseCells) {
      lo_ = lo;
      extent_ = extent.cast<int>();
      plane_ = static_cast<std::ptrdiff_t>(extent_.x()) * extent_.y();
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
  std::ptrdiff_t plane_ = 0;  // cells per z plane of the dense table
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

/// The voxels' order of the hash path as (key, voxel id) in (z, y, x) cell
/// order, as pcl::VoxelGrid orders them.
inline std::vector<std::pair<std::uint64_t, int>> voxel_order(const VoxelScratch& s) {
  const std::size_t m = s.voxel_keys.size();
  std::vector<std::pair<std::uint64_t, int>> order(m);
  for (std::size_t v = 0; v < m; ++v) order[v] = {s.voxel_keys[v], static_cast<int>(v)};
  std::sort(order.begin(), order.end());
  return order;
}

/// The grid from the scratch's sums and the first `points` entries of
/// point_voxel: `m` voxels, the r-th of cell order being `voxel_at(r)` = {its
/// voxel id, its cell}; each point's voxel by rank.
template <typename VoxelAt>
void fill_grid(VoxelScratch& s, std::size_t m, VoxelAt&& voxel_at, std::size_t points, VoxelGrid& grid) {
  s.rank.resize(m);
  grid.centroids.resize(m);
  grid.cells.resize(m);
  grid.counts.resize(m);
  for (std::size_t r = 0; r < m; ++r) {
    const std::pair<int, Eigen::Vector3i> at = voxel_at(r);
    const std::size_t v = static_cast<std::size_t>(at.first);
    s.rank[v] = static_cast<int>(r);
    const auto& a = s.sums[v];
    grid.centroids[r] = Eigen::Vector3f(a.x, a.y, a.z) / static_cast<float>(a.n);
    grid.counts[r] = a.n;
    grid.cells[r] = at.second;
  }
  grid.voxel_of.resize(points);
  for (std::size_t k = 0; k < points; ++k) grid.voxel_of[k] = s.rank[static_cast<std::size_t>(s.point_voxel[k])];
}

/// The pass over the points of both paths: each selected point's voxel id
/// into point_voxel and its index into point_index, the voxels' sums;
/// `entry(x, y, z)` is the table entry (voxel id + 1, or 0) of cell (x, y, z)
/// of the box of ex × ey × ez cells from `lo`, `created(x, y, z)` told of
/// each new voxel's cell in turn. Returns the points selected, or kGaveUp
/// when one lies outside the box (or is not finite). Takes fewer than 2^24
/// points (the counts are summed as floats).
constexpr std::size_t kGaveUp = ~std::size_t{0};
template <typename Cloud, typename Select, typename Entry, typename Created>
std::size_t dense_pass(const Cloud& cloud, std::size_t n, Select&& select, const Eigen::Vector3i& lo, unsigned ex, unsigned ey,
                       unsigned ez, float leaf, VoxelScratch& s, Entry&& entry, Created&& created) {
  if (s.point_voxel.size() < n) s.point_voxel.resize(n);
  if (s.point_index.size() < n) s.point_index.resize(n);
  int* const voxel = s.point_voxel.data();
  int* const index = s.point_index.data();
  const float inv = 1.0f / leaf;
  s.sums4.clear();
  std::size_t m = 0;
#if defined(__SSE2__)
  // The three cells of a point at once: floor as truncation, one less where
  // that rounded up (exactly fast_floor per axis); in the box when each is
  // below its extent as unsigned numbers (compared signed after flipping the sign bits).
  const __m128 vinv = _mm_setr_ps(inv, inv, inv, 0.0f);
  const __m128i vlo = _mm_setr_epi32(lo.x(), lo.y(), lo.z(), 0);
  const __m128i flip = _mm_set1_epi32(static_cast<int>(0x80000000u));
  const __m128 xyz_mask = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
  const __m128 w_one = _mm_setr_ps(0.0f, 0.0f, 0.0f, 1.0f);
  const __m128i vext = _mm_xor_si128(_mm_setr_epi32(static_cast<int>(ex), static_cast<int>(ey), static_cast<int>(ez), 1), flip);
#endif
  // Every selected point the same few steps, no branch on whether it stays
  // in the voxel of the point before (on noisy depth that branch is
  // unpredictable): its cell, its voxel from the table, the voxel's sums in
  // memory plus (x, y, z, 1). The additions per voxel are in point order.
  for (std::size_t i = 0; i < n; ++i) {
    if (!select(i)) continue;
    const auto& p = cloud[i];
#if defined(__SSE2__)
    __m128 xyz1;  // (x, y, z, 1)
    if constexpr (has_xyz4<std::decay_t<decltype(p)>>::value)
      xyz1 = _mm_or_ps(_mm_and_ps(_mm_loadu_ps(p.data), xyz_mask), w_one);
    else
      xyz1 = _mm_setr_ps(p.x, p.y, p.z, 1.0f);
    const __m128 f = _mm_mul_ps(xyz1, vinv);
    const __m128i t = _mm_cvttps_epi32(f);
    const __m128i u = _mm_sub_epi32(_mm_add_epi32(t, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(t), f))), vlo);
    if (_mm_movemask_epi8(_mm_cmplt_epi32(_mm_xor_si128(u, flip), vext)) != 0xffff) return kGaveUp;
    const unsigned ux = static_cast<unsigned>(_mm_cvtsi128_si32(u));
    const unsigned uy = static_cast<unsigned>(_mm_cvtsi128_si32(_mm_shuffle_epi32(u, 1)));
    const unsigned uz = static_cast<unsigned>(_mm_cvtsi128_si32(_mm_shuffle_epi32(u, 2)));
#else
    const float fx = p.x * inv, fy = p.y * inv, fz = p.z * inv;
    constexpr float kFar = float(1 << 30);
    if (!(std::abs(fx) < kFar && std::abs(fy) < kFar && std::abs(fz) < kFar)) return kGaveUp;
    const unsigned ux = static_cast<unsigned>(static_cast<int>(fast_floor(fx)) - lo.x());
    const unsigned uy = static_cast<unsigned>(static_cast<int>(fast_floor(fy)) - lo.y());
    const unsigned uz = static_cast<unsigned>(static_cast<int>(fast_floor(fz)) - lo.z());
    if (!((ux < ex) & (uy < ey) & (uz < ez))) return kGaveUp;
#endif
    int& d = entry(ux, uy, uz);
    if (d == 0) {
      created(ux, uy, uz);
      s.sums4.push_back({0.0f, 0.0f, 0.0f, 0.0f});
      d = static_cast<int>(s.sums4.size());
    }
    const int id = d - 1;
    float* const a = &s.sums4[static_cast<std::size_t>(id)].x;
#if defined(__SSE2__)
    _mm_storeu_ps(a, _mm_add_ps(_mm_loadu_ps(a), xyz1));
#else
    a[0] += p.x, a[1] += p.y, a[2] += p.z, a[3] += 1.0f;
#endif
    voxel[m] = id;
    index[m] = static_cast<int>(i);
    ++m;
  }
  s.sums.resize(s.sums4.size());
  for (std::size_t v = 0; v < s.sums4.size(); ++v) {
    const auto& a = s.sums4[v];
    s.sums[v] = {a.x, a.y, a.z, static_cast<int>(a.n)};
  }
  return m;
}

/// The dense path of voxelize_selected, for points known to lie in `box`: a
/// cell's voxel is one load from the scratch's dense table (x fastest, as the
/// image's rows run; on the scratch's first dense frame, two from its blocked
/// table), and the voxels' (z, y, x) order is the table's own (two
/// counting-sort passes over the used cells' indices instead of a sort of
/// keys). Consecutive points of an image row mostly fall into the voxel of the
/// point before: while they do, neither the table nor the voxel's sums in
/// memory are touched (the running sums stay in registers: the same additions
/// in the same order as one per point through memory).
/// Returns false, leaving `grid` to the caller, when a selected point's cell
/// lies outside the box (rounding at its edge): the hash path takes it.
template <typename Cloud, typename Select>
bool voxelize_dense(const Cloud& cloud, std::size_t n, Select&& select, const CellBox& box, float leaf, VoxelScratch& s,
                    VoxelGrid& grid) {
  const Eigen::Vector3i extent = box.hi - box.lo + Eigen::Vector3i::Ones();
  const unsigned ex = static_cast<unsigned>(extent.x()), ey = static_cast<unsigned>(extent.y()), ez = static_cast<unsigned>(extent.z());
  std::size_t m;
  s.dense_used.clear();
  const auto created = [&](unsigned x, unsigned y, unsigned z) { s.dense_used.push_back(static_cast<int>(x + ex * (y + ey * z))); };
  if (s.dense_frames++ == 0) {
    s.first_dense.shape(ex, ey, ez);
    m = dense_pass(cloud, n, select, box.lo, ex, ey, ez, leaf, s,
                   [&](unsigned x, unsigned y, unsigned z) -> int& { return s.first_dense.at(x, y, z); }, created);
  } else {
    s.dense.ensure(std::size_t{ex} * ey * ez);
    int* const table = s.dense.data();
    m = dense_pass(cloud, n, select, box.lo, ex, ey, ez, leaf, s,
                   [&](unsigned x, unsigned y, unsigned z) -> int& { return table[x + ex * (y + ey * z)]; }, created);
  }
  if (m == kGaveUp) {
    s.clear_tables();
    return false;
  }
  const int* const index = s.point_index.data();
  grid.points.assign(index, index + m);
  // The voxels in cell order: ids sorted by their cells (two counting-sort
  // passes of 11 bits over the dense index).
  static_assert(kMaxDenseCells <= (std::int64_t{1} << 22), "two passes of 11 bits");
  const std::size_t voxels = s.dense_used.size();
  std::vector<int>& ids = s.order;
  std::vector<int>& next = s.order_tmp;
  ids.resize(voxels);
  next.resize(voxels);
  for (std::size_t v = 0; v < voxels; ++v) ids[v] = static_cast<int>(v);
  for (const int shift : {0, 11}) {
    std::array<std::size_t, 2049> start{};
    for (const int v : ids) ++start[static_cast<std::size_t>((s.dense_used[static_cast<std::size_t>(v)] >> shift) & 2047) + 1];
    for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
    for (const int v : ids) next[start[static_cast<std::size_t>((s.dense_used[static_cast<std::size_t>(v)] >> shift) & 2047)]++] = v;
    ids.swap(next);
  }
  fill_grid(
      s, voxels,
      [&](std::size_t r) {
        const int v = ids[r];
        const unsigned c = static_cast<unsigned>(s.dense_used[static_cast<std::size_t>(v)]);
        return std::pair<int, Eigen::Vector3i>(
            v, box.lo + Eigen::Vector3i(static_cast<int>(c % ex), static_cast<int>((c / ex) % ey), static_cast<int>(c / (ex * ey))));
      },
      m, grid);
  s.clear_tables();
  return true;
}

/// The voxel grid of the points `cloud[i]` for which `select(i)` holds, i in
/// [0, n) visited in order (`select` a function of i alone: a pass that gives
/// up is made again another way), into `grid` (its buffers reused); the core of
/// voxelize() and voxelize_workspace(). With a `box` that the selected points
/// lie in, the dense path; otherwise (or when a point falls outside it) one
/// pass over the points: each point's cell, and its voxel id through the last
/// two keys seen (noise makes neighbouring points alternate between two
/// voxels) or the scratch's hash table.
template <typename Cloud, typename Select>
void voxelize_selected(const Cloud& cloud, std::size_t n, Select&& select, float leaf, VoxelScratch& s, VoxelGrid& grid,
                       const std::optional<CellBox>& box = std::nullopt) {
  if (!(leaf > 0) || !std::isfinite(leaf)) throw std::invalid_argument("finst::voxelize: leaf must be > 0");
  grid.leaf = leaf;
  s.clear_tables();
  if (box && n < (std::size_t{1} << 24) && voxelize_dense(cloud, n, select, *box, leaf, s, grid)) return;
  if (n < (std::size_t{1} << 24)) {
    // The cells of ±2^20 voxels around the origin as one box: the same pass
    // as the dense path's, the cells' blocks found by hash.
    constexpr int kHalf = 1 << 20;
    s.voxel_keys.clear();
    const std::size_t m = dense_pass(
        cloud, n, select, Eigen::Vector3i::Constant(-kHalf), 2u * kHalf, 2u * kHalf, 2u * kHalf, leaf, s,
        [&](unsigned x, unsigned y, unsigned z) -> int& { return s.sparse.at(x, y, z); },
        [&](unsigned x, unsigned y, unsigned z) {
          s.voxel_keys.push_back(cell_key(static_cast<int>(x) - kHalf, static_cast<int>(y) - kHalf, static_cast<int>(z) - kHalf));
        });
    const bool scattered = s.sparse.overflowed();
    s.clear_tables();
    if (m == kGaveUp) throw std::invalid_argument("finst::voxelize: a point lies beyond 2^20 voxels from the origin");
    if (!scattered) {
      grid.points.assign(s.point_index.data(), s.point_index.data() + m);
      const auto order = voxel_order(s);
      fill_grid(
          s, order.size(), [&](std::size_t r) { return std::pair<int, Eigen::Vector3i>(order[r].second, cell_of_key(order[r].first)); },
          m, grid);
      return;
    }
  }
  // More points than the float counts take, or points scattered over more
  // blocks than the table holds: one probe of the hash table of cells per
  // point that is not in either of the last two voxels.
  const float inv = 1.0f / leaf;
  constexpr float kLimit = 1 << 20;
  constexpr std::uint64_t kNone = ~std::uint64_t{0};
  s.voxel_keys.clear();
  s.sums.clear();
  s.point_voxel.clear();
  s.point_voxel.reserve(n);
  grid.points.clear();
  grid.points.reserve(n);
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
    const std::uint64_t key = cell_key(static_cast<int>(fast_floor(fx)), static_cast<int>(fast_floor(fy)), static_cast<int>(fast_floor(fz)));
    int id;
    if (key == key0) {
      id = id0;
    } else if (key == key1) {
      id = id1;
      std::swap(key0, key1), std::swap(id0, id1);
    } else {
      const int fresh = static_cast<int>(s.voxel_keys.size());
      id = s.table.insert(key, fresh);
      if (id == fresh) {
        s.voxel_keys.push_back(key);
        s.sums.push_back({0.0f, 0.0f, 0.0f, 0});
      }
      key1 = key0, id1 = id0;
      key0 = key, id0 = id;
    }
    auto& a = s.sums[static_cast<std::size_t>(id)];
    a.x += p.x;
    a.y += p.y;
    a.z += p.z;
    ++a.n;
    s.point_voxel.push_back(id);
    grid.points.push_back(static_cast<int>(i));
  }
  const auto order = voxel_order(s);
  s.clear_tables();
  fill_grid(
      s, order.size(), [&](std::size_t r) { return std::pair<int, Eigen::Vector3i>(order[r].second, cell_of_key(order[r].first)); },
      s.point_voxel.size(), grid);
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
  const std::size_t end = indices.empty() ? 0 : static_cast<std::size_t>(indices.back()) + 1;
  std::vector<std::uint8_t> chosen(end, 0);  // a function of i alone: a pass may be made twice
  for (const int i : indices) chosen[static_cast<std::size_t>(i)] = 1;
  VoxelGrid grid;
  detail::voxelize_selected(cloud, end, [&](std::size_t i) { return chosen[i] != 0; }, leaf, scratch, grid);
  return grid;
}

/// The same with temporary buffers.
template <typename Cloud>
VoxelGrid voxelize(const Cloud& cloud, const std::vector<int>& indices, float leaf) {
  detail::VoxelScratch scratch;
  return voxelize(cloud, indices, leaf, scratch);
}

}  // namespace finst

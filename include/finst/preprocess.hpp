// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The front end's first steps (SPEC §1): workspace crop, voxel grid with the
// map back to the input points, and the table plane. Templated on the cloud
// type: anything with size() and operator[] giving points with x, y, z
// (a pcl::PointCloud<PointT>, a std::vector of such points); no PCL header.
// Non-finite points are skipped in place: the cloud is never copied.
#pragma once

#include "finst/rng.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace finst {

/// Where the objects can be. Default: a sphere of radius 0.5 m around a
/// centre found from the first frame (where the optical axis meets the table);
/// or an explicit sphere centre, or an axis-aligned box (camera frame).
struct Workspace {
  std::optional<Eigen::Vector3f> centre;  ///< unset: found from the first frame
  float radius = 0.5f;                    ///< [m], the paper's half sphere of 50 cm
  std::optional<Eigen::Vector3f> box_min, box_max;  ///< when both set: a box instead of the sphere

  bool is_box() const { return box_min.has_value() && box_max.has_value(); }
  /// Throws std::invalid_argument for a non-positive or non-finite radius or
  /// an empty box.
  void validate() const {
    if (!(radius > 0) || !std::isfinite(radius)) throw std::invalid_argument("finst::Workspace: radius must be > 0");
    if (box_min.has_value() != box_max.has_value())
      throw std::invalid_argument("finst::Workspace: give both box_min and box_max");
    if (is_box() && !((box_min->array() < box_max->array()).all() && box_min->allFinite() && box_max->allFinite()))
      throw std::invalid_argument("finst::Workspace: box_min must be < box_max on every axis");
    if (centre && !centre->allFinite()) throw std::invalid_argument("finst::Workspace: centre must be finite");
  }
};

/// The 64-bit key of an integer voxel cell, in the order the voxel grid sorts
/// its voxels by: 21 bits per axis (z, y, x from the top), each offset by 2^20.
inline std::uint64_t cell_key(const Eigen::Vector3i& c) {
  const auto b = [](int v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + (1 << 20)) & 0x1fffff; };
  return (b(c.z()) << 42) | (b(c.y()) << 21) | b(c.x());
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

/// Reusable buffers of voxelize(): keep one per stream so that a frame's voxel
/// grid allocates no hash table.
struct VoxelScratch {
  struct Slot {
    std::uint64_t key;
    int id;
  };
  std::vector<Slot> table;  ///< all keys ~0 (empty) between calls
  std::vector<std::size_t> used;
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
};

/// Indices of the finite points of `cloud` inside `ws` (whose centre must be
/// set unless it is a box), in input order.
template <typename Cloud>
std::vector<int> crop_to_workspace(const Cloud& cloud, const Workspace& ws) {
  std::vector<int> kept;
  const std::size_t n = cloud.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("finst::crop_to_workspace: more than 2^31 points");
  if (ws.is_box()) {
    const Eigen::Vector3f lo = *ws.box_min, hi = *ws.box_max;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& p = cloud[i];
      if (detail::finite_xyz(p) && p.x >= lo.x() && p.x <= hi.x() && p.y >= lo.y() && p.y <= hi.y() && p.z >= lo.z() &&
          p.z <= hi.z())
        kept.push_back(static_cast<int>(i));
    }
    return kept;
  }
  if (!ws.centre) throw std::invalid_argument("finst::crop_to_workspace: the workspace has no centre yet");
  const Eigen::Vector3f c = *ws.centre;
  const float r2 = ws.radius * ws.radius;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = cloud[i];
    const float dx = p.x - c.x(), dy = p.y - c.y(), dz = p.z - c.z();
    if (dx * dx + dy * dy + dz * dz <= r2) kept.push_back(static_cast<int>(i));  // false for NaN
  }
  return kept;
}

/// All finite points' indices.
template <typename Cloud>
std::vector<int> finite_indices(const Cloud& cloud) {
  std::vector<int> kept;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (detail::finite_xyz(cloud[i])) kept.push_back(static_cast<int>(i));
  return kept;
}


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

/// The voxel grid of the points `cloud[i]` for which `select(i)` holds, i in
/// [0, n) visited in order; the core of voxelize() and voxelize_workspace().
/// One pass over the points: each point's cell; its voxel id from the dense
/// table when `box` is given and holds the cell, otherwise through the last
/// two keys seen (noise makes neighbouring points alternate between two
/// voxels) or an open-addressing hash table of (key, id) slots kept empty
/// between calls, at most half full, grown by doubling.
template <typename Cloud, typename Select>
VoxelGrid voxelize_selected(const Cloud& cloud, std::size_t n, Select&& select, float leaf, VoxelScratch& s,
                            const std::optional<CellBox>& box = std::nullopt) {
  if (!(leaf > 0) || !std::isfinite(leaf)) throw std::invalid_argument("finst::voxelize: leaf must be > 0");
  VoxelGrid grid;
  grid.leaf = leaf;
  const float inv = 1.0f / leaf;
  constexpr float kLimit = 1 << 20;
  const std::uint64_t empty = ~std::uint64_t{0};
  std::size_t capacity = std::max<std::size_t>(s.table.size(), 1 << 12);
  const auto rebuild = [&](std::size_t cap) {
    for (const std::size_t slot : s.used) s.table[slot].key = empty;
    s.table.assign(cap, {empty, 0});
    s.used.clear();
  };
  if (s.table.size() != capacity) rebuild(capacity);
  int shift = 64;
  for (std::size_t c = capacity; c > 1; c >>= 1) --shift;
  const auto insert = [&](std::uint64_t key, int id_if_new) -> int {
    std::size_t slot = static_cast<std::size_t>((key * 0x9e3779b97f4a7c15ull) >> shift);
    while (s.table[slot].key != empty && s.table[slot].key != key) slot = (slot + 1) & (capacity - 1);
    if (s.table[slot].key == empty) {
      s.table[slot] = {key, id_if_new};
      s.used.push_back(slot);
    }
    return s.table[slot].id;
  };
  s.voxel_keys.clear();
  s.sums.clear();
  s.point_voxel.clear();
  s.point_voxel.reserve(n);
  grid.points.reserve(n);
  const auto clear_tables = [&] {
    for (const std::size_t slot : s.used) s.table[slot].key = empty;
    s.used.clear();
    for (const std::size_t cell : s.dense_used) s.dense[cell] = -1;
    s.dense_used.clear();
  };
  // Dense ids over `box`, when given: x fastest, as the image's rows run.
  const Eigen::Vector3i dlo = box ? box->lo : Eigen::Vector3i::Zero();
  const Eigen::Vector3i dext = box ? Eigen::Vector3i(box->hi - box->lo + Eigen::Vector3i::Ones()) : Eigen::Vector3i::Zero();
  if (box) {
    const std::size_t cells = static_cast<std::size_t>(dext.x()) * static_cast<std::size_t>(dext.y()) * static_cast<std::size_t>(dext.z());
    if (s.dense.size() < cells) s.dense.assign(cells, -1);
  }
  const auto add = [&](int id, const auto& p) {
    auto& a = s.sums[static_cast<std::size_t>(id)];
    a.x += p.x;
    a.y += p.y;
    a.z += p.z;
    ++a.n;
  };
  const auto new_voxel = [&](std::uint64_t key) {
    s.voxel_keys.push_back(key);
    s.sums.push_back({0.0f, 0.0f, 0.0f, 0});
    return static_cast<int>(s.voxel_keys.size() - 1);
  };
  std::uint64_t key0 = empty, key1 = empty;
  int id0 = -1, id1 = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (!select(i)) continue;
    const auto& p = cloud[i];
    const float fx = p.x * inv, fy = p.y * inv, fz = p.z * inv;
    if (!(std::abs(fx) < kLimit && std::abs(fy) < kLimit && std::abs(fz) < kLimit)) {
      clear_tables();
      throw std::invalid_argument("finst::voxelize: a point lies beyond 2^20 voxels from the origin");
    }
    const int cx = static_cast<int>(fast_floor(fx)), cy = static_cast<int>(fast_floor(fy)), cz = static_cast<int>(fast_floor(fz));
    const auto b = [](int v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + (1 << 20)); };
    int id;
    if (box) {
      const unsigned ux = static_cast<unsigned>(cx - dlo.x()), uy = static_cast<unsigned>(cy - dlo.y()),
                     uz = static_cast<unsigned>(cz - dlo.z());
      if (ux < static_cast<unsigned>(dext.x()) && uy < static_cast<unsigned>(dext.y()) && uz < static_cast<unsigned>(dext.z())) {
        const std::size_t cell = ux + static_cast<std::size_t>(dext.x()) * (uy + static_cast<std::size_t>(dext.y()) * uz);
        id = s.dense[cell];
        if (id < 0) {
          id = s.dense[cell] = new_voxel((b(cz) << 42) | (b(cy) << 21) | b(cx));
          s.dense_used.push_back(cell);
        }
        add(id, p);
        s.point_voxel.push_back(id);
        grid.points.push_back(static_cast<int>(i));
        continue;
      }
    }
    const std::uint64_t key = (b(cz) << 42) | (b(cy) << 21) | b(cx);
    if (key == key0) {
      id = id0;
    } else if (key == key1) {
      id = id1;
      std::swap(key0, key1), std::swap(id0, id1);
    } else {
      const int fresh = static_cast<int>(s.voxel_keys.size());
      id = insert(key, fresh);
      if (id == fresh) {
        new_voxel(key);
        if (2 * s.used.size() > capacity) {  // grow and re-insert the hashed voxels
          capacity *= 2;
          --shift;
          std::vector<std::pair<std::uint64_t, int>> hashed;
          for (const std::size_t slot : s.used) hashed.emplace_back(s.table[slot].key, s.table[slot].id);
          rebuild(capacity);
          for (const auto& [k, v] : hashed) insert(k, v);
        }
      }
      key1 = key0, id1 = id0;
      key0 = key, id0 = id;
    }
    add(id, p);
    s.point_voxel.push_back(id);
    grid.points.push_back(static_cast<int>(i));
  }
  // Voxels in (z, y, x) cell order, as pcl::VoxelGrid orders them.
  const std::size_t m = s.voxel_keys.size();
  std::vector<std::pair<std::uint64_t, int>> order(m);
  if (box && s.used.empty()) {
    // Every voxel in the dense box, whose cell index (x fastest) orders the
    // voxels as their keys do: two counting-sort passes of 11 bits.
    static_assert(kMaxDenseCells <= (std::int64_t{1} << 22), "two passes of 11 bits");
    std::vector<int> ids(m), next(m);
    for (std::size_t v = 0; v < m; ++v) ids[v] = static_cast<int>(v);
    for (const int shift : {0, 11}) {
      std::array<std::size_t, 2049> start{};
      for (const int v : ids) ++start[((s.dense_used[static_cast<std::size_t>(v)] >> shift) & 2047) + 1];
      for (std::size_t b2 = 1; b2 < start.size(); ++b2) start[b2] += start[b2 - 1];
      for (const int v : ids) next[start[(s.dense_used[static_cast<std::size_t>(v)] >> shift) & 2047]++] = v;
      ids.swap(next);
    }
    for (std::size_t r = 0; r < m; ++r) order[r] = {s.voxel_keys[static_cast<std::size_t>(ids[r])], ids[r]};
  } else {
    for (std::size_t v = 0; v < m; ++v) order[v] = {s.voxel_keys[v], static_cast<int>(v)};
    std::sort(order.begin(), order.end());
  }
  clear_tables();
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
    const std::uint64_t key = order[r].first;
    const auto cell = [&](int at) { return static_cast<int>(static_cast<std::int64_t>((key >> at) & 0x1fffff) - (1 << 20)); };
    grid.cells[r] = Eigen::Vector3i(cell(0), cell(21), cell(42));
  }
  grid.voxel_of.resize(s.point_voxel.size());
  for (std::size_t k = 0; k < s.point_voxel.size(); ++k) grid.voxel_of[k] = rank[static_cast<std::size_t>(s.point_voxel[k])];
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

/// Crop and voxel grid in one pass: voxelize(cloud, crop_to_workspace(cloud, ws), leaf).
template <typename Cloud>
VoxelGrid voxelize_workspace(const Cloud& cloud, const Workspace& ws, float leaf, detail::VoxelScratch& scratch) {
  if (cloud.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("finst::voxelize_workspace: more than 2^31 points");
  if (ws.is_box()) {
    const Eigen::Vector3f lo = *ws.box_min, hi = *ws.box_max;
    return detail::voxelize_selected(
        cloud, cloud.size(),
        [&](std::size_t i) {
          const auto& p = cloud[i];
          return detail::finite_xyz(p) && p.x >= lo.x() && p.x <= hi.x() && p.y >= lo.y() && p.y <= hi.y() &&
                 p.z >= lo.z() && p.z <= hi.z();
        },
        leaf, scratch, detail::dense_cells(lo, hi, leaf));
  }
  if (!ws.centre) throw std::invalid_argument("finst::voxelize_workspace: the workspace has no centre yet");
  const Eigen::Vector3f c = *ws.centre;
  const float r2 = ws.radius * ws.radius;
  return detail::voxelize_selected(
      cloud, cloud.size(),
      [&](std::size_t i) {
        const auto& p = cloud[i];
        const float dx = p.x - c.x(), dy = p.y - c.y(), dz = p.z - c.z();
        return dx * dx + dy * dy + dz * dz <= r2;  // false for NaN
      },
      leaf, scratch, detail::dense_cells(c - Eigen::Vector3f::Constant(ws.radius), c + Eigen::Vector3f::Constant(ws.radius), leaf));
}

/// A plane n·p + d = 0 with unit normal n oriented towards the camera (the
/// origin), so that the signed distance n·p + d is positive on the camera's
/// side.
struct Plane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float d = 0;
  float distance(const Eigen::Vector3f& p) const { return normal.dot(p) + d; }
};

struct PlaneFit {
  Plane plane;
  std::vector<int> inliers;  ///< indices into the points given, |distance| ≤ threshold
  bool refit_previous = false;  ///< true when last frame's plane was reused
};

struct PlaneParams {
  float threshold = 0.01f;       ///< [m] inlier distance (the paper: 10 mm)
  int max_iterations = 200;      ///< RANSAC hypotheses
  std::uint64_t seed = 42;       ///< RANSAC is seeded: same input → same plane
  /// A plane explaining less than this share of the workspace's voxels is not
  /// a table (a slab through an object explains ~20 %; the table, most).
  float min_inlier_fraction = 0.3f;
  std::size_t min_inliers = 50;
  /// Reuse last frame's plane while it explains at least this share of its
  /// own previous inlier count.
  float reuse_fraction = 0.7f;
  void validate() const {
    if (!(threshold > 0) || !std::isfinite(threshold)) throw std::invalid_argument("finst::PlaneParams: threshold must be > 0");
    if (max_iterations < 1) throw std::invalid_argument("finst::PlaneParams: max_iterations must be >= 1");
    if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
      throw std::invalid_argument("finst::PlaneParams: min_inlier_fraction must be in [0, 1]");
    if (!(reuse_fraction >= 0 && reuse_fraction <= 1))
      throw std::invalid_argument("finst::PlaneParams: reuse_fraction must be in [0, 1]");
  }
};

namespace detail {

inline Plane orient_to_camera(Plane p) {
  if (p.d < 0) p.normal = -p.normal, p.d = -p.d;
  return p;
}

/// Least-squares plane (the smallest principal axis of the points' scatter).
inline std::optional<Plane> fit_plane(const std::vector<Eigen::Vector3f>& pts, const std::vector<int>& which) {
  if (which.size() < 3) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const int i : which) mean += pts[static_cast<std::size_t>(i)].cast<double>();
  mean /= static_cast<double>(which.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const int i : which) {
    const Eigen::Vector3d q = pts[static_cast<std::size_t>(i)].cast<double>() - mean;
    scatter.noalias() += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  if (!n.allFinite()) return std::nullopt;
  Plane p;
  p.normal = n.cast<float>().normalized();
  p.d = static_cast<float>(-n.dot(mean));
  return orient_to_camera(p);
}

inline std::vector<int> inliers_of(const Plane& plane, const std::vector<Eigen::Vector3f>& pts, float threshold) {
  std::vector<int> in;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (std::abs(plane.distance(pts[i])) <= threshold) in.push_back(static_cast<int>(i));
  return in;
}

}  // namespace detail

/// The dominant plane of `points` by seeded RANSAC, refined by least squares on
/// its inliers (as pcl::SACSegmentation with optimised coefficients). With a
/// `previous` plane, that plane is refitted on its current inliers instead and
/// full RANSAC runs only when it explains fewer than reuse_fraction × its last
/// inlier count (`previous_inliers`). Returns nothing when no plane has
/// min_inliers and min_inlier_fraction of the points (no table in view).
inline std::optional<PlaneFit> find_plane(const std::vector<Eigen::Vector3f>& points, const PlaneParams& params,
                                          const std::optional<Plane>& previous = std::nullopt,
                                          std::size_t previous_inliers = 0) {
  params.validate();
  const std::size_t n = points.size();
  const std::size_t needed =
      std::max(params.min_inliers, static_cast<std::size_t>(std::ceil(params.min_inlier_fraction * n)));
  const auto accept = [&](const Plane& p, bool reused) -> std::optional<PlaneFit> {
    // Refine once on the inliers, then take the refined plane's inliers.
    std::vector<int> in = detail::inliers_of(p, points, params.threshold);
    if (in.size() < std::max<std::size_t>(needed, 3)) return std::nullopt;
    const auto refined = detail::fit_plane(points, in);
    if (!refined) return std::nullopt;
    PlaneFit fit{*refined, detail::inliers_of(*refined, points, params.threshold), reused};
    if (fit.inliers.size() < needed) return std::nullopt;
    return fit;
  };
  if (previous) {
    const std::size_t still = detail::inliers_of(*previous, points, params.threshold).size();
    if (static_cast<double>(still) >= params.reuse_fraction * static_cast<double>(previous_inliers)) {
      if (auto fit = accept(*previous, true)) return fit;
    }
  }
  if (n < 3) return std::nullopt;
  Rng rng(params.seed);
  Plane best;
  std::size_t best_count = 0;
  // Adaptive stopping (as PCL's RANSAC): enough hypotheses that one of them
  // is all-inlier with probability 0.99, given the best inlier ratio so far.
  double needed_iterations = params.max_iterations;
  for (int it = 0; it < params.max_iterations && it < needed_iterations; ++it) {
    const auto pick = [&]() { return static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)); };
    const std::size_t a = pick(), b = pick(), c = pick();
    if (a == b || b == c || a == c) continue;
    const Eigen::Vector3f nrm = (points[b] - points[a]).cross(points[c] - points[a]);
    const float len = nrm.norm();
    if (!(len > 1e-12f)) continue;  // collinear sample
    Plane p;
    p.normal = nrm / len;
    p.d = -p.normal.dot(points[a]);
    std::size_t count = 0;
    for (const auto& q : points) count += std::abs(p.distance(q)) <= params.threshold;
    if (count > best_count) {
      best_count = count, best = p;
      const double w = static_cast<double>(count) / static_cast<double>(n);
      const double miss = 1.0 - w * w * w;
      needed_iterations = miss <= 0 ? 0 : std::log(0.01) / std::log(std::max(miss, 1e-12));
    }
  }
  if (best_count < std::max<std::size_t>(needed, 3)) return std::nullopt;
  return accept(detail::orient_to_camera(best), false);
}

}  // namespace finst

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The front end's first steps (SPEC §1): the workspace and its crop (in one
// pass with the voxel grid of voxel_grid.hpp), and the table plane. Templated
// on the cloud type like voxel_grid.hpp; no PCL header.
#pragma once

#include "finst/rng.hpp"
#include "finst/voxel_grid.hpp"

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
  /// Whether `p` (inside the workspace) lies within `margin` of its boundary:
  /// where something reaching in from outside is cut off. False while the
  /// sphere's centre is unset.
  bool near_boundary(const Eigen::Vector3f& p, float margin) const {
    if (is_box())
      return ((p - *box_min).array() <= margin).any() || ((*box_max - p).array() <= margin).any();
    return centre && (p - *centre).norm() >= radius - margin;
  }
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


/// Crop and voxel grid in one go: voxelize(cloud, crop_to_workspace(cloud, ws), leaf),
/// into `grid`, whose buffers are reused (a stream that passes the same grid
/// and scratch frame after frame allocates nothing once they have grown).
template <typename Cloud>
void voxelize_workspace(const Cloud& cloud, const Workspace& ws, float leaf, detail::VoxelScratch& scratch, VoxelGrid& grid) {
  if (cloud.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("finst::voxelize_workspace: more than 2^31 points");
  if (ws.is_box()) {
    const Eigen::Vector3f lo = *ws.box_min, hi = *ws.box_max;
    detail::voxelize_selected(
        cloud, cloud.size(),
        [&cloud, lo, hi](std::size_t i) {  // by value: kept in registers across the loop's stores
          const auto& p = cloud[i];
          return detail::finite_xyz(p) && p.x >= lo.x() && p.x <= hi.x() && p.y >= lo.y() && p.y <= hi.y() &&
                 p.z >= lo.z() && p.z <= hi.z();
        },
        leaf, scratch, grid, detail::dense_cells(lo, hi, leaf));
    return;
  }
  if (!ws.centre) throw std::invalid_argument("finst::voxelize_workspace: the workspace has no centre yet");
  const Eigen::Vector3f c = *ws.centre;
  const float r2 = ws.radius * ws.radius;
  detail::voxelize_selected(
      cloud, cloud.size(),
      [&cloud, c, r2](std::size_t i) {  // by value: kept in registers across the loop's stores
        const auto& p = cloud[i];
        const float dx = p.x - c.x(), dy = p.y - c.y(), dz = p.z - c.z();
        return dx * dx + dy * dy + dz * dz <= r2;  // false for NaN
      },
      leaf, scratch, grid, detail::dense_cells(c - Eigen::Vector3f::Constant(ws.radius), c + Eigen::Vector3f::Constant(ws.radius), leaf));
}

/// The same into a new grid.
template <typename Cloud>
VoxelGrid voxelize_workspace(const Cloud& cloud, const Workspace& ws, float leaf, detail::VoxelScratch& scratch) {
  VoxelGrid grid;
  voxelize_workspace(cloud, ws, leaf, scratch, grid);
  return grid;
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

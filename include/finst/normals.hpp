// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Surface normals of voxels: the direction of least spread of the points
// around a voxel, turned towards the eye. A voxel starts from the moments of
// its own input points (or of its centroid alone); each pass sums them over
// the 3×3×3 cells around it, so that one pass sees the 3 cm around a 10 mm
// voxel and two weigh the 5×5×5 cells by a triangular kernel at 2·27
// look-ups instead of 125. No PCL type.
#pragma once

#include "finst/voxel_grid.hpp"

#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace finst {

struct NormalParams {
  /// Start from each voxel's input points (true) or from its centroid
  bool from_points = true;
  int passes = 1;  ///< sums over the 3×3×3 cells around a voxel: the reach is `passes` cells
  /// A neighbourhood whose second spread is below this fraction of its first
  /// is a line (or a point): no surface, no normal (NaN).
  float min_planarity = 0.01f;
  /// A voxel with at least this many moments of its own (input points, with
  /// `from_points`) takes its normal from them alone, without the passes:
  /// sharp at creases where its points suffice. 0: never.
  std::size_t own_points = 40;
  void validate() const {
    if (passes < 0 || passes > 4) throw std::invalid_argument("finst::NormalParams: passes must be in [0, 4]");
    if (!(min_planarity >= 0 && min_planarity < 1))
      throw std::invalid_argument("finst::NormalParams: min_planarity must be in [0, 1)");
  }
};

namespace detail {
/// Zeroth, first and second moments of a set of points (10 sums), relative
/// to an origin near them.
struct Moments {
  std::array<double, 10> m{};  // n, x, y, z, xx, xy, xz, yy, yz, zz
  void add(const Eigen::Vector3d& p) {
    m[0] += 1, m[1] += p.x(), m[2] += p.y(), m[3] += p.z();
    m[4] += p.x() * p.x(), m[5] += p.x() * p.y(), m[6] += p.x() * p.z();
    m[7] += p.y() * p.y(), m[8] += p.y() * p.z(), m[9] += p.z() * p.z();
  }
  void add(const Moments& o) {
    for (std::size_t k = 0; k < m.size(); ++k) m[k] += o.m[k];
  }
};
}  // namespace detail

namespace detail {
/// The normals of `voxels` from the moments `moments` of each (one per
/// entry): summed over the 3×3×3 cells params.passes times, then the
/// direction of least spread, turned towards `eye`.
inline std::vector<Eigen::Vector3f> normals_of_moments(const VoxelGrid& grid, const std::vector<int>& voxels,
                                                       std::vector<Moments> moments, const Eigen::Vector3f& eye,
                                                       const NormalParams& params, const VoxelNeighbours* index) {
  const std::size_t n = voxels.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> normals(n, Eigen::Vector3f::Constant(nan));
  if (n == 0) return normals;
  std::vector<int> position(grid.size(), -1);
  for (std::size_t k = 0; k < n; ++k) position[static_cast<std::size_t>(voxels[k])] = static_cast<int>(k);
  std::optional<VoxelNeighbours> own_index;
  if (!index) index = &own_index.emplace(grid, voxels, [](std::size_t) { return true; });
  std::vector<Moments> next(n);
  const std::vector<Moments> own = params.own_points > 0 ? moments : std::vector<Moments>();
  for (int pass = 0; pass < params.passes; ++pass) {
    for (std::size_t k = 0; k < n; ++k) {
      Moments sum;
      index->for_each_neighbour(grid.cells[static_cast<std::size_t>(voxels[k])], 1, [&](int u) {
        const int at = position[static_cast<std::size_t>(u)];
        if (at >= 0) sum.add(moments[static_cast<std::size_t>(at)]);
      });
      next[k] = sum;
    }
    moments.swap(next);
  }
  for (std::size_t k = 0; k < own.size(); ++k)
    if (own[k].m[0] >= static_cast<double>(params.own_points)) moments[k] = own[k];
  for (std::size_t k = 0; k < n; ++k) {
    const auto& m = moments[k].m;
    if (m[0] < 3) continue;
    const Eigen::Vector3d mean(m[1] / m[0], m[2] / m[0], m[3] / m[0]);
    Eigen::Matrix3d c;
    c << m[4], m[5], m[6], m[5], m[7], m[8], m[6], m[8], m[9];
    c = c / m[0] - mean * mean.transpose();
    // The covariance in double (its moments are sums about a far origin);
    // its eigenvectors in float, as precise as the normals are kept.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
    eig.computeDirect(c.cast<float>());
    const Eigen::Vector3f& l = eig.eigenvalues();  // ascending
    if (!(l(2) > 0) || !(l(1) > params.min_planarity * l(2))) continue;
    Eigen::Vector3f normal = eig.eigenvectors().col(0).normalized();
    const Eigen::Vector3f p = grid.centroids[static_cast<std::size_t>(voxels[k])];
    if (normal.dot(eye - p) < 0) normal = -normal;
    if (normal.allFinite()) normals[k] = normal;
  }
  return normals;
}
}  // namespace detail

/// Per entry of `voxels` (voxels of `grid`), its unit normal turned towards
/// `eye` (n · (eye − p) ≥ 0) from the centroids of the voxels within
/// params.passes cells (`from_points` is not read), or NaN where they are no
/// surface: fewer than three voxels, or a line (NormalParams). Only the
/// voxels of the list are neighbours of each other. `index`: a neighbour
/// index over them (or more) to reuse; built when not given.
inline std::vector<Eigen::Vector3f> voxel_normals(const VoxelGrid& grid, const std::vector<int>& voxels,
                                                  const Eigen::Vector3f& eye, const NormalParams& params = {},
                                                  const VoxelNeighbours* index = nullptr) {
  params.validate();
  if (voxels.empty()) return {};
  const Eigen::Vector3d origin = grid.centroids[static_cast<std::size_t>(voxels.front())].cast<double>();
  std::vector<detail::Moments> moments(voxels.size());
  for (std::size_t k = 0; k < voxels.size(); ++k)
    moments[k].add(grid.centroids[static_cast<std::size_t>(voxels[k])].cast<double>() - origin);
  return detail::normals_of_moments(grid, voxels, std::move(moments), eye, params, index);
}

/// The same from the input points of the voxels within params.passes cells
/// (`cloud` is the cloud `grid` was made of): with no pass, a voxel's own
/// points alone (NaN below three, or in a line). `also(k, p)` is called for
/// every input point p of voxels[k], in the pass that reads them (a caller
/// that needs more of the same points reads them once).
template <typename Cloud, typename Also>
std::vector<Eigen::Vector3f> voxel_point_normals(const Cloud& cloud, const VoxelGrid& grid, const std::vector<int>& voxels,
                                                 const Eigen::Vector3f& eye, const NormalParams& params,
                                                 const VoxelNeighbours* index, Also&& also) {
  params.validate();
  if (voxels.empty()) return {};
  std::vector<int> position(grid.size(), -1);
  for (std::size_t k = 0; k < voxels.size(); ++k) position[static_cast<std::size_t>(voxels[k])] = static_cast<int>(k);
  const Eigen::Vector3d origin = grid.centroids[static_cast<std::size_t>(voxels.front())].cast<double>();
  std::vector<detail::Moments> moments(voxels.size());
  for (std::size_t k = 0; k < grid.points.size(); ++k) {
    const int at = position[static_cast<std::size_t>(grid.voxel_of[k])];
    if (at < 0) continue;
    const auto& p = cloud[static_cast<std::size_t>(grid.points[k])];
    moments[static_cast<std::size_t>(at)].add(Eigen::Vector3d(p.x, p.y, p.z) - origin);
    also(static_cast<std::size_t>(at), p);
  }
  return detail::normals_of_moments(grid, voxels, std::move(moments), eye, params, index);
}

template <typename Cloud>
std::vector<Eigen::Vector3f> voxel_point_normals(const Cloud& cloud, const VoxelGrid& grid, const std::vector<int>& voxels,
                                                 const Eigen::Vector3f& eye, const NormalParams& params = {},
                                                 const VoxelNeighbours* index = nullptr) {
  return voxel_point_normals(cloud, grid, voxels, eye, params, index, [](std::size_t, const auto&) {});
}

}  // namespace finst

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// One surface seen on both sides of a nearer object: a box behind a can shows
// left and right of it as two regions that nothing in 3-D connects. In the
// organized image a row (or column) that leaves one region, crosses only
// points nearer to the eye than the line between the two ends (or no depth),
// and enters the other is a *bridge*; where the two ends' normals agree and
// each end lies on the other's tangent plane, the surface continues behind the
// occluder. Two regions with enough such bridges are one. No PCL type.
#pragma once

#include "finst/convex_segmentation.hpp"
#include "finst/voxel_grid.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

namespace finst {

struct OcclusionJoin {
  bool enabled = true;
  /// Image rows and columns that bridge two regions across a nearer object
  /// and continue the surface, at least.
  std::size_t min_bridges = 5;
  /// ... and at least this share of all the rows and columns that cross from
  /// one region to the other over nearer points.
  float min_bridge_share = 0.3f;
  /// [deg] the two ends' normals within this angle
  float max_angle_deg = 20.0f;
  /// [m] each end within this distance of the other end's tangent plane, plus
  /// `offset_slope` of the distance between them (a normal's error tilts the
  /// plane)
  float max_offset = 0.01f;
  float offset_slope = 0.1f;
  /// [m] every point between the ends nearer to the eye than the straight
  /// line between them by this much (an occluder, not the table or a gap)
  float margin = 0.01f;
  /// [m] each end's normal is the mean of its region's normals along the
  /// row (column) within this distance of it
  float side = 0.03f;
  void validate() const {
    if (!(min_bridge_share >= 0 && min_bridge_share <= 1))
      throw std::invalid_argument("finst::OcclusionJoin: min_bridge_share must be in [0, 1]");
    if (!(max_angle_deg >= 0 && max_angle_deg <= 90))
      throw std::invalid_argument("finst::OcclusionJoin: max_angle_deg must be in [0, 90]");
    if (!(max_offset >= 0) || !std::isfinite(max_offset))
      throw std::invalid_argument("finst::OcclusionJoin: max_offset must be finite and >= 0");
    if (!(offset_slope >= 0) || !std::isfinite(offset_slope))
      throw std::invalid_argument("finst::OcclusionJoin: offset_slope must be finite and >= 0");
    if (!(margin >= 0) || !std::isfinite(margin)) throw std::invalid_argument("finst::OcclusionJoin: margin must be finite and >= 0");
    if (!(side >= 0) || !std::isfinite(side)) throw std::invalid_argument("finst::OcclusionJoin: side must be finite and >= 0");
    if (min_bridges < 1) throw std::invalid_argument("finst::OcclusionJoin: min_bridges must be >= 1");
  }
};

namespace detail {
template <typename Cloud, typename = void>
struct has_image_size : std::false_type {};
template <typename Cloud>
struct has_image_size<Cloud, std::void_t<decltype(std::declval<const Cloud&>().width), decltype(std::declval<const Cloud&>().height)>>
    : std::true_type {};

/// Width and height of an organized cloud (an image of points, height > 1);
/// {0, 0} for any other.
template <typename Cloud>
std::pair<std::size_t, std::size_t> image_size(const Cloud& cloud) {
  if constexpr (has_image_size<Cloud>::value) {
    const std::size_t w = cloud.width, h = cloud.height;
    if (h > 1 && w > 1 && w * h == cloud.size()) return {w, h};
  }
  return {0, 0};
}
}  // namespace detail

/// The regions `regions` (positions into `voxels`, the voxels of `grid` they
/// were made of; `normals` one unit normal per position, NaN where none) with
/// those that bridge each other behind a nearer object (OcclusionJoin) made
/// one, in convex_regions' order (largest first). `cloud` is the organized cloud the grid was made from (`grid.points`
/// index it); any other cloud, or fewer than two regions, gives `regions`
/// back unchanged. Joins are transitive. `pixels`, when given, is a buffer
/// the caller keeps between frames (empty, or one entry per pixel, all −1;
/// left so): a stream need not clear a whole image each frame.
template <typename Cloud>
std::vector<std::vector<int>> join_behind_occluders(const Cloud& cloud, const VoxelGrid& grid, const std::vector<int>& voxels,
                                                    std::vector<std::vector<int>> regions,
                                                    const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3f& eye,
                                                    const OcclusionJoin& params, std::vector<int>* pixels = nullptr) {
  params.validate();
  if (normals.size() != voxels.size()) throw std::invalid_argument("finst::join_behind_occluders: one normal per voxel");
  for (const int v : voxels)
    if (v < 0 || static_cast<std::size_t>(v) >= grid.size()) throw std::invalid_argument("finst::join_behind_occluders: voxels must be the grid's");
  for (const auto& r : regions)
    for (const int k : r)
      if (k < 0 || static_cast<std::size_t>(k) >= voxels.size())
        throw std::invalid_argument("finst::join_behind_occluders: regions must be positions into voxels");
  const auto [width, height] = detail::image_size(cloud);
  if (!params.enabled || regions.size() < 2 || width == 0) return regions;
  // Per pixel: its object voxel (position into `voxels`) where that voxel is
  // in a region, -1 elsewhere. Only the box of pixels the regions reach is
  // scanned.
  // `position`: per grid voxel, its position into `voxels` where it is in a
  // region, −1 elsewhere.
  std::vector<int> position(grid.size(), -1), region_of(voxels.size(), -1);
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (const int k : regions[r]) {
      region_of[static_cast<std::size_t>(k)] = static_cast<int>(r);
      position[static_cast<std::size_t>(voxels[static_cast<std::size_t>(k)])] = k;
    }
  std::vector<int> own;
  std::vector<int>& pixel_voxel = pixels ? *pixels : own;
  if (pixel_voxel.size() != width * height) pixel_voxel.assign(width * height, -1);
  std::size_t x0 = width, x1 = 0, y0 = height, y1 = 0;
  std::size_t row = 0, row_start = 0;  // the row of the last pixel, and its first pixel
  // Every pixel written lies in the box [x0, x1] × [y0, y1]: all −1 again on
  // the way out.
  struct Restore {
    std::vector<int>& image;
    const std::size_t &width, &x0, &x1, &y0, &y1;
    ~Restore() {
      if (x0 > x1) return;
      for (std::size_t y = y0; y <= y1; ++y) std::fill_n(image.begin() + static_cast<std::ptrdiff_t>(y * width + x0), x1 - x0 + 1, -1);
    }
  } restore{pixel_voxel, width, x0, x1, y0, y1};
  for (std::size_t k = 0; k < grid.points.size(); ++k) {
    const int at = position[static_cast<std::size_t>(grid.voxel_of[k])];
    if (at < 0) continue;
    const std::size_t i = static_cast<std::size_t>(grid.points[k]);
    if (i >= pixel_voxel.size()) return regions;  // not this cloud's grid
    pixel_voxel[i] = at;
    if (i < row_start || i - row_start >= width) row = i / width, row_start = row * width;  // (points mostly come in image order)
    x0 = std::min(x0, i - row_start), x1 = std::max(x1, i - row_start), y0 = std::min(y0, row), y1 = std::max(y1, row);
  }
  if (x0 > x1) return regions;
  const float cos_angle = std::cos(params.max_angle_deg * (3.14159265358979f / 180.0f));
  struct Count {
    std::size_t crossings = 0, bridges = 0;
  };
  std::map<std::pair<int, int>, Count> pairs;  // (lower region, higher region)
  const auto range = [&](std::size_t i) -> float {
    const auto& q = cloud[i];
    const Eigen::Vector3f x(q.x, q.y, q.z);
    return x.allFinite() ? (x - eye).norm() : -1.0f;
  };
  // The mean normal of the region's voxels met from pixel `end` outwards
  // (`step` apart, within the scan's line [lo, hi]) within `params.side` of
  // `at`, the end's centroid: the voxels at a region's silhouette have half a
  // neighbourhood, and tilted normals.
  const float side2 = params.side * params.side;
  const auto side_normal = [&](std::size_t end, std::ptrdiff_t step, std::size_t lo, std::size_t hi, int region,
                               const Eigen::Vector3f& at) {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (auto i = static_cast<std::ptrdiff_t>(end); i >= static_cast<std::ptrdiff_t>(lo) && i <= static_cast<std::ptrdiff_t>(hi); i += step) {
      const int k = pixel_voxel[static_cast<std::size_t>(i)];
      if (k < 0) continue;
      if (region_of[static_cast<std::size_t>(k)] != region) break;
      const auto v = static_cast<std::size_t>(voxels[static_cast<std::size_t>(k)]);
      if ((grid.centroids[v] - at).squaredNorm() > side2) break;
      if (normals[static_cast<std::size_t>(k)].allFinite()) sum += normals[static_cast<std::size_t>(k)];
    }
    return sum.squaredNorm() > 0 ? Eigen::Vector3f(sum.normalized()) : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  };
  // The pixels from → to, `step` apart on the line [lo, hi], `from` the
  // scan's anchor and `to` the next pixel of a region not nearer than it;
  // the pixels between may be of other regions (the occluder), of none, or
  // without depth.
  const auto cross = [&](std::size_t from, std::size_t to, std::size_t step, std::size_t lo, std::size_t hi) {
    const int ka = pixel_voxel[from], kb = pixel_voxel[to];
    const int ra = region_of[static_cast<std::size_t>(ka)], rb = region_of[static_cast<std::size_t>(kb)];
    if (ra == rb || to - from == step) return;
    const float da = range(from), db = range(to);
    if (!(da > 0 && db > 0)) return;
    const std::size_t n = (to - from) / step;
    bool nearer = false;
    for (std::size_t j = 1; j < n; ++j) {
      const float d = range(from + j * step);
      if (d < 0) continue;  // no depth
      const float t = static_cast<float>(j) / static_cast<float>(n);
      const float line = (1 - t) * da + t * db;
      if (!(d < line - params.margin)) return;  // something at or behind the line: no occluder
      nearer = true;
    }
    if (!nearer) return;
    Count& c = pairs[{std::min(ra, rb), std::max(ra, rb)}];
    ++c.crossings;
    const Eigen::Vector3f pa = grid.centroids[static_cast<std::size_t>(voxels[static_cast<std::size_t>(ka)])];
    const Eigen::Vector3f pb = grid.centroids[static_cast<std::size_t>(voxels[static_cast<std::size_t>(kb)])];
    const Eigen::Vector3f na = side_normal(from, -static_cast<std::ptrdiff_t>(step), lo, hi, ra, pa);
    const Eigen::Vector3f nb = side_normal(to, static_cast<std::ptrdiff_t>(step), lo, hi, rb, pb);
    if (!na.allFinite() || !nb.allFinite() || !(std::abs(na.dot(nb)) >= cos_angle)) return;
    const Eigen::Vector3f d = pb - pa;
    const float allowed = params.max_offset + params.offset_slope * d.norm();
    if (std::abs(na.dot(d)) <= allowed && std::abs(nb.dot(d)) <= allowed) ++c.bridges;
  };
  // One row or column: the last pixel of a region stays the anchor while the
  // pixels of other regions are nearer than it (an occluder); the next pixel
  // of a region that is not is the far end of a possible bridge. The rows and
  // the columns are scanned in one sweep in image order, each column keeping
  // its own anchor (a column's pixels lie a row apart in memory).
  // (A pixel's range is measured only where a line changes region.)
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  const std::size_t box_width = x1 - x0 + 1, last_row = y1 * width;
  std::vector<std::size_t> columns(box_width, none);  // per column, its anchor
  const auto visit = [&](std::size_t& anchor, std::size_t i, int k, std::size_t step, std::size_t lo, std::size_t hi) {
    if (anchor != none && region_of[static_cast<std::size_t>(k)] != region_of[static_cast<std::size_t>(pixel_voxel[anchor])]) {
      const float a = range(anchor), d = range(i);
      if (a > 0 && d > 0 && d < a - params.margin) return;  // in front of the anchor
      if (a > 0) cross(anchor, i, step, lo, hi);
    }
    anchor = i;
  };
  for (std::size_t y = y0; y <= y1; ++y) {
    std::size_t row_anchor = none;
    const std::size_t first = y * width + x0;
    for (std::size_t x = 0; x < box_width; ++x) {
      const std::size_t i = first + x;
      const int k = pixel_voxel[i];
      if (k < 0) continue;
      visit(row_anchor, i, k, 1, first, first + box_width - 1);
      visit(columns[x], i, k, width, y0 * width + x0 + x, last_row + x0 + x);
    }
  }
  std::vector<int> parent(regions.size());
  std::iota(parent.begin(), parent.end(), 0);
  bool joined = false;
  for (const auto& [pair, c] : pairs)
    if (c.bridges >= params.min_bridges && static_cast<float>(c.bridges) >= params.min_bridge_share * static_cast<float>(c.crossings))
      detail::unite(parent, pair.first, pair.second), joined = true;
  return joined ? detail::joined_regions(parent, regions) : regions;
}

}  // namespace finst

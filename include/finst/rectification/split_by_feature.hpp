// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Splitting a segment by features (SPEC §4): the voxels of one segment (or of
// the whole frame, for the feature-only method) shared among the objects it
// holds by individuation by feature; clusters of the voxels no model explains
// become new candidates, the rest join the part they touch; every input point
// follows its voxel, and the table-band points the part whose Gaussian is
// densest there.
#pragma once

#include "finst/colour_signature.hpp"
#include "finst/euclidean_clustering.hpp"
#include "finst/location_front_end.hpp"
#include "finst/rectification/individual.hpp"
#include "finst/voxel_grid.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

namespace finst {

namespace detail {

/// The Gaussian of voxel centroids on a grid of `leaf`.
inline Gaussian<double, 3> voxel_gaussian(const std::vector<Eigen::Vector3f>& pts, float leaf) {
  return fit_gaussian_by<double, 3>(pts.size(), [&](std::size_t k) -> const Eigen::Vector3f& { return pts[k]; }, voxel_variance(leaf));
}

/// One pass: every voxel of `voxels` without a part (−1 in `part_of_voxel`)
/// joins the part below `parts` of the nearest voxel that has one, within
/// `tolerance`; joins are applied after the pass (no chains). Returns how many
/// joined.
inline std::size_t attach_leftovers(const VoxelGrid& grid, const std::vector<int>& voxels, float tolerance,
                                    std::vector<int>& part_of_voxel, std::vector<std::vector<Eigen::Vector3f>>& part_pts,
                                    std::size_t parts) {
  std::vector<int> leftover;
  for (const int v : voxels)
    if (part_of_voxel[static_cast<std::size_t>(v)] < 0) leftover.push_back(v);
  if (leftover.empty()) return 0;
  const VoxelNeighbours labelled(grid, voxels, [&](std::size_t v) {
    const int q = part_of_voxel[v];
    return q >= 0 && q < static_cast<int>(parts);
  });
  if (labelled.empty()) return 0;
  const int reach = cells_within(tolerance, grid.leaf);
  std::vector<std::pair<int, int>> joins;  // (voxel, part)
  for (const int v : leftover) {
    const Eigen::Vector3f& x = grid.centroids[static_cast<std::size_t>(v)];
    float best = tolerance * tolerance;
    int part = -1;
    labelled.for_each_neighbour(grid.cells[static_cast<std::size_t>(v)], reach, [&](int u) {
      const float d2 = (grid.centroids[static_cast<std::size_t>(u)] - x).squaredNorm();
      if (d2 <= best) best = d2, part = part_of_voxel[static_cast<std::size_t>(u)];
    });
    if (part >= 0) joins.emplace_back(v, part);
  }
  for (const auto& [v, q] : joins) {
    part_of_voxel[static_cast<std::size_t>(v)] = q;
    part_pts[static_cast<std::size_t>(q)].push_back(grid.centroids[static_cast<std::size_t>(v)]);
  }
  return joins.size();
}

/// A point's colour (r, g, b) with a count of 1, to be summed.
template <typename P>
Eigen::Vector4f colour_of(const P& q) {
  return Eigen::Vector4f(static_cast<float>(q.r), static_cast<float>(q.g), static_cast<float>(q.b), 1.0f);
}

/// Per voxel of `voxels`, the sum of its input points' colours (r, g, b) and
/// their count in w: the points of `points` (a segment's) whose voxel is one
/// of them. Empty for a cloud without colour.
template <typename Cloud>
std::vector<Eigen::Vector4f> voxel_colour_sums(const Cloud& cloud, const std::vector<int>& voxel_of_point, const VoxelGrid& grid,
                                               const std::vector<int>& voxels, const std::vector<int>& points) {
  using Point = std::decay_t<decltype(cloud[0])>;
  if constexpr (!has_rgb_v<Point>) {
    return {};
  } else {
    std::vector<int> at(grid.size(), -1);
    for (std::size_t k = 0; k < voxels.size(); ++k) at[static_cast<std::size_t>(voxels[k])] = static_cast<int>(k);
    std::vector<Eigen::Vector4f> sums(voxels.size(), Eigen::Vector4f::Zero());
    for (const int i : points) {
      const int v = voxel_of_point[static_cast<std::size_t>(i)];
      const int k = v >= 0 ? at[static_cast<std::size_t>(v)] : -1;
      if (k < 0) continue;
      sums[static_cast<std::size_t>(k)] += colour_of(cloud[static_cast<std::size_t>(i)]);
    }
    return sums;
  }
}

/// Whether the outlier cluster `cluster` (positions in `voxels`) has the
/// colour of a part it touches (a labelled voxel within the clustering
/// tolerance): more of that object seen (an arm reaching further in, fingers
/// turned to the camera), not a new one. `colour`: per voxel of `voxels` its
/// colour sum (voxel_colour_sums).
inline bool grows_a_touching_part(const FrontEndFrame& f, const std::vector<int>& voxels, const std::vector<int>& cluster_voxels,
                                  const std::vector<Eigen::Vector4f>& colour, const std::vector<int>& part_of_voxel, std::size_t parts,
                                  const VoxelNeighbours& labelled, const std::vector<Eigen::Vector3f>& part_chroma, double max_chroma) {
  Eigen::Vector4f sum = Eigen::Vector4f::Zero();
  for (const int k : cluster_voxels) sum += colour[static_cast<std::size_t>(k)];
  const Eigen::Vector3f chroma = chromaticity_of_sum(sum);
  if (!chroma.allFinite()) return false;
  const int reach = cells_within(f.clustering.tolerance, f.voxels.leaf);
  const float tol2 = f.clustering.tolerance * f.clustering.tolerance;
  std::vector<char> touched(parts, 0);
  for (const int k : cluster_voxels) {
    const int v = voxels[static_cast<std::size_t>(k)];
    const Eigen::Vector3f& x = f.voxels.centroids[static_cast<std::size_t>(v)];
    labelled.for_each_neighbour(f.voxels.cells[static_cast<std::size_t>(v)], reach, [&](int u) {
      if ((f.voxels.centroids[static_cast<std::size_t>(u)] - x).squaredNorm() <= tol2)
        touched[static_cast<std::size_t>(part_of_voxel[static_cast<std::size_t>(u)])] = 1;
    });
  }
  for (std::size_t q = 0; q < parts; ++q)
    if (touched[q] && part_chroma[q].allFinite() && (part_chroma[q] - chroma).norm() <= max_chroma) return true;
  return false;
}

/// Outlier voxels (label −1 of `voxels`): their clusters at the frame's
/// clustering tolerance of at least min_new_voxels, whose mean lies outside
/// every part's Gaussian by inside_mahalanobis, that do not reach the
/// workspace's boundary (within edge_margin: more of something reaching in
/// from outside, the arm entering, which joins the part it touches) and are
/// not of the colour of a part they touch (within growth_chroma, where
/// `colour` is not empty: more of that part), become new parts numbered from
/// `parts` in `part_of_voxel`. Returns their voxels' centroids.
inline std::vector<std::vector<Eigen::Vector3f>> new_parts_of_outliers(
    const FrontEndFrame& f, const std::vector<int>& voxels, const std::vector<Eigen::Vector3f>& pts, const std::vector<int>& label,
    const std::vector<std::optional<Gaussian<double, 3>>>& part_gaussian, const RectificationParams& params,
    const std::vector<Eigen::Vector4f>& colour, std::vector<int>& part_of_voxel) {
  std::vector<Eigen::Vector3f> outlier_pts;
  std::vector<int> outlier_voxels, outlier_at;  // voxel, position in `voxels`
  for (std::size_t k = 0; k < voxels.size(); ++k)
    if (label[k] < 0) outlier_pts.push_back(pts[k]), outlier_voxels.push_back(voxels[k]), outlier_at.push_back(static_cast<int>(k));
  ClusteringParams cp = f.clustering;
  cp.min_size = 1;
  const Clusters outliers = euclidean_clusters(outlier_pts, cp);
  const std::size_t parts = part_gaussian.size();
  std::vector<std::vector<Eigen::Vector3f>> out;
  const double inside2 = params.inside_mahalanobis * params.inside_mahalanobis;
  // The parts' colours and a neighbour index of their voxels, for the colour
  // test: made when a cluster first comes to it (most splits have none).
  const bool by_colour = params.growth_chroma > 0 && !colour.empty() && parts > 0;
  std::vector<Eigen::Vector3f> part_chroma;
  std::optional<VoxelNeighbours> labelled;
  const auto prepare_colour_test = [&] {
    std::vector<Eigen::Vector4f> sums(parts, Eigen::Vector4f::Zero());
    for (std::size_t k = 0; k < voxels.size(); ++k)
      if (label[k] >= 0) sums[static_cast<std::size_t>(label[k])] += colour[k];
    for (const auto& s : sums) part_chroma.push_back(chromaticity_of_sum(s));
    labelled.emplace(f.voxels, voxels, [&](std::size_t v) {
      const int q = part_of_voxel[v];
      return q >= 0 && q < static_cast<int>(parts);
    });
  };
  for (const auto& cluster : outliers.clusters) {
    if (cluster.size() < static_cast<std::size_t>(params.min_new_voxels)) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int k : cluster) mean += outlier_pts[static_cast<std::size_t>(k)].cast<double>();
    mean /= static_cast<double>(cluster.size());
    bool inside = false;
    for (const auto& g : part_gaussian) inside = inside || (g && g->mahalanobis_squared(mean) <= inside2);
    if (inside) continue;
    if (params.edge_margin > 0) {
      const auto margin = static_cast<float>(params.edge_margin);
      const bool at_edge = std::any_of(cluster.begin(), cluster.end(), [&](int k) {
        return f.workspace.near_boundary(outlier_pts[static_cast<std::size_t>(k)], margin);
      });
      if (at_edge) continue;
    }
    if (by_colour) {
      if (!labelled) prepare_colour_test();
      std::vector<int> cluster_voxels;  // positions in `voxels`
      for (const int k : cluster) cluster_voxels.push_back(outlier_at[static_cast<std::size_t>(k)]);
      if (grows_a_touching_part(f, voxels, cluster_voxels, colour, part_of_voxel, parts, *labelled, part_chroma, params.growth_chroma))
        continue;
    }
    out.emplace_back();
    for (const int k : cluster) {
      part_of_voxel[static_cast<std::size_t>(outlier_voxels[static_cast<std::size_t>(k)])] = static_cast<int>(parts + out.size() - 1);
      out.back().push_back(outlier_pts[static_cast<std::size_t>(k)]);
    }
  }
  return out;
}

/// Every input point of `points`: its voxel's part; a point whose voxel is
/// not among the segment's `voxels` (a table-band point) goes to the part
/// whose Gaussian `g` is densest there. Per part, its points in input order.
template <typename Cloud>
std::vector<std::vector<int>> points_of_parts(const Cloud& cloud, const std::vector<int>& voxel_of_point, const std::vector<int>& voxels,
                                              const std::vector<int>& points, const std::vector<int>& part_of_voxel,
                                              const std::vector<std::optional<Gaussian<double, 3>>>& g) {
  std::vector<int> sorted_voxels = voxels;
  std::sort(sorted_voxels.begin(), sorted_voxels.end());
  std::vector<std::vector<int>> part_points(g.size());
  for (const int i : points) {
    const int v = voxel_of_point[static_cast<std::size_t>(i)];
    int q = v >= 0 ? part_of_voxel[static_cast<std::size_t>(v)] : -1;
    const bool in_segment = v >= 0 && std::binary_search(sorted_voxels.begin(), sorted_voxels.end(), v);
    if (q < 0 && !in_segment && v >= 0) {
      const auto& pt = cloud[static_cast<std::size_t>(i)];
      const Eigen::Vector3d x(pt.x, pt.y, pt.z);
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t p = 0; p < g.size(); ++p)
        if (g[p]) {
          const double l = log_density(*g[p], x);
          if (l > best) best = l, q = static_cast<int>(p);
        }
    }
    if (q >= 0) part_points[static_cast<std::size_t>(q)].push_back(i);
  }
  return part_points;
}

}  // namespace detail

/// Splits the voxels `voxels` of frame `f` (and the input points `points` they
/// and the table band hold; `voxel_of_point` maps an input point to its voxel
/// or −1) among the objects `memories` by their features. Outlier voxels form
/// new candidates. Appends the individuals made to `out`: one per object
/// given a part (Rectified::split, with the object's memory moved in) and one
/// per new candidate (Rectified::none, a fresh memory of its voxels). Returns,
/// per object of `memories`, whether it was given a part; one given none is
/// occluded here and keeps its memory.
template <typename Cloud>
std::vector<bool> split_by_feature(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point,
                                   const std::vector<int>& voxels, const std::vector<int>& points,
                                   const std::vector<FeatureMemory*>& memories, const RectificationParams& params,
                                   std::vector<Individual>& out) {
  const float leaf = f.voxels.leaf;
  const auto pts = f.voxels.centroids_of(voxels);
  const Eigen::Vector3d up = f.table ? Eigen::Vector3d(f.table->normal.cast<double>()) : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
  const std::vector<int> label = individuate_by_feature(
      memories, pts.size(), [&](std::size_t k) -> const Eigen::Vector3f& { return pts[k]; }, up, params, voxel_variance(leaf));
  // Voxel → part (memories' position), or part count + outlier cluster.
  const std::size_t parts = memories.size();
  std::vector<int> part_of_voxel(f.voxels.size(), -1);
  std::vector<std::vector<Eigen::Vector3f>> part_pts(parts);
  for (std::size_t k = 0; k < voxels.size(); ++k)
    if (label[k] >= 0) {
      part_of_voxel[static_cast<std::size_t>(voxels[k])] = label[k];
      part_pts[static_cast<std::size_t>(label[k])].push_back(pts[k]);
    }
  // Outlier voxels: clusters of them that are large and lie outside every
  // part's Gaussian are new candidates (an object no model knows, say one
  // lifted off a pile). The others join the part they touch (a chain of
  // neighbours within the clustering tolerance): the edges and newly seen
  // faces of an object its model explains poorly.
  std::vector<std::optional<Gaussian<double, 3>>> part_gaussian(parts);
  for (std::size_t q = 0; q < parts; ++q)
    if (!part_pts[q].empty()) part_gaussian[q] = detail::voxel_gaussian(part_pts[q], leaf);
  const std::vector<Eigen::Vector4f> colour =
      params.growth_chroma > 0 ? detail::voxel_colour_sums(cloud, voxel_of_point, f.voxels, voxels, points) : std::vector<Eigen::Vector4f>{};
  const auto new_pts = detail::new_parts_of_outliers(f, voxels, pts, label, part_gaussian, params, colour, part_of_voxel);
  while (detail::attach_leftovers(f.voxels, voxels, f.clustering.tolerance, part_of_voxel, part_pts, parts) > 0) {
  }
  const std::size_t total = parts + new_pts.size();
  std::vector<std::optional<Gaussian<double, 3>>> g(total);
  for (std::size_t q = 0; q < parts; ++q)
    if (!part_pts[q].empty()) g[q] = detail::voxel_gaussian(part_pts[q], leaf);
  for (std::size_t c = 0; c < new_pts.size(); ++c) g[parts + c] = detail::voxel_gaussian(new_pts[c], leaf);
  auto part_points = detail::points_of_parts(cloud, voxel_of_point, voxels, points, part_of_voxel, g);
  std::vector<bool> given(parts, false);
  for (std::size_t q = 0; q < total; ++q) {
    if (!g[q] || part_points[q].empty()) continue;  // occluded here
    if (q < parts) {
      out.push_back(Individual{std::move(*g[q]), std::move(part_points[q]), Rectified::split, std::move(*memories[q]), {}});
      given[q] = true;
    } else {
      FeatureMemory m;
      m.observe_clear(new_pts[q - parts]);
      out.push_back(Individual{std::move(*g[q]), std::move(part_points[q]), Rectified::none, std::move(m), {}});
    }
  }
  return given;
}

}  // namespace finst

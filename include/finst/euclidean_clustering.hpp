// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Euclidean clustering (the paper's eq 1, SPEC §1.5): connected components of
// points closer than a tolerance. The same sets as
// pcl::EuclideanClusterExtraction with the same tolerance — its k-d tree
// radius search keeps neighbours with squared float distance < tolerance² —
// found through a hash grid of tolerance-sized cells (voxel_grid.hpp's cell
// key and table) instead of a tree.
#pragma once

#include "finst/voxel_grid.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace finst {

struct ClusteringParams {
  float tolerance = 0.02f;   ///< [m] neighbour distance (2 voxels of 10 mm)
  std::size_t min_size = 30;  ///< smaller components are dropped (noise)
  std::size_t max_size = std::numeric_limits<std::size_t>::max();
  void validate() const {
    if (!(tolerance > 0) || !std::isfinite(tolerance))
      throw std::invalid_argument("finst::ClusteringParams: tolerance must be > 0");
    if (min_size > max_size) throw std::invalid_argument("finst::ClusteringParams: min_size must be <= max_size");
  }
};

/// Clusters as lists of point indices, each sorted ascending; clusters sorted
/// by size (largest first), then by their first index. `labels` (when given)
/// receives, per point, its cluster's position + 1, or 0 for points in no kept
/// cluster.
struct Clusters {
  std::vector<std::vector<int>> clusters;
  std::vector<std::uint32_t> labels;
};

namespace detail {

/// Points binned into cells of (a hair more than) `size`: per point its
/// integer cell, and per cell its points (CSR, through the grid's hash table).
struct PointCells {
  std::vector<std::int64_t> coords;  ///< 3 per point
  CellTable table;                   ///< cell key → cell
  std::vector<int> cell_start, cell_points;

  PointCells(const std::vector<Eigen::Vector3f>& points, float size) : table(2 * points.size()) {
    const std::size_t n = points.size();
    // Cells a hair wider than the tolerance, so that float rounding in the
    // cell computation can never put two neighbours two cells apart.
    const float inv = 1.0f / (size * 1.0001f);
    constexpr std::int64_t kLimit = 1 << 20;
    std::vector<int> point_cell(n), cell_count;
    coords.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      std::int64_t* c = &coords[3 * i];
      for (int k = 0; k < 3; ++k) {
        const float f = points[i][k] * inv;
        if (!(std::abs(f) < kLimit)) throw std::invalid_argument("finst::euclidean_clusters: a point is too far out");
        c[k] = static_cast<std::int64_t>(fast_floor(f));
      }
      point_cell[i] = table.insert(cell_key(c[0], c[1], c[2]), static_cast<int>(cell_count.size()));
      if (point_cell[i] == static_cast<int>(cell_count.size())) cell_count.push_back(0);
      ++cell_count[static_cast<std::size_t>(point_cell[i])];
    }
    cell_start.assign(cell_count.size() + 1, 0);
    for (std::size_t c = 0; c < cell_count.size(); ++c) cell_start[c + 1] = cell_start[c] + cell_count[c];
    cell_points.resize(n);
    std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_points[static_cast<std::size_t>(fill[static_cast<std::size_t>(point_cell[i])]++)] = static_cast<int>(i);
  }
};

}  // namespace detail

/// Clusters `points` (finite). Throws std::invalid_argument for bad params or
/// a coordinate beyond 2^20 tolerance cells from the origin.
inline Clusters euclidean_clusters(const std::vector<Eigen::Vector3f>& points, const ClusteringParams& params) {
  params.validate();
  const std::size_t n = points.size();
  Clusters out;
  out.labels.assign(n, 0);
  if (n == 0) return out;
  const detail::PointCells grid(points, params.tolerance);
  const auto& coords = grid.coords;
  const auto& cell_start = grid.cell_start;
  const auto& cell_points = grid.cell_points;
  const auto& table = grid.table;
  // A radius search with r² rounded to float, as PCL passes it to FLANN.
  const float r2 = static_cast<float>(static_cast<double>(params.tolerance) * static_cast<double>(params.tolerance));

  // Breadth-first search over the 27 neighbouring cells of every point.
  std::vector<char> seen(n, 0);
  std::vector<int> queue;
  queue.reserve(n);
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (seen[seed]) continue;
    queue.clear();
    queue.push_back(static_cast<int>(seed));
    seen[seed] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t i = static_cast<std::size_t>(queue[q]);
      const Eigen::Vector3f& p = points[i];
      const std::int64_t* c = &coords[3 * i];
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dx = -1; dx <= 1; ++dx) {
            // Keys alias beyond ±2^20 cells; the distance test below decides.
            const int cell = table.find(cell_key(c[0] + dx, c[1] + dy, c[2] + dz));
            if (cell < 0) continue;
            for (int k = cell_start[static_cast<std::size_t>(cell)]; k < cell_start[static_cast<std::size_t>(cell) + 1]; ++k) {
              const std::size_t j = static_cast<std::size_t>(cell_points[static_cast<std::size_t>(k)]);
              if (seen[j]) continue;
              const float ex = p.x() - points[j].x(), ey = p.y() - points[j].y(), ez = p.z() - points[j].z();
              float d2 = 0;  // the summation order of FLANN's L2
              d2 += ex * ex;
              d2 += ey * ey;
              d2 += ez * ez;
              if (d2 < r2) {
                seen[j] = 1;
                queue.push_back(static_cast<int>(j));
              }
            }
          }
    }
    if (queue.size() >= params.min_size && queue.size() <= params.max_size) {
      out.clusters.emplace_back(queue.begin(), queue.end());
      std::sort(out.clusters.back().begin(), out.clusters.back().end());
    }
  }
  std::stable_sort(out.clusters.begin(), out.clusters.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  for (std::size_t c = 0; c < out.clusters.size(); ++c)
    for (const int i : out.clusters[c]) out.labels[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(c + 1);
  return out;
}

}  // namespace finst

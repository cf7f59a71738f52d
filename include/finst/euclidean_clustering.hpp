// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Euclidean clustering (the paper's eq 1, SPEC §1.5): connected components of
// points closer than a tolerance. The same sets as
// pcl::EuclideanClusterExtraction with the same tolerance — its k-d tree
// radius search keeps neighbours with squared float distance < tolerance² —
// found through a hash grid of tolerance-sized cells instead of a tree.
#pragma once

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

/// Clusters `points` (finite). Throws std::invalid_argument for bad params or
/// a coordinate beyond 2^20 tolerance cells from the origin.
inline Clusters euclidean_clusters(const std::vector<Eigen::Vector3f>& points, const ClusteringParams& params) {
  params.validate();
  const std::size_t n = points.size();
  Clusters out;
  out.labels.assign(n, 0);
  if (n == 0) return out;
  // Cells a hair wider than the tolerance, so that float rounding in the
  // cell computation can never put two neighbours two cells apart.
  const float inv = 1.0f / (params.tolerance * 1.0001f);
  // A radius search with r² rounded to float, as PCL passes it to FLANN.
  const float r2 = static_cast<float>(static_cast<double>(params.tolerance) * static_cast<double>(params.tolerance));
  constexpr std::int64_t kLimit = 1 << 20;
  const auto cell_of = [&](const Eigen::Vector3f& p, std::int64_t c[3]) {
    for (int k = 0; k < 3; ++k) {
      const float f = p[k] * inv;
      if (!(std::abs(f) < kLimit)) throw std::invalid_argument("finst::euclidean_clusters: a point is too far out");
      const auto t = static_cast<std::int64_t>(f);  // floor without a libm call
      c[k] = static_cast<float>(t) > f ? t - 1 : t;
    }
  };
  const auto key_of = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    const auto b = [](std::int64_t v) { return static_cast<std::uint64_t>(v + kLimit + 2); };
    return (b(z) << 42) | (b(y) << 21) | b(x);
  };
  // Cells → point ranges (CSR) through an open-addressing hash table.
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity <<= 1;
  int shift = 64;
  for (std::size_t c = capacity; c > 1; c >>= 1) --shift;
  const std::uint64_t empty = ~std::uint64_t{0};
  std::vector<std::uint64_t> table_keys(capacity, empty);
  std::vector<int> table_cell(capacity, -1);
  std::vector<int> point_cell(n);
  std::vector<int> cell_count;
  std::vector<std::int64_t> coords(3 * n);
  const auto slot_of = [&](std::uint64_t key) {
    std::size_t slot = static_cast<std::size_t>((key * 0x9e3779b97f4a7c15ull) >> shift);
    while (table_keys[slot] != empty && table_keys[slot] != key) slot = (slot + 1) & (capacity - 1);
    return slot;
  };
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t* c = &coords[3 * i];
    cell_of(points[i], c);
    const std::uint64_t key = key_of(c[0], c[1], c[2]);
    const std::size_t slot = slot_of(key);
    if (table_keys[slot] == empty) {
      table_keys[slot] = key;
      table_cell[slot] = static_cast<int>(cell_count.size());
      cell_count.push_back(0);
    }
    point_cell[i] = table_cell[slot];
    ++cell_count[static_cast<std::size_t>(point_cell[i])];
  }
  std::vector<int> cell_start(cell_count.size() + 1, 0);
  for (std::size_t c = 0; c < cell_count.size(); ++c) cell_start[c + 1] = cell_start[c] + cell_count[c];
  std::vector<int> cell_points(n);
  {
    std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_points[static_cast<std::size_t>(fill[static_cast<std::size_t>(point_cell[i])]++)] = static_cast<int>(i);
  }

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
            const std::size_t slot = slot_of(key_of(c[0] + dx, c[1] + dy, c[2] + dz));
            if (table_keys[slot] == empty) continue;
            const int cell = table_cell[slot];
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

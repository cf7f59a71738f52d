// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Segmentation by shape: neighbouring voxels are one object only across
// convex or flat connections (the local-convexity idea of Stein et al.,
// CVPR 2014, applied to the voxels themselves instead of supervoxels). Two
// touching objects meet at a concave crease (a box on a box, a can against a
// box); the faces of one convex object meet at convex edges. The regions
// refine the Euclidean clusters: every region lies within one cluster, and
// every voxel of a cluster ends in one region. No PCL type.
#pragma once

#include "finst/normals.hpp"
#include "finst/voxel_grid.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

namespace finst {

struct ConvexParams {
  NormalParams normals;
  /// [deg] concave connections whose normals differ by less than this are
  /// still joined (surface noise, gently curved objects)
  float concavity_deg = 5.0f;
  /// Convex connections whose normals' crossing line runs along the line
  /// between the voxels are undecidable (a step, not an edge): not joined.
  bool sanity = true;
  /// [voxels] smaller regions join the neighbouring region they touch most
  /// (the voxels along a crease, whose normals are blends of both sides)
  std::size_t min_region = 20;
  /// [deg] two regions are cut apart only where the normals across their
  /// boundary differ by this much on average (a crease); gentler boundaries
  /// (the inside of a bowl or a mug, cut voxel by voxel) are joined again.
  /// 0: every cut stands.
  float crease_deg = 15.0f;
  void validate() const {
    normals.validate();
    if (!(concavity_deg >= 0 && concavity_deg <= 180))
      throw std::invalid_argument("finst::ConvexParams: concavity_deg must be in [0, 180]");
    if (min_region > (std::size_t{1} << 30)) throw std::invalid_argument("finst::ConvexParams: min_region is absurd");
  }
};

namespace detail {
inline float angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float c = a.dot(b) / std::sqrt(a.squaredNorm() * b.squaredNorm());
  return std::acos(std::clamp(c, -1.0f, 1.0f)) * (180.0f / 3.14159265358979f);
}
}  // namespace detail

/// Whether two neighbouring surface patches (centroids `ps`, `pt`, unit
/// normals `ns`, `nt`, both turned towards the eye) are one surface: flat
/// (normals within `concavity_deg`), or convex — (ns − nt)·(ps − pt) > 0, each
/// normal leaning away from the other patch — and, with `sanity`, the line
/// ns × nt where the two planes cross is no closer in direction to ps − pt
/// than 60° / (1 + e^(−0.25 (β − 25°))) for normals β apart. A patch without
/// a normal (NaN) is joined: location alone decides there.
inline bool convex_connection(const Eigen::Vector3f& ps, const Eigen::Vector3f& ns, const Eigen::Vector3f& pt,
                              const Eigen::Vector3f& nt, const ConvexParams& params) {
  if (!ns.allFinite() || !nt.allFinite()) return true;
  const float beta = detail::angle_deg(ns, nt);
  if (beta < params.concavity_deg) return true;
  const Eigen::Vector3f d = ps - pt;
  if (!((ns - nt).dot(d) > 0)) return false;  // concave
  if (!params.sanity) return true;
  const Eigen::Vector3f crossing = ns.cross(nt);
  if (!(crossing.squaredNorm() > 0) || !(d.squaredNorm() > 0)) return false;
  const float theta = detail::angle_deg(crossing, d);
  const float folded = std::min(theta, 180.0f - theta);
  return folded >= 60.0f / (1.0f + std::exp(-0.25f * (beta - 25.0f)));
}

namespace detail {
inline int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}
}  // namespace detail

/// The convex regions of `clusters` (lists of positions into `voxels`, voxels
/// of `grid`; e.g. the Euclidean clusters of their centroids): per region its
/// positions, ascending; regions largest first, then by first position.
/// `normals[k]` is the normal of voxels[k] (voxel_normals). Voxels in no
/// cluster are in no region. Neighbours are the 26 cells around a voxel; a
/// region below `min_region` joins the region of its cluster it touches most
/// (over the cube of `reach` cells when it touches none at one cell), until
/// every region is large enough or alone in its cluster.
inline std::vector<std::vector<int>> convex_regions(const VoxelGrid& grid, const std::vector<int>& voxels,
                                                    const std::vector<Eigen::Vector3f>& normals,
                                                    const std::vector<std::vector<int>>& clusters,
                                                    const ConvexParams& params, int reach = 2) {
  params.validate();
  if (normals.size() != voxels.size()) throw std::invalid_argument("finst::convex_regions: one normal per voxel");
  const std::size_t n = voxels.size();
  std::vector<int> cluster_of(n, -1), position(grid.size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const int k : clusters[c]) cluster_of[static_cast<std::size_t>(k)] = static_cast<int>(c);
  for (std::size_t k = 0; k < n; ++k)
    if (cluster_of[k] >= 0) position[static_cast<std::size_t>(voxels[k])] = static_cast<int>(k);
  const VoxelNeighbours index(grid, voxels, [&](std::size_t v) { return position[v] >= 0; });
  const auto neighbours = [&](std::size_t k, int r, auto&& visit) {
    index.for_each_neighbour(grid.cells[static_cast<std::size_t>(voxels[k])], r, [&](int u) {
      const int j = position[static_cast<std::size_t>(u)];
      if (j != static_cast<int>(k) && cluster_of[static_cast<std::size_t>(j)] == cluster_of[k]) visit(static_cast<std::size_t>(j));
    });
  };
  // Regions: connected components over the convex connections.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  struct Cut {
    int a, b;
    float beta;
  };
  std::vector<Cut> cuts;
  for (std::size_t k = 0; k < n; ++k) {
    if (cluster_of[k] < 0) continue;
    const Eigen::Vector3f& p = grid.centroids[static_cast<std::size_t>(voxels[k])];
    neighbours(k, 1, [&](std::size_t j) {
      if (j < k) return;
      if (convex_connection(p, normals[k], grid.centroids[static_cast<std::size_t>(voxels[j])], normals[j], params)) {
        const int a = detail::find_root(parent, static_cast<int>(k)), b = detail::find_root(parent, static_cast<int>(j));
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      } else if (params.crease_deg > 0) {
        cuts.push_back({static_cast<int>(k), static_cast<int>(j), detail::angle_deg(normals[k], normals[j])});
      }
    });
  }
  // Boundaries between two regions that are no crease on average are joined.
  if (!cuts.empty()) {
    for (auto& c : cuts) {
      c.a = detail::find_root(parent, c.a), c.b = detail::find_root(parent, c.b);
      if (c.a > c.b) std::swap(c.a, c.b);
    }
    std::sort(cuts.begin(), cuts.end(), [](const Cut& x, const Cut& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    std::vector<std::pair<int, int>> joins;
    for (std::size_t i = 0; i < cuts.size();) {
      std::size_t e = i;
      double sum = 0;
      for (; e < cuts.size() && cuts[e].a == cuts[i].a && cuts[e].b == cuts[i].b; ++e) sum += static_cast<double>(cuts[e].beta);
      if (cuts[i].a != cuts[i].b && sum < static_cast<double>(params.crease_deg) * static_cast<double>(e - i))
        joins.emplace_back(cuts[i].a, cuts[i].b);
      i = e;
    }
    for (const auto& [x, y] : joins) {
      const int a = detail::find_root(parent, x), b = detail::find_root(parent, y);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  // Members of every root.
  std::vector<std::vector<int>> members(n);
  for (std::size_t k = 0; k < n; ++k)
    if (cluster_of[k] >= 0) members[static_cast<std::size_t>(detail::find_root(parent, static_cast<int>(k)))].push_back(static_cast<int>(k));
  // Small regions join the neighbour they touch most, smallest first.
  std::vector<int> small;
  for (std::size_t r = 0; r < n; ++r)
    if (!members[r].empty() && members[r].size() < params.min_region) small.push_back(static_cast<int>(r));
  std::stable_sort(small.begin(), small.end(), [&](int a, int b) {
    return members[static_cast<std::size_t>(a)].size() < members[static_cast<std::size_t>(b)].size();
  });
  std::vector<std::pair<int, int>> contacts;  // (root, count)
  for (const int r : small) {
    const int root = detail::find_root(parent, r);
    if (root != r || members[static_cast<std::size_t>(r)].size() >= params.min_region) continue;  // grown by a join
    for (const int at : {1, reach}) {
      contacts.clear();
      for (const int k : members[static_cast<std::size_t>(r)])
        neighbours(static_cast<std::size_t>(k), at, [&](std::size_t j) {
          const int o = detail::find_root(parent, static_cast<int>(j));
          if (o == r) return;
          auto it = std::find_if(contacts.begin(), contacts.end(), [&](const auto& c) { return c.first == o; });
          if (it == contacts.end()) contacts.emplace_back(o, 1);
          else ++it->second;
        });
      if (!contacts.empty() || at >= reach) break;
    }
    if (contacts.empty()) continue;
    const auto best = std::max_element(contacts.begin(), contacts.end(), [&](const auto& a, const auto& b) {
      if (a.second != b.second) return a.second < b.second;
      return members[static_cast<std::size_t>(a.first)].size() < members[static_cast<std::size_t>(b.first)].size();
    });
    const int into = best->first;
    parent[static_cast<std::size_t>(r)] = into;
    auto& to = members[static_cast<std::size_t>(into)];
    to.insert(to.end(), members[static_cast<std::size_t>(r)].begin(), members[static_cast<std::size_t>(r)].end());
    members[static_cast<std::size_t>(r)].clear();
  }
  std::vector<std::vector<int>> regions;
  for (auto& m : members)
    if (!m.empty()) {
      std::sort(m.begin(), m.end());
      regions.push_back(std::move(m));
    }
  std::stable_sort(regions.begin(), regions.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return regions;
}

}  // namespace finst

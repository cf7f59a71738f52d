// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Stacks cut at their ledge (FrontEndParams::stacks): two boxes stacked with
// one face flush and alike in colour are one convex region — the flush faces
// join them flatly, and no colour edge parts them. Where the lower one's top
// shows beside the upper one, the two meet at a concave crease: a surface
// facing up (the ledge) and upright faces rising from it. A region holding
// such creases along one height, with the ledge around the upper part's
// footprint, is cut there: what rises above the ledge is one region, the
// rest another (a cut by a plane parallel to the table, the planar-cut idea
// of Schoeler et al., CVPR 2015, restricted to the table's planes). No PCL type.
#pragma once

#include "finst/convex_segmentation.hpp"
#include "finst/footprint.hpp"
#include "finst/voxel_grid.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace finst {

struct StackCut {
  bool enabled = true;
  /// [m] a ledge's voxels lie within this of its height; the upper part is
  /// what lies more than this above it
  float margin = 0.01f;
  /// voxels of the ledge, at least, each with a concave connection to an
  /// upright voxel above it (the crease along the upper part's foot)
  std::size_t min_creases = 4;
  /// share of the upper part's voxels, at least, whose footprint on the
  /// table lies within the convex hull of the ledge's (the lower one's top
  /// shows around the upper one, on two sides at least; a step of one object, or a taller object
  /// beside a lower one, has its ledge to one side)
  float min_cover = 0.2f;
  /// [m] the lower part of a region's first cut reaches down to within this
  /// of the table: the stack stands on it (a hand in the air is no stack)
  float max_base = 0.03f;
  /// Or it rests on another region that reaches down so (a stack on a base
  /// that colour or convexity parted from it): at least half of its lowest
  /// voxels (within margin of its bottom) have a voxel of such a region
  /// below them, within one cell.
  bool on_regions = true;
  /// cuts of one region, at most (a stack of depth + 1 objects)
  int max_depth = 3;
  void validate() const {
    if (!(margin > 0) || !std::isfinite(margin)) throw std::invalid_argument("finst::StackCut: margin must be finite and > 0");
    if (!(max_base >= 0) || !std::isfinite(max_base)) throw std::invalid_argument("finst::StackCut: max_base must be finite and >= 0");
    if (min_creases < 1) throw std::invalid_argument("finst::StackCut: min_creases must be >= 1");
    if (!(min_cover >= 0 && min_cover <= 1)) throw std::invalid_argument("finst::StackCut: min_cover must be in [0, 1]");
    if (max_depth < 0 || max_depth > 64) throw std::invalid_argument("finst::StackCut: max_depth must be in [0, 64]");
  }
};

/// `regions` (lists of positions into `voxels`, voxels of `grid`; `normals`
/// one unit normal per position, NaN where none) with every stacked region
/// cut at its ledge, along the table's unit normal `up` (a voxel's height
/// above the table: up · x + `offset`): a region with at least
/// min_creases voxels facing up (within 30° of `up`) at one height (within
/// margin), each open above (no voxel of the region one voxel over it), that
/// each meet an upright voxel (its normal within 30° of horizontal) above
/// them, within two cells (past the voxels of the crease itself, whose
/// normals blend both faces), at a concave connection
/// (classify_connection with `convex`), whose
/// voxels more than margin above that height are at least `min_size` and
/// the rest too, the rest reaching down to within max_base of the table
/// (for the parts of a cut region: the stack it was stands),
/// and of whose upper voxels at least min_cover lie, seen
/// along `up`, within the hull of the ledge's voxels, is two: the upper
/// voxels and the rest, each cut again in turn (max_depth). A zero `up`, or
/// `params.enabled` false, gives `regions` back. Regions are given largest
/// first, then by first position; each is ascending.
inline std::vector<std::vector<int>> cut_stacks(const VoxelGrid& grid, const std::vector<int>& voxels,
                                                const std::vector<Eigen::Vector3f>& normals, std::vector<std::vector<int>> regions,
                                                const Eigen::Vector3f& up, float offset, const StackCut& params, const ConvexParams& convex,
                                                std::size_t min_size, const VoxelNeighbours* index = nullptr) {
  params.validate();
  if (normals.size() != voxels.size()) throw std::invalid_argument("finst::cut_stacks: one normal per voxel");
  if (!params.enabled || !up.allFinite() || !(up.squaredNorm() > 0) || regions.empty()) return regions;
  const Eigen::Vector3f u = up.normalized();
  const Eigen::Vector3f e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  std::vector<int> position(grid.size(), -1);
  for (std::size_t k = 0; k < voxels.size(); ++k) position[static_cast<std::size_t>(voxels[k])] = static_cast<int>(k);
  std::optional<VoxelNeighbours> own;
  if (!index) index = &own.emplace(grid, voxels, [](std::size_t) { return true; });
  const detail::ConnectionTest test(convex);
  const float cos_up = std::cos(30.0f * (3.14159265358979f / 180.0f));  // facing up: within 30° of up
  const float sin_upright = std::sin(30.0f * (3.14159265358979f / 180.0f));  // upright: the normal within 30° of horizontal
  const auto at = [&](int k) -> const Eigen::Vector3f& { return grid.centroids[static_cast<std::size_t>(voxels[static_cast<std::size_t>(k)])]; };
  std::vector<float> heights(voxels.size());  // above the table, per position (a region is looked at once per cut)
  for (std::size_t k = 0; k < voxels.size(); ++k) heights[k] = u.dot(grid.centroids[static_cast<std::size_t>(voxels[k])]) + offset;
  const auto height = [&](int k) { return heights[static_cast<std::size_t>(k)]; };
  const auto facing_up = [&](int k) { return std::abs(u.dot(normals[static_cast<std::size_t>(k)])) >= cos_up; };
  const auto upright = [&](int k) { return std::abs(u.dot(normals[static_cast<std::size_t>(k)])) <= sin_upright; };
  const auto footprint = [&](int k) { return Eigen::Vector2f(e1.dot(at(k)), e2.dot(at(k))); };
  std::vector<int> stamp(voxels.size(), -1);  // the region being looked at, per position
  // Per position its input region, and per input region whether it reaches
  // down to within max_base of the table (for on_regions).
  std::vector<int> region_of;
  std::vector<char> region_stands;
  if (params.on_regions) {
    region_of.assign(voxels.size(), -1);
    region_stands.assign(regions.size(), 0);
    for (std::size_t i = 0; i < regions.size(); ++i)
      for (const int k : regions[i]) {
        region_of[static_cast<std::size_t>(k)] = static_cast<int>(i);
        if (height(k) <= params.max_base) region_stands[i] = 1;
      }
  }
  // The lower part `lower` (of a region whose voxels are stamped `id`, its
  // bottom at `base`) rests on a region that stands: at least half of its
  // lowest voxels have a voxel of such a region below them, within one cell
  // (a box held just above a pile touches it at a corner or two).
  const auto rests = [&](const std::vector<int>& lower, float base, int id) {
    if (!params.on_regions) return false;
    std::size_t lowest = 0, supported = 0;
    for (const int k : lower) {
      if (height(k) > base + params.margin) continue;
      ++lowest;
      bool found = false;
      index->for_each_neighbour(grid.cells[static_cast<std::size_t>(voxels[static_cast<std::size_t>(k)])], 1, [&](int v) {
        const int j = position[static_cast<std::size_t>(v)];
        if (found || j < 0 || stamp[static_cast<std::size_t>(j)] == id || region_of[static_cast<std::size_t>(j)] < 0) return;
        found = region_stands[static_cast<std::size_t>(region_of[static_cast<std::size_t>(j)])] && height(j) < height(k);
      });
      supported += found;
    }
    return lowest > 0 && 2 * supported >= lowest;
  };
  int serial = 0;
  std::vector<std::vector<int>> out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float width = grid.leaf > 0 ? grid.leaf : params.margin;  // a voxel: of the hull's strips, and over a ledge
  std::vector<std::pair<Eigen::Vector2f, Eigen::Vector2f>> strips;  // the hull's scratch: per strip, its least and most y
  std::vector<std::pair<std::vector<int>, int>> todo;  // (region, cuts so far)
  for (auto& r : regions) todo.emplace_back(std::move(r), 0);
  while (!todo.empty()) {
    auto [r, depth] = std::move(todo.back());
    todo.pop_back();
    if (depth >= params.max_depth || r.size() < 2 * min_size) {
      out.push_back(std::move(r));
      continue;
    }
    const int id = serial++;
    for (const int k : r) stamp[static_cast<std::size_t>(k)] = id;
    // The heights of the crease voxels: facing up, with a concave connection
    // to an upright voxel of the region above them.
    std::vector<float> creases;
    for (const int k : r) {
      if (!normals[static_cast<std::size_t>(k)].allFinite() || !facing_up(k)) continue;
      const float h = height(k);
      const Eigen::Vector3i& cell = grid.cells[static_cast<std::size_t>(voxels[static_cast<std::size_t>(k)])];
      // Most voxels facing up are inside a top, their neighbours about as
      // high and facing up too, or at its convex edge, the others below:
      // only one with a neighbour rising above it can meet a crease.
      bool near_crease = false;
      index->for_each_neighbour(cell, 1, [&](int v) {
        const int j = position[static_cast<std::size_t>(v)];
        if (near_crease || j < 0 || stamp[static_cast<std::size_t>(j)] != id) return;
        const float rise = height(j) - h;
        near_crease = rise > 0.25f * params.margin || (rise > 0 && !(normals[static_cast<std::size_t>(j)].allFinite() && facing_up(j)));
      });
      if (!near_crease) continue;
      bool crease = false;
      index->for_each_neighbour(cell, 2, [&](int v) {
        const int j = position[static_cast<std::size_t>(v)];
        if (crease || j < 0 || stamp[static_cast<std::size_t>(j)] != id || !normals[static_cast<std::size_t>(j)].allFinite()) return;
        if (!upright(j) || !(height(j) > h + 0.5f * params.margin)) return;
        crease = test(at(k), normals[static_cast<std::size_t>(k)], at(j), normals[static_cast<std::size_t>(j)]) != Connection::joined;
      });
      // A ledge lies open above: no voxel of the region one voxel over it
      // (the underside of a solid of points, whose normal the eye turns up, does not).
      for (const float step : {1.0f, 1.5f}) {  // (a centroid on its cell's boundary rounds back into it at one voxel)
        if (!crease) break;
        const Eigen::Vector3f over = (at(k) + step * width * u) / width;
        const int v = index->at(Eigen::Vector3i(int(std::floor(over.x())), int(std::floor(over.y())), int(std::floor(over.z()))));
        const int j = v < 0 ? -1 : position[static_cast<std::size_t>(v)];
        crease = j < 0 || j == k || stamp[static_cast<std::size_t>(j)] != id;
      }
      if (crease) creases.push_back(h);
    }
    bool cut = false;
    if (creases.size() >= params.min_creases) {
      // The height of the most creases within one margin.
      std::sort(creases.begin(), creases.end());
      std::size_t best = 0, best_count = 0;
      for (std::size_t i = 0, e = 0; i < creases.size(); ++i) {
        while (e < creases.size() && creases[e] <= creases[i] + params.margin) ++e;
        if (e - i > best_count) best = i, best_count = e - i;
      }
      if (best_count >= params.min_creases) {
        const float ledge = creases[best + best_count / 2];
        std::vector<int> upper, lower;
        std::vector<Eigen::Vector2f> ledge_foot;
        float base = std::numeric_limits<float>::infinity();
        for (const int k : r) {
          const float h = height(k);
          (h > ledge + params.margin ? upper : lower).push_back(k);
          if (!(h > ledge + params.margin)) base = std::min(base, h);
          if (std::abs(h - ledge) <= params.margin && normals[static_cast<std::size_t>(k)].allFinite() && facing_up(k))
            ledge_foot.push_back(footprint(k));
        }
        if (upper.size() >= min_size && lower.size() >= min_size && (depth > 0 || base <= params.max_base || rests(lower, base, id))) {
          // The hull of the ledge from its extremes across each strip one
          // voxel wide: the same hull to within a voxel, of a few dozen points.
          float lo = std::numeric_limits<float>::infinity();
          for (const auto& q : ledge_foot) lo = std::min(lo, q.x());
          for (const auto& q : ledge_foot) {
            const auto strip = static_cast<std::size_t>((q.x() - lo) / width);
            if (strip >= strips.size()) strips.resize(strip + 1, {Eigen::Vector2f::Constant(nan), Eigen::Vector2f::Constant(nan)});
            auto& [least, most] = strips[strip];
            if (!(least.y() <= q.y())) least = q;  // (NaN: none yet)
            if (!(most.y() >= q.y())) most = q;
          }
          std::vector<Eigen::Vector2f> corners;
          for (const auto& [least, most] : strips)
            if (least.allFinite()) corners.push_back(least), corners.push_back(most);
          strips.clear();
          const auto hull = convex_hull(std::move(corners));
          std::size_t covered = 0;
          for (const int k : upper) covered += inside_distance(hull, footprint(k)) >= 0;
          if (static_cast<float>(covered) >= params.min_cover * static_cast<float>(upper.size())) {
            todo.emplace_back(std::move(upper), depth + 1);
            todo.emplace_back(std::move(lower), depth + 1);
            cut = true;
          }
        }
      }
    }
    if (!cut) out.push_back(std::move(r));
  }
  return detail::sorted_regions(out);
}

}  // namespace finst

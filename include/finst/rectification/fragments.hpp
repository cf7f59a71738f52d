// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Fragments (RectificationParams::join_fragments): the clusters of object
// voxels too small to be segments enter the ambiguity graph; one that is a
// part of a previous object seen in a segment as well joins that segment,
// unless the segment hides part of it from the sensor (the hand over the box
// it holds). Fragments are never objects by themselves.
#pragma once

#include "finst/ambiguity_graph.hpp"
#include "finst/euclidean_clustering.hpp"
#include "finst/location_front_end.hpp"
#include "finst/occlusion.hpp"
#include "finst/rectification/split_by_feature.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace finst {

/// The clusters, at the frame's clustering tolerance, of the object voxels no
/// segment of `f` holds (each below clustering.min_size voxels), with their
/// input points and Gaussians; ordered as euclidean_clusters orders them.
inline std::vector<Segment> fragments_of(const FrontEndFrame& f) {
  std::vector<char> in_segment(f.voxels.size(), 0);
  for (const auto& s : f.segments)
    for (const int v : s.voxels) in_segment[static_cast<std::size_t>(v)] = 1;
  std::vector<int> loose;
  for (const int v : f.object_voxels)
    if (!in_segment[static_cast<std::size_t>(v)]) loose.push_back(v);
  if (loose.empty()) return {};
  ClusteringParams cp = f.clustering;
  cp.min_size = 1;
  cp.max_size = std::max<std::size_t>(f.clustering.min_size, 2) - 1;
  const Clusters clusters = euclidean_clusters(f.voxels.centroids_of(loose), cp);
  std::vector<Segment> out;
  std::vector<int> fragment_of_voxel(f.voxels.size(), -1);
  for (const auto& cluster : clusters.clusters) {
    std::vector<int> voxels;
    for (const int k : cluster) {
      const int v = loose[static_cast<std::size_t>(k)];
      voxels.push_back(v);
      fragment_of_voxel[static_cast<std::size_t>(v)] = static_cast<int>(out.size());
    }
    Gaussian<double, 3> g = gaussian_of_voxels(f.voxels, voxels);
    out.push_back(Segment{std::move(voxels), {}, std::move(g)});
  }
  auto points = f.voxels.points_of_parts([&](std::size_t v) { return fragment_of_voxel[v]; }, out.size());
  for (std::size_t g = 0; g < out.size(); ++g) out[g].points = std::move(points[g]);
  return out;
}

/// Folds the fragments into the graph `a` (their candidates follow the
/// segments of `f`: fold_fragments) and grows each segment by the fragments
/// that join it, with its Gaussian refitted. A fragment joins no segment that
/// occludes it seen from `eye`. Returns, per fragment, the segment it joined
/// or −1.
inline std::vector<int> join_fragments(FrontEndFrame& f, const std::vector<Segment>& fragments, const Eigen::Vector3f& eye, Ambiguity& a) {
  const std::size_t segments = f.segments.size();
  std::vector<std::vector<Eigen::Vector3f>> heir_points(segments);
  const std::vector<int> joins = fold_fragments(a, segments, [&](std::size_t g, int c) {
    auto& front = heir_points[static_cast<std::size_t>(c)];
    if (front.empty()) front = f.voxels.centroids_of(f.segments[static_cast<std::size_t>(c)].voxels);
    return !occludes(front, f.voxels.centroids_of(fragments[g].voxels), eye, f.clustering.tolerance);
  });
  std::vector<bool> grown(segments, false);
  for (std::size_t g = 0; g < fragments.size(); ++g) {
    if (joins[g] < 0) continue;
    Segment& s = f.segments[static_cast<std::size_t>(joins[g])];
    s.voxels.insert(s.voxels.end(), fragments[g].voxels.begin(), fragments[g].voxels.end());
    const auto middle = s.points.insert(s.points.end(), fragments[g].points.begin(), fragments[g].points.end());
    std::inplace_merge(s.points.begin(), middle, s.points.end());
    grown[static_cast<std::size_t>(joins[g])] = true;
  }
  for (std::size_t c = 0; c < segments; ++c)
    if (grown[c]) f.segments[c].gaussian = gaussian_of_voxels(f.voxels, f.segments[c].voxels);
  return joins;
}

}  // namespace finst

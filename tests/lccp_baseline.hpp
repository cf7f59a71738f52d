// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// PCL's convexity segmentation as a new user sets it up, the baseline of the
// convex front end: pcl::SupervoxelClustering (voxel 10 mm, seed 20 mm,
// colour 0, space 1, normal 4, no single-camera transform) and
// pcl::LCCPSegmentation (concavity tolerance 8°, sanity criterion on,
// extended convexity off, no smoothness check, segments of at least 3
// supervoxels), on the points finst's front end keeps above the table — so
// that both start from the same crop, table plane and band. For the
// segmentation tool, the tests and the benchmark.
#pragma once

#include "finst/pcl/front_end.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <cstdint>
#include <map>
#include <vector>

namespace finst::testing {

struct LccpSetting {
  float voxel = 0.01f, seed = 0.02f;
  float colour = 0.0f, space = 1.0f, normal = 4.0f;
  float concavity_deg = 8.0f;
  bool sanity = true;
  bool extended = false;
  unsigned min_segment = 3;
};

/// Per point of `kept`: its LCCP segment (1, 2, …), or 0 for a point in no
/// supervoxel.
template <typename PointT>
std::vector<std::uint32_t> lccp_segments(const typename pcl::PointCloud<PointT>::Ptr& kept, const LccpSetting& s = {}) {
  std::vector<std::uint32_t> out(kept->size(), 0);
  if (kept->empty()) return out;
  pcl::SupervoxelClustering<PointT> supervoxels(s.voxel, s.seed);
  supervoxels.setUseSingleCameraTransform(false);
  supervoxels.setInputCloud(kept);
  supervoxels.setColorImportance(s.colour);
  supervoxels.setSpatialImportance(s.space);
  supervoxels.setNormalImportance(s.normal);
  std::map<std::uint32_t, typename pcl::Supervoxel<PointT>::Ptr> clusters;
  supervoxels.extract(clusters);
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  supervoxels.getSupervoxelAdjacency(adjacency);
  pcl::LCCPSegmentation<PointT> lccp;
  lccp.setConcavityToleranceThreshold(s.concavity_deg);
  lccp.setSanityCheck(s.sanity);
  lccp.setSmoothnessCheck(false, s.voxel, s.seed, 0.1f);
  lccp.setKFactor(s.extended ? 1 : 0);
  lccp.setInputSupervoxels(clusters, adjacency);
  lccp.setMinSegmentSize(s.min_segment);
  lccp.segment();
  const auto labelled = supervoxels.getLabeledCloud();
  lccp.relabelCloud(*labelled);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const std::uint32_t l = (*labelled)[k].label;
    out[k] = l == 0 ? 0 : l + 1;  // label 0: in no supervoxel
  }
  return out;
}

/// Per point of `cloud`: its LCCP segment + 1, or 0 for the points that
/// `front` (a front-end result on `cloud`) put in no segment.
template <typename PointT>
std::vector<std::uint32_t> lccp_labels(const pcl::PointCloud<PointT>& cloud, const FrontEndFrame& front,
                                       const LccpSetting& s = {}) {
  typename pcl::PointCloud<PointT>::Ptr kept(new pcl::PointCloud<PointT>);
  std::vector<int> index;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (front.labels[i] != 0) {
      kept->push_back(cloud[i]);
      index.push_back(static_cast<int>(i));
    }
  const std::vector<std::uint32_t> segments = lccp_segments<PointT>(kept, s);
  std::vector<std::uint32_t> out(cloud.size(), 0);
  for (std::size_t k = 0; k < index.size(); ++k) out[static_cast<std::size_t>(index[k])] = segments[k];
  return out;
}

}  // namespace finst::testing

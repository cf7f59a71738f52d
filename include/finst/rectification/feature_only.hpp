// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The paper's individuation-by-feature baseline: every known object
// registered into all object voxels and every voxel labelled by eq 10, every
// frame; clustering only seeds new objects from the voxels no model explains;
// the models are refreshed each frame from the voxels they were given.
#pragma once

#include "finst/location_front_end.hpp"
#include "finst/rectification/individual.hpp"
#include "finst/rectification/params.hpp"
#include "finst/rectification/split_by_feature.hpp"

#include <algorithm>
#include <vector>

namespace finst {

class FeatureOnly {
 public:
  /// Throws std::invalid_argument for absurd parameters. growth_chroma is
  /// the proposed method's: the baseline stays the paper's (every cluster no
  /// model explains is new).
  explicit FeatureOnly(RectificationParams params = {}) : params_(std::move(params)) {
    params_.validate();
    params_.growth_chroma = 0;
    params_.keep_unobserved = 0;  // the last frame's objects only, as the paper
  }

  const ObjectMemory& memory() const { return memory_; }

  /// The individuals of frame `f` of `cloud`.
  template <typename Cloud>
  std::vector<Individual> individuate(const Cloud& cloud, FrontEndFrame& f) {
    if (memory_.empty()) {
      std::vector<Individual> out;
      for (auto& s : f.segments) out.push_back(clear_individual(f, s, Rectified::none, {}));
      return out;
    }
    std::vector<FeatureMemory*> memories;
    for (auto& p : memory_.objects()) memories.push_back(&p.memory);
    std::vector<int> points;
    for (const auto& s : f.segments) points.insert(points.end(), s.points.begin(), s.points.end());
    std::sort(points.begin(), points.end());
    const std::vector<int> voxel_of_point = f.voxels.voxel_of_points(cloud.size());
    std::vector<Individual> out;
    const std::vector<bool> given = split_by_feature(cloud, f, voxel_of_point, f.object_voxels, points, memories, params_, out);
    for (std::size_t q = 0; q < given.size(); ++q)
      if (given[q]) memory_.objects()[q].taken = true;
    for (auto& o : out) refresh(f, voxel_of_point, o);
    return out;
  }

  void remember(std::vector<Individual>& individuals) { memory_.remember(individuals, params_.keep_unobserved); }
  void reset() { memory_.clear(); }

 private:
  // The model follows the object: refitted from the voxels of its points
  // (one entry per voxel), started from the model where the filter put it.
  void refresh(const FrontEndFrame& f, const std::vector<int>& voxel_of_point, Individual& o) const {
    if (!o.memory.track) return;
    std::vector<Eigen::Vector3f> pts;
    for (const int i : o.points) {
      const int v = voxel_of_point[static_cast<std::size_t>(i)];
      if (v >= 0) pts.push_back(f.voxels.centroids[static_cast<std::size_t>(v)]);
    }
    std::sort(pts.begin(), pts.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    if (pts.size() < 3) return;
    ModelTrack& t = *o.memory.track;
    const auto at = [&](std::size_t k) -> const Eigen::Vector3f& { return pts[k]; };
    GmmParams gp = params_.gmm;
    gp.max_iterations = 5;
    const RigidPose<double> pose = t.map().pose;
    t.model = refresh_gmm_by(t.model.transformed(pose.rotation, pose.translation), pts.size(), at, voxel_variance(f.voxels.leaf), gp);
    t.hypotheses = {PoseHypothesis{}};
    t.reference_support = static_cast<double>(pts.size());
    o.memory.clear_points = std::move(pts);
  }

  RectificationParams params_;
  ObjectMemory memory_;
};

}  // namespace finst

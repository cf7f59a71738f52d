// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Individuation by feature (SPEC §4): what an object carries from frame to
// frame — its voxels from the last frame where it was a clear individual, and
// the GMM fitted lazily from them with its pose filter — and one step of it
// over a set of voxels: the objects registered jointly by the Gaussian sum
// filter, every voxel to the object of highest eq 10 likelihood, the outlier
// class for what none explains, an object that explains almost nothing
// occluded, not invented. Independent of PCL.
#pragma once

#include "finst/rectification/params.hpp"

#include <Eigen/Core>

#include <optional>
#include <stdexcept>
#include <vector>

namespace finst {

/// What an object carries from frame to frame for individuation by feature.
struct FeatureMemory {
  std::vector<Eigen::Vector3f> clear_points;  ///< its voxels the last time it was a clear individual
  std::optional<ModelTrack> track;            ///< its GMM and pose filter, once needed

  /// The object was a clear individual with these voxels: the next model is fitted from them.
  void observe_clear(std::vector<Eigen::Vector3f> points) {
    clear_points = std::move(points);
    track.reset();
  }
  /// The model track, fitted now from the clear voxels if there is none yet
  /// (`eps`: the voxel variance of the grid they come from).
  ModelTrack& model(const RectificationParams& params, double eps) {
    if (!track) {
      if (clear_points.empty()) throw std::logic_error("finst::FeatureMemory: no points to fit a model");
      const auto at = [this](std::size_t k) -> const Eigen::Vector3f& { return clear_points[k]; };
      track = start_model_track(fit_gmm_by<double, 3>(clear_points.size(), at, eps, params.gmm), clear_points.size(), at,
                                params.registration);
    }
    return *track;
  }
};

/// Individuation by feature of `n` voxels `point(k)` among the objects
/// `memories`: one GSF step, then eq 10. Returns per voxel the object's
/// position in `memories`, or −1 for the outlier class. `up` is the table
/// normal, `eps` the voxel variance (models are fitted on first need).
template <typename PointAt>
std::vector<int> individuate_by_feature(const std::vector<FeatureMemory*>& memories, std::size_t n, PointAt&& point, const Eigen::Vector3d& up,
                                        const RectificationParams& params, double eps) {
  std::vector<ModelTrack*> tracks;
  std::vector<const Gmm<double, 3>*> models;
  for (auto* m : memories) {
    tracks.push_back(&m->model(params, eps));
    models.push_back(&tracks.back()->model);
  }
  if (tracks.empty() || n == 0) return std::vector<int>(n, -1);
  const GsfStep step = gsf_step(tracks, n, point, up, params.gsf, params.registration);
  std::vector<int> label = label_points(models, step.poses, n, point, params.registration);
  // An object given too few voxels is occluded here: its voxels go to the others or the outliers.
  std::vector<int> count(memories.size(), 0);
  for (const int l : label)
    if (l >= 0) ++count[static_cast<std::size_t>(l)];
  for (auto& l : label)
    if (l >= 0 && count[static_cast<std::size_t>(l)] < params.min_part_voxels) l = -1;
  return label;
}

}  // namespace finst

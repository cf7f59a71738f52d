// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Rectification (the paper's section III-B; SPEC §4): individuation by
// feature of the points of one segment. The objects it holds — each with its
// GMM, fitted lazily from the voxels of the last frame where it was a clear
// individual, and its pose filter — are registered jointly into the segment
// by the Gaussian sum filter; every voxel goes to the object of highest eq 10
// likelihood; voxels the outlier class wins are left for new candidates; an
// object that explains almost nothing is occluded, not invented. The same
// step over all objects and all voxels of a frame is the feature-only method.
// Independent of PCL.
#pragma once

#include "finst/ambiguity_graph.hpp"
#include "finst/gaussian_sum_filter.hpp"
#include "finst/gmm.hpp"
#include "finst/gmm_registration.hpp"

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

namespace finst {

struct RectificationParams {
  AmbiguityParams graph;             ///< first cut of the ambiguity graph
  GmmParams gmm;                     ///< object models (K from the object's size)
  RegistrationParams registration;  ///< robust GMM registration
  GsfParams gsf;                     ///< pose filter
  /// Objects not seen stay known to the ambiguity graph for this many frames
  /// (with their last Gaussian and model): one hidden under the hand is found
  /// again when the hand's segment takes it in. 0 (the paper): only the last
  /// frame's. Measured on stacking: 30 lifts seed 4 from 0.13 to 0.85 but
  /// costs 0.15-0.17 on seeds 2 and 3 (docs/results.md, Table I).
  int keep_unobserved = 0;
  int min_part_voxels = 5;   ///< an object given fewer voxels of the segment is occluded there
  /// An object "does not change substantially" between frames (constraint 1)
  /// while dKL(now ‖ before) is at most this. Falsely separated parts whose
  /// union is farther from the object they came from are individuals (a pile
  /// taken apart); a matched candidate farther from its parent is split by
  /// the parent's features (it picked something up).
  /// Measured on the training seeds (docs/results.md): 3 (the first choice)
  /// left a hand that took an object in as one track; 0.5 with
  /// max_split_growth 1.5 lifted unstacking from −0.34 to 0.67.
  double max_change_kl = 0.5;
  /// … unless it holds more than this many times the parent's input points:
  /// then it is the parent uncovered (the hand lifted off it), kept whole.
  double max_split_growth = 1.5;
  /// A previous object the ambiguity graph leaves unobserved, whose Gaussian
  /// holds at least min_part_voxels voxels of a matched or merged candidate
  /// within this Mahalanobis distance, is taken to be in that candidate (it
  /// went into another object's segment beyond the graph's gate: a box at
  /// the hand's fingers). 0: off.
  double contain_mahalanobis = 3.0;
  /// Clusters of object voxels too small to be segments (below
  /// clustering.min_size, dropped as clutter by location-only) enter the
  /// ambiguity graph as fragments: one that is a part of a previous object
  /// seen in a segment as well joins that segment, unless the segment hides
  /// part of it from the sensor (the hand over the box it holds). The sliver
  /// an occluder cuts off an object stays the object's, so its Gaussian still
  /// covers it when the sliver grows into a segment of its own. Fragments are
  /// never objects by themselves. Off: they are background (the paper).
  /// Measured (docs/results.md): occluding +0.015-0.035 on 10 of 12 seeds,
  /// stacking unchanged.
  bool join_fragments = true;
  int min_new_voxels = 30;  ///< outlier voxels form a new candidate from this many (per cluster) …
  double inside_mahalanobis = 0.0;  ///< … when their mean lies farther than this from every part's Gaussian (0: always)
  void validate() const {
    graph.validate();
    gmm.validate();
    registration.validate();
    gsf.validate();
    if (keep_unobserved < 0 || keep_unobserved > 100000)
      throw std::invalid_argument("finst::RectificationParams: keep_unobserved must be in [0, 100000]");
    if (min_part_voxels < 1) throw std::invalid_argument("finst::RectificationParams: min_part_voxels must be >= 1");
    if (!(max_change_kl >= 0)) throw std::invalid_argument("finst::RectificationParams: max_change_kl must be >= 0");
    if (!(max_split_growth >= 1) || std::isnan(max_split_growth))
      throw std::invalid_argument("finst::RectificationParams: max_split_growth must be >= 1");
    if (!(inside_mahalanobis >= 0) || !std::isfinite(inside_mahalanobis))
      throw std::invalid_argument("finst::RectificationParams: inside_mahalanobis must be finite and >= 0");
    if (!(contain_mahalanobis >= 0) || !std::isfinite(contain_mahalanobis))
      throw std::invalid_argument("finst::RectificationParams: contain_mahalanobis must be finite and >= 0");
    if (min_new_voxels < 1) throw std::invalid_argument("finst::RectificationParams: min_new_voxels must be >= 1");
  }
};

/// What an object carries from frame to frame for individuation by feature.
struct FeatureMemory {
  std::vector<Eigen::Vector3f> clear_points;  ///< its voxels the last time it was a clear individual
  std::optional<ModelTrack> track;            ///< its GMM and pose filter, once needed

  /// The object was a clear individual with these voxels: the next model is fitted from them.
  void observe_clear(std::vector<Eigen::Vector3f> points) {
    clear_points = std::move(points);
    track.reset();
  }
  /// The model track, fitted now from the clear voxels if there is none yet.
  ModelTrack& model(const RectificationParams& params) {
    if (!track) {
      if (clear_points.empty()) throw std::logic_error("finst::FeatureMemory: no points to fit a model");
      const auto at = [this](std::size_t k) -> const Eigen::Vector3f& { return clear_points[k]; };
      track = start_model_track(fit_gmm_by<double, 3>(clear_points.size(), at, params.gmm), clear_points.size(), at,
                                params.registration);
    }
    return *track;
  }
};

/// Individuation by feature of `n` voxels `point(k)` among the objects
/// `memories`: one GSF step, then eq 10. Returns per voxel the object's
/// position in `memories`, or −1 for the outlier class. `up` is the table
/// normal.
template <typename PointAt>
std::vector<int> individuate_by_feature(const std::vector<FeatureMemory*>& memories, std::size_t n, PointAt&& point, const Eigen::Vector3d& up,
                                        const RectificationParams& params) {
  std::vector<ModelTrack*> tracks;
  std::vector<const Gmm<double, 3>*> models;
  for (auto* m : memories) {
    tracks.push_back(&m->model(params));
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

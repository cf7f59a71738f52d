// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Gaussian sum filter over the 6-DoF poses of the objects merged in one
// segment (SPEC §4): each object's pose posterior is up to H weighted
// hypotheses (pose, 6×6 covariance over translation and rotation vector).
// Per frame: predict (constant velocity), refine every hypothesis by GMM
// registration (gmm_registration.hpp) started at its mean, reweight by the
// registration likelihood (log domain), spawn yaw perturbations about the
// table normal when unsure (not again for a while after a spawn that found
// no other mode), prune, merge, and report the most probable
// hypothesis — never the mixture mean (averaging rotation modes is
// meaningless). Independent of PCL.
#pragma once

#include "finst/gmm.hpp"
#include "finst/gmm_registration.hpp"
#include "finst/rigid_pose.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace finst {

struct GsfParams {
  int max_hypotheses = 5;             ///< H; 1 is plain single-hypothesis tracking
  double process_translation = 0.01;  ///< [m] σ of the constant-velocity prediction per frame
  double process_rotation = 5.0 * 3.14159265358979323846 / 180.0;  ///< [rad] σ per frame
  double measurement_translation = 0.002;  ///< [m] σ of a registered pose
  double measurement_rotation = 1.0 * 3.14159265358979323846 / 180.0;  ///< [rad]
  double spawn_yaw = 20.0 * 3.14159265358979323846 / 180.0;  ///< [rad] perturbations ±1, ±2 × this about the normal
  double confident_weight = 0.5;  ///< unsure when no hypothesis weighs more …
  double fit_margin = 1.0;        ///< … or the best fits worse than the model's own points by this [nats per point] …
  double support_ratio = 0.7;     ///< … or explains less than this share of the points its own points gave it
  double prune_weight = 1e-3;
  double merge_distance = 4.0;    ///< hypotheses within this Mahalanobis distance are merged
  /// After a spawn that found no other mode (no spawned hypothesis ended the
  /// most probable more than spawn_yaw / 2 from where it was spawned: the
  /// object fits badly because it bends or is hidden in part, not because it
  /// turned), spawn again only this many filter steps (frames the object is
  /// split in) later.
  /// 0: whenever unsure (SPEC §4). A spawn that wins allows the next at once.
  /// Measured on the training seeds (docs/results.md): unstacking 29 → 16 ms
  /// per frame, every score within 0.001 (the hand, split by its parts'
  /// models every frame, was unsure in all of them).
  int respawn_after = 30;
  void validate() const {
    if (max_hypotheses < 1 || max_hypotheses > 64) throw std::invalid_argument("finst::GsfParams: max_hypotheses must be in [1, 64]");
    for (const double v : {process_translation, process_rotation, measurement_translation, measurement_rotation})
      if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument("finst::GsfParams: noise levels must be finite and > 0");
    if (!(spawn_yaw > 0 && spawn_yaw < 3.2)) throw std::invalid_argument("finst::GsfParams: spawn_yaw must be in (0, pi]");
    if (!(confident_weight > 0 && confident_weight < 1)) throw std::invalid_argument("finst::GsfParams: confident_weight must be in (0, 1)");
    if (!(fit_margin >= 0) || !std::isfinite(fit_margin)) throw std::invalid_argument("finst::GsfParams: fit_margin must be finite and >= 0");
    if (!(support_ratio >= 0 && support_ratio <= 1)) throw std::invalid_argument("finst::GsfParams: support_ratio must be in [0, 1]");
    if (!(prune_weight >= 0 && prune_weight < 1)) throw std::invalid_argument("finst::GsfParams: prune_weight must be in [0, 1)");
    if (!(merge_distance >= 0) || !std::isfinite(merge_distance)) throw std::invalid_argument("finst::GsfParams: merge_distance must be >= 0");
    if (respawn_after < 0 || respawn_after > 100000) throw std::invalid_argument("finst::GsfParams: respawn_after must be in [0, 100000]");
  }
};

struct PoseHypothesis {
  double weight = 1;
  RigidPose<double> pose;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
};

/// An object's appearance model and its pose posterior: the GMM as fitted in
/// the frame where the object was last a clear individual, and the poses
/// that move it from there to the current frame.
struct ModelTrack {
  Gmm<double, 3> model;
  double reference_fit = 0;      ///< registration fit of the model on its own points (nats per point)
  double reference_support = 0;  ///< responsibility mass the model's own points give it
  std::vector<PoseHypothesis> hypotheses{PoseHypothesis{}};
  RigidPose<double> velocity;  ///< last frame-to-frame motion, for the prediction
  int quiet = 0;               ///< filter steps before it may spawn again (GsfParams::respawn_after)

  const PoseHypothesis& map() const { return hypotheses[map_index()]; }
  PoseHypothesis& map() { return hypotheses[map_index()]; }
  std::size_t map_index() const {
    return static_cast<std::size_t>(
        std::max_element(hypotheses.begin(), hypotheses.end(), [](const auto& a, const auto& b) { return a.weight < b.weight; }) -
        hypotheses.begin());
  }
};

/// Starts a track from a model fitted on `n` points: identity pose, no motion.
template <typename PointAt>
ModelTrack start_model_track(Gmm<double, 3> model, std::size_t n, PointAt&& point, const RegistrationParams& registration = {}) {
  ModelTrack t;
  t.model = std::move(model);
  RegistrationParams once = registration;
  once.max_iterations = 1;
  once.initial_noise = once.sensor_noise;
  const auto r = register_gmms({&t.model}, {RigidPose<double>{}}, n, point, once, {true});
  t.reference_fit = std::isfinite(r.fit[0]) ? r.fit[0] : 0.0;
  t.reference_support = r.support[0];
  return t;
}

namespace detail {

inline Eigen::Matrix<double, 6, 6> pose_noise(double translation, double rotation) {
  Eigen::Matrix<double, 6, 1> d;
  d << translation, translation, translation, rotation, rotation, rotation;
  return d.cwiseAbs2().asDiagonal();
}

/// A rotation by `angle` about `axis` through `centre`, after `pose`.
inline RigidPose<double> turned(const RigidPose<double>& pose, const Eigen::Vector3d& axis, const Eigen::Vector3d& centre, double angle) {
  RigidPose<double> r;
  r.rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  r.translation = centre - r.rotation * centre;
  return r * pose;
}

/// Step 5 of gsf_step: the hypotheses `hs`, heaviest first, without those
/// lighter than prune_weight (but the heaviest) and with those within
/// merge_distance of a heavier one merged into it (the heavier keeps its
/// pose: modes are not averaged), at most max_hypotheses. `spawned` receives,
/// per hypothesis kept, whether it was spawned this step (at or after
/// `first_spawned`). Weights are not renormalised.
inline std::vector<PoseHypothesis> prune_and_merge(const std::vector<PoseHypothesis>& hs, std::size_t first_spawned, const GsfParams& params,
                                                   std::vector<bool>& spawned) {
  std::vector<PoseHypothesis> kept;
  spawned.clear();
  std::vector<std::size_t> order(hs.size());
  for (std::size_t h = 0; h < hs.size(); ++h) order[h] = h;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return hs[a].weight > hs[b].weight; });
  for (const std::size_t h : order) {
    if (!kept.empty() && hs[h].weight < params.prune_weight) continue;
    bool merged = false;
    for (auto& k : kept) {
      Eigen::Matrix<double, 6, 1> d;
      d.head<3>() = hs[h].pose.translation - k.pose.translation;
      const Eigen::AngleAxisd aa(k.pose.rotation.transpose() * hs[h].pose.rotation);
      d.tail<3>() = aa.axis() * aa.angle();
      const Eigen::Matrix<double, 6, 6> s = hs[h].covariance + k.covariance;
      if (std::sqrt(d.dot(s.ldlt().solve(d))) < params.merge_distance) {
        k.weight += hs[h].weight;
        merged = true;
        break;
      }
    }
    if (!merged && static_cast<int>(kept.size()) < params.max_hypotheses) kept.push_back(hs[h]), spawned.push_back(h >= first_spawned);
  }
  return kept;
}

}  // namespace detail

/// What one filter step decided, per object.
struct GsfStep {
  std::vector<RigidPose<double>> poses;  ///< the MAP pose of every object
  RegistrationResult registration;       ///< the joint registration at those poses
  std::vector<int> spawned;              ///< hypotheses spawned, per object
};

namespace detail {
/// Step 6 of gsf_step: every object's MAP pose settled by one joint
/// registration at the sensor's noise (its result is the step's), the MAP
/// hypothesis moved there, and the motion since `previous` taken as the
/// velocity unless it is a jump (a recovered mode, not motion).
template <typename PointAt>
void settle_map_poses(const std::vector<ModelTrack*>& tracks, const std::vector<const Gmm<double, 3>*>& models,
                      const std::vector<RigidPose<double>>& previous, std::size_t n, PointAt&& point, const GsfParams& params,
                      const RegistrationParams& registration, GsfStep& out) {
  const std::size_t count = tracks.size();
  for (std::size_t i = 0; i < count; ++i) out.poses.push_back(tracks[i]->map().pose);
  RegistrationParams settle = registration;
  settle.initial_noise = settle.sensor_noise;
  out.registration = register_gmms(models, out.poses, n, point, settle);
  for (std::size_t i = 0; i < count; ++i) {
    out.poses[i] = out.registration.poses[i];
    // Keep the MAP hypothesis at the settled pose; the motion since the last
    // frame is the velocity, unless it is a jump (a recovered mode, not motion).
    tracks[i]->map().pose = out.poses[i];
    const RigidPose<double> v = out.poses[i] * previous[i].inverse();
    const Eigen::Vector3d c = previous[i] * tracks[i]->model.moment_matched().mean();
    const bool jump = (v * c - c).norm() > 3 * params.process_translation || v.angle() > 3 * params.process_rotation;
    tracks[i]->velocity = jump ? RigidPose<double>{} : v;
  }
}
}  // namespace detail

/// One frame of the filter for the objects `tracks` merged in the segment of
/// `n` points `point(k)`; `up` is the table normal (yaw axis).
template <typename PointAt>
GsfStep gsf_step(const std::vector<ModelTrack*>& tracks, std::size_t n, PointAt&& point, const Eigen::Vector3d& up,
                 const GsfParams& params = {}, const RegistrationParams& registration = {}) {
  params.validate();
  registration.validate();
  const std::size_t count = tracks.size();
  std::vector<const Gmm<double, 3>*> models;
  for (auto* t : tracks) {
    if (!t || t->model.empty() || t->hypotheses.empty()) throw std::invalid_argument("finst::gsf_step: a track without model or hypothesis");
    models.push_back(&t->model);
  }
  GsfStep out;
  if (count == 0) return out;
  const Eigen::Vector3d axis = up.normalized();
  std::vector<RigidPose<double>> previous(count);
  // 1. Predict every hypothesis with the object's velocity.
  const auto q = detail::pose_noise(params.process_translation, params.process_rotation);
  for (std::size_t i = 0; i < count; ++i) {
    previous[i] = tracks[i]->map().pose;
    for (auto& h : tracks[i]->hypotheses) h.pose = tracks[i]->velocity * h.pose, h.covariance += q;
  }
  // 2. Joint registration from every object's most probable hypothesis.
  std::vector<std::size_t> best(count);
  std::vector<RigidPose<double>> start(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto& hs = tracks[i]->hypotheses;
    best[i] = tracks[i]->map_index();
    start[i] = hs[best[i]].pose;
  }
  RegistrationResult joint = register_gmms(models, start, n, point, registration);
  const auto m = detail::pose_noise(params.measurement_translation, params.measurement_rotation);
  std::vector<bool> fixed(count, true);
  // Registers object i from `pose`, the others held at the joint solution.
  const auto refine = [&](std::size_t i, const RigidPose<double>& pose) {
    std::vector<RigidPose<double>> s = joint.poses;
    s[i] = pose;
    fixed[i] = false;
    auto r = register_gmms(models, s, n, point, registration, fixed);
    fixed[i] = true;
    return r;
  };
  out.spawned.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    auto& hs = tracks[i]->hypotheses;
    // 3. Refine and reweight every hypothesis (log domain).
    std::vector<double> log_w(hs.size());
    std::vector<double> fit(hs.size()), support(hs.size());
    for (std::size_t h = 0; h < hs.size(); ++h) {
      if (h == best[i]) {
        hs[h].pose = joint.poses[i];
        log_w[h] = std::log(hs[h].weight) + joint.log_likelihood;
        fit[h] = joint.fit[i];
        support[h] = joint.support[i];
      } else {
        const auto r = refine(i, hs[h].pose);
        hs[h].pose = r.poses[i];
        log_w[h] = std::log(hs[h].weight) + r.log_likelihood;
        fit[h] = r.fit[i];
        support[h] = r.support[i];
      }
      hs[h].covariance = m;
    }
    const auto normalise = [&]() {
      const double top = *std::max_element(log_w.begin(), log_w.end());
      double sum = 0;
      for (const double l : log_w) sum += std::exp(l - top);
      for (std::size_t h = 0; h < hs.size(); ++h) hs[h].weight = std::exp(log_w[h] - top) / sum;
    };
    normalise();
    // 4. Unsure: spawn yaw perturbations of the best hypothesis.
    std::size_t top = static_cast<std::size_t>(std::max_element(log_w.begin(), log_w.end()) - log_w.begin());
    const bool fits = std::isfinite(fit[top]) && fit[top] >= tracks[i]->reference_fit - params.fit_margin &&
                      support[top] >= params.support_ratio * tracks[i]->reference_support;
    const std::size_t before_spawn = hs.size();
    const RigidPose<double> base = hs[top].pose;
    int& quiet = tracks[i]->quiet;
    const bool may_spawn = quiet == 0;
    if (quiet > 0) --quiet;
    if ((hs[top].weight <= params.confident_weight || !fits) && static_cast<int>(hs.size()) < params.max_hypotheses && may_spawn) {
      const Eigen::Vector3d centre = base * tracks[i]->model.moment_matched().mean();
      const double base_log_w = log_w[top];
      for (const double k : {1.0, -1.0, 2.0, -2.0}) {
        if (static_cast<int>(hs.size()) >= params.max_hypotheses) break;
        const auto r = refine(i, detail::turned(base, axis, centre, k * params.spawn_yaw));
        hs.push_back(PoseHypothesis{0, r.poses[i], m});
        log_w.push_back(base_log_w - joint.log_likelihood + r.log_likelihood);
        ++out.spawned[i];
      }
      normalise();
    }
    // 5. Prune, then merge hypotheses that have become one.
    std::vector<bool> kept_spawned;
    std::vector<PoseHypothesis> kept = detail::prune_and_merge(hs, before_spawn, params, kept_spawned);
    if (hs.size() > before_spawn) {
      // Found another mode: a spawned hypothesis is the most probable and did
      // not slide back to where the unperturbed one was.
      const std::size_t map = static_cast<std::size_t>(
          std::max_element(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.weight < b.weight; }) - kept.begin());
      const bool found = kept_spawned[map] && (kept[map].pose * base.inverse()).angle() > 0.5 * params.spawn_yaw;
      quiet = found ? 0 : params.respawn_after;
    }
    double sum = 0;
    for (const auto& k : kept) sum += k.weight;
    for (auto& k : kept) k.weight /= sum;
    hs = std::move(kept);
  }
  // 6. The MAP poses; the joint registration at them gives the labels' responsibilities.
  detail::settle_map_poses(tracks, models, previous, n, point, params, registration, out);
  return out;
}

}  // namespace finst

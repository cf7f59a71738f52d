// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Joint robust rigid registration of several object GMMs into one point set
// (SPEC §4), and the point labels of eq 10. The points x are explained by
// every model i moved by its pose T_i = (R_i, t_i), with components
// N(x | R_i μ_im + t_i, R_i Σ_im R_iᵀ + s² I), plus a uniform outlier class of
// weight w over the points' bounding box, at least a litre (the hand and other objects). EM:
// the E-step gives every point its responsibilities (log-sum-exp), the M-step
// a weighted Procrustes per model between its component means and the
// responsibility-weighted means of the points, in the metric of each moved
// component (a Gauss–Newton step; SPEC §4 names the SVD form, which treats the
// components as isotropic points and is biased by faces seen in part:
// docs/feature.md). s² starts at
// `initial_noise`² and shrinks towards the sensor noise (annealing widens the
// basin). Each point only visits the components whose box of `cutoff` standard
// deviations contains it. Independent of PCL.
#pragma once

#include "finst/gmm.hpp"
#include "finst/rigid_pose.hpp"

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace finst {

struct RegistrationParams {
  double outlier_weight = 0.3;   ///< w, the prior of the uniform outlier class
  double sensor_noise = 0.005;   ///< [m] s_n, added to every component (eq 10)
  double initial_noise = 0.01;   ///< [m] s at the first iteration; annealed to sensor_noise
  double annealing = 0.7;        ///< s² − s_n² shrinks by this factor per iteration
  int max_iterations = 30;
  double translation_tolerance = 1e-4;  ///< [m] converged when every pose moves less …
  double rotation_tolerance = 1e-3;     ///< [rad] … and turns less than this, at s = s_n
  double cutoff = 4.0;  ///< components farther than this many σ (per axis) from a point are skipped
  double min_support = 3.0;  ///< a model explaining less responsibility mass keeps its pose
  void validate() const {
    if (!(outlier_weight > 0 && outlier_weight < 1)) throw std::invalid_argument("finst::RegistrationParams: outlier_weight must be in (0, 1)");
    if (!(sensor_noise > 0) || !std::isfinite(sensor_noise)) throw std::invalid_argument("finst::RegistrationParams: sensor_noise must be > 0");
    if (!(initial_noise >= sensor_noise) || !std::isfinite(initial_noise))
      throw std::invalid_argument("finst::RegistrationParams: initial_noise must be finite and >= sensor_noise");
    if (!(annealing >= 0 && annealing < 1)) throw std::invalid_argument("finst::RegistrationParams: annealing must be in [0, 1)");
    if (max_iterations < 1 || max_iterations > 10000) throw std::invalid_argument("finst::RegistrationParams: max_iterations must be in [1, 10000]");
    if (!(translation_tolerance > 0) || !(rotation_tolerance > 0))
      throw std::invalid_argument("finst::RegistrationParams: tolerances must be > 0");
    if (!(cutoff >= 1) || !std::isfinite(cutoff)) throw std::invalid_argument("finst::RegistrationParams: cutoff must be finite and >= 1");
    if (!(min_support >= 0) || !std::isfinite(min_support)) throw std::invalid_argument("finst::RegistrationParams: min_support must be >= 0");
  }
};

/// Settings for a motion of unknown size (tens of degrees, centimetres) from
/// a poor start: s annealed from 3 cm, more iterations.
inline RegistrationParams wide_basin_registration() {
  RegistrationParams p;
  p.initial_noise = 0.03;
  p.annealing = 0.8;
  p.max_iterations = 100;
  return p;
}

struct RegistrationResult {
  std::vector<RigidPose<double>> poses;  ///< per model
  /// Σ_n ln p(x_n) under the final poses at s = s_n, outlier class included.
  double log_likelihood = 0;
  std::vector<double> support;  ///< per model: Σ_n of its responsibilities
  /// Per model: mean over its points of ln N of its best component, weighted by
  /// responsibility — how tightly the points sit on the model (NaN without support).
  std::vector<double> fit;
  double outliers = 0;  ///< Σ_n of the outlier responsibilities
  int iterations = 0;
  bool converged = false;
};

namespace detail {

/// The moved components of every model, ready for the E-step.
struct MovedComponents {
  std::vector<int> model;                 // per component: which model
  std::vector<Eigen::Vector3d> mean;      // R μ + t
  std::vector<Eigen::Matrix3d> l_inv;     // L⁻¹ of R Σ Rᵀ + s² I
  std::vector<double> log_norm;           // ln(β_i π_m) − ½(3 ln 2π + ln|Σ'|)
  std::vector<double> log_norm_shape;     // − ½(3 ln 2π + ln|Σ'|)
  std::vector<Eigen::Vector3d> half;      // cutoff · sqrt(diag Σ')

  void build(const std::vector<const Gmm<double, 3>*>& models, const std::vector<RigidPose<double>>& poses,
             const std::vector<double>& prior, double s2, double cutoff) {
    model.clear(), mean.clear(), l_inv.clear(), log_norm.clear(), log_norm_shape.clear(), half.clear();
    for (std::size_t i = 0; i < models.size(); ++i) {
      const auto& g = *models[i];
      const Eigen::Matrix3d& r = poses[i].rotation;
      for (std::size_t m = 0; m < g.size(); ++m) {
        Eigen::Matrix3d s = r * g.component(m).covariance() * r.transpose();
        s.diagonal().array() += s2;
        const Eigen::LLT<Eigen::Matrix3d> llt(s);
        const Eigen::Matrix3d l = llt.matrixL();
        model.push_back(static_cast<int>(i));
        mean.push_back(poses[i] * g.component(m).mean());
        l_inv.push_back(l.inverse());  // 3×3 triangular, well conditioned (s² I added)
        const double shape = -0.5 * (3.0 * log_two_pi<double>() + 2.0 * l.diagonal().array().log().sum());
        log_norm_shape.push_back(shape);
        log_norm.push_back(std::log(prior[i]) + std::log(g.weight(m)) + shape);
        half.push_back(cutoff * s.diagonal().cwiseSqrt());
      }
    }
  }
  std::size_t size() const { return mean.size(); }
  bool reaches(std::size_t c, const Eigen::Vector3d& x) const {
    return ((x - mean[c]).cwiseAbs().array() <= half[c].array()).all();
  }
  double log_term(std::size_t c, const Eigen::Vector3d& x) const {
    return log_norm[c] - 0.5 * (l_inv[c] * (x - mean[c])).squaredNorm();
  }
};

/// ln(1/V), V the volume of the points' bounding box but at least one litre
/// (a 10 cm cube): the density of the outlier class.
template <typename PointAt>
double outlier_log_density(std::size_t n, PointAt&& point) {
  Eigen::AlignedBox3d box;
  for (std::size_t k = 0; k < n; ++k) box.extend(point(k).template cast<double>());
  const Eigen::Vector3d side = box.sizes().cwiseMax(1e-3);
  return -std::log(std::max(side.prod(), 1e-3));
}

/// One Gauss–Newton step of the M-step objective of one model,
/// Σ_m W_m (x̄_m − y_m)ᵀ P_m (x̄_m − y_m) with y_m = R μ_m + t, P_m the precision
/// of the moved component and x̄_m, W_m its responsibility-weighted point mean
/// and mass: a weighted Procrustes in the metric of each component (a flat
/// component pulls only along its normal, so a face seen in part does not
/// drag the pose along itself). Rotation updates are left-multiplied,
/// R ← exp([δθ]×) R, with a Levenberg damping that leaves a direction no
/// component constrains (one component: rotation) unchanged.
inline RigidPose<double> mahalanobis_procrustes_step(const std::vector<Eigen::Vector3d>& model_mean,
                                                     const std::vector<Eigen::Vector3d>& target,
                                                     const std::vector<Eigen::Matrix3d>& precision,
                                                     const std::vector<double>& weight, const RigidPose<double>& current) {
  using M6 = Eigen::Matrix<double, 6, 6>;
  using V6 = Eigen::Matrix<double, 6, 1>;
  M6 h = M6::Zero();
  V6 g = V6::Zero();
  double total = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < model_mean.size(); ++k) total += weight[k], centre += weight[k] * (current * model_mean[k]);
  if (!(total > 0)) return current;
  centre /= total;  // rotate about the weighted centre: decouples δθ from δt
  for (std::size_t k = 0; k < model_mean.size(); ++k) {
    const Eigen::Vector3d q = current.rotation * model_mean[k] + current.translation - centre;
    const Eigen::Vector3d e = target[k] - centre - q;
    Eigen::Matrix<double, 3, 6> j;
    j.leftCols<3>().setIdentity();
    j.rightCols<3>() << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;  // −[q]×
    const Eigen::Matrix<double, 6, 3> jtp = weight[k] * j.transpose() * precision[k];
    h += jtp * j;
    g += jtp * e;
  }
  const double damping = 1e-9 * h.trace() / 6.0 + 1e-300;
  h.diagonal().array() += damping;
  const V6 d = h.ldlt().solve(g);
  if (!d.allFinite()) return current;
  RigidPose<double> step;
  const double angle = d.tail<3>().norm();
  if (angle > 0) step.rotation = Eigen::AngleAxisd(angle, d.tail<3>() / angle).toRotationMatrix();
  // x ↦ step.R (x − c) + c + δt, applied after the current pose.
  step.translation = centre + d.head<3>() - step.rotation * centre;
  return step * current;
}

/// The models' first priors: each its share of all components' point counts.
inline std::vector<double> size_priors(const std::vector<const Gmm<double, 3>*>& models) {
  std::vector<double> prior(models.size());
  double total = 0;
  for (std::size_t i = 0; i < models.size(); ++i) {
    double c = 0;
    for (const auto& g : models[i]->components()) c += static_cast<double>(std::max<std::size_t>(g.count(), 1));
    total += prior[i] = c;
  }
  for (auto& p : prior) p = p / total;
  return prior;
}

/// The M-step of one model whose components start at `first` among the moved
/// components: one Mahalanobis-weighted Procrustes step between its component
/// means and the responsibility-weighted means of the points, into `pose`.
/// Returns whether the pose moved by more than the tolerances.
inline bool procrustes_model(const Gmm<double, 3>& model, std::size_t first, const std::vector<double>& mass,
                             const std::vector<Eigen::Vector3d>& weighted, const MovedComponents& moved, const RegistrationParams& params,
                             RigidPose<double>& pose) {
  std::vector<Eigen::Vector3d> src, dst;
  std::vector<Eigen::Matrix3d> prec;
  std::vector<double> wts;
  for (std::size_t m = 0; m < model.size(); ++m)
    if (mass[first + m] > 1e-12) {
      src.push_back(model.component(m).mean());
      dst.push_back(weighted[first + m] / mass[first + m]);
      prec.push_back(moved.l_inv[first + m].transpose() * moved.l_inv[first + m]);
      wts.push_back(mass[first + m]);
    }
  const RigidPose<double> next = mahalanobis_procrustes_step(src, dst, prec, wts, pose);
  const bool far = (next.translation - pose.translation).norm() > params.translation_tolerance ||
                   rotation_error(next, pose) > params.rotation_tolerance;
  pose = next;
  return far;
}

}  // namespace detail

/// Registers `models` jointly into the `n` points given by `point(k)`
/// (fixed-size 3-vectors), each model starting at its pose in `initial`.
/// Models flagged in `fixed` (optional, one flag per model) keep their pose
/// but still explain points. Throws std::invalid_argument when the sizes
/// differ, a model is empty, or a parameter is absurd.
template <typename PointAt>
RegistrationResult register_gmms(const std::vector<const Gmm<double, 3>*>& models, const std::vector<RigidPose<double>>& initial,
                                 std::size_t n, PointAt&& point, const RegistrationParams& params = {},
                                 const std::vector<bool>& fixed = {}) {
  params.validate();
  if (models.size() != initial.size()) throw std::invalid_argument("finst::register_gmms: one initial pose per model");
  if (!fixed.empty() && fixed.size() != models.size()) throw std::invalid_argument("finst::register_gmms: one fixed flag per model");
  for (const auto* m : models)
    if (!m || m->empty()) throw std::invalid_argument("finst::register_gmms: empty model");
  RegistrationResult out;
  out.poses = initial;
  out.support.assign(models.size(), 0.0);
  out.fit.assign(models.size(), std::numeric_limits<double>::quiet_NaN());
  if (models.empty() || n == 0) return out;

  const double log_w = std::log(params.outlier_weight), log_1w = std::log1p(-params.outlier_weight);
  const double log_u = detail::outlier_log_density(n, point) + log_w;
  // Model priors β_i: by model size at first, then by the mass each explains.
  std::vector<double> prior = detail::size_priors(models);
  const double sn2 = params.sensor_noise * params.sensor_noise;
  double extra = params.initial_noise * params.initial_noise - sn2;
  detail::MovedComponents moved;
  std::vector<double> terms;
  std::vector<int> near;
  // Per component: Σ r and Σ r x.
  std::vector<double> mass;
  std::vector<Eigen::Vector3d> weighted;
  std::vector<double> best_shape_sum(models.size()), best_shape_mass(models.size());

  const auto e_step = [&](double s2, bool final_pass) {
    moved.build(models, out.poses, prior, s2, params.cutoff);
    for (auto& l : moved.log_norm) l += log_1w;
    mass.assign(moved.size(), 0.0);
    weighted.assign(moved.size(), Eigen::Vector3d::Zero());
    std::fill(out.support.begin(), out.support.end(), 0.0);
    std::fill(best_shape_sum.begin(), best_shape_sum.end(), 0.0);
    std::fill(best_shape_mass.begin(), best_shape_mass.end(), 0.0);
    out.outliers = 0;
    double ll = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d x = point(k).template cast<double>();
      near.clear(), terms.clear();
      double best = log_u;
      for (std::size_t c = 0; c < moved.size(); ++c)
        if (moved.reaches(c, x)) {
          const double t = moved.log_term(c, x);
          near.push_back(static_cast<int>(c)), terms.push_back(t);
          best = std::max(best, t);
        }
      double sum = std::exp(log_u - best);
      for (const double t : terms) sum += std::exp(t - best);
      const double log_p = best + std::log(sum);
      ll += log_p;
      out.outliers += std::exp(log_u - log_p);
      // Per model, the component of highest shape density this point sits on.
      for (std::size_t j = 0; j < near.size(); ++j) {
        const std::size_t c = static_cast<std::size_t>(near[j]);
        const double r = std::exp(terms[j] - log_p);
        mass[c] += r;
        weighted[c] += r * x;
        out.support[static_cast<std::size_t>(moved.model[c])] += r;
        if (final_pass) {
          const int i = moved.model[c];
          best_shape_sum[static_cast<std::size_t>(i)] += r * (terms[j] - moved.log_norm[c] + moved.log_norm_shape[c]);
          best_shape_mass[static_cast<std::size_t>(i)] += r;
        }
      }
    }
    return ll;
  };

  for (int it = 0; it < params.max_iterations; ++it) {
    const double s2 = sn2 + std::max(extra, 0.0);
    e_step(s2, false);
    out.iterations = it + 1;
    // M-step: per model, Procrustes between its component means and the weighted point means.
    bool moved_much = false;
    std::size_t c = 0;
    for (std::size_t i = 0; i < models.size(); ++i) {
      const bool keep = (!fixed.empty() && fixed[i]) || out.support[i] < params.min_support;
      if (!keep) moved_much |= detail::procrustes_model(*models[i], c, mass, weighted, moved, params, out.poses[i]);
      c += models[i]->size();
    }
    // Priors follow the explained mass (floored so that no model vanishes).
    double total = 0;
    for (std::size_t i = 0; i < models.size(); ++i) total += out.support[i];
    if (total > 0)
      for (std::size_t i = 0; i < models.size(); ++i) prior[i] = std::max(out.support[i] / total, 1e-3);
    const bool annealed = extra <= 1e-3 * sn2;
    extra *= params.annealing;
    if (annealed && !moved_much) {
      out.converged = true;
      break;
    }
  }
  out.log_likelihood = e_step(sn2, true);
  for (std::size_t i = 0; i < models.size(); ++i)
    if (best_shape_mass[i] > 0) out.fit[i] = best_shape_sum[i] / best_shape_mass[i];
  return out;
}

/// Eq 10: the label of each of `n` points — the model i of highest
/// L(Ô_i | p) = Σ_m π_im N(p | R_i μ_im + t_i, R_i Σ_im R_iᵀ + s_n² I), or −1
/// when the outlier class (weight w, uniform over the points' box) wins.
/// `margin` (optional) receives per point ln L_best − ln(second best or outlier).
template <typename PointAt>
std::vector<int> label_points(const std::vector<const Gmm<double, 3>*>& models, const std::vector<RigidPose<double>>& poses, std::size_t n,
                              PointAt&& point, const RegistrationParams& params = {}, std::vector<double>* margin = nullptr,
                              double outlier_log_density = std::numeric_limits<double>::quiet_NaN()) {
  params.validate();
  if (models.size() != poses.size()) throw std::invalid_argument("finst::label_points: one pose per model");
  std::vector<int> label(n, -1);
  if (margin) margin->assign(n, 0.0);
  if (n == 0) return label;
  const double log_u = (std::isnan(outlier_log_density) ? detail::outlier_log_density(n, point) : outlier_log_density) +
                       std::log(params.outlier_weight) - std::log1p(-params.outlier_weight);
  detail::MovedComponents moved;
  const std::vector<double> ones(models.size(), 1.0);
  moved.build(models, poses, ones, params.sensor_noise * params.sensor_noise, params.cutoff);
  std::vector<double> per_model(models.size());
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d x = point(k).template cast<double>();
    std::fill(per_model.begin(), per_model.end(), 0.0);
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < moved.size(); ++c)
      if (moved.reaches(c, x)) top = std::max(top, moved.log_term(c, x));
    if (!std::isfinite(top)) continue;  // no model reaches it: an outlier
    for (std::size_t c = 0; c < moved.size(); ++c)
      if (moved.reaches(c, x)) per_model[static_cast<std::size_t>(moved.model[c])] += std::exp(moved.log_term(c, x) - top);
    double best = log_u, second = -std::numeric_limits<double>::infinity();
    int arg = -1;
    for (std::size_t i = 0; i < models.size(); ++i) {
      if (per_model[i] <= 0) continue;
      const double l = top + std::log(per_model[i]);
      if (l > best) {
        second = best, best = l, arg = static_cast<int>(i);
      } else if (l > second) {
        second = l;
      }
    }
    if (arg < 0) second = -std::numeric_limits<double>::infinity();
    label[k] = arg;
    if (margin) (*margin)[k] = arg < 0 ? 0.0 : best - std::max(second, log_u);
  }
  return label;
}

}  // namespace finst

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Distances between object Gaussians (the paper's eq 3–6) and the gates of the
// ambiguity graph's first cut (eq 9). Everything is evaluated in log space with
// Cholesky solves; no covariance is ever inverted explicitly.
#pragma once

#include "finst/gaussian.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace finst {

namespace detail {
template <typename Scalar>
constexpr Scalar log_two_pi() {
  return Scalar(1.8378770664093454835606594728112L);
}

/// ln φ(0 | delta, S) for a covariance S given by its Cholesky factorisation.
template <typename Scalar, int Dim>
Scalar log_normal_at_zero(const Eigen::Matrix<Scalar, Dim, 1>& delta, const Eigen::Matrix<Scalar, Dim, Dim>& s) {
  const Eigen::LLT<Eigen::Matrix<Scalar, Dim, Dim>> llt(s);
  const Scalar log_det = Scalar(2) * llt.matrixLLT().diagonal().array().log().sum();
  const Scalar maha = llt.matrixL().solve(delta).squaredNorm();
  return Scalar(-0.5) * (Scalar(Dim) * log_two_pi<Scalar>() + log_det + maha);
}

/// ln φ(0 | 0, 2Σ) = −½(d ln 2π + d ln 2 + ln|Σ|): the log of ∫ p² for p = N(μ, Σ).
template <typename Scalar, int Dim>
Scalar log_self_overlap(const Gaussian<Scalar, Dim>& g) {
  return Scalar(-0.5) * (Scalar(Dim) * (log_two_pi<Scalar>() + std::log(Scalar(2))) + g.log_det());
}
}  // namespace detail

/// ln N(x | mean, covariance) of `g`, the log of eq 2.
template <typename Scalar, int Dim>
Scalar log_density(const Gaussian<Scalar, Dim>& g, const Eigen::Matrix<Scalar, Dim, 1>& x) {
  return Scalar(-0.5) * (Scalar(Dim) * detail::log_two_pi<Scalar>() + g.log_det() + g.mahalanobis_squared(x));
}

/// KL(a ‖ b), eq 4: ½[tr(Σb⁻¹Σa) + (μb−μa)ᵀΣb⁻¹(μb−μa) − ln(|Σa|/|Σb|) − d].
/// tr(Σb⁻¹Σa) = ‖Lb⁻¹La‖²_F. Rounding can push the exact zero of equal
/// Gaussians a few ulps below 0: the result is clamped to ≥ 0.
template <typename Scalar, int Dim>
Scalar kl_divergence(const Gaussian<Scalar, Dim>& a, const Gaussian<Scalar, Dim>& b) {
  using M = Eigen::Matrix<Scalar, Dim, Dim>;
  const M la = a.cholesky_l();
  const M x = b.llt().matrixL().solve(la);
  const Scalar trace = x.squaredNorm();
  const Scalar maha = b.mahalanobis_squared(a.mean());
  const Scalar kl = Scalar(0.5) * (trace + maha - a.log_det() + b.log_det() - Scalar(Dim));
  return std::max(kl, Scalar(0));
}

/// Symmetric KL, eq 5: KL(a‖b) + KL(b‖a). The distance of the IMFT weights.
template <typename Scalar, int Dim>
Scalar symmetric_kl(const Gaussian<Scalar, Dim>& a, const Gaussian<Scalar, Dim>& b) {
  return kl_divergence(a, b) + kl_divergence(b, a);
}

/// The true L2 distance ∫(pa − pb)² dx =
/// φ(0|0,2Σa) + φ(0|0,2Σb) − 2φ(0|μa−μb, Σa+Σb). It has units of 1/volume: it
/// is not bounded and changes with the unit of length (see normalized_l2); for
/// covariances so small that the densities overflow the scalar it is +inf.
template <typename Scalar, int Dim>
Scalar l2_distance(const Gaussian<Scalar, Dim>& a, const Gaussian<Scalar, Dim>& b) {
  const Scalar laa = detail::log_self_overlap(a);
  const Scalar lbb = detail::log_self_overlap(b);
  const Eigen::Matrix<Scalar, Dim, 1> delta = a.mean() - b.mean();
  const Eigen::Matrix<Scalar, Dim, Dim> sum = a.covariance() + b.covariance();
  const Scalar lab = detail::log_normal_at_zero<Scalar, Dim>(delta, sum);
  // Factor out the largest term so that tiny covariances overflow to +inf
  // at worst, never to inf − inf = NaN. `inner` is a difference of O(1)
  // terms: below a few ulps it is rounding, and the densities are equal.
  const Scalar top = std::max(laa, lbb);
  const Scalar inner = std::exp(laa - top) + std::exp(lbb - top) - Scalar(2) * std::exp(lab - top);
  if (!(inner > Scalar(8) * std::numeric_limits<Scalar>::epsilon())) return Scalar(0);
  return std::exp(top) * inner;
}

/// The L2 distance between the two densities each scaled to unit L2 norm,
/// 2 − 2·φ(0|μa−μb, Σa+Σb)/√(φ(0|0,2Σa)·φ(0|0,2Σb)) (SPEC §2): in [0, 2], 0 iff
/// a = b, → 2 as they separate, unchanged by a common rigid motion or a change
/// of units. This is the form the first cut of the ambiguity graph uses (eq 9).
template <typename Scalar, int Dim>
Scalar normalized_l2(const Gaussian<Scalar, Dim>& a, const Gaussian<Scalar, Dim>& b) {
  const Eigen::Matrix<Scalar, Dim, 1> delta = a.mean() - b.mean();
  const Eigen::Matrix<Scalar, Dim, Dim> sum = a.covariance() + b.covariance();
  const Scalar log_ratio = detail::log_normal_at_zero<Scalar, Dim>(delta, sum) -
                           Scalar(0.5) * (detail::log_self_overlap(a) + detail::log_self_overlap(b));
  // The ratio is ≤ 1 by Cauchy–Schwarz; clamp the rounding.
  const Scalar ratio = std::min(std::exp(log_ratio), Scalar(1));
  return Scalar(2) - Scalar(2) * ratio;
}

/// The shape-free gate of SPEC §3: 1 − exp(−½ δᵀ(Σa+Σb)⁻¹δ), δ = μa − μb.
/// 0 when the means coincide whatever the shapes, in [0, 1); a gate threshold
/// alpha = 1 − exp(−c²/2) keeps pairs whose means are within c Mahalanobis units.
template <typename Scalar, int Dim>
Scalar mean_gate(const Gaussian<Scalar, Dim>& a, const Gaussian<Scalar, Dim>& b) {
  const Eigen::Matrix<Scalar, Dim, 1> delta = a.mean() - b.mean();
  const Eigen::LLT<Eigen::Matrix<Scalar, Dim, Dim>> llt(a.covariance() + b.covariance());
  const Scalar maha = llt.matrixL().solve(delta).squaredNorm();
  return -std::expm1(Scalar(-0.5) * maha);
}

/// The weights of eq 6 over one association step: w = 1 − d / max(dmax, floor),
/// with dmax the largest finite entry of `distances`. Entries that are +∞ mark
/// pairs that are not candidates: their weight is 0 and they do not enter dmax.
/// With floor = 0 (plain eq 6), if all finite distances are equal every finite
/// entry gets weight 1 (SPEC §2); with a floor > 0 the floored formula holds
/// throughout, so one lone candidate far beyond the floor weighs 0. A NaN or negative distance, or a negative or non-finite floor, throws
/// `std::invalid_argument`.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, Eigen::Dynamic> kl_weights(
    const Eigen::MatrixBase<Derived>& distances, typename Derived::Scalar floor = 0) {
  using Scalar = typename Derived::Scalar;
  using Out = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  if (!(floor >= Scalar(0)) || !std::isfinite(floor))
    throw std::invalid_argument("finst::kl_weights: floor must be finite and >= 0");
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  Scalar dmax = -inf;
  Scalar dmin = inf;
  for (Eigen::Index j = 0; j < distances.cols(); ++j)
    for (Eigen::Index i = 0; i < distances.rows(); ++i) {
      const Scalar d = distances(i, j);
      if (std::isnan(d) || d < Scalar(0))
        throw std::invalid_argument("finst::kl_weights: distances must be >= 0 (or +inf), not NaN");
      if (d == inf) continue;
      dmax = std::max(dmax, d);
      dmin = std::min(dmin, d);
    }
  Out w(distances.rows(), distances.cols());
  const bool all_equal = floor == Scalar(0) && dmax == dmin;
  const Scalar denominator = std::max(dmax, floor);
  for (Eigen::Index j = 0; j < distances.cols(); ++j)
    for (Eigen::Index i = 0; i < distances.rows(); ++i) {
      const Scalar d = distances(i, j);
      if (d == inf)
        w(i, j) = Scalar(0);
      else if (all_equal || denominator == Scalar(0))
        w(i, j) = Scalar(1);
      else
        w(i, j) = Scalar(1) - d / denominator;
    }
  return w;
}

}  // namespace finst

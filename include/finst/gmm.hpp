// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Gaussian mixture models of objects (SPEC §4): an object's shape as K
// Gaussians, fitted by EM from seeded k-means++ starts, every covariance
// regularised like a single object Gaussian (§2), likelihoods in log space
// (log-sum-exp), moved by rigid poses, and kept bounded by merging the
// cheapest pair (Runnalls' bound) and pruning tiny weights. Independent of PCL.
#pragma once

#include "finst/distances.hpp"
#include "finst/gaussian.hpp"
#include "finst/rng.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace finst {

/// How a Gmm is fitted and kept bounded. Defaults: SPEC §4.
struct GmmParams {
  int points_per_component = 30;  ///< K = clamp(round(n / this), 1, max_components)
  int max_components = 16;
  int max_iterations = 20;        ///< EM iterations at most (on surfaces 50 were often reached unconverged: bench_gmm)
  double tolerance = 1e-4;        ///< [nats] stop when the mean log-likelihood per point gains less
  double min_weight = 1e-3;       ///< components lighter than this are pruned
  std::uint64_t seed = 1;         ///< k-means++ seeding
  void validate() const {
    if (points_per_component < 1) throw std::invalid_argument("finst::GmmParams: points_per_component must be >= 1");
    if (max_components < 1 || max_components > 1024)
      throw std::invalid_argument("finst::GmmParams: max_components must be in [1, 1024]");
    if (max_iterations < 0 || max_iterations > 100000)
      throw std::invalid_argument("finst::GmmParams: max_iterations must be in [0, 100000]");
    if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw std::invalid_argument("finst::GmmParams: tolerance must be finite and >= 0");
    if (!(min_weight >= 0 && min_weight < 1)) throw std::invalid_argument("finst::GmmParams: min_weight must be in [0, 1)");
  }
  /// The number of components SPEC §4 gives an object of n points.
  int components_for(std::size_t n) const {
    const double k = std::round(static_cast<double>(n) / points_per_component);
    return static_cast<int>(std::clamp(k, 1.0, static_cast<double>(max_components)));
  }
};

/// A weighted sum of Gaussians. Weights are positive and sum to 1.
template <typename Scalar = double, int Dim = 3>
class Gmm {
 public:
  using G = Gaussian<Scalar, Dim>;
  using Vector = typename G::Vector;
  using Matrix = typename G::Matrix;

  Gmm() = default;
  /// Throws std::invalid_argument when the sizes differ, a weight is not
  /// positive and finite, or there is no component. Weights are normalised.
  Gmm(std::vector<Scalar> weights, std::vector<G> components) : weights_(std::move(weights)), components_(std::move(components)) {
    if (components_.empty() || weights_.size() != components_.size())
      throw std::invalid_argument("finst::Gmm: needs as many weights as components, at least one");
    Scalar sum = 0;
    for (const Scalar w : weights_) {
      if (!(w > 0) || !std::isfinite(w)) throw std::invalid_argument("finst::Gmm: weights must be positive and finite");
      sum += w;
    }
    for (auto& w : weights_) w /= sum;
    refresh_cache();
  }

  std::size_t size() const { return components_.size(); }
  bool empty() const { return components_.empty(); }
  const std::vector<Scalar>& weights() const { return weights_; }
  const std::vector<G>& components() const { return components_; }
  const G& component(std::size_t m) const { return components_[m]; }
  Scalar weight(std::size_t m) const { return weights_[m]; }

  /// ln(π_m N(x | μ_m, Σ_m)).
  Scalar log_weighted_density(std::size_t m, const Vector& x) const {
    return log_norm_[m] - Scalar(0.5) * components_[m].mahalanobis_squared(x);
  }

  /// ln p(x) = ln Σ_m π_m N(x | μ_m, Σ_m), by log-sum-exp.
  Scalar log_likelihood(const Vector& x) const {
    Scalar best = -std::numeric_limits<Scalar>::infinity();
    thread_local std::vector<Scalar> terms;
    terms.resize(size());
    for (std::size_t m = 0; m < size(); ++m) best = std::max(best, terms[m] = log_weighted_density(m, x));
    if (!std::isfinite(best)) return best;
    Scalar sum = 0;
    for (const Scalar t : terms) sum += std::exp(t - best);
    return best + std::log(sum);
  }

  /// The mixture moved by x ↦ R x + t: means R μ + t, covariances R Σ Rᵀ,
  /// plus `extra_variance`·I (sensor noise).
  Gmm transformed(const Matrix& rotation, const Vector& translation, Scalar extra_variance = 0) const {
    std::vector<G> moved;
    moved.reserve(size());
    for (const auto& c : components_) {
      Matrix s = rotation * c.covariance() * rotation.transpose();
      s.diagonal().array() += extra_variance;
      moved.emplace_back(rotation * c.mean() + translation, s, c.count());
    }
    return Gmm(weights_, std::move(moved));
  }

  /// The single Gaussian with the mixture's mean and covariance.
  G moment_matched() const {
    Eigen::Matrix<double, Dim, 1> mean = Eigen::Matrix<double, Dim, 1>::Zero();
    for (std::size_t m = 0; m < size(); ++m) mean += double(weights_[m]) * components_[m].mean().template cast<double>();
    Eigen::Matrix<double, Dim, Dim> cov = Eigen::Matrix<double, Dim, Dim>::Zero();
    for (std::size_t m = 0; m < size(); ++m) {
      const Eigen::Matrix<double, Dim, 1> d = components_[m].mean().template cast<double>() - mean;
      cov += double(weights_[m]) * (components_[m].covariance().template cast<double>() + d * d.transpose());
    }
    std::size_t n = 0;
    for (const auto& c : components_) n += c.count();
    return G(mean.template cast<Scalar>(), cov.template cast<Scalar>(), n);
  }

  /// Drops components lighter than `min_weight` (never the heaviest one) and
  /// renormalises.
  void prune(Scalar min_weight) {
    if (empty()) return;
    const std::size_t heaviest = static_cast<std::size_t>(std::max_element(weights_.begin(), weights_.end()) - weights_.begin());
    std::vector<Scalar> w;
    std::vector<G> c;
    for (std::size_t m = 0; m < size(); ++m)
      if (m == heaviest || weights_[m] >= min_weight) w.push_back(weights_[m]), c.push_back(components_[m]);
    *this = Gmm(std::move(w), std::move(c));
  }

  /// Merges the pair with the smallest Runnalls bound
  /// B = ½[(wi+wj) ln|Σij| − wi ln|Σi| − wj ln|Σj|] (Σij moment-matched) until
  /// at most `max_components` remain.
  void reduce(std::size_t max_components) {
    if (max_components < 1) throw std::invalid_argument("finst::Gmm::reduce: max_components must be >= 1");
    while (size() > max_components) {
      Scalar best = std::numeric_limits<Scalar>::infinity();
      std::size_t bi = 0, bj = 1;
      for (std::size_t i = 0; i < size(); ++i)
        for (std::size_t j = i + 1; j < size(); ++j) {
          const Scalar wi = weights_[i], wj = weights_[j];
          const G mij = merge_pair(i, j);
          const Scalar b = Scalar(0.5) * ((wi + wj) * mij.log_det() - wi * components_[i].log_det() - wj * components_[j].log_det());
          if (b < best) best = b, bi = i, bj = j;
        }
      const G merged = merge_pair(bi, bj);
      const Scalar w = weights_[bi] + weights_[bj];
      weights_[bi] = w;
      components_[bi] = merged;
      weights_.erase(weights_.begin() + static_cast<std::ptrdiff_t>(bj));
      components_.erase(components_.begin() + static_cast<std::ptrdiff_t>(bj));
      refresh_cache();
    }
  }

 private:
  G merge_pair(std::size_t i, std::size_t j) const {
    const double wi = weights_[i] / (weights_[i] + weights_[j]), wj = 1.0 - wi;
    const Eigen::Matrix<double, Dim, 1> mi = components_[i].mean().template cast<double>(), mj = components_[j].mean().template cast<double>();
    const Eigen::Matrix<double, Dim, 1> m = wi * mi + wj * mj;
    const Eigen::Matrix<double, Dim, Dim> c =
        wi * (components_[i].covariance().template cast<double>() + (mi - m) * (mi - m).transpose()) +
        wj * (components_[j].covariance().template cast<double>() + (mj - m) * (mj - m).transpose());
    return G(m.template cast<Scalar>(), c.template cast<Scalar>(), components_[i].count() + components_[j].count());
  }
  void refresh_cache() {
    log_norm_.resize(size());
    for (std::size_t m = 0; m < size(); ++m)
      log_norm_[m] = std::log(weights_[m]) - Scalar(0.5) * (Scalar(Dim) * detail::log_two_pi<Scalar>() + components_[m].log_det());
  }

  std::vector<Scalar> weights_;
  std::vector<G> components_;
  std::vector<Scalar> log_norm_;  // ln π_m − ½(d ln 2π + ln|Σ_m|)
};

/// What an EM fit did.
struct GmmFitReport {
  int iterations = 0;
  bool converged = false;
  double mean_log_likelihood = 0;  ///< per point, at the end
};

namespace detail {

inline void check_gmm_eps(double eps) {
  if (!(eps > 0) || !std::isfinite(eps)) throw std::invalid_argument("finst::fit_gmm: eps must be finite and > 0");
}

/// One EM run from hard assignments `label` (one per point, in [0, k)).
template <typename Scalar, int Dim, typename PointAt>
Gmm<Scalar, Dim> em_from_labels(std::size_t n, PointAt&& point, std::vector<int> label, int k, double eps,
                                const GmmParams& params, GmmFitReport* report, const Gmm<Scalar, Dim>* start = nullptr) {
  using V = Eigen::Matrix<double, Dim, 1>;
  using M = Eigen::Matrix<double, Dim, Dim>;
  using G = Gaussian<Scalar, Dim>;
  // Responsibilities, n × k, row-major by point.
  std::vector<double> r(n * static_cast<std::size_t>(k), 0.0);
  if (!start)
    for (std::size_t i = 0; i < n; ++i) r[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(label[i])] = 1.0;
  const auto m_step = [&]() {
    std::vector<Scalar> w;
    std::vector<G> comps;
    // One pass: per component Σr, Σr·x and Σr·x·xᵀ about a shift (the first
    // point: coordinates ~1 m, spreads ~1 cm), then the shifted moments.
    const V shift = point(0).template cast<double>();
    std::vector<double> sum(static_cast<std::size_t>(k), 0.0);
    std::vector<V> s1(static_cast<std::size_t>(k), V::Zero());
    std::vector<M> s2(static_cast<std::size_t>(k), M::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      const V d = point(i).template cast<double>() - shift;
      const M dd = d * d.transpose();
      for (int m = 0; m < k; ++m) {
        const double ri = r[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(m)];
        if (ri == 0) continue;
        const auto um = static_cast<std::size_t>(m);
        sum[um] += ri, s1[um] += ri * d, s2[um] += ri * dd;
      }
    }
    for (int m = 0; m < k; ++m) {
      const auto um = static_cast<std::size_t>(m);
      if (!(sum[um] > 1e-9)) continue;  // an empty component disappears
      const V mean = s1[um] / sum[um];
      M cov = s2[um] / sum[um] - mean * mean.transpose();
      cov = (0.5 * (cov + cov.transpose())).eval();
      cov.diagonal().array() += eps;
      w.push_back(static_cast<Scalar>(sum[um]));
      comps.emplace_back((mean + shift).template cast<Scalar>(), cov.template cast<Scalar>(),
                         static_cast<std::size_t>(std::lround(sum[um])));
    }
    return Gmm<Scalar, Dim>(std::move(w), std::move(comps));
  };
  Gmm<Scalar, Dim> model = start ? *start : m_step();
  double previous = -std::numeric_limits<double>::infinity();
  GmmFitReport rep;
  std::vector<double> terms;
  for (int it = 0; it < params.max_iterations; ++it) {
    // E-step, log-sum-exp per point.
    k = static_cast<int>(model.size());
    r.assign(n * static_cast<std::size_t>(k), 0.0);
    terms.resize(static_cast<std::size_t>(k));
    // Per component: mean, L⁻¹ and ln(π N-normaliser), so that each term is one small product.
    std::vector<V> mu(static_cast<std::size_t>(k));
    std::vector<M> l_inv(static_cast<std::size_t>(k));
    std::vector<double> log_norm(static_cast<std::size_t>(k));
    for (int m = 0; m < k; ++m) {
      const auto& c = model.component(static_cast<std::size_t>(m));
      mu[static_cast<std::size_t>(m)] = c.mean().template cast<double>();
      l_inv[static_cast<std::size_t>(m)] = c.cholesky_l().template cast<double>().inverse();
      log_norm[static_cast<std::size_t>(m)] = double(model.log_weighted_density(static_cast<std::size_t>(m), c.mean()));
    }
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const V x = point(i).template cast<double>();
      double best = -std::numeric_limits<double>::infinity();
      for (int m = 0; m < k; ++m) {
        const auto um = static_cast<std::size_t>(m);
        best = std::max(best, terms[um] = log_norm[um] - 0.5 * (l_inv[um] * (x - mu[um])).squaredNorm());
      }
      double sum = 0;
      for (int m = 0; m < k; ++m) sum += std::exp(terms[static_cast<std::size_t>(m)] - best);
      for (int m = 0; m < k; ++m)
        r[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(m)] = std::exp(terms[static_cast<std::size_t>(m)] - best) / sum;
      total += best + std::log(sum);
    }
    const double mean_ll = total / static_cast<double>(n);
    rep.iterations = it + 1;
    rep.mean_log_likelihood = mean_ll;
    if (mean_ll - previous < params.tolerance) {
      rep.converged = true;
      break;
    }
    previous = mean_ll;
    model = m_step();
  }
  model.prune(static_cast<Scalar>(params.min_weight));
  if (report) *report = rep;
  return model;
}

}  // namespace detail

/// Fits a GMM to `n` points given by an accessor `point(i)` (any fixed-size
/// Eigen vector of dimension Dim): K = params.components_for(n) (fewer when
/// there are fewer distinct points), k-means++ seeding with params.seed, a few
/// k-means steps, then EM. `eps` [m²] is added to every covariance: the
/// variance the points' quantization hides (voxel_variance(leaf) for voxel
/// centroids). Throws std::invalid_argument for no point, a non-finite
/// coordinate or eps not finite and > 0.
template <typename Scalar = double, int Dim = 3, typename PointAt>
Gmm<Scalar, Dim> fit_gmm_by(std::size_t n, PointAt&& point, double eps, const GmmParams& params = {},
                            GmmFitReport* report = nullptr) {
  params.validate();
  detail::check_gmm_eps(eps);
  if (n == 0) throw std::invalid_argument("finst::fit_gmm: no points");
  using V = Eigen::Matrix<double, Dim, 1>;
  for (std::size_t i = 0; i < n; ++i)
    if (!point(i).allFinite()) throw std::invalid_argument("finst::fit_gmm: a point is not finite");
  const int k = std::min<int>(params.components_for(n), static_cast<int>(n));
  // k-means++: the first centre at random, every next one with probability ∝ D².
  Rng rng(params.seed);
  std::vector<V> centres;
  centres.push_back(point(static_cast<std::size_t>(rng.integer(0, static_cast<int>(n) - 1))).template cast<double>());
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(centres.size()) < k) {
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], (point(i).template cast<double>() - centres.back()).squaredNorm());
      sum += d2[i];
    }
    if (!(sum > 0)) break;  // fewer distinct points than k
    double u = rng.uniform() * sum;
    std::size_t pick = n - 1;
    for (std::size_t i = 0; i < n; ++i) {
      if (u < d2[i]) {
        pick = i;
        break;
      }
      u -= d2[i];
    }
    centres.push_back(point(pick).template cast<double>());
  }
  // A few Lloyd steps to settle the hard assignment EM starts from.
  std::vector<int> label(n, 0);
  for (int step = 0; step < 5; ++step) {
    for (std::size_t i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t c = 0; c < centres.size(); ++c) {
        const double d = (point(i).template cast<double>() - centres[c]).squaredNorm();
        if (d < best) best = d, label[i] = static_cast<int>(c);
      }
    }
    std::vector<V> sum(centres.size(), V::Zero());
    std::vector<int> count(centres.size(), 0);
    for (std::size_t i = 0; i < n; ++i) sum[static_cast<std::size_t>(label[i])] += point(i).template cast<double>(), ++count[static_cast<std::size_t>(label[i])];
    for (std::size_t c = 0; c < centres.size(); ++c)
      if (count[c] > 0) centres[c] = sum[c] / count[c];
  }
  return detail::em_from_labels<Scalar, Dim>(n, point, std::move(label), static_cast<int>(centres.size()), eps, params, report);
}

/// fit_gmm_by over a random-access range of fixed-size Eigen vectors.
template <typename Scalar = double, int Dim = 3, typename Range>
Gmm<Scalar, Dim> fit_gmm(const Range& points, double eps, const GmmParams& params = {}, GmmFitReport* report = nullptr) {
  return fit_gmm_by<Scalar, Dim>(
      static_cast<std::size_t>(std::size(points)), [&](std::size_t i) -> const auto& { return points[i]; }, eps, params, report);
}

/// Refreshes `model` from new points of the same object: EM started from the
/// current components (at most params.max_iterations), then pruned and
/// reduced to params.max_components. The model follows rotation,
/// deformation and partial views without a new k-means start.
template <typename Scalar, int Dim, typename PointAt>
Gmm<Scalar, Dim> refresh_gmm_by(const Gmm<Scalar, Dim>& model, std::size_t n, PointAt&& point, double eps,
                                const GmmParams& params = {}, GmmFitReport* report = nullptr) {
  params.validate();
  detail::check_gmm_eps(eps);
  if (n == 0) throw std::invalid_argument("finst::refresh_gmm: no points");
  if (model.empty()) return fit_gmm_by<Scalar, Dim>(n, point, eps, params, report);
  GmmParams p = params;
  p.max_iterations = std::max(1, params.max_iterations);
  Gmm<Scalar, Dim> out = detail::em_from_labels<Scalar, Dim>(n, point, {}, static_cast<int>(model.size()), eps, p, report, &model);
  out.reduce(static_cast<std::size_t>(params.max_components));
  return out;
}

}  // namespace finst

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// One multivariate normal distribution per object (the paper's eq 2), with the
// factorisation every distance needs computed once.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace finst {

/// A Gaussian N(mean, covariance) in `Dim` dimensions, together with the
/// number of samples it summarises.
///
/// The covariance is checked on construction: it must be finite, symmetric
/// (up to a relative tolerance of sqrt(machine epsilon); it is then stored
/// exactly symmetric) and numerically positive definite (its Cholesky factor
/// must exist with every pivot above 64·epsilon·trace/Dim). Anything else throws
/// `std::invalid_argument`, so a `Gaussian` that exists is always usable by the
/// distances in distances.hpp. The lower Cholesky factor L (covariance = L·Lᵀ)
/// and ln|covariance| are cached.
template <typename Scalar, int Dim = 3>
class Gaussian {
  static_assert(std::is_floating_point<Scalar>::value, "finst::Gaussian needs a floating-point scalar");
  static_assert(Dim >= 1, "finst::Gaussian needs a fixed dimension >= 1");

 public:
  using Vector = Eigen::Matrix<Scalar, Dim, 1>;
  using Matrix = Eigen::Matrix<Scalar, Dim, Dim>;
  static constexpr int dimension = Dim;

  /// Build from a mean and a covariance; `count` is the number of points the
  /// Gaussian summarises (used as the weight when two are merged).
  Gaussian(const Vector& mean, const Matrix& covariance, std::size_t count = 1)
      : mean_(mean), covariance_(covariance), count_(count) {
    if (!mean_.allFinite()) throw std::invalid_argument("finst::Gaussian: mean is not finite");
    if (!covariance_.allFinite()) throw std::invalid_argument("finst::Gaussian: covariance is not finite");
    const Scalar scale = covariance_.cwiseAbs().maxCoeff();
    const Scalar asym = (covariance_ - covariance_.transpose()).cwiseAbs().maxCoeff();
    if (asym > std::sqrt(std::numeric_limits<Scalar>::epsilon()) * scale)
      throw std::invalid_argument("finst::Gaussian: covariance is not symmetric");
    covariance_ = ((covariance_ + covariance_.transpose()) * Scalar(0.5)).eval();
    llt_.compute(covariance_);
    const Scalar floor = Scalar(64) * std::numeric_limits<Scalar>::epsilon() * covariance_.trace() / Scalar(Dim);
    const auto pivots = llt_.matrixLLT().diagonal();
    if (llt_.info() != Eigen::Success || !(covariance_.trace() > Scalar(0)) ||
        !((pivots.array() * pivots.array()).minCoeff() > floor)) {
      std::ostringstream msg;
      msg << "finst::Gaussian: covariance is not positive definite (diagonal " << covariance_.diagonal().transpose()
          << "); fit with eps > 0, e.g. leaf^2/12 for a voxel grid";
      throw std::invalid_argument(msg.str());
    }
    log_det_ = Scalar(2) * pivots.array().log().sum();
  }

  const Vector& mean() const { return mean_; }
  const Matrix& covariance() const { return covariance_; }
  std::size_t count() const { return count_; }
  /// Lower-triangular Cholesky factor L with covariance = L Lᵀ.
  Matrix cholesky_l() const { return llt_.matrixL(); }
  const Eigen::LLT<Matrix>& llt() const { return llt_; }
  /// ln det(covariance), from the Cholesky factor.
  Scalar log_det() const { return log_det_; }

  /// Squared Mahalanobis distance (x − mean)ᵀ Σ⁻¹ (x − mean), by a triangular solve.
  Scalar mahalanobis_squared(const Vector& x) const {
    return llt_.matrixL().solve(x - mean_).squaredNorm();
  }

  /// The same Gaussian in another scalar type (refactorised in that type).
  template <typename Other>
  Gaussian<Other, Dim> cast() const {
    return Gaussian<Other, Dim>(mean_.template cast<Other>(), covariance_.template cast<Other>(), count_);
  }

 private:
  Vector mean_;
  Matrix covariance_;
  std::size_t count_;
  Eigen::LLT<Matrix> llt_;
  Scalar log_det_{};
};

namespace detail {

template <typename Scalar>
void check_eps(Scalar eps) {
  if (!(eps >= Scalar(0)) || !std::isfinite(eps))
    throw std::invalid_argument("finst::fit_gaussian: eps must be finite and >= 0");
}

/// Two-pass moments of `n` points given by `point(i)` (any Eigen vector of
/// size Dim), accumulated in double. Throws on a non-finite coordinate.
template <int Dim, typename PointAt>
void moments(std::size_t n, PointAt&& point, Eigen::Matrix<double, Dim, 1>& mean,
             Eigen::Matrix<double, Dim, Dim>& covariance) {
  using V = Eigen::Matrix<double, Dim, 1>;
  V sum = V::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const V p = point(i).template cast<double>();
    if (!p.allFinite()) {
      std::ostringstream msg;
      msg << "finst::fit_gaussian: point " << i << " has a non-finite coordinate";
      throw std::invalid_argument(msg.str());
    }
    sum += p;
  }
  mean = sum / static_cast<double>(n);
  covariance.setZero();
  for (std::size_t i = 0; i < n; ++i) {
    const V d = point(i).template cast<double>() - mean;
    covariance.noalias() += d * d.transpose();
  }
  covariance /= static_cast<double>(n);
}

template <typename Scalar, int Dim>
Gaussian<Scalar, Dim> gaussian_from_moments(std::size_t n, const Eigen::Matrix<double, Dim, 1>& mean,
                                            Eigen::Matrix<double, Dim, Dim> covariance, Scalar eps) {
  covariance.diagonal().array() += static_cast<double>(eps);
  return Gaussian<Scalar, Dim>(mean.template cast<Scalar>(), covariance.template cast<Scalar>(), n);
}

/// Fit from `n` points given by an accessor; the core of every fit_gaussian.
template <typename Scalar, int Dim, typename PointAt>
Gaussian<Scalar, Dim> fit_gaussian_by(std::size_t n, PointAt&& point, Scalar eps) {
  check_eps(eps);
  if (n == 0) throw std::invalid_argument("finst::fit_gaussian: no points");
  Eigen::Matrix<double, Dim, 1> mean;
  Eigen::Matrix<double, Dim, Dim> covariance;
  moments<Dim>(n, point, mean, covariance);
  return gaussian_from_moments<Scalar, Dim>(n, mean, covariance, eps);
}

}  // namespace detail

/// Maximum-likelihood Gaussian of a set of points: the mean and the
/// population covariance (divided by n), accumulated in double by two passes
/// over the points, plus `eps`·I (SPEC §2: eps = leaf²/12 for a voxel grid with
/// leaf size `leaf`, the variance of a uniform quantisation over one leaf).
///
/// `points` is any forward range of `Eigen::Matrix<Scalar, Dim, 1>` (a
/// `std::vector`, an array, an Eigen-aligned vector, ...).
/// Outcomes for degenerate input, all documented in docs/gaussian.md:
///  - no point, a non-finite coordinate, eps < 0 → `std::invalid_argument`;
///  - one point, repeated points, collinear or coplanar points → with eps > 0,
///    a valid Gaussian whose flat directions have variance eps; with eps = 0,
///    `std::invalid_argument` (the covariance is singular).
template <typename Range>
auto fit_gaussian(const Range& points,
                  typename std::decay_t<decltype(*std::begin(points))>::Scalar eps)
    -> Gaussian<typename std::decay_t<decltype(*std::begin(points))>::Scalar,
                std::decay_t<decltype(*std::begin(points))>::RowsAtCompileTime> {
  using Point = std::decay_t<decltype(*std::begin(points))>;
  using Scalar = typename Point::Scalar;
  constexpr int Dim = Point::RowsAtCompileTime;
  static_assert(Dim >= 1 && Point::ColsAtCompileTime == 1, "fit_gaussian needs fixed-size column vectors");
  using Iterator = decltype(std::begin(points));
  const Iterator first = std::begin(points);
  const std::size_t n = static_cast<std::size_t>(std::distance(first, std::end(points)));
  // Random access makes the accessor O(1); other forward ranges are walked
  // once per pass by the iterator-based accessor below.
  if constexpr (std::is_base_of<std::random_access_iterator_tag,
                                typename std::iterator_traits<Iterator>::iterator_category>::value) {
    return detail::fit_gaussian_by<Scalar, Dim>(
        n, [&](std::size_t i) -> const Point& { return first[static_cast<std::ptrdiff_t>(i)]; }, eps);
  } else {
    auto it = first;
    std::size_t at = 0;
    return detail::fit_gaussian_by<Scalar, Dim>(
        n,
        [&](std::size_t i) -> const Point& {
          if (i < at) it = first, at = 0;  // a new pass restarts from the beginning
          std::advance(it, static_cast<std::ptrdiff_t>(i - at));
          at = i;
          return *it;
        },
        eps);
  }
}

/// Exact Gaussian of the union of the two point sets that `a` and `b`
/// summarise, from their moments alone (counts as weights). If both were fitted
/// with the same eps, the result equals the fit of the union with that eps.
/// Throws `std::invalid_argument` if both counts are zero.
template <typename Scalar, int Dim>
Gaussian<Scalar, Dim> merge(const Gaussian<Scalar, Dim>& a, const Gaussian<Scalar, Dim>& b) {
  const std::size_t n = a.count() + b.count();
  if (n == 0) throw std::invalid_argument("finst::merge: both Gaussians have count 0");
  using V = Eigen::Matrix<double, Dim, 1>;
  using M = Eigen::Matrix<double, Dim, Dim>;
  const double wa = static_cast<double>(a.count()) / static_cast<double>(n);
  const double wb = 1.0 - wa;
  const V ma = a.mean().template cast<double>();
  const V mb = b.mean().template cast<double>();
  const V m = wa * ma + wb * mb;
  const V da = ma - m;
  const V db = mb - m;
  const M c = wa * (a.covariance().template cast<double>() + da * da.transpose()) +
              wb * (b.covariance().template cast<double>() + db * db.transpose());
  return Gaussian<Scalar, Dim>(m.template cast<Scalar>(), c.template cast<Scalar>(), n);
}

}  // namespace finst

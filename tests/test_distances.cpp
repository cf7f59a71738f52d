// Distances between Gaussians (eq 3–6) against closed forms, sampling and
// numerical integration.
#include "finst/distances.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

namespace {

using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;
using G3 = finst::Gaussian<double, 3>;
using G1 = finst::Gaussian<double, 1>;
using G2 = finst::Gaussian<double, 2>;
const double kPi = 3.14159265358979323846;

G1 g1(double mean, double variance) {
  return G1(Eigen::Matrix<double, 1, 1>(mean), Eigen::Matrix<double, 1, 1>(variance));
}

G3 isotropic(const V3& mean, double sigma) { return G3(mean, sigma * sigma * M3::Identity()); }

// A uniformly random rotation: a normalised 4-D Gaussian sample as quaternion.
M3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  return Eigen::Quaterniond(n01(rng), n01(rng), n01(rng), n01(rng)).normalized().toRotationMatrix();
}

// A random SPD covariance with spreads between lo and hi.
M3 random_spd(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  const M3 r = random_rotation(rng);
  const V3 s(u(rng), u(rng), u(rng));
  return r * s.array().square().matrix().asDiagonal() * r.transpose();
}

G3 random_gaussian(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  return G3(V3(u(rng), u(rng), u(rng)), random_spd(rng, 0.005, 0.05));
}

// 1-D closed form of eq 4.
double kl_1d(double ma, double va, double mb, double vb) {
  return 0.5 * (va / vb + (mb - ma) * (mb - ma) / vb - std::log(va / vb) - 1.0);
}

TEST(KlDivergence, OneDimensionalClosedForm) {
  EXPECT_NEAR(finst::kl_divergence(g1(0, 1), g1(1, 4)), kl_1d(0, 1, 1, 4), 1e-14);
  EXPECT_NEAR(finst::kl_divergence(g1(1, 4), g1(0, 1)), kl_1d(1, 4, 0, 1), 1e-14);
  EXPECT_NEAR(finst::kl_divergence(g1(0, 1), g1(1, 4)), 0.5 * (0.25 + 0.25 + std::log(4.0) - 1.0), 1e-14);
}

TEST(KlDivergence, ThreeDimensionalClosedFormAndRotationInvariance) {
  // Axis-aligned covariances: KL is the sum of 1-D KLs per axis.
  const V3 ma(0.1, -0.2, 0.3), mb(0.0, 0.1, 0.5);
  const V3 va(0.01, 0.04, 0.002), vb(0.02, 0.01, 0.005);
  const G3 a(ma, va.asDiagonal().toDenseMatrix()), b(mb, vb.asDiagonal().toDenseMatrix());
  double expected = 0;
  for (int k = 0; k < 3; ++k) expected += kl_1d(ma[k], va[k], mb[k], vb[k]);
  EXPECT_NEAR(finst::kl_divergence(a, b), expected, 1e-12 * expected);
  // Rotate and translate both: full covariances, same KL.
  const M3 r = Eigen::AngleAxisd(0.7, V3(1, 2, 3).normalized()).toRotationMatrix();
  const V3 t(1, -2, 0.5);
  const G3 ra(r * ma + t, r * a.covariance() * r.transpose()), rb(r * mb + t, r * b.covariance() * r.transpose());
  EXPECT_NEAR(finst::kl_divergence(ra, rb), expected, 1e-10 * expected);
}

TEST(KlDivergence, MonteCarloAgreesWithinStandardError) {
  std::mt19937_64 rng(11);
  const G3 a = random_gaussian(rng);
  const G3 b = random_gaussian(rng);
  const M3 la = a.cholesky_l();
  std::normal_distribution<double> n01;
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const V3 x = a.mean() + la * V3(n01(rng), n01(rng), n01(rng));
    const double v = finst::log_density(a, x) - finst::log_density(b, x);
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  const double se = std::sqrt((sum2 / n - mean * mean) / n);
  EXPECT_NEAR(finst::kl_divergence(a, b), mean, 5 * se);
  EXPECT_GT(finst::kl_divergence(a, b), 10 * se);  // a real difference, not noise
}

TEST(KlDivergence, NonNegativeZeroOnlyForEqualAndSymmetricSum) {
  std::mt19937_64 rng(12);
  for (int i = 0; i < 200; ++i) {
    const G3 a = random_gaussian(rng), b = random_gaussian(rng);
    EXPECT_GT(finst::kl_divergence(a, b), 0.0);
    EXPECT_EQ(finst::symmetric_kl(a, b), finst::symmetric_kl(b, a));
    EXPECT_NEAR(finst::symmetric_kl(a, b), finst::kl_divergence(a, b) + finst::kl_divergence(b, a), 1e-12);
    EXPECT_NEAR(finst::kl_divergence(a, a), 0.0, 1e-12);
  }
}

TEST(LogDensity, MatchesTheExplicitFormula) {
  std::mt19937_64 rng(13);
  const G3 g = random_gaussian(rng);
  const V3 x(0.02, -0.01, 0.05);
  const V3 d = x - g.mean();
  const double expected = -0.5 * (3 * std::log(2 * kPi) + std::log(g.covariance().determinant()) +
                                  d.dot(g.covariance().inverse() * d));
  EXPECT_NEAR(finst::log_density(g, x), expected, 1e-10);
  EXPECT_NEAR(finst::log_density(g1(1, 4), Eigen::Matrix<double, 1, 1>(3.0)),
              std::log(std::exp(-0.5 * 4.0 / 4.0) / std::sqrt(2 * kPi * 4.0)), 1e-14);
}

// ∫(pa − pb)² by the trapezoid rule on a grid wide enough to hold both.
TEST(L2Distance, MatchesNumericalIntegrationIn1D) {
  const G1 a = g1(0.0, 1.0), b = g1(1.5, 0.25);
  const double h = 1e-3;
  double integral = 0;
  for (double x = -15; x <= 15; x += h) {
    const Eigen::Matrix<double, 1, 1> v(x);
    const double d = std::exp(finst::log_density(a, v)) - std::exp(finst::log_density(b, v));
    integral += d * d * h;
  }
  EXPECT_NEAR(finst::l2_distance(a, b), integral, 1e-8);
  // Closed form in 1-D: 1/√(4πva) + 1/√(4πvb) − 2 N(0 | δ, va + vb).
  const double closed = 1 / std::sqrt(4 * kPi * 1.0) + 1 / std::sqrt(4 * kPi * 0.25) -
                        2 * std::exp(-0.5 * 1.5 * 1.5 / 1.25) / std::sqrt(2 * kPi * 1.25);
  EXPECT_NEAR(finst::l2_distance(a, b), closed, 1e-14);
}

TEST(L2Distance, MatchesNumericalIntegrationIn2D) {
  Eigen::Matrix2d sa, sb;
  sa << 1.0, 0.4, 0.4, 0.5;
  sb << 0.3, -0.1, -0.1, 0.8;
  const G2 a(Eigen::Vector2d(0, 0), sa), b(Eigen::Vector2d(0.8, -0.5), sb);
  const double h = 0.01;
  double integral = 0;
  for (double x = -8; x <= 8; x += h)
    for (double y = -8; y <= 8; y += h) {
      const Eigen::Vector2d v(x, y);
      const double d = std::exp(finst::log_density(a, v)) - std::exp(finst::log_density(b, v));
      integral += d * d * h * h;
    }
  EXPECT_NEAR(finst::l2_distance(a, b), integral, 1e-6);
  EXPECT_NEAR(finst::l2_distance(a, a), 0.0, 1e-15);
}

TEST(NormalizedL2, BoundedZeroIffEqualAndSaturating) {
  std::mt19937_64 rng(14);
  for (int i = 0; i < 200; ++i) {
    const G3 a = random_gaussian(rng), b = random_gaussian(rng);
    const double d = finst::normalized_l2(a, b);
    EXPECT_GT(d, 0.0);
    EXPECT_LE(d, 2.0);
    EXPECT_NEAR(finst::normalized_l2(a, a), 0.0, 1e-12);
    EXPECT_NEAR(d, finst::normalized_l2(b, a), 1e-12);
  }
  const G3 a = isotropic(V3::Zero(), 0.01);
  EXPECT_NEAR(finst::normalized_l2(a, isotropic(V3(10, 0, 0), 0.01)), 2.0, 1e-15);
  // SPEC §3: σ = 5 around σ = 1, concentric, 3-D: normalized_l2 / 2 = 1 − (2·5·1/(25+1))^{3/2}.
  const double wide_narrow = finst::normalized_l2(isotropic(V3::Zero(), 5), isotropic(V3::Zero(), 1)) / 2;
  EXPECT_NEAR(wide_narrow, 1 - std::pow(10.0 / 26.0, 1.5), 1e-12);
  EXPECT_NEAR(wide_narrow, 0.76, 0.005);
}

TEST(NormalizedL2, InvariantToRigidMotionAndUnits) {
  std::mt19937_64 rng(15);
  for (int i = 0; i < 50; ++i) {
    const G3 a = random_gaussian(rng), b = random_gaussian(rng);
    const M3 r = random_rotation(rng);
    const V3 t(0.3, -1.0, 2.0);
    const G3 ra(r * a.mean() + t, r * a.covariance() * r.transpose());
    const G3 rb(r * b.mean() + t, r * b.covariance() * r.transpose());
    const double d = finst::normalized_l2(a, b);
    EXPECT_NEAR(finst::normalized_l2(ra, rb), d, 1e-10);
    // metres → millimetres
    const G3 ma(1000 * a.mean(), 1e6 * a.covariance()), mb(1000 * b.mean(), 1e6 * b.covariance());
    EXPECT_NEAR(finst::normalized_l2(ma, mb), d, 1e-10);
    // the true L2 is not unit-free: it scales with 1/volume
    EXPECT_NEAR(finst::l2_distance(ma, mb), finst::l2_distance(a, b) * 1e-9, 1e-9 * finst::l2_distance(a, b) * 1e-9);
  }
}

// The paper's Fig. 5: a fixed wide scene Gaussian (σ = 5) and a narrow model
// (σ = 1) moving from 0 to 60 along x.
TEST(Fig5, KlOrderMonotonicityAndL2Saturation) {
  const G3 scene = isotropic(V3::Zero(), 5);
  double prev_ms = -1, prev_sm = -1, prev_l2 = -1;
  const double limit = finst::l2_distance(scene, isotropic(V3(1e4, 0, 0), 1));
  for (int x = 0; x <= 60; ++x) {
    const G3 model = isotropic(V3(x, 0, 0), 1);
    const double ms = finst::kl_divergence(model, scene);
    const double sm = finst::kl_divergence(scene, model);
    const double l2 = finst::l2_distance(model, scene);
    EXPECT_LT(ms, sm) << "x = " << x;
    EXPECT_GT(ms, prev_ms) << "x = " << x;
    EXPECT_GT(sm, prev_sm) << "x = " << x;
    EXPECT_GE(l2, prev_l2) << "x = " << x;
    if (x >= 30) {
      EXPECT_NEAR(l2, limit, 1e-6 * limit) << "x = " << x;
      EXPECT_NEAR(finst::normalized_l2(model, scene), 2.0, 1e-6) << "x = " << x;
    }
    prev_ms = ms, prev_sm = sm, prev_l2 = l2;
  }
  // It did rise: in 3-D the narrow model's own ∫p² dominates, so the true L2
  // starts close to its limit; the normalized form spans [1.52, 2].
  EXPECT_LT(finst::l2_distance(scene, isotropic(V3::Zero(), 1)), 0.98 * limit);
  EXPECT_LT(finst::normalized_l2(scene, isotropic(V3::Zero(), 1)), 1.53);
}

TEST(MeanGate, ShapeFreeAndCalibratedInMahalanobisUnits) {
  EXPECT_EQ(finst::mean_gate(isotropic(V3::Zero(), 5), isotropic(V3::Zero(), 1)), 0.0);
  // δ along x, Σa + Σb = diag(2, ...) → Mahalanobis c = |δ|/√2.
  const double c = 3.0;
  const G3 a(V3::Zero(), M3::Identity()), b(V3(c * std::sqrt(2.0), 0, 0), M3::Identity());
  EXPECT_NEAR(finst::mean_gate(a, b), 1 - std::exp(-c * c / 2), 1e-14);
}

TEST(KlWeights, Eq6OverOneAssociationStep) {
  Eigen::MatrixXd d(2, 3);
  d << 1, 2, 4,  //
      0, 3, std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd w = finst::kl_weights(d);
  Eigen::MatrixXd expected(2, 3);
  expected << 0.75, 0.5, 0.0,  //
      1.0, 0.25, 0.0;
  EXPECT_TRUE(w.isApprox(expected));
  // A floor above dmax: w = 1 − d/floor.
  const Eigen::MatrixXd wf = finst::kl_weights(d, 8.0);
  EXPECT_DOUBLE_EQ(wf(0, 2), 0.5);
  EXPECT_DOUBLE_EQ(wf(1, 1), 1 - 3.0 / 8);
  // Degenerate: one candidate, all equal → 1.
  EXPECT_EQ(finst::kl_weights(Eigen::MatrixXd::Constant(1, 1, 2.5))(0, 0), 1.0);
  EXPECT_TRUE(finst::kl_weights(Eigen::MatrixXd::Constant(3, 2, 0.7)).isOnes());
  EXPECT_TRUE(finst::kl_weights(Eigen::MatrixXd::Zero(2, 2)).isOnes());
  EXPECT_EQ(finst::kl_weights(Eigen::MatrixXd(0, 0)).size(), 0);
  Eigen::MatrixXd bad = d;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(finst::kl_weights(bad), std::invalid_argument);
  bad(0, 0) = -1;
  EXPECT_THROW(finst::kl_weights(bad), std::invalid_argument);
  EXPECT_THROW(finst::kl_weights(d, -1.0), std::invalid_argument);
}

TEST(Distances, TinyCovariancesGiveFiniteOrInfiniteNeverNaN) {
  const G3 a(V3::Zero(), 1e-14 * M3::Identity()), b(V3(1e-7, 0, 0), 1e-14 * M3::Identity());
  for (const double v : {finst::kl_divergence(a, b), finst::symmetric_kl(a, b), finst::l2_distance(a, b),
                         finst::normalized_l2(a, b), finst::mean_gate(a, b)})
    EXPECT_FALSE(std::isnan(v));
  using G3f = finst::Gaussian<float, 3>;
  const G3f fa(Eigen::Vector3f::Zero(), 1e-30f * Eigen::Matrix3f::Identity());
  const G3f fb(Eigen::Vector3f(1e-15f, 0, 0), 1e-30f * Eigen::Matrix3f::Identity());
  EXPECT_EQ(finst::l2_distance(fa, fb), std::numeric_limits<float>::infinity());  // overflows, says so
  EXPECT_EQ(finst::l2_distance(fa, fa), 0.0f);
  EXPECT_FALSE(std::isnan(finst::normalized_l2(fa, fb)));
}

TEST(Distances, FloatAndDoubleAgree) {
  std::mt19937_64 rng(16);
  for (int i = 0; i < 50; ++i) {
    const G3 a = random_gaussian(rng), b = random_gaussian(rng);
    const auto fa = a.cast<float>(), fb = b.cast<float>();
    const auto rel = [](double x, double y) { return std::abs(x - y) / std::max(std::abs(x), 1e-6); };
    EXPECT_LT(rel(finst::kl_divergence(a, b), finst::kl_divergence(fa, fb)), 1e-3);
    EXPECT_LT(rel(finst::symmetric_kl(a, b), finst::symmetric_kl(fa, fb)), 1e-3);
    EXPECT_LT(rel(finst::l2_distance(a, b), finst::l2_distance(fa, fb)), 1e-3);
    EXPECT_NEAR(finst::normalized_l2(a, b), finst::normalized_l2(fa, fb), 1e-4);
  }
}

}  // namespace

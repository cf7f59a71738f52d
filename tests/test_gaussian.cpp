// Gaussian statistics (eq 2): construction checks, fitting, merging.
#include "finst/gaussian.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <list>
#include <random>
#include <vector>

namespace {

using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;
using G3 = finst::Gaussian<double, 3>;

M3 spd_example() {
  M3 m;
  m << 4.0, 1.0, 0.5,  //
      1.0, 3.0, 0.2,   //
      0.5, 0.2, 2.0;
  return m;
}

TEST(Gaussian, CachesCholeskyAndLogDeterminant) {
  const M3 s = spd_example();
  const G3 g(V3(1, 2, 3), s, 7);
  const M3 l = g.cholesky_l();
  EXPECT_TRUE((l * l.transpose()).isApprox(s, 1e-14));
  EXPECT_NEAR(g.log_det(), std::log(s.determinant()), 1e-12);
  EXPECT_EQ(g.count(), 7u);
  const V3 x(0.5, -1.0, 2.0);
  EXPECT_NEAR(g.mahalanobis_squared(x), (x - g.mean()).dot(s.inverse() * (x - g.mean())), 1e-12);
}

TEST(Gaussian, RejectsInvalidCovariances) {
  M3 asym = spd_example();
  asym(0, 1) += 0.1;
  EXPECT_THROW(G3(V3::Zero(), asym), std::invalid_argument);
  M3 indefinite = M3::Identity();
  indefinite(2, 2) = -1.0;
  EXPECT_THROW(G3(V3::Zero(), indefinite), std::invalid_argument);
  EXPECT_THROW(G3(V3::Zero(), M3::Zero()), std::invalid_argument);
  M3 rank_one = V3(1, 2, 3) * V3(1, 2, 3).transpose();
  EXPECT_THROW(G3(V3::Zero(), rank_one), std::invalid_argument);
  M3 inf = M3::Identity();
  inf(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(G3(V3::Zero(), inf), std::invalid_argument);
  EXPECT_THROW(G3(V3(0, std::nan(""), 0), M3::Identity()), std::invalid_argument);
}

TEST(Gaussian, SymmetrisesRoundingAsymmetry) {
  M3 s = spd_example();
  s(0, 1) += 1e-13;
  const G3 g(V3::Zero(), s);
  EXPECT_EQ(g.covariance()(0, 1), g.covariance()(1, 0));
}

TEST(FitGaussian, HandComputedMomentsPlusEps) {
  // ±1 on x, ±2 on y, ±3 on z: mean 0, population variances 1/3, 4/3, 9/3.
  const std::vector<V3> pts = {V3(1, 0, 0), V3(-1, 0, 0), V3(0, 2, 0), V3(0, -2, 0), V3(0, 0, 3), V3(0, 0, -3)};
  const double eps = 0.01;
  const G3 g = finst::fit_gaussian(pts, eps);
  EXPECT_TRUE(g.mean().isZero(1e-15));
  M3 expected = M3::Zero();
  expected.diagonal() << 1.0 / 3 + eps, 4.0 / 3 + eps, 9.0 / 3 + eps;
  EXPECT_TRUE(g.covariance().isApprox(expected, 1e-14));
  EXPECT_EQ(g.count(), 6u);
}

TEST(FitGaussian, FloatPointsAtKinectRangeKeepTheirCentimetreSpread) {
  // Points 1 m from the origin with 1 cm spread, stored in float: the
  // covariance must match a long-double brute force of the same floats.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n01;
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20000; ++i)
    pts.emplace_back(static_cast<float>(0.6 + 0.01 * n01(rng)), static_cast<float>(-0.4 + 0.02 * n01(rng)),
                     static_cast<float>(1.1 + 0.005 * n01(rng)));
  long double m[3] = {0, 0, 0};
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) m[k] += p[k];
  for (auto& v : m) v /= pts.size();
  long double c[3][3] = {};
  for (const auto& p : pts)
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) c[r][k] += (p[r] - m[r]) * (p[k] - m[k]);
  const auto g = finst::fit_gaussian(pts, 0.0f);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(g.mean()[r], static_cast<double>(m[r]), 1e-6);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(g.covariance()(r, k), static_cast<double>(c[r][k] / pts.size()), 1e-4 * 1e-4);
  }
  EXPECT_NEAR(g.covariance()(0, 0), 1e-4, 0.05e-4);  // the spread itself survived
}

TEST(FitGaussian, AnyForwardRangeGivesTheSameResult) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<V3> vec;
  for (int i = 0; i < 50; ++i) vec.emplace_back(u(rng), u(rng), 0.1 * u(rng));
  const std::list<V3> lst(vec.begin(), vec.end());
  std::array<V3, 50> arr;
  std::copy(vec.begin(), vec.end(), arr.begin());
  const G3 a = finst::fit_gaussian(vec, 1e-6);
  const G3 b = finst::fit_gaussian(lst, 1e-6);
  const G3 c = finst::fit_gaussian(arr, 1e-6);
  EXPECT_TRUE(a.mean().isApprox(b.mean(), 1e-15));
  EXPECT_TRUE(a.covariance().isApprox(b.covariance(), 1e-15));
  EXPECT_TRUE(a.covariance().isApprox(c.covariance(), 1e-15));
}

TEST(FitGaussian, DegenerateSetsAreRegularisedByEps) {
  const double eps = 1e-4 / 12;  // a 10 mm leaf
  // One point, and the same point repeated: variance eps in every direction.
  for (const std::size_t n : {1u, 5u}) {
    const std::vector<V3> same(n, V3(0.3, 0.2, 0.9));
    const G3 g = finst::fit_gaussian(same, eps);
    EXPECT_TRUE(g.mean().isApprox(V3(0.3, 0.2, 0.9)));
    EXPECT_TRUE(g.covariance().isApprox(eps * M3::Identity(), 1e-9));
    EXPECT_THROW(finst::fit_gaussian(same, 0.0), std::invalid_argument);
  }
  // Two points / collinear: the line's variance, eps across it.
  const std::vector<V3> line = {V3(0, 0, 0), V3(0.1, 0, 0), V3(0.2, 0, 0)};
  const G3 l = finst::fit_gaussian(line, eps);
  EXPECT_NEAR(l.covariance()(0, 0), 0.02 / 3 + eps, 1e-15);
  EXPECT_NEAR(l.covariance()(1, 1), eps, 1e-18);
  EXPECT_THROW(finst::fit_gaussian(line, 0.0), std::invalid_argument);
  // Coplanar (a flat top face): eps along the normal.
  const std::vector<V3> plane = {V3(0, 0, 1), V3(0.1, 0, 1), V3(0, 0.1, 1), V3(0.1, 0.1, 1)};
  const G3 p = finst::fit_gaussian(plane, eps);
  EXPECT_NEAR(p.covariance()(2, 2), eps, 1e-15);
  EXPECT_THROW(finst::fit_gaussian(plane, 0.0), std::invalid_argument);
}

TEST(FitGaussian, BadInputIsAClearError) {
  EXPECT_THROW(finst::fit_gaussian(std::vector<V3>{}, 1e-6), std::invalid_argument);
  std::vector<V3> pts = {V3(0, 0, 0), V3(1, 1, 1), V3(0, std::numeric_limits<double>::quiet_NaN(), 0)};
  try {
    finst::fit_gaussian(pts, 1e-6);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
  }
  pts[2] = V3(std::numeric_limits<double>::infinity(), 0, 0);
  EXPECT_THROW(finst::fit_gaussian(pts, 1e-6), std::invalid_argument);
  pts[2] = V3(2, 0, 1);
  EXPECT_THROW(finst::fit_gaussian(pts, -1e-6), std::invalid_argument);
  EXPECT_THROW(finst::fit_gaussian(pts, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(MergeGaussians, EqualsTheFitOfTheUnion) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  std::vector<V3> a, b, all;
  for (int i = 0; i < 40; ++i) a.emplace_back(0.1 * n01(rng), 0.05 * n01(rng), 0.02 * n01(rng) + 0.8);
  for (int i = 0; i < 70; ++i) b.emplace_back(0.1 + 0.03 * n01(rng), 0.2 + 0.01 * n01(rng), 0.9);
  all = a;
  all.insert(all.end(), b.begin(), b.end());
  const double eps = 1e-5;
  const G3 m = finst::merge(finst::fit_gaussian(a, eps), finst::fit_gaussian(b, eps));
  const G3 u = finst::fit_gaussian(all, eps);
  EXPECT_EQ(m.count(), 110u);
  EXPECT_TRUE(m.mean().isApprox(u.mean(), 1e-12));
  EXPECT_TRUE(m.covariance().isApprox(u.covariance(), 1e-12));
  EXPECT_THROW(finst::merge(G3(V3::Zero(), M3::Identity(), 0), G3(V3::Ones(), M3::Identity(), 0)),
               std::invalid_argument);
}

TEST(FitGaussian, FloatAndDoubleAgree) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01;
  std::vector<V3> d;
  std::vector<Eigen::Vector3f> f;
  for (int i = 0; i < 1000; ++i) {
    d.emplace_back(0.5 + 0.03 * n01(rng), 0.1 * n01(rng), 1.0 + 0.01 * n01(rng));
    f.push_back(d.back().cast<float>());
  }
  const G3 gd = finst::fit_gaussian(d, 1e-5);
  const auto gf = finst::fit_gaussian(f, 1e-5f);
  EXPECT_TRUE(gd.mean().isApprox(gf.mean().cast<double>(), 1e-6));
  EXPECT_TRUE(gd.covariance().isApprox(gf.covariance().cast<double>(), 1e-5));
  EXPECT_NEAR(gd.log_det(), gf.log_det(), 1e-4);
}

}  // namespace

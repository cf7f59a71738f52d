// Tests of gmm.hpp: EM against sampled mixtures with known components,
// the moments kept by reduction, degenerate inputs, refresh.
#include "finst/gmm.hpp"
#include "point_sets.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace {

using namespace finst_test;

TEST(Gmm, ComponentsRuleOfSpec) {
  const finst::GmmParams p;
  EXPECT_EQ(p.components_for(1), 1);
  EXPECT_EQ(p.components_for(44), 1);
  EXPECT_EQ(p.components_for(46), 2);
  EXPECT_EQ(p.components_for(300), 10);
  EXPECT_EQ(p.components_for(100000), 16);
}

TEST(Gmm, EmRecoversSampledComponents) {
  finst::Rng rng(7);
  const std::vector<V3> means{{0, 0, 0}, {0.1, 0, 0}, {0, 0.08, 0.05}};
  const std::vector<V3> sigma{{0.01, 0.02, 0.005}, {0.015, 0.01, 0.01}, {0.008, 0.008, 0.02}};
  const std::vector<double> weight{0.5, 0.3, 0.2};
  Points pts;
  for (int k = 0; k < 3000; ++k) {
    const double u = rng.uniform();
    const int c = u < 0.5 ? 0 : u < 0.8 ? 1 : 2;
    pts.push_back(means[c] + V3(rng.normal(), rng.normal(), rng.normal()).cwiseProduct(sigma[c]));
  }
  finst::GmmParams params;
  params.max_components = 3;
  finst::GmmFitReport report;
  const Gmm<double> g = finst::fit_gmm(pts, 1e-8, params, &report);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_TRUE(report.converged);
  for (int c = 0; c < 3; ++c) {
    // The fitted component nearest to the true mean.
    std::size_t best = 0;
    for (std::size_t m = 1; m < g.size(); ++m)
      if ((g.component(m).mean() - means[c]).norm() < (g.component(best).mean() - means[c]).norm()) best = m;
    const double se = sigma[c].maxCoeff() / std::sqrt(3000.0 * weight[c]);
    EXPECT_LT((g.component(best).mean() - means[c]).norm(), 6 * se) << "component " << c;
    EXPECT_NEAR(g.weight(best), weight[c], 0.03);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(std::sqrt(g.component(best).covariance()(a, a)), sigma[c](a), 0.1 * sigma[c](a));
  }
  // The likelihood of the fit is at least that of the true mixture (EM is a maximum-likelihood fit).
  std::vector<finst::Gaussian<double, 3>> truth;
  for (int c = 0; c < 3; ++c) truth.emplace_back(means[c], Eigen::Matrix3d(sigma[c].cwiseAbs2().asDiagonal()));
  const Gmm<double> true_gmm(weight, truth);
  double ll_fit = 0, ll_true = 0;
  for (const auto& p : pts) ll_fit += g.log_likelihood(p), ll_true += true_gmm.log_likelihood(p);
  EXPECT_GE(ll_fit, ll_true - 1e-6 * std::abs(ll_true));
}

TEST(Gmm, LogLikelihoodIsLogSumExpOfComponents) {
  const Gmm<double> g({0.25, 0.75}, {finst::Gaussian<double, 3>(V3(0, 0, 0), Eigen::Matrix3d::Identity() * 1e-4),
                                     finst::Gaussian<double, 3>(V3(0.05, 0, 0), Eigen::Matrix3d::Identity() * 4e-4)});
  const V3 x(0.01, 0.02, -0.01);
  double direct = 0;
  for (std::size_t m = 0; m < 2; ++m) direct += g.weight(m) * std::exp(finst::log_density(g.component(m), x));
  EXPECT_NEAR(g.log_likelihood(x), std::log(direct), 1e-12);
  // Far away, direct evaluation underflows; log-sum-exp does not.
  const V3 far(10, 0, 0);
  EXPECT_TRUE(std::isfinite(g.log_likelihood(far)));
  EXPECT_LT(g.log_likelihood(far), -1e4);
}

TEST(Gmm, TransformMovesMeansAndTurnsCovariances) {
  finst::Rng rng(3);
  const Points pts = box_surface(V3(0.1, 0.2, 0.9), V3(0.1, 0.06, 0.04), 0.004, rng);
  const Gmm<double> g = finst::fit_gmm(pts, kEps);
  const RigidPose<double> pose = pose_of(35, V3(0.2, 0.3, 1), V3(0.03, -0.02, 0.01));
  const Gmm<double> h = g.transformed(pose.rotation, pose.translation);
  for (const auto& p : pts) EXPECT_NEAR(h.log_likelihood(pose * p), g.log_likelihood(p), 1e-8);
}

TEST(Gmm, ReduceKeepsMomentsAndBoundsSize) {
  finst::Rng rng(5);
  const Points pts = box_surface(V3(0, 0, 1), V3(0.12, 0.08, 0.05), 0.003, rng);
  Gmm<double> g = finst::fit_gmm(pts, kEps);
  ASSERT_EQ(g.size(), 16u);
  const auto before = g.moment_matched();
  g.reduce(5);
  EXPECT_EQ(g.size(), 5u);
  const auto after = g.moment_matched();
  // Moment-matching merges preserve the mixture's mean and covariance exactly.
  EXPECT_LT((after.mean() - before.mean()).norm(), 1e-12);
  EXPECT_LT((after.covariance() - before.covariance()).norm(), 1e-12);
  double sum = 0;
  for (const double w : g.weights()) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(Gmm, DegenerateInputs) {
  EXPECT_THROW(finst::fit_gmm(Points{}, kEps), std::invalid_argument);
  EXPECT_THROW(finst::fit_gmm(Points{V3(0, 0, std::nan(""))}, kEps), std::invalid_argument);
  // One point, or many copies of one point: one component, covariance eps·I.
  const Gmm<double> one = finst::fit_gmm(Points(100, V3(0.1, 0.2, 0.3)), kEps);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one.component(0).covariance()(0, 0), kEps, 1e-12);
  // A flat object (all points in one plane) still gives SPD components.
  finst::Rng rng(1);
  const Points flat = box_surface(V3(0, 0, 1), V3(0.1, 0.1, 0.0), 0.003, rng, {4});
  const Gmm<double> g = finst::fit_gmm(flat, kEps);
  EXPECT_GT(g.size(), 1u);
  for (const auto& p : flat) EXPECT_TRUE(std::isfinite(g.log_likelihood(p)));
  EXPECT_THROW(finst::fit_gmm(flat, 0.0), std::invalid_argument);
}

TEST(Gmm, RefreshFollowsTheObject) {
  finst::Rng rng(9);
  const Points a = box_surface(V3(0, 0, 1), V3(0.1, 0.06, 0.04), 0.004, rng);
  const Gmm<double> g = finst::fit_gmm(a, kEps);
  const RigidPose<double> pose = pose_of(10, V3(0, 0, 1), V3(0.01, 0, 0));
  const Points b = moved(box_surface(V3(0, 0, 1), V3(0.1, 0.06, 0.04), 0.004, rng), pose);
  const Gmm<double> h = finst::refresh_gmm_by(g, b.size(), at(b), kEps);
  double ll_old = 0, ll_new = 0;
  for (const auto& p : b) ll_old += g.log_likelihood(p), ll_new += h.log_likelihood(p);
  EXPECT_GT(ll_new, ll_old);
  EXPECT_LE(h.size(), 16u);
}

}  // namespace

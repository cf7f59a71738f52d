// Tests of gmm.hpp, gmm_registration.hpp: EM against sampled mixtures with
// known components, registration against known rigid motions, eq 10 labels
// against the points' true objects.
#include "finst/gmm.hpp"
#include "finst/gaussian_sum_filter.hpp"
#include "finst/gmm_registration.hpp"
#include "finst/rng.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace {

using finst::Gmm;
using finst::RigidPose;
using V3 = Eigen::Vector3d;
using Points = std::vector<V3>;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Points on the surface of an axis-aligned box of `size` centred at
/// `centre`, on the faces listed in `faces` (0..5 = −x, +x, −y, +y, −z, +z):
/// one uniform point in every `spacing`² cell of each face (stratified, like
/// the centroids of a voxel grid).
Points box_surface(const V3& centre, const V3& size, double spacing, finst::Rng& rng, std::vector<int> faces = {0, 1, 2, 3, 4, 5}) {
  Points out;
  for (const int f : faces) {
    const int axis = f / 2;
    const double sign = f % 2 ? 1 : -1;
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(1, static_cast<int>(std::round(size(u) / spacing)));
    const int nv = std::max(1, static_cast<int>(std::round(size(v) / spacing)));
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        V3 p;
        p(axis) = sign * size(axis) / 2;
        p(u) = size(u) * ((i + rng.uniform()) / nu - 0.5);
        p(v) = size(v) * ((j + rng.uniform()) / nv - 0.5);
        out.push_back(centre + p);
      }
  }
  return out;
}

Points moved(const Points& pts, const RigidPose<double>& pose) {
  Points out;
  for (const auto& p : pts) out.push_back(pose * p);
  return out;
}

RigidPose<double> pose_of(double yaw_deg, const V3& axis, const V3& t) {
  RigidPose<double> p;
  p.rotation = Eigen::AngleAxisd(yaw_deg * kDeg, axis.normalized()).toRotationMatrix();
  p.translation = t;
  return p;
}

template <typename Pts>
auto at(const Pts& pts) {
  return [&pts](std::size_t i) -> const V3& { return pts[i]; };
}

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
  params.eps = 1e-8;
  finst::GmmFitReport report;
  const Gmm<double> g = finst::fit_gmm(pts, params, &report);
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
  const Gmm<double> g = finst::fit_gmm(pts);
  const RigidPose<double> pose = pose_of(35, V3(0.2, 0.3, 1), V3(0.03, -0.02, 0.01));
  const Gmm<double> h = g.transformed(pose.rotation, pose.translation);
  for (const auto& p : pts) EXPECT_NEAR(h.log_likelihood(pose * p), g.log_likelihood(p), 1e-8);
}

TEST(Gmm, ReduceKeepsMomentsAndBoundsSize) {
  finst::Rng rng(5);
  const Points pts = box_surface(V3(0, 0, 1), V3(0.12, 0.08, 0.05), 0.003, rng);
  Gmm<double> g = finst::fit_gmm(pts);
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
  EXPECT_THROW(finst::fit_gmm(Points{}), std::invalid_argument);
  EXPECT_THROW(finst::fit_gmm(Points{V3(0, 0, std::nan(""))}), std::invalid_argument);
  // One point, or many copies of one point: one component, covariance eps·I.
  const Gmm<double> one = finst::fit_gmm(Points(100, V3(0.1, 0.2, 0.3)));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one.component(0).covariance()(0, 0), finst::GmmParams{}.eps, 1e-12);
  // A flat object (all points in one plane) still gives SPD components.
  finst::Rng rng(1);
  const Points flat = box_surface(V3(0, 0, 1), V3(0.1, 0.1, 0.0), 0.003, rng, {4});
  const Gmm<double> g = finst::fit_gmm(flat);
  EXPECT_GT(g.size(), 1u);
  for (const auto& p : flat) EXPECT_TRUE(std::isfinite(g.log_likelihood(p)));
  finst::GmmParams bad;
  bad.eps = 0;
  EXPECT_THROW(finst::fit_gmm(flat, bad), std::invalid_argument);
}

TEST(Gmm, RefreshFollowsTheObject) {
  finst::Rng rng(9);
  const Points a = box_surface(V3(0, 0, 1), V3(0.1, 0.06, 0.04), 0.004, rng);
  const Gmm<double> g = finst::fit_gmm(a);
  const RigidPose<double> pose = pose_of(10, V3(0, 0, 1), V3(0.01, 0, 0));
  const Points b = moved(box_surface(V3(0, 0, 1), V3(0.1, 0.06, 0.04), 0.004, rng), pose);
  const Gmm<double> h = finst::refresh_gmm_by(g, b.size(), at(b));
  double ll_old = 0, ll_new = 0;
  for (const auto& p : b) ll_old += g.log_likelihood(p), ll_new += h.log_likelihood(p);
  EXPECT_GT(ll_new, ll_old);
  EXPECT_LE(h.size(), 16u);
}

// ---- registration ----

struct Scene {
  Points model_points;  // the object where its model was fitted
  Points scene;         // the object moved, then its neighbour
  std::size_t object_count = 0;
};

/// A 10×6×4 cm box seen from above (top and four sides) and, touching it, a
/// second box that makes up `neighbour_share` of the scene's points.
Scene contact_scene(const RigidPose<double>& motion, double neighbour_share, std::uint64_t seed) {
  finst::Rng rng(seed);
  Scene s;
  const V3 size(0.10, 0.06, 0.04), centre(0, 0, 0.02);
  s.model_points = box_surface(centre, size, 0.004, rng, {0, 1, 2, 3, 5});
  // In contact, the +x face is hidden by the neighbour.
  s.scene = moved(box_surface(centre, size, 0.004, rng, {0, 2, 3, 5}), motion);
  s.object_count = s.scene.size();
  // The neighbour stands against the moved box's +x face.
  const V3 nsize(0.08, 0.08, 0.06);
  const V3 ncentre = motion * V3(size.x() / 2 + nsize.x() / 2, 0, 0) + V3(0, 0, nsize.z() / 2 - 0.02);
  Points n = box_surface(V3::Zero(), nsize, 0.003, rng, {1, 2, 3, 5});  // its −x face is hidden
  const RigidPose<double> npose{motion.rotation, ncentre};
  // Keep as many neighbour points as the share asks for.
  const std::size_t want = static_cast<std::size_t>(neighbour_share / (1 - neighbour_share) * static_cast<double>(s.object_count));
  for (std::size_t k = 0; k < n.size() && k < want; ++k) s.scene.push_back(npose * n[k]);
  return s;
}

TEST(GmmRegistration, RecoversKnownMotionsBesideAnAdjacentObject) {
  finst::Rng rng(11);
  int trial = 0;
  for (const double yaw : {0.0, 10.0, -20.0, 30.0})
    for (const V3& t : {V3(0.05, 0, 0), V3(0, -0.03, 0.02), V3(-0.02, 0.02, 0)}) {
      const V3 axis(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 1.0);
      const RigidPose<double> motion = pose_of(yaw, axis, t.normalized() * std::min(t.norm(), 0.05));
      const Scene s = contact_scene(motion, 0.5, 100 + trial++);
      const Gmm<double> model = finst::fit_gmm(s.model_points);
      finst::RegistrationParams params = finst::wide_basin_registration();
      params.sensor_noise = 0.001;  // the points are noise-free
      const auto r = finst::register_gmms({&model}, {RigidPose<double>{}}, s.scene.size(), at(s.scene), params);
      EXPECT_LT((r.poses[0].translation - motion.translation).norm(), 0.002) << "yaw " << yaw << " t " << t.transpose();
      EXPECT_LT(finst::rotation_error(r.poses[0], motion), 1.0 * kDeg) << "yaw " << yaw << " t " << t.transpose();
    }
}

TEST(GmmRegistration, LabelsAMergedContactSegment) {
  // Two boxes in contact, both modelled; the segment holding both is labelled by eq 10.
  finst::Rng rng(21);
  const V3 sa(0.10, 0.06, 0.04), sb(0.08, 0.08, 0.06);
  const V3 ca(0, 0, 0.02), cb(0.09, 0, 0.03);
  const Points ma = box_surface(ca, sa, 0.004, rng, {0, 1, 2, 3, 5});
  const Points mb = box_surface(cb, sb, 0.004, rng, {0, 1, 2, 3, 5});
  const Gmm<double> ga = finst::fit_gmm(ma), gb = finst::fit_gmm(mb);
  // Both moved a little, then seen merged (new samples).
  const RigidPose<double> ta = pose_of(4, V3(0, 0, 1), V3(0.005, 0.004, 0)), tb = pose_of(-3, V3(0, 0, 1), V3(0.003, -0.002, 0));
  Points seg;
  std::vector<int> truth;
  // The faces in contact (A's +x, B's −x) are hidden.
  for (const auto& p : box_surface(ca, sa, 0.004, rng, {0, 2, 3, 5})) seg.push_back(ta * p), truth.push_back(0);
  for (const auto& p : box_surface(cb, sb, 0.004, rng, {1, 2, 3, 5})) seg.push_back(tb * p), truth.push_back(1);
  finst::RegistrationParams params;
  params.sensor_noise = 0.001;  // noise-free points
  const auto r = finst::register_gmms({&ga, &gb}, {RigidPose<double>{}, RigidPose<double>{}}, seg.size(), at(seg), params);
  EXPECT_LT((r.poses[0].translation - ta.translation).norm(), 0.002);
  EXPECT_LT((r.poses[1].translation - tb.translation).norm(), 0.002);
  const auto labels = finst::label_points({&ga, &gb}, r.poses, seg.size(), at(seg), params);
  std::size_t correct = 0;
  for (std::size_t k = 0; k < seg.size(); ++k) correct += labels[k] == truth[k];
  EXPECT_GE(static_cast<double>(correct) / static_cast<double>(seg.size()), 0.98);
}

TEST(GmmRegistration, FewPointsAndOneComponentMoveOnlyTheTranslation) {
  const Gmm<double> g({1.0}, {finst::Gaussian<double, 3>(V3(0, 0, 1), Eigen::Matrix3d::Identity() * 1e-4)});
  const Points pts{V3(0.004, 0, 1), V3(0.006, 0.001, 1.001), V3(0.005, -0.001, 0.999), V3(0.005, 0, 1)};
  const auto r = finst::register_gmms({&g}, {RigidPose<double>{}}, pts.size(), at(pts));
  EXPECT_TRUE(r.poses[0].rotation.isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_NEAR(r.poses[0].translation.x(), 0.005, 1e-3);
  // No point at all: poses unchanged, nothing explained.
  const auto e = finst::register_gmms({&g}, {RigidPose<double>{}}, 0, at(pts));
  EXPECT_EQ(e.support[0], 0.0);
  EXPECT_THROW(finst::register_gmms({&g}, {}, pts.size(), at(pts)), std::invalid_argument);
  finst::RegistrationParams bad;
  bad.outlier_weight = 1.0;
  EXPECT_THROW(finst::register_gmms({&g}, {RigidPose<double>{}}, pts.size(), at(pts), bad), std::invalid_argument);
}

// ---- Gaussian sum filter ----

/// An L-shaped object: a 10×3 cm bar with a 3×4 cm foot at one end, 4 cm
/// tall, sampled every 4 mm (noise-free).
Points l_shape_points(const V3& centre, finst::Rng& rng) {
  Points p = box_surface(centre, V3(0.10, 0.03, 0.04), 0.004, rng, {0, 1, 2, 3, 5});
  for (const auto& q : box_surface(centre + V3(0.035, 0.035, 0), V3(0.03, 0.04, 0.04), 0.004, rng, {0, 1, 3, 5})) p.push_back(q);
  return p;
}

/// Error [deg] of the GSF's MAP pose after one step on an L-shaped object
/// (a 10×3 cm bar with a 3×4 cm foot at one end, 4 cm tall, noise-free) turned
/// by `yaw` degrees about the table normal, with at most `h` hypotheses and a
/// local registration (no annealing).
double gsf_yaw_error(double yaw, int h, int* spawned = nullptr) {
  finst::Rng rng(31);
  const V3 centre(0.02, -0.01, 0.02);
  const auto l_shape = [&]() { return l_shape_points(centre, rng); };
  const Points model_points = l_shape();
  RigidPose<double> turn;
  turn.rotation = Eigen::AngleAxisd(yaw * kDeg, V3::UnitZ()).toRotationMatrix();
  turn.translation = centre - turn.rotation * centre;
  const Points scene = moved(l_shape(), turn);
  finst::GmmParams converged;
  converged.max_iterations = 50;  // a fully converged model: the wrong optimum below was measured with it
  finst::ModelTrack track = finst::start_model_track(finst::fit_gmm(model_points, converged), model_points.size(), at(model_points));
  finst::GsfParams params;
  params.max_hypotheses = h;
  finst::RegistrationParams reg;
  reg.sensor_noise = reg.initial_noise = 0.001;  // noise-free points, no annealing
  const auto step = finst::gsf_step({&track}, scene.size(), at(scene), V3::UnitZ(), params, reg);
  if (spawned) *spawned = step.spawned[0];
  return finst::rotation_error(step.poses[0], turn) / kDeg;
}

TEST(GaussianSumFilter, SmallTurnNeedsOneHypothesis) {
  int spawned = -1;
  EXPECT_LT(gsf_yaw_error(8, 1), 1.0);
  EXPECT_LT(gsf_yaw_error(8, 5, &spawned), 1.0);
  EXPECT_EQ(spawned, 0);  // confident: nothing spawned
}

TEST(GaussianSumFilter, RecoversATurnThatTrapsSingleHypothesisRegistration) {
  // Turned 100° between two frames: a single hypothesis started at the
  // prediction (no turn) falls into a wrong optimum (measured 110° off); the
  // filter notices that the model explains too few points, spawns yaw
  // perturbations and keeps the one that explains them.
  const double single = gsf_yaw_error(100, 1);
  int spawned = 0;
  const double filtered = gsf_yaw_error(100, 5, &spawned);
  EXPECT_GT(single, 10.0);
  EXPECT_GT(spawned, 0);
  EXPECT_LT(filtered, 1.0);
}

/// Spawns per step of one track through `scenes` (each the L of
/// gsf_yaw_error, turned and cut as given), with respawn_after = `quiet`;
/// the yaw errors [deg] of the MAP pose in `errors`.
std::vector<int> gsf_spawns(const std::vector<std::pair<double, bool>>& scenes, int quiet, std::vector<double>* errors = nullptr) {
  finst::Rng rng(31);
  const V3 centre(0.02, -0.01, 0.02);
  const auto l_shape = [&]() { return l_shape_points(centre, rng); };
  const Points model_points = l_shape();
  finst::GmmParams converged;
  converged.max_iterations = 50;
  finst::ModelTrack track = finst::start_model_track(finst::fit_gmm(model_points, converged), model_points.size(), at(model_points));
  finst::GsfParams params;
  params.respawn_after = quiet;
  finst::RegistrationParams reg;
  reg.sensor_noise = reg.initial_noise = 0.001;
  std::vector<int> spawns;
  double yaw = 0;
  for (const auto& [turn_deg, cut] : scenes) {
    yaw += turn_deg;
    RigidPose<double> turn;
    turn.rotation = Eigen::AngleAxisd(yaw * kDeg, V3::UnitZ()).toRotationMatrix();
    turn.translation = centre - turn.rotation * centre;
    Points scene;
    for (const auto& q : l_shape())  // cut: the far half of the bar hidden, the corner with the foot seen
      if (!cut || q.x() > centre.x() + 0.015) scene.push_back(q);
    scene = moved(scene, turn);
    const auto step = finst::gsf_step({&track}, scene.size(), at(scene), V3::UnitZ(), params, reg);
    spawns.push_back(step.spawned[0]);
    if (errors) errors->push_back(finst::rotation_error(step.poses[0], turn) / kDeg);
  }
  return spawns;
}

TEST(GaussianSumFilter, ASpawnThatFindsNothingBetterWaitsBeforeTheNext) {
  // Half the object hidden, not turned: the model explains too few points,
  // so the filter is unsure every frame; the yaw perturbations never win.
  const std::vector<std::pair<double, bool>> hidden(6, {0.0, true});
  std::vector<double> always_error, waiting_error;
  const std::vector<int> always = gsf_spawns(hidden, 0, &always_error);
  for (const int n : always) EXPECT_GT(n, 0);  // SPEC §4: whenever unsure
  const std::vector<int> waiting = gsf_spawns(hidden, 3, &waiting_error);
  EXPECT_EQ(waiting, (std::vector<int>{always[0], 0, 0, 0, always[4], 0}));
  // The spawns skipped would have found nothing: the pose is as good without them
  // (a few degrees off either way: half the model has no points to hold it).
  for (std::size_t k = 0; k < hidden.size(); ++k) {
    EXPECT_LT(waiting_error[k], 5.0);
    EXPECT_NEAR(waiting_error[k], always_error[k], 0.5);
  }
}

TEST(GaussianSumFilter, ASpawnThatWinsAllowsTheNextAtOnce) {
  // Turned 100° in one frame, then 100° more the next: each time a spawned
  // hypothesis is what explains the points, so waiting does not apply.
  std::vector<double> errors;
  const std::vector<int> spawns = gsf_spawns({{100.0, false}, {100.0, false}}, 1000, &errors);
  ASSERT_EQ(spawns.size(), 2u);
  EXPECT_GT(spawns[0], 0);
  EXPECT_GT(spawns[1], 0);
  for (const double e : errors) EXPECT_LT(e, 1.0);
}

TEST(GaussianSumFilter, RejectsAbsurdParameters) {
  finst::GsfParams p;
  p.max_hypotheses = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.process_rotation = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.respawn_after = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace

namespace {

// The generator under the tests' random scenes: integer() over the widest
// ranges (a span that does not fit an int) stays inside them.
TEST(Rng, IntegerCoversAnyRangeWithoutOverflow) {
  finst::Rng rng(5);
  const int lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  bool negative = false, positive = false;
  for (int k = 0; k < 1000; ++k) {
    const int full = rng.integer(lo, hi);
    negative |= full < 0;
    positive |= full > 0;
    const int upper = rng.integer(0, hi);
    EXPECT_GE(upper, 0);
    const int one = rng.integer(7, 7);
    EXPECT_EQ(one, 7);
  }
  EXPECT_TRUE(negative && positive);
  // Small ranges: every value, about equally often.
  std::array<int, 6> seen{};
  for (int k = 0; k < 6000; ++k) ++seen[static_cast<std::size_t>(rng.integer(-2, 3) + 2)];
  for (const int n : seen) EXPECT_NEAR(n, 1000, 5 * std::sqrt(1000.0));
}

}  // namespace

// Tests of gaussian_sum_filter.hpp: turns a single hypothesis cannot follow,
// when spawning pays and when it waits, absurd parameters.
#include "finst/gaussian_sum_filter.hpp"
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
  finst::ModelTrack track = finst::start_model_track(finst::fit_gmm(model_points, kEps, converged), model_points.size(), at(model_points));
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
  finst::ModelTrack track = finst::start_model_track(finst::fit_gmm(model_points, kEps, converged), model_points.size(), at(model_points));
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

// Tests of gmm_registration.hpp: registration against known rigid motions,
// eq 10 labels against the points' true objects.
#include "finst/gmm.hpp"
#include "finst/gmm_registration.hpp"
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
      const Gmm<double> model = finst::fit_gmm(s.model_points, kEps);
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
  const Gmm<double> ga = finst::fit_gmm(ma, kEps), gb = finst::fit_gmm(mb, kEps);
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

}  // namespace

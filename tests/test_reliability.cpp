// Reliability of the Individuator: every kind of bad cloud gives a defined
// result or a clear error and leaves the instance usable; hostile random
// clouds keep the result's rules; a 10,000-frame stream holds bounded state.
#include "hostile_clouds.hpp"

#include "finst/pcl/individuator.hpp"
#include "finst/sim/scene.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <limits>
#include <string>

namespace {

using finst::Method;
using finst::testing::broken_rules;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;
using V3 = Eigen::Vector3d;
constexpr Method kMethods[] = {Method::proposed, Method::location_only, Method::feature_only};

finst::IndividuatorConfig with(Method m) {
  finst::IndividuatorConfig c;
  c.method = m;
  return c;
}

// Two boxes and a cylinder on the table, seen from the scenarios' camera.
Cloud table_scene(int width = 320, int height = 240, std::uint64_t seed = 1) {
  finst::sim::Scene scene;
  scene.primitives.push_back(finst::sim::Primitive::box(V3(-0.1, 0, 0.03), Eigen::Matrix3d::Identity(), V3(0.06, 0.06, 0.06), 1, {200, 40, 40}));
  scene.primitives.push_back(finst::sim::Primitive::box(V3(0.12, 0.05, 0.04), Eigen::Matrix3d::Identity(), V3(0.08, 0.05, 0.08), 2, {40, 200, 40}));
  scene.primitives.push_back(finst::sim::Primitive::cylinder(V3(0.0, 0.2, 0.05), Eigen::Matrix3d::Identity(), 0.03, 0.1, 3, {40, 40, 200}));
  finst::Rng rng(seed);
  Cloud out;
  finst::testing::as_camera_cloud(finst::sim::render(scene, finst::testing::camera_at(width, height), finst::sim::DepthNoise{}, rng), out);
  return out;
}

std::size_t finite_points(const Cloud& c) {
  std::size_t n = 0;
  for (const auto& p : c) n += finst::detail::finite_xyz(p);
  return n;
}

Cloud organized(std::uint32_t width, std::uint32_t height, const pcl::PointXYZRGB& p) {
  Cloud c;
  c.resize(std::size_t{width} * height, p);
  c.width = width;
  c.height = height;
  c.is_dense = false;
  return c;
}

pcl::PointXYZRGB point(float x, float y, float z) {
  pcl::PointXYZRGB p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

// Every method, one fresh instance: the frame's result keeps the rules, then a
// good frame still gives the scene's three objects.
void expect_defined_then_usable(const Cloud& bad, const std::string& what, std::size_t max_objects) {
  const Cloud good = table_scene();
  for (const Method m : kMethods) {
    finst::Individuator<pcl::PointXYZRGB> ind(with(m));
    const finst::FrameResult r = ind.process(bad);
    EXPECT_EQ(broken_rules(bad, r), "") << what << ", method " << finst::to_string(m);
    EXPECT_LE(r.objects.size(), max_objects) << what << ", method " << finst::to_string(m);
    const finst::FrameResult after = ind.process(good);
    EXPECT_EQ(broken_rules(good, after), "") << what;
    EXPECT_EQ(after.objects.size(), 3u) << "after " << what << ", method " << finst::to_string(m);
  }
}

TEST(Reliability, EmptyAllNanAndMostlyNanClouds) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_defined_then_usable(Cloud(), "an empty cloud", 0);
  expect_defined_then_usable(organized(640, 480, point(nan, nan, nan)), "an organized all-NaN cloud", 0);
  Cloud unorganized_nan = organized(1000, 1, point(nan, 0, 1));
  expect_defined_then_usable(unorganized_nan, "an unorganized cloud with x NaN", 0);
  // 99 % holes in a real scene: what is left is too little for an object, or
  // a few, but never a NaN point in one.
  Cloud holes = table_scene();
  finst::Rng rng(3);
  for (auto& p : holes)
    if (rng.chance(0.99)) p.x = p.y = p.z = nan;
  ASSERT_GT(finite_points(holes), 0u);
  expect_defined_then_usable(holes, "a 99 % NaN organized cloud", 3);
}

TEST(Reliability, OnePointAndAllPointsIdentical) {
  Cloud one;
  one.push_back(point(0, 0, 0.9f));
  expect_defined_then_usable(one, "one point", 0);
  expect_defined_then_usable(organized(640, 480, point(0.01f, 0.02f, 0.9f)), "307200 identical points", 1);
  expect_defined_then_usable(organized(8, 8, point(0, 0, 0)), "all points at the camera centre", 1);
}

TEST(Reliability, AbsurdCoordinatesAreOutsideTheWorkspace) {
  Cloud c = table_scene();
  const std::size_t n = c.size();
  const float far[] = {1e6f, -1e6f, 1e30f, std::numeric_limits<float>::max(), std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
  for (std::size_t k = 0; k < 600; ++k) {
    auto& p = c[(k * 7919) % n];
    p.x = far[k % 6];
    p.z = far[(k / 6) % 6];
  }
  // The first frame finds the workspace centre, the absurd points included.
  for (const Method m : kMethods) {
    finst::Individuator<pcl::PointXYZRGB> ind(with(m));
    const finst::FrameResult r = ind.process(c);
    EXPECT_EQ(broken_rules(c, r), "") << finst::to_string(m);
    EXPECT_EQ(r.objects.size(), 3u) << finst::to_string(m);
    for (std::size_t k = 0; k < 600; ++k) EXPECT_EQ(r.labels[(k * 7919) % n], 0u);
  }
  // Only absurd points: nothing to find, nothing thrown.
  expect_defined_then_usable(organized(64, 48, point(1e6f, 1e6f, 1e6f)), "a cloud 1e6 m away", 0);
}

TEST(Reliability, FlatAndLineObjectsHaveFiniteGaussians) {
  for (const auto& [half, what] : {std::pair{V3(0.05, 0.0005, 0.06), "a standing board 1 mm thick"},
                                   std::pair{V3(0.003, 0.003, 0.08), "a rod 6 mm across"}}) {
    finst::sim::Scene scene;
    scene.primitives.push_back(
        finst::sim::Primitive::box(V3(0, 0.05, half.z()), Eigen::Matrix3d::Identity(), 2 * half, 1, {200, 40, 40}));
    finst::Rng rng(2);
    const auto rendered = finst::sim::render(scene, finst::sim::Camera::looking_at(V3(0, -0.5, 0.9), V3(0, 0.05, 0)),
                                             finst::sim::DepthNoise{}, rng);
    pcl::PointCloud<pcl::PointXYZ> cloud;
    for (const auto& p : rendered) cloud.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    cloud.width = rendered.width;
    cloud.height = rendered.height;
    for (const Method m : kMethods) {
      finst::Individuator<pcl::PointXYZ> ind(with(m));
      for (int frame = 0; frame < 3; ++frame) {
        const finst::FrameResult r = ind.process(cloud);
        EXPECT_EQ(broken_rules(cloud, r), "") << what;
        ASSERT_EQ(r.objects.size(), 1u) << what << ", method " << finst::to_string(m);
        EXPECT_EQ(r.objects[0].id, 1u) << what;
        // Flat along one axis (or two): the Gaussian is regularised, not singular.
        EXPECT_GT(r.objects[0].gaussian.covariance().determinant(), 0) << what;
      }
    }
  }
}

TEST(Reliability, TheCloudMayChangeSizeAndOrganizationBetweenFrames) {
  for (const Method m : kMethods) {
    finst::Individuator<pcl::PointXYZRGB> ind(with(m));
    std::uint32_t first_id = 0;
    for (const auto& [w, h] : {std::pair{640, 480}, std::pair{320, 240}, std::pair{640, 480}, std::pair{160, 120}}) {
      Cloud c = table_scene(w, h);
      const finst::FrameResult r = ind.process(c);
      EXPECT_EQ(broken_rules(c, r), "") << w << "x" << h;
      EXPECT_EQ(r.objects.size(), 3u) << w << "x" << h << ", method " << finst::to_string(m);
      c.width = static_cast<std::uint32_t>(c.size());  // the same points, unorganized
      c.height = 1;
      EXPECT_EQ(broken_rules(c, ind.process(c)), "");
      if (first_id == 0) first_id = r.objects.empty() ? 0 : r.objects[0].id;
    }
    // The same scene at other resolutions is the same objects: no new tracks.
    const finst::FrameResult last = ind.process(table_scene());
    for (const auto& o : last.objects) EXPECT_LE(o.id, 3u) << finst::to_string(m);
  }
}

TEST(Reliability, AbsurdParametersAreClearErrors) {
  const auto expect_refused = [](auto&& change, const std::string& names) {
    finst::IndividuatorConfig c;
    change(c);
    try {
      finst::Individuator<pcl::PointXYZ> ind(c);
      ADD_FAILURE() << "accepted: " << names;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_refused([](auto& c) { c.front_end.leaf = -0.01f; }, "leaf");
  expect_refused([&](auto& c) { c.front_end.leaf = nan; }, "leaf");
  expect_refused([](auto& c) { c.front_end.leaf = 0; }, "leaf");
  expect_refused([](auto& c) { c.rectification.graph.alpha = 1.0; }, "alpha");
  expect_refused([](auto& c) { c.rectification.graph.alpha = 1.5; }, "alpha");
  expect_refused([](auto& c) { c.tracker.window = 0; }, "window");
  expect_refused([](auto& c) { c.tracker.window = -3; }, "window");
  expect_refused([](auto& c) { c.front_end.clustering.tolerance = -1; }, "tolerance");
  expect_refused([](auto& c) { c.front_end.workspace.radius = 0; }, "radius");
  expect_refused([](auto& c) { c.rectification.gmm.max_components = 0; }, "max_components");
  expect_refused([](auto& c) { c.rectification.gsf.max_hypotheses = 0; }, "max_hypotheses");
  expect_refused([](auto& c) { c.rectification.keep_unobserved = -1; }, "keep_unobserved");
  expect_refused([](auto& c) { c.rectification.recall_frames = -1; }, "recall_frames");
  expect_refused([](auto& c) { c.rectification.recall_frames = 1000000; }, "recall_frames");
  expect_refused([](auto& c) { c.rectification.max_fragment_spread = 0.5; }, "max_fragment_spread");
  expect_refused([](auto& c) { c.rectification.max_fragment_spread = std::numeric_limits<double>::infinity(); }, "max_fragment_spread");
  expect_refused([](auto& c) { c.rectification.piece_distance = -0.01; }, "piece_distance");
  expect_refused([](auto& c) { c.rectification.piece_distance = std::numeric_limits<double>::quiet_NaN(); }, "piece_distance");
  expect_refused([](auto& c) { c.rectification.piece_edge_margin = -0.01; }, "piece_edge_margin");
  expect_refused([](auto& c) { c.rectification.piece_edge_margin = std::numeric_limits<double>::infinity(); }, "piece_edge_margin");
}

// A point beyond the voxel keys' range inside an explicit, absurdly large
// workspace box is refused with a clear error, and the instance goes on.
TEST(Reliability, AFrameRefusedLeavesTheInstanceUsable) {
  finst::IndividuatorConfig c;
  c.front_end.workspace.box_min = Eigen::Vector3f(-1e7f, -1e7f, -1e7f);
  c.front_end.workspace.box_max = Eigen::Vector3f(1e7f, 1e7f, 1e7f);
  for (const Method m : kMethods) {
    c.method = m;
    finst::Individuator<pcl::PointXYZRGB> ind(c);
    Cloud c1 = table_scene();
    const Cloud good = c1;
    c1[100] = point(1e6f, 0, 1e6f);
    EXPECT_THROW(ind.process(c1), std::invalid_argument);
    const finst::FrameResult r = ind.process(good);
    EXPECT_EQ(broken_rules(good, r), "");
    EXPECT_GE(r.objects.size(), 3u) << finst::to_string(m);
  }
}

// Random hostile sequences (the fuzzer's generator with seeded choices): every
// result keeps the rules; the only exception allowed is a clear
// std::invalid_argument from finst, after which the instance goes on.
TEST(Reliability, HostileRandomSequencesKeepTheRules) {
  finst::sim::Renderer renderer;
  int refused = 0, frames = 0;
  std::size_t objects = 0;
  int with_objects = 0;
  for (std::uint64_t seed = 1; seed <= 150; ++seed) {
    finst::testing::RngChoices choices(seed);
    finst::Individuator<pcl::PointXYZRGB> ind(with(kMethods[seed % 3]));
    for (int k = 0; k < 6; ++k, ++frames) {
      const Cloud c = finst::testing::hostile_frame(choices, renderer);
      try {
        const finst::FrameResult r = ind.process(c);
        ASSERT_EQ(broken_rules(c, r), "") << "seed " << seed << " frame " << k;
        objects += r.objects.size();
        with_objects += !r.objects.empty();
      } catch (const std::invalid_argument& e) {
        ++refused;
        EXPECT_EQ(std::string(e.what()).rfind("finst::", 0), 0u) << e.what();
      }
    }
  }
  EXPECT_LT(refused, frames / 20) << "hostile frames are mostly defined results, not errors";
  std::printf("%d hostile frames: %d with objects (%zu in all), %d refused with a clear error\n", frames, with_objects, objects, refused);
  // A check of the generator, not of finst: it must not make only garbage.
  EXPECT_GE(with_objects, frames / 10) << "the generator must make scenes with objects, not only garbage";
}

}  // namespace

#include <unistd.h>

namespace {

// Resident memory of this process [bytes], from /proc (0 where there is none).
std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;  // ASan's quarantine holds freed memory: resident size says nothing
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// 10,000 small frames of objects that come and go and touch
// (LongRunStream): what the instance holds must stay bounded by the scene.
// FINST_LONG_RUN_FRAMES shortens it (the sanitizer build runs 1,000: twenty
// times slower there, and its memory figures mean nothing).
TEST(Reliability, TenThousandFramesHoldBoundedState) {
  const char* frames_env = std::getenv("FINST_LONG_RUN_FRAMES");
  const int kFrames = frames_env ? std::max(1000, std::atoi(frames_env)) : 10000;
  finst::IndividuatorConfig config;  // the proposed method
  finst::Individuator<pcl::PointXYZRGB> ind(config);
  finst::testing::LongRunStream stream;
  Cloud cloud;
  std::set<std::uint32_t> ids;
  int appearances = 0;
  finst::IndividuatorState most;
  std::size_t rss_warm = 0, rss_peak = 0;
  for (int k = 0; k < kFrames; ++k) {
    appearances += stream.frame(k, cloud);
    const finst::FrameResult r = ind.process(cloud);
    ASSERT_EQ(broken_rules(cloud, r), "") << "frame " << k;
    for (const auto& o : r.objects) ids.insert(o.id);
    const finst::IndividuatorState s = ind.state();
    most.window_observations = std::max(most.window_observations, s.window_observations);
    most.remembered_objects = std::max(most.remembered_objects, s.remembered_objects);
    most.model_components = std::max(most.model_components, s.model_components);
    most.pose_hypotheses = std::max(most.pose_hypotheses, s.pose_hypotheses);
    if (k == 999) rss_warm = resident_bytes();
    if (k >= 999) rss_peak = std::max(rss_peak, resident_bytes());
  }
  // Never more than five objects in view (and a few segments of them).
  const std::size_t in_view = 5 + 3, window = static_cast<std::size_t>(config.tracker.window);
  EXPECT_LE(most.window_observations, window * in_view);
  // … and, for recall, the objects that left in the last recall_frames
  // frames: one per lane (a lane's next object comes kLife + kGap frames on).
  ASSERT_GT(finst::testing::LongRunStream::kLife + finst::testing::LongRunStream::kGap, config.rectification.recall_frames);
  EXPECT_LE(most.remembered_objects, in_view + 3);
  EXPECT_LE(most.model_components, in_view * static_cast<std::size_t>(config.rectification.gmm.max_components));
  EXPECT_LE(most.pose_hypotheses, in_view * static_cast<std::size_t>(config.rectification.gsf.max_hypotheses));
  // Every object that came after a gap longer than the window is a new track.
  EXPECT_GE(ids.size(), static_cast<std::size_t>(appearances));
  std::printf("%d frames: %zu track IDs for %d appearances; held at most %zu window observations, %zu objects, "
              "%zu components, %zu hypotheses; resident %.1f MB after 1000 frames, peak %.1f MB after\n",
              kFrames, ids.size(), appearances, most.window_observations, most.remembered_objects, most.model_components,
              most.pose_hypotheses, rss_warm / 1e6, rss_peak / 1e6);
  if (!kSanitized && rss_warm > 0) {
    EXPECT_LT(rss_peak, rss_warm + (8u << 20)) << "memory grows with the stream";
  }
}

}  // namespace

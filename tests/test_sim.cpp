// The renderer against geometry computed independently, its noise model
// against statistics, and the scenarios against what they promise.
#include "finst/footprint.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {
namespace fs = std::filesystem;
using finst::sim::Camera;
using finst::sim::DepthNoise;
using finst::sim::Primitive;
using finst::sim::Rng;
using finst::sim::Scene;
using V3 = Eigen::Vector3d;

DepthNoise no_noise() {
  DepthNoise n;
  n.enabled = false;
  return n;
}

const Camera& oblique_camera() {
  static const Camera cam = Camera::looking_at(V3(0, -0.5, 0.9), V3(0, 0.05, 0));
  return cam;
}

// Pixel coordinates of a world point.
Eigen::Vector2d project(const Camera& cam, const V3& world) {
  const V3 c = cam.pose.inverse() * world;
  return {cam.cx + cam.fx * c.x() / c.z(), cam.cy + cam.fy * c.y() / c.z()};
}

TEST(Render, DepthUnderTheTopFaceCentreIsExact) {
  const Camera& cam = oblique_camera();
  const V3 size(0.08, 0.06, 0.05);
  Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.05, 0.02, size.z() / 2), Eigen::Matrix3d::Identity(), size, 7, {200, 0, 0}));
  Rng rng(1);
  const auto cloud = finst::sim::render(scene, cam, no_noise(), rng);
  const Eigen::Vector2d uv = project(cam, V3(0.05, 0.02, size.z()));
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  const auto& p = cloud.at(u, v);
  ASSERT_EQ(p.label, 7u);
  // Independently: where the pixel's ray meets the plane z = top, in camera coordinates.
  const V3 dir = cam.pose.linear() * V3((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
  const V3 eye = cam.pose.translation();
  const double s = (size.z() - eye.z()) / dir.z();
  const V3 hit_cam = cam.pose.inverse() * V3(eye + s * dir);
  EXPECT_NEAR(p.z, hit_cam.z(), 1e-6);
  EXPECT_NEAR(p.x, hit_cam.x(), 1e-6);
  EXPECT_NEAR(p.y, hit_cam.y(), 1e-6);
  EXPECT_NEAR((cam.pose * V3(p.x, p.y, p.z)).z(), size.z(), 1e-6);  // back in the world: on the top face
}

TEST(Render, SilhouetteIsTheProjectedBox) {
  const Camera& cam = oblique_camera();
  const V3 size(0.1, 0.05, 0.07), centre(-0.04, 0.08, 0.035);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5, V3::UnitZ()).toRotationMatrix();
  Scene scene;
  scene.primitives.push_back(Primitive::box(centre, r, size, 3, {0, 200, 0}));
  Rng rng(1);
  const auto cloud = finst::sim::render(scene, cam, no_noise(), rng);
  std::vector<Eigen::Vector2f> corners;
  for (int i = 0; i < 8; ++i) {
    const V3 s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    corners.push_back(project(cam, centre + r * s.cwiseProduct(size)).cast<float>());
  }
  const auto hull = finst::convex_hull(corners);
  std::size_t inside = 0, wrong = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double d = finst::inside_distance(hull, Eigen::Vector2f(static_cast<float>(u), static_cast<float>(v)));
      const bool labelled = cloud.at(u, v).label == 3;
      if (std::abs(d) < 0.01) continue;  // a pixel centre on the outline itself
      inside += d > 0;
      wrong += labelled != (d > 0);
    }
  EXPECT_GT(inside, 500u);
  EXPECT_EQ(wrong, 0u);
}

TEST(Render, EachPixelShowsTheNearestPrimitive) {
  const Camera& cam = oblique_camera();
  const Primitive back = Primitive::box(V3(0, 0.1, 0.04), Eigen::Matrix3d::Identity(), V3(0.1, 0.1, 0.08), 1, {1, 1, 1});
  const Primitive front = Primitive::cylinder(V3(0.02, 0.0, 0.06), Eigen::Matrix3d::Identity(), 0.03, 0.12, 2, {2, 2, 2});
  const Primitive arm = Primitive::capsule(V3(-0.1, 0.05, 0.2), V3(0.2, 0.05, 0.25), 0.03, 3, {3, 3, 3});
  Rng rng(1);
  Scene all, only[3];
  for (int i = 0; i < 3; ++i) {
    const Primitive& p = i == 0 ? back : (i == 1 ? front : arm);
    all.primitives.push_back(p);
    only[i].primitives.push_back(p);
  }
  const auto combined = finst::sim::render(all, cam, no_noise(), rng);
  std::vector<pcl::PointCloud<pcl::PointXYZRGBL>> alone;
  for (auto& s : only) alone.push_back(finst::sim::render(s, cam, no_noise(), rng));
  std::size_t overlaps = 0;
  for (std::size_t i = 0; i < combined.size(); ++i) {
    // The nearest of the single-primitive renders that hit this pixel.
    std::uint32_t expect = 0;
    float best = std::numeric_limits<float>::infinity();
    int hits = 0;
    for (int k = 0; k < 3; ++k)
      if (alone[k][i].label != 0) {
        ++hits;
        if (alone[k][i].z < best) best = alone[k][i].z, expect = alone[k][i].label;
      }
    overlaps += hits >= 2;
    if (hits > 0) {
      ASSERT_EQ(combined[i].label, expect) << i;
      ASSERT_EQ(combined[i].z, best) << i;
    }
  }
  EXPECT_GT(overlaps, 300u);  // the scene really has occlusions
}

TEST(Render, NoiseOnAFlatPatchMatchesTheModel) {
  // Straight down at a table 1.2 m away: depth z is the same for every pixel.
  const double height = 1.2;
  const Camera cam = Camera::looking_at(V3(0, 0, height), V3(0, 0, 0));
  Scene scene;
  scene.table.x_min = scene.table.y_min = -2;
  scene.table.x_max = scene.table.y_max = 2;
  const DepthNoise noise;
  Rng rng(77);
  const auto cloud = finst::sim::render(scene, cam, noise, rng);
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (int v = 140; v < 340; ++v)
    for (int u = 220; u < 420; ++u) {
      const double e = cloud.at(u, v).z - height;
      sum += e, sum2 += e * e, ++n;
    }
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  const double sigma = noise.sigma_at_0_4m + noise.quadratic * (height - 0.4) * (height - 0.4);
  // Disparity quantisation adds a uniform error of one depth step: Δz = z²·step/(f·b).
  const double step = height * height * noise.disparity_step / (cam.fx * noise.baseline);
  const double expected = std::sqrt(sigma * sigma + step * step / 12);
  EXPECT_NEAR(std, expected, 0.1 * expected);
  EXPECT_NEAR(mean, 0.0, 0.2 * expected);
  // Depths take only quantised values.
  const double z0 = cloud.at(300, 200).z;
  const double disparity = cam.fx * noise.baseline / z0;
  EXPECT_NEAR(disparity / noise.disparity_step, std::round(disparity / noise.disparity_step), 1e-3);
}

TEST(Render, DepthEdgesAndGrazingAnglesDropPixels) {
  const Camera& cam = oblique_camera();
  Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0, 0.05, 0.05), Eigen::Matrix3d::Identity(), V3(0.1, 0.1, 0.1), 1, {1, 1, 1}));
  Rng a(1), b(1);
  const auto exact = finst::sim::render(scene, cam, no_noise(), a);
  const auto noisy = finst::sim::render(scene, cam, DepthNoise{}, b);
  std::size_t exact_valid = 0, noisy_valid = 0;
  for (std::size_t i = 0; i < exact.size(); ++i) {
    exact_valid += std::isfinite(exact[i].z);
    noisy_valid += std::isfinite(noisy[i].z);
    if (!std::isfinite(exact[i].z)) {
      ASSERT_FALSE(std::isfinite(noisy[i].z));  // noise never invents depth
    }
  }
  EXPECT_LT(noisy_valid, exact_valid);
  EXPECT_GT(noisy_valid, exact_valid * 9 / 10);
}

finst::sim::ScenarioConfig config(finst::sim::ScenarioKind kind, std::uint64_t seed, int frames = 300) {
  finst::sim::ScenarioConfig c;
  c.kind = kind;
  c.seed = seed;
  c.frames = frames;
  return c;
}

TEST(Scenario, DeterministicBySeed) {
  const finst::sim::Scenario a(config(finst::sim::ScenarioKind::stacking, 5, 40));
  const finst::sim::Scenario b(config(finst::sim::ScenarioKind::stacking, 5, 40));
  const finst::sim::Scenario c(config(finst::sim::ScenarioKind::stacking, 6, 40));
  const auto fa = a.render_frame(17), fb = b.render_frame(17), fc = c.render_frame(17);
  ASSERT_EQ(fa.size(), fb.size());
  EXPECT_EQ(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(fa[0])), 0);
  EXPECT_NE(a.objects()[0].size, c.objects()[0].size);  // the seed changes the scene
}

TEST(Scenario, BadConfigsAreRejected) {
  EXPECT_THROW(finst::sim::Scenario(config(finst::sim::ScenarioKind::stacking, 1, 5)), std::invalid_argument);
  auto c = config(finst::sim::ScenarioKind::unstacking, 1);
  c.objects = 2;
  EXPECT_THROW(finst::sim::Scenario{c}, std::invalid_argument);
  c.objects = 50;
  EXPECT_THROW(finst::sim::Scenario{c}, std::invalid_argument);
  EXPECT_THROW(finst::sim::parse_scenario_kind("juggling"), std::invalid_argument);
}

// Counts of what the frames show, from the rendered labels.
struct Counts {
  int object_contact = 0;
  std::map<std::uint32_t, int> longest_split, longest_hidden;
  finst::sim::FrameAnalysis first, last;
};
Counts analyse(const finst::sim::Scenario& s) {
  Counts c;
  std::map<std::uint32_t, int> split_run, hidden_run;
  const int frames = s.config().frames;
  finst::sim::Renderer renderer;
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int k = 0; k < frames; ++k) {
    s.render_frame(k, renderer, cloud);
    const auto a = finst::sim::analyse_frame(cloud);
    bool contact = false;
    for (const auto& [x, y] : a.contacts) contact = contact || y != s.hand_label();
    c.object_contact += contact;
    for (const auto& o : s.objects()) {
      const auto p = a.pieces.find(o.label);
      const bool split = p != a.pieces.end() && p->second >= 2;
      const bool hidden = !a.visible.count(o.label);
      split_run[o.label] = split ? split_run[o.label] + 1 : 0;
      hidden_run[o.label] = hidden ? hidden_run[o.label] + 1 : 0;
      c.longest_split[o.label] = std::max(c.longest_split[o.label], split_run[o.label]);
      c.longest_hidden[o.label] = std::max(c.longest_hidden[o.label], hidden_run[o.label]);
    }
    if (k == 0) c.first = a;
    if (k == frames - 1) c.last = a;
  }
  return c;
}

int max_of(const std::map<std::uint32_t, int>& m) {
  int best = 0;
  for (const auto& [k, v] : m) best = std::max(best, v);
  return best;
}

// The three tests below render and analyse whole 300-frame sequences, two
// seeds each: 6-13 s in Release, 4-9 min each in the sanitizer build. There
// they are left to Release; the renderer and the analysis run under the
// sanitizers in the other tests of this file (the apart scenario's whole
// sequence, simulate's 30 frames) and in the pipeline tests.
#ifdef FINST_SANITIZED
#define FINST_RELEASE_ONLY() GTEST_SKIP() << "a whole-sequence property of the simulator: checked in the Release build"
#else
#define FINST_RELEASE_ONLY() (void)0
#endif

TEST(Scenario, StackingTouchesInAtLeastAThirdOfTheFrames) {
  FINST_RELEASE_ONLY();
  for (const std::uint64_t seed : {11u, 12u}) {
    const finst::sim::Scenario s(config(finst::sim::ScenarioKind::stacking, seed));
    const Counts c = analyse(s);
    EXPECT_GE(c.object_contact, 90) << "seed " << seed;
    EXPECT_TRUE(c.first.contacts.empty()) << "seed " << seed;  // apart at the start
    const std::pair<std::uint32_t, std::uint32_t> stacked{1, 2};
    EXPECT_NE(std::find(c.last.contacts.begin(), c.last.contacts.end(), stacked), c.last.contacts.end());
  }
}

TEST(Scenario, UnstackingTakesAPileOfThreeApart) {
  FINST_RELEASE_ONLY();
  const finst::sim::Scenario s(config(finst::sim::ScenarioKind::unstacking, 13));
  const Counts c = analyse(s);
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> pile{{1, 2}, {2, 3}};
  EXPECT_EQ(c.first.contacts, pile);
  EXPECT_TRUE(c.last.contacts.empty());
}

TEST(Scenario, OccludingSplitsOneObjectAndHidesAnother) {
  FINST_RELEASE_ONLY();
  for (const std::uint64_t seed : {14u, 15u}) {
    const finst::sim::Scenario s(config(finst::sim::ScenarioKind::occluding, seed));
    const Counts c = analyse(s);
    EXPECT_GE(max_of(c.longest_split), 10) << "seed " << seed;
    EXPECT_GE(max_of(c.longest_hidden), 15) << "seed " << seed;
  }
}

// SPEC §7: a point outside the workspace has no truth (0), as the crop sees
// it; inside, the label is the primitive the ray hits. The workspace is the
// sphere of 0.5 m around the point where the optical axis meets the table.
TEST(Scenario, TheTruthEndsAtTheWorkspace) {
  auto c = config(finst::sim::ScenarioKind::unstacking, 13);
  c.noise = false;  // then a direct render draws the same points
  const finst::sim::Scenario s(c);
  const V3 centre = s.workspace_centre();
  EXPECT_NEAR(centre.x(), 0.0, 1e-9);  // on the optical axis
  EXPECT_NEAR(centre.y(), 0.0, 1e-9);
  EXPECT_NEAR((s.camera().pose * centre).z(), 0.0, 1e-9);  // on the table top (z = 0)
  finst::sim::Renderer renderer;
  Rng rng(1);
  std::size_t hand_outside = 0, hand_inside = 0;
  for (int k = 0; k < c.frames; k += 10) {
    const auto cloud = s.render_frame(k);
    pcl::PointCloud<pcl::PointXYZRGBL> raw;
    renderer.render(s.scene_at(k), s.camera(), no_noise(), rng, raw);
    ASSERT_EQ(raw.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = raw[i];
      if (!std::isfinite(p.z)) {
        ASSERT_EQ(cloud[i].label, 0u);
        continue;
      }
      ASSERT_EQ(cloud[i].z, p.z);
      const double distance = (V3(p.x, p.y, p.z) - centre).norm();
      if (std::abs(distance - finst::sim::Scenario::kWorkspaceRadius) < 1e-5) continue;  // on the sphere: float or double
      const bool inside = distance < finst::sim::Scenario::kWorkspaceRadius;
      ASSERT_EQ(cloud[i].label, inside ? p.label : 0u) << "frame " << k << " point " << i;
      if (p.label == s.hand_label()) ++(inside ? hand_inside : hand_outside);
    }
  }
  EXPECT_GT(hand_outside, 1000u);  // the forearm beyond the sphere: what the rule removes
  EXPECT_GT(hand_inside, 1000u);   // the hand in it stays an object
}

TEST(Simulate, WritesFramesTruthAndInfoByteIdentically) {
  const fs::path root = fs::temp_directory_path() / ("finst_test_sim_" + std::to_string(::getpid()));
  fs::remove_all(root);
  auto c = config(finst::sim::ScenarioKind::occluding, 21, 30);
  const auto s1 = finst::sim::simulate(c, root / "a");
  finst::sim::simulate(c, root / "b");
  const finst::io::PcdSequence seq(root / "a");
  ASSERT_EQ(seq.size(), 30u);
  EXPECT_EQ(s1.frames, 30);
  const auto frame = seq.read<pcl::PointXYZRGBL>(0);
  EXPECT_EQ(frame.cloud->width, 640u);
  EXPECT_EQ(frame.cloud->height, 480u);
  EXPECT_TRUE(frame.has_truth);
  for (const auto& entry : fs::directory_iterator(root / "a")) {
    std::ifstream x(entry.path(), std::ios::binary), y(root / "b" / entry.path().filename(), std::ios::binary);
    const std::string bx((std::istreambuf_iterator<char>(x)), {}), by((std::istreambuf_iterator<char>(y)), {});
    EXPECT_TRUE(bx == by) << entry.path().filename();
  }
  EXPECT_TRUE(fs::exists(root / "a" / "truth.json"));
  EXPECT_TRUE(fs::exists(root / "a" / "sequence.json"));
  fs::remove_all(root);
}

}  // namespace

namespace {
TEST(Scenario, ApartObjectsNeverTouchAndTheHandStaysOutOfView) {
  for (const std::uint64_t seed : {16u, 17u}) {
    const finst::sim::Scenario s(config(finst::sim::ScenarioKind::apart, seed, 60));
    finst::sim::Renderer renderer;
    pcl::PointCloud<pcl::PointXYZRGBL> cloud;
    for (int k = 0; k < 60; k += 3) {
      s.render_frame(k, renderer, cloud);
      const auto a = finst::sim::analyse_frame(cloud);
      EXPECT_TRUE(a.contacts.empty()) << "seed " << seed << " frame " << k;
      EXPECT_FALSE(a.visible.count(s.hand_label()));
      EXPECT_EQ(a.visible.size(), s.objects().size());
    }
    EXPECT_GT((s.pose_at(0, 59).base - s.pose_at(0, 0).base).norm(), 0.035);  // they do move
  }
}
}  // namespace

// The Individuator end to end on rendered sequences, scored by PMOTA against
// the renderer's truth.
#include "finst/eval/pmota.hpp"
#include "finst/pcl/individuator.hpp"
#include "finst/rng.hpp"
#include "finst/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <initializer_list>
#include <map>
#include <set>

namespace {

using finst::sim::Primitive;
using V3 = Eigen::Vector3d;

// One frame of a hand-made scene from the scenarios' camera pose, with depth noise seeded by `seed`.
pcl::PointCloud<pcl::PointXYZRGBL> render(const finst::sim::Scene& scene, std::uint64_t seed, finst::sim::Renderer& renderer) {
  const auto cam = finst::sim::Camera::looking_at(V3(0, -0.5, 0.9), V3(0, 0.05, 0));
  finst::Rng rng(seed);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  renderer.render(scene, cam, finst::sim::DepthNoise{}, rng, cloud);
  return cloud;
}

// Three objects sliding on the table in lanes of their own: they never touch
// nor hide each other.
pcl::PointCloud<pcl::PointXYZRGBL> sliding_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  const double s = 0.002 * k;
  scene.primitives.push_back(Primitive::box(V3(-0.2 + s, 0.0, 0.03), Eigen::Matrix3d::Identity(), V3(0.06, 0.05, 0.06), 1, {200, 40, 40}));
  scene.primitives.push_back(Primitive::cylinder(V3(0.2 - s, -0.05, 0.045), Eigen::Matrix3d::Identity(), 0.03, 0.09, 2, {40, 200, 40}));
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.15 + 0.5 * s, 0.025),
                                            Eigen::AngleAxisd(0.02 * k, V3::UnitZ()).toRotationMatrix(), V3(0.08, 0.04, 0.05),
                                            3, {40, 40, 200}));
  return render(scene, 1000 + static_cast<std::uint64_t>(k), renderer);
}

TEST(Pipeline, ObjectsThatNeverTouchAreTrackedPerfectly) {
  finst::IndividuatorConfig config;
  config.method = finst::Method::location_only;
  finst::Individuator<pcl::PointXYZRGBL> individuator(config);
  finst::eval::PmotaAccumulator acc;
  finst::sim::Renderer renderer;
  for (int k = 0; k < 60; ++k) {
    const auto cloud = sliding_frame(k, renderer);
    std::vector<std::uint32_t> truth(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) truth[i] = cloud[i].label;
    const finst::FrameResult r = individuator.process(cloud);
    ASSERT_EQ(r.labels.size(), cloud.size());
    EXPECT_EQ(r.objects.size(), 3u) << "frame " << k;
    acc.add_frame(truth, r.labels);
  }
  const auto s = acc.summary();
  // The bar for objects that never touch. The errors left are points
  // where a face meets the table (BandRecovery).
  std::printf("three objects in lanes: PMOTA %.4f\n", s.pmota_mean);
  EXPECT_GE(s.pmota_mean, 0.99);
  EXPECT_EQ(s.totals.id_switches, 0u);
  EXPECT_EQ(s.totals.mismatches, 0u);
}

// The same bar on a scenario seed no parameter was chosen on: three
// boxes or cylinders of random sizes sliding and turning apart.
TEST(Pipeline, ApartScenarioOfAHeldOutSeedScoresAtLeast099) {
  finst::sim::ScenarioConfig sc;
  sc.kind = finst::sim::ScenarioKind::apart;
  sc.seed = 11;
  sc.frames = 60;
  const finst::sim::Scenario scenario(sc);
  finst::IndividuatorConfig config;
  config.method = finst::Method::location_only;
  finst::Individuator<pcl::PointXYZRGBL> individuator(config);
  finst::eval::PmotaAccumulator acc;
  finst::sim::Renderer renderer;
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int k = 0; k < sc.frames; ++k) {
    scenario.render_frame(k, renderer, cloud);
    std::vector<std::uint32_t> truth(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) truth[i] = cloud[i].label;
    acc.add_frame(truth, individuator.process(cloud).labels);
  }
  const auto s = acc.summary();
  std::printf("apart, seed 11: PMOTA %.4f\n", s.pmota_mean);
  EXPECT_GE(s.pmota_mean, 0.99);
  EXPECT_EQ(s.totals.id_switches, 0u);
  EXPECT_EQ(s.totals.mismatches, 0u);
}

// A box pushed against another one (no hand): from frame 16 on they touch
// and the front end sees one segment.
pcl::PointCloud<pcl::PointXYZRGBL> contact_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  const double x = std::min(-0.15 + 0.005 * k, -0.07);
  scene.primitives.push_back(Primitive::box(V3(x, 0.0, 0.03), Eigen::Matrix3d::Identity(), V3(0.06, 0.06, 0.06), 1, {200, 40, 40}));
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.0, 0.04), Eigen::Matrix3d::Identity(),
                                            V3(0.08, 0.10, 0.08), 2, {40, 40, 200}));
  return render(scene, 2000 + static_cast<std::uint64_t>(k), renderer);
}

// Per method, over the 40 contact frames (each rendered once for all of
// them): PMOTA, and in how many frames from 18 on there are two objects.
std::vector<std::pair<double, int>> contact_runs(const std::vector<finst::Method>& methods,
                                                 finst::Segmentation segmentation = finst::Segmentation::euclidean) {
  std::vector<finst::Individuator<pcl::PointXYZRGBL>> individuators;
  for (const finst::Method method : methods) {
    finst::IndividuatorConfig config;
    config.method = method;
    config.front_end.segmentation = segmentation;
    individuators.emplace_back(config);
  }
  std::vector<finst::eval::PmotaAccumulator> acc(methods.size());
  std::vector<std::pair<double, int>> out(methods.size(), {0.0, 0});
  finst::sim::Renderer renderer;
  for (int k = 0; k < 40; ++k) {
    const auto cloud = contact_frame(k, renderer);
    std::vector<std::uint32_t> truth(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) truth[i] = cloud[i].label;
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const finst::FrameResult r = individuators[m].process(cloud);
      if (k >= 18 && r.objects.size() == 2) ++out[m].second;
      acc[m].add_frame(truth, r.labels);
    }
  }
  for (std::size_t m = 0; m < methods.size(); ++m) out[m].first = acc[m].summary().pmota_mean;
  return out;
}

// With the Euclidean front end (the paper's), which merges the two boxes
// while they touch: rectification must split them.
TEST(Pipeline, RectificationSplitsTouchingBoxes) {
  const auto runs = contact_runs({finst::Method::location_only, finst::Method::proposed, finst::Method::feature_only});
  const auto [location, location_two] = runs[0];
  const auto [proposed, proposed_two] = runs[1];
  const auto [feature, feature_two] = runs[2];
  std::printf("contact PMOTA: location %.3f (two objects in %d/22 contact frames), proposed %.3f (%d/22), feature %.3f (%d/22)\n",
              location, location_two, proposed, proposed_two, feature, feature_two);
  // Measured: location 0.789, 3/24 from frame 16; proposed 0.984, 24/24; feature 0.955, 24/24.
  EXPECT_LE(location_two, 3);   // the front end merges them
  EXPECT_GE(proposed_two, 20);  // the graph sees the merge, the features split it
  EXPECT_GE(feature_two, 20);
  EXPECT_GT(proposed, location + 0.1);
  EXPECT_GT(proposed, 0.95);
}

// The convex front end (the pipeline's default) sees the same two touching
// boxes apart by itself: location-only keeps two objects through the contact.
TEST(Pipeline, ConvexFrontEndSeesTouchingBoxesApart) {
  const auto runs = contact_runs({finst::Method::location_only, finst::Method::proposed}, finst::Segmentation::convex);
  const auto [location, two] = runs[0];
  EXPECT_GE(two, 20);
  EXPECT_GT(location, 0.95);
  const auto [proposed, proposed_two] = runs[1];
  EXPECT_GT(proposed, 0.95);
  EXPECT_GE(proposed_two, 20);
}

// A thin pole slides between the camera and a box: while it stands in front
// of the box's middle, the box is seen in two pieces.
pcl::PointCloud<pcl::PointXYZRGBL> occlusion_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.04), Eigen::Matrix3d::Identity(), V3(0.14, 0.06, 0.08), 1, {200, 40, 40}));
  const double x = -0.16 + 0.008 * k;
  scene.primitives.push_back(Primitive::box(V3(x, -0.03, 0.175), Eigen::Matrix3d::Identity(), V3(0.03, 0.015, 0.35), 2, {40, 200, 40}));
  return render(scene, 3000 + static_cast<std::uint64_t>(k), renderer);
}

/// Frames in which the box (label 1) is seen in two pieces, and of those,
/// how many give all its labelled points one track ID.
std::pair<int, int> box_kept_whole(finst::Method method, bool occlusion_join) {
  finst::IndividuatorConfig config;
  config.method = method;
  config.front_end.occlusion.enabled = occlusion_join;
  finst::Individuator<pcl::PointXYZRGBL> individuator(config);
  finst::sim::Renderer renderer;
  int split = 0, whole = 0;
  for (int k = 0; k < 40; ++k) {
    const auto cloud = occlusion_frame(k, renderer);
    const finst::FrameResult r = individuator.process(cloud);
    if (finst::sim::analyse_frame(cloud).pieces[1] < 2) continue;
    ++split;
    std::set<std::uint32_t> ids;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud[i].label == 1 && r.labels[i] != 0) ids.insert(r.labels[i]);
    whole += ids.size() == 1;
  }
  return {split, whole};
}

// A board standing in front of a box hides nearly half of it for ten frames,
// then is gone: the box's segment grows 1.9× from one frame to the next.
pcl::PointCloud<pcl::PointXYZRGBL> uncover_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.12, 0.08, 0.06), 1, {200, 40, 40}));
  if (k < 10)
    scene.primitives.push_back(Primitive::box(V3(-0.035, -0.03, 0.175), Eigen::Matrix3d::Identity(), V3(0.06, 0.015, 0.35), 2, {40, 200, 40}));
  return render(scene, 4000 + static_cast<std::uint64_t>(k), renderer);
}

// The box's track IDs in frames 10–19 (after the board left), and whether
// every frame gave all of its labelled points one ID.
std::pair<std::set<std::uint32_t>, bool> uncovered_box_ids(double max_split_growth, double growth_chroma) {
  finst::IndividuatorConfig config;
  config.rectification.max_split_growth = max_split_growth;
  config.rectification.growth_chroma = growth_chroma;
  finst::Individuator<pcl::PointXYZRGBL> individuator(config);
  finst::sim::Renderer renderer;
  std::set<std::uint32_t> all;
  bool one_per_frame = true;
  std::size_t half = 0, full = 0;
  for (int k = 0; k < 20; ++k) {
    const auto cloud = uncover_frame(k, renderer);
    const finst::FrameResult r = individuator.process(cloud);
    std::set<std::uint32_t> ids;
    std::size_t points = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud[i].label == 1) ++points, ids.insert(r.labels[i]);
    ids.erase(0);
    if (k == 9) half = points;
    if (k == 10) full = points;
    if (k >= 10) {
      all.insert(ids.begin(), ids.end());
      one_per_frame = one_per_frame && ids.size() == 1;
    }
  }
  // The scene does uncover the box at once: it grows past the default limit.
  EXPECT_GT(static_cast<double>(full), finst::RectificationParams{}.max_split_growth * static_cast<double>(half));
  return {all, one_per_frame};
}

TEST(Pipeline, AnUncoveredObjectIsKeptWhole) {
  // The box grew beyond its parent (dKL > max_change_kl) by more than
  // max_split_growth: it is the box seen more, one track.
  const double limit = finst::RectificationParams{}.max_split_growth;
  const auto [ids, whole] = uncovered_box_ids(limit, 0.0);
  EXPECT_TRUE(whole);
  EXPECT_EQ(ids.size(), 1u);
  // Without the growth limit the half-box model explains half of it and the
  // other half becomes a new object — unless growth is read by colour
  // (growth_chroma): the uncovered half has the box's colour, more of it.
  const auto [ids_off, whole_off] = uncovered_box_ids(1e9, 0.0);
  EXPECT_FALSE(whole_off && ids_off.size() == 1);
  const auto [ids_colour, whole_colour] = uncovered_box_ids(1e9, 20.0);
  EXPECT_TRUE(whole_colour);
  EXPECT_EQ(ids_colour.size(), 1u);
}

// An arm (a skin-coloured capsule, label 2) reaching into view from beyond the
// workspace, 3 cm further each frame, over a box (label 1) it never touches.
pcl::PointCloud<pcl::PointXYZRGBL> arm_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(-0.15, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.08, 0.06, 0.06), 1, {40, 40, 200}));
  const V3 tip(0.42 - 0.03 * k, 0.05, 0.12);
  scene.primitives.push_back(Primitive::capsule(tip, V3(0.9, 0.05, 0.35), 0.035, 2, {224, 172, 135}));
  return render(scene, 5000 + static_cast<std::uint64_t>(k), renderer);
}

// The arm's track IDs over the frames, and in how many frames one ID held
// at least 95 % of its labelled points.
std::pair<std::set<std::uint32_t>, int> arm_ids(double growth_chroma) {
  finst::IndividuatorConfig config;
  config.rectification.growth_chroma = growth_chroma;
  finst::Individuator<pcl::PointXYZRGBL> individuator(config);
  finst::sim::Renderer renderer;
  std::set<std::uint32_t> all;
  int whole = 0;
  for (int k = 0; k < 10; ++k) {
    const auto cloud = arm_frame(k, renderer);
    const finst::FrameResult r = individuator.process(cloud);
    std::map<std::uint32_t, std::size_t> count;
    std::size_t labelled = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud[i].label == 2 && r.labels[i] != 0) ++count[r.labels[i]], ++labelled;
    for (const auto& [id, n] : count) all.insert(id);
    const bool one = std::any_of(count.begin(), count.end(), [&](const auto& c) { return c.second >= 0.95 * labelled; });
    whole += one;
  }
  return {all, whole};
}

TEST(Pipeline, AnArmEnteringTheViewStaysOneTrackWithGrowthByColour) {
  // With growth_chroma, what the arm's model does not explain as it reaches
  // in has its colour: more of it, one track in every frame. Without (the
  // paper), the growth is split off as new objects.
  const auto [ids, whole] = arm_ids(20.0);
  EXPECT_EQ(ids.size(), 1u);
  EXPECT_EQ(whole, 10);
  const auto [ids_off, whole_off] = arm_ids(0.0);
  std::printf("arm entering: %zu tracks with growth by colour, %zu without\n", ids.size(), ids_off.size());
  EXPECT_GT(ids_off.size(), 1u);
}

// Per frame of a run over `frame(k, renderer)`, per truth label: the track
// IDs holding at least 20 % of its labelled points. One run per config, side
// by side: each frame is rendered once for all of them.
using IdsPerFrame = std::vector<std::map<std::uint32_t, std::set<std::uint32_t>>>;
template <typename Frame>
std::vector<IdsPerFrame> ids_per_frame(const std::vector<finst::IndividuatorConfig>& configs, Frame&& frame, int frames) {
  std::vector<finst::Individuator<pcl::PointXYZRGBL>> individuators(configs.begin(), configs.end());
  finst::sim::Renderer renderer;
  std::vector<IdsPerFrame> out(configs.size());
  for (int k = 0; k < frames; ++k) {
    const auto cloud = frame(k, renderer);
    for (std::size_t c = 0; c < configs.size(); ++c) {
      const finst::FrameResult r = individuators[c].process(cloud);
      std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> count;
      std::map<std::uint32_t, std::size_t> labelled;
      for (std::size_t i = 0; i < cloud.size(); ++i) ++labelled[cloud[i].label], ++count[cloud[i].label][r.labels[i]];
      auto& ids = out[c].emplace_back();
      for (const auto& [label, of] : count)
        for (const auto& [id, n] : of)
          if (label != 0 && id != 0 && n >= 0.2 * static_cast<double>(labelled[label])) ids[label].insert(id);
    }
  }
  return out;
}
// The IDs of `label` over frames [from, to).
std::set<std::uint32_t> ids_of(const IdsPerFrame& run, std::uint32_t label, int from, int to) {
  std::set<std::uint32_t> all;
  for (int k = from; k < to; ++k) {
    const auto it = run[static_cast<std::size_t>(k)].find(label);
    if (it != run[static_cast<std::size_t>(k)].end()) all.insert(it->second.begin(), it->second.end());
  }
  return all;
}

// A box (label 1) and, from frame 10 to 69, a board (label 2) standing in
// front of it that hides all of it from the camera: 60 frames (2 s) unseen.
pcl::PointCloud<pcl::PointXYZRGBL> hidden_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.10, 0.08, 0.06), 1, {200, 40, 40}));
  if (k >= 10 && k < 70)
    scene.primitives.push_back(Primitive::box(V3(0.0, -0.03, 0.175), Eigen::Matrix3d::Identity(), V3(0.26, 0.015, 0.35), 2, {40, 200, 40}));
  return render(scene, 6000 + static_cast<std::uint64_t>(k), renderer);
}

// The box (label 1) of `frame` shows no point in frames `hidden`; a default
// run gives it one ID over frames 0–9 and the same one over [back, frames),
// a run without recall (the paper) another one there. Returns the default run.
template <typename Frame>
IdsPerFrame expect_back_with_its_id(Frame&& frame, std::initializer_list<int> hidden, int back, int frames) {
  finst::sim::Renderer renderer;
  for (const int k : hidden) EXPECT_EQ(finst::sim::analyse_frame(frame(k, renderer)).visible[1], 0u) << "frame " << k;
  finst::IndividuatorConfig config, off;
  off.rectification.recall_frames = 0;
  const auto runs = ids_per_frame({config, off}, frame, frames);
  const auto& run = runs[0];
  const auto before = ids_of(run, 1, 0, 10);
  EXPECT_EQ(before.size(), 1u);
  EXPECT_EQ(ids_of(run, 1, back, frames), before);
  const auto after_off = ids_of(runs[1], 1, back, frames);
  EXPECT_EQ(after_off.size(), 1u);
  EXPECT_NE(after_off, before);
  return run;
}

TEST(Pipeline, ABoxHiddenForTwoSecondsComesBackWithItsId) {
  ASSERT_GE(finst::RectificationParams{}.recall_frames, 60);
  expect_back_with_its_id(hidden_frame, {10, 40, 69}, 70, 80);
}

// A box (label 1, blue) and a cupped hand (label 2, skin: a hollow-looking
// box over it) that slides in from the right over frames 10–19, covers the
// box whole for frames 20–39 and slides away over frames 40–49.
pcl::PointCloud<pcl::PointXYZRGBL> cupped_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.06, 0.06, 0.06), 1, {40, 40, 200}));
  const double x = k < 10 ? 0.30 : k < 20 ? 0.30 - 0.03 * (k - 9) : k < 40 ? 0.0 : std::min(0.30, 0.03 * (k - 39));
  scene.primitives.push_back(Primitive::box(V3(x, 0.05, 0.05), Eigen::Matrix3d::Identity(), V3(0.12, 0.12, 0.10), 2, {224, 172, 135}));
  return render(scene, 7000 + static_cast<std::uint64_t>(k), renderer);
}

// The box of hidden_frame behind a board that leaves its right end in view
// in frames 10–39: a strip too small to be a segment, a fragment.
pcl::PointCloud<pcl::PointXYZRGBL> glimpsed_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.10, 0.08, 0.06), 1, {200, 40, 40}));
  if (k >= 10 && k < 40)
    scene.primitives.push_back(Primitive::box(V3(-0.048, -0.03, 0.175), Eigen::Matrix3d::Identity(), V3(0.17, 0.015, 0.35), 2, {40, 200, 40}));
  return render(scene, 6100 + static_cast<std::uint64_t>(k), renderer);
}

TEST(Pipeline, AGlimpseOfAHiddenBoxCarriesItsId) {
  finst::IndividuatorConfig off;
  off.rectification.glimpse_mahalanobis = 0;
  finst::Individuator<pcl::PointXYZRGBL> on_run{finst::IndividuatorConfig{}}, off_run{off};
  finst::sim::Renderer renderer;
  std::uint32_t box = 0;
  int glimpsed = 0;
  for (int k = 0; k < 45; ++k) {
    const auto cloud = glimpsed_frame(k, renderer);
    const finst::FrameResult on = on_run.process(cloud), without = off_run.process(cloud);
    std::map<std::uint32_t, std::size_t> ids, ids_off;  // of the box's points
    std::size_t shown = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud[i].label == 1) ++shown, ++ids[on.labels[i]], ++ids_off[without.labels[i]];
    if (k < 10) {  // in view: one ID holds it
      ids.erase(0);
      ASSERT_FALSE(ids.empty()) << "frame " << k;
      const auto most = std::max_element(ids.begin(), ids.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
      box = box ? box : most->first;
      EXPECT_GE(ids[box], shown * 9 / 10) << "frame " << k;
      continue;
    }
    if (k >= 40) {  // uncovered: the box itself again
      EXPECT_GE(ids[box], shown * 9 / 10) << "frame " << k;
      continue;
    }
    ASSERT_GE(shown, 10u) << "frame " << k;
    ASSERT_LT(shown, 600u) << "frame " << k;  // a strip of the box
    // Without glimpses the strip is no object: unlabelled.
    EXPECT_EQ(ids_off[0], shown) << "frame " << k;
    // With them it carries the box's ID, a glimpsed object of the frame.
    EXPECT_GE(ids[box], shown * 8 / 10) << "frame " << k;
    const auto it = std::find_if(on.objects.begin(), on.objects.end(), [&](const finst::TrackedObject& o) { return o.id == box; });
    ASSERT_NE(it, on.objects.end()) << "frame " << k;
    EXPECT_EQ(it->state, finst::ObjectState::glimpsed);
    EXPECT_EQ(std::count(on.occluded.begin(), on.occluded.end(), box), 0);
    glimpsed += it->state == finst::ObjectState::glimpsed;
  }
  EXPECT_EQ(glimpsed, 30);
}

TEST(Pipeline, ABoxTakenIntoTheHandsSegmentUnseenComesOutWithItsId) {
  const auto run = expect_back_with_its_id(cupped_frame, {20, 30, 39}, 50, 60);
  EXPECT_EQ(ids_of(run, 2, 0, 60).size(), 1u);  // and the hand is one track throughout
}

// A long box (label 1, blue) behind a board (label 2, green) that hides all
// of it but its right end in frames 0–9; from frame 10 the board is a pole
// 2.5 cm wide: the box shows whole but for the pole's shadow, in two pieces,
// the left one far from the Gaussian of the end seen before.
pcl::PointCloud<pcl::PointXYZRGBL> pole_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.30, 0.06, 0.06), 1, {40, 40, 200}));
  const double left = k < 10 ? -0.19 : -0.0125, right = k < 10 ? 0.08 : 0.0125;
  scene.primitives.push_back(Primitive::box(V3(0.5 * (left + right), -0.03, 0.175), Eigen::Matrix3d::Identity(),
                                            V3(right - left, 0.015, 0.35), 2, {40, 200, 40}));
  return render(scene, 8000 + static_cast<std::uint64_t>(k), renderer);
}

TEST(Pipeline, APartOfABoxUncoveredBeyondAGapJoinsIt) {
  finst::sim::Renderer renderer;
  for (const int k : {10, 19}) EXPECT_EQ(finst::sim::analyse_frame(pole_frame(k, renderer)).pieces[1], 2) << "frame " << k;
  finst::IndividuatorConfig any, off, table, joined, beside;
  any.rectification.piece_edge_margin = 0;  // pieces join any object, not only one reaching the workspace's edge
  off.rectification.piece_distance = 0;     // the paper: the uncovered piece is a new object
  table.rectification.piece_beside = false;  // only the arm takes pieces
  any.front_end.occlusion.enabled = off.front_end.occlusion.enabled = table.front_end.occlusion.enabled = false;  // two segments
  beside.front_end.occlusion.enabled = false;
  // The defaults: the front end joins the two pieces across the pole.
  const auto runs = ids_per_frame({any, off, table, joined, beside}, pole_frame, 20);
  const auto before = ids_of(runs[0], 1, 0, 10);
  EXPECT_EQ(before.size(), 1u);
  EXPECT_EQ(ids_of(runs[0], 1, 10, 20), before);  // both pieces, one ID
  EXPECT_GT(ids_of(runs[1], 1, 10, 20).size(), 1u);
  // The box lies on the table, far from the workspace's edge: only the arm taking pieces, it takes none.
  EXPECT_GT(ids_of(runs[2], 1, 10, 20).size(), 1u);
  EXPECT_EQ(ids_of(runs[3], 1, 0, 10), before);
  EXPECT_EQ(ids_of(runs[3], 1, 10, 20), before);
  // With piece_beside (the default) the piece, near no arm, joins the box it lies beside.
  EXPECT_EQ(ids_of(runs[4], 1, 0, 10), before);
  EXPECT_EQ(ids_of(runs[4], 1, 10, 20), before);
}

// An arm (label 2, a skin-coloured capsule reaching in from beyond the
// workspace) held still over a box (label 1); from frame 5 its fingertips
// (label 3, skin) show beyond a 2.5 cm gap of lost depth, a segment of their own.
// With `inside`, the arm's far end draws back into the workspace over
// frames 5–10 (the rest of the arm out of view), and the fingertips show
// from frame 12: it came in from the edge, and no longer reaches it.
pcl::PointCloud<pcl::PointXYZRGBL> fingers_frame(int k, finst::sim::Renderer& renderer, bool inside) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(-0.15, 0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.08, 0.06, 0.06), 1, {40, 40, 200}));
  const V3 tip(0.12, 0.05, 0.10), far(0.9, 0.05, 0.35), near(0.37, 0.05, 0.20);  // near: 0.456 m from the workspace's centre at most
  const double back = inside ? std::clamp((k - 4) / 6.0, 0.0, 1.0) : 0.0;
  scene.primitives.push_back(Primitive::capsule(tip, far + back * (near - far), 0.035, 2, {224, 172, 135}));
  if (k >= (inside ? 12 : 5))
    scene.primitives.push_back(Primitive::box(V3(tip.x() - 0.035 - 0.025 - 0.02, 0.05, 0.10), Eigen::Matrix3d::Identity(), V3(0.04, 0.05, 0.03), 3,
                                              {224, 172, 135}));
  return render(scene, 9500 + static_cast<std::uint64_t>(k), renderer);
}

TEST(Pipeline, FingertipsBeyondAGapJoinTheArmReachingIn) {
  finst::IndividuatorConfig defaults, off;
  off.rectification.piece_distance = 0;  // the paper: the fingertips are a new object
  const auto runs = ids_per_frame({defaults, off}, [](int k, finst::sim::Renderer& r) { return fingers_frame(k, r, false); }, 15);
  const auto arm = ids_of(runs[0], 2, 0, 15);
  EXPECT_EQ(arm.size(), 1u);
  EXPECT_EQ(ids_of(runs[0], 3, 5, 15), arm);  // the fingertips carry the arm's ID
  EXPECT_EQ(ids_of(runs[0], 1, 0, 15).size(), 1u);
  EXPECT_NE(ids_of(runs[0], 1, 0, 15), arm);
  // Without the join they are an object of their own: the front end sees them apart.
  const auto arm_off = ids_of(runs[1], 2, 0, 15), tips_off = ids_of(runs[1], 3, 5, 15);
  EXPECT_EQ(arm_off.size(), 1u);
  ASSERT_FALSE(tips_off.empty());
  EXPECT_EQ(tips_off.count(*arm_off.begin()), 0u);
}

TEST(Pipeline, FingertipsJoinTheArmThatCameInFromTheEdgeAndDrewBackInside) {
  // The workspace's centre is where the camera's axis meets the table, (0, 0.05, 0).
  ASSERT_LT((V3(0.37, 0.05, 0.20) - V3(0, 0.05, 0)).norm() + 0.035, 0.5 - finst::RectificationParams{}.piece_edge_margin);
  // The defaults (entry_remembered) and edge_remembered remember that the arm came in.
  finst::IndividuatorConfig defaults, remembered, forgotten;
  remembered.rectification.edge_remembered = true;
  remembered.rectification.entry_remembered = false;
  forgotten.rectification.entry_remembered = false;
  // (piece_beside would join the fingertips to the arm beside them as to any object: off, only the arm takes pieces)
  defaults.rectification.piece_beside = remembered.rectification.piece_beside = forgotten.rectification.piece_beside = false;
  const auto runs = ids_per_frame({defaults, remembered, forgotten}, [](int k, finst::sim::Renderer& r) { return fingers_frame(k, r, true); }, 22);
  for (const int run : {0, 1}) {
    const auto arm = ids_of(runs[static_cast<std::size_t>(run)], 2, 0, 22);
    EXPECT_EQ(arm.size(), 1u) << run;
    EXPECT_EQ(ids_of(runs[static_cast<std::size_t>(run)], 3, 12, 22), arm) << run;
  }
  // Found anew in each frame, the arm no longer reaches the edge when the fingertips show: they are new.
  const auto arm_off = ids_of(runs[2], 2, 0, 22), tips_off = ids_of(runs[2], 3, 12, 22);
  EXPECT_EQ(arm_off.size(), 1u);
  ASSERT_FALSE(tips_off.empty());
  EXPECT_EQ(tips_off.count(*arm_off.begin()), 0u);
}

// Two boxes of one colour stacked flush (one box to any front end: label 1
// below, 2 on it); from frame 10 the top one rises 5 mm a frame, on its own.
pcl::PointCloud<pcl::PointXYZRGBL> lifted_frame(int k, finst::sim::Renderer& renderer) {
  finst::sim::Scene scene;
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.025), Eigen::Matrix3d::Identity(), V3(0.10, 0.08, 0.05), 1, {200, 120, 40}));
  const double lift = 0.005 * std::max(0, k - 9);
  scene.primitives.push_back(Primitive::box(V3(0.0, 0.05, 0.07 + lift), Eigen::Matrix3d::Identity(), V3(0.10, 0.08, 0.04), 2, {200, 120, 40}));
  return render(scene, 9000 + static_cast<std::uint64_t>(k), renderer);
}

TEST(Pipeline, ABoxLiftedSlowlyOffAPileSeenAsOneIsTwoOnceApart) {
  finst::sim::Renderer renderer;
  EXPECT_EQ(finst::sim::analyse_frame(lifted_frame(0, renderer)).contacts.size(), 1u);
  EXPECT_TRUE(finst::sim::analyse_frame(lifted_frame(45, renderer)).contacts.empty());
  finst::IndividuatorConfig config, off;
  // Without the spread test the union of the two changes little from frame
  // to frame (dKL below max_change_kl): the pile's parts stay one object.
  off.rectification.max_fragment_spread = 0;
  const auto runs = ids_per_frame({config, off}, lifted_frame, 50);
  const auto& run = runs[0];
  const auto pile = ids_of(run, 1, 0, 10);
  EXPECT_EQ(pile.size(), 1u);
  EXPECT_EQ(ids_of(run, 2, 0, 10), pile);  // one object while it looks like one
  const auto below = ids_of(run, 1, 45, 50), above = ids_of(run, 2, 45, 50);
  EXPECT_EQ(below.size(), 1u);
  EXPECT_EQ(above.size(), 1u);
  EXPECT_NE(below, above);  // apart by 18 cm: two
  EXPECT_EQ(ids_of(runs[1], 1, 45, 50), ids_of(runs[1], 2, 45, 50));
}

// Without the front end's occlusion join the two pieces are two segments and
// joining them is the rectifier's; with it (the default) the front end sees
// one segment, so that location-only keeps the box whole as well.
TEST(Pipeline, RectificationMergesAnObjectSplitByOcclusion) {
  const auto [split_l, whole_l] = box_kept_whole(finst::Method::location_only, false);
  const auto [split_p, whole_p] = box_kept_whole(finst::Method::proposed, false);
  std::printf("box seen in two pieces in %d frames; one ID for all of it: location %d, proposed %d\n", split_p, whole_l, whole_p);
  ASSERT_EQ(split_l, split_p);
  ASSERT_GE(split_p, 5);  // the scene does split the box
  EXPECT_EQ(whole_l, 0);  // two segments, two IDs
  EXPECT_GE(whole_p, split_p - 1);
  const auto [split_j, whole_j] = box_kept_whole(finst::Method::location_only, true);
  EXPECT_EQ(split_j, split_p);
  EXPECT_EQ(whole_j, split_j);
}

// The tracker's IDs against rectification's continuations (keep_continuations).
TEST(ContinuedIds, TwoObjectsTheTrackerSwappedGetTheirOwnBack) {
  std::vector<std::uint32_t> ids{3, 1, 2};
  const auto changed = finst::keep_continued_ids(ids, {1, 3, 2});
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{1, 3, 2}));
  EXPECT_EQ(changed, (std::vector<std::size_t>{0, 1}));
}

TEST(ContinuedIds, OnlyTwoObjectsHoldingEachOthersContinuedIdsExchangeThem) {
  std::vector<std::uint32_t> ids{7, 2};
  EXPECT_TRUE(finst::keep_continued_ids(ids, {2, 0}).empty());  // the second is new: the tracker's 2 stays its
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{7, 2}));
  EXPECT_TRUE(finst::keep_continued_ids(ids, {2, 5}).empty());  // it continues 5, not the first's 7
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{7, 2}));
  ids = {2, 3, 1};  // a cycle of three is not an exchange of two
  EXPECT_TRUE(finst::keep_continued_ids(ids, {1, 2, 3}).empty());
}

TEST(ContinuedIds, NothingChangesWhereTheHolderContinuesItOrNoOneHoldsIt) {
  std::vector<std::uint32_t> ids{3, 1};
  EXPECT_TRUE(finst::keep_continued_ids(ids, {1, 1}).empty());  // both continue 1: the tracker decides
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{3, 1}));
  ids = {3, 5};
  EXPECT_TRUE(finst::keep_continued_ids(ids, {1, 0}).empty());  // 1 is no object's: the new-track rule's case
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{3, 5}));
  ids = {1, 3};
  EXPECT_TRUE(finst::keep_continued_ids(ids, {1, 3}).empty());
  EXPECT_THROW(finst::keep_continued_ids(ids, {1}), std::invalid_argument);
}

TEST(ContinuedIds, AnObjectSeenWholeTakesItsContinuedIdFromANewOne) {
  // Object 0 continues 4 and is seen whole; the tracker gave it 2 and gave 4
  // to object 1, which is new: they exchange. Not seen whole, or with the
  // holder continuing another object, nothing changes.
  std::vector<std::uint32_t> ids{2, 4, 3};
  const auto changed = finst::keep_continued_ids(ids, {4, 0, 3}, {1, 0, 1});
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{4, 2, 3}));
  EXPECT_EQ(changed, (std::vector<std::size_t>{0, 1}));
  ids = {2, 4, 3};
  EXPECT_TRUE(finst::keep_continued_ids(ids, {4, 0, 3}, {0, 1, 1}).empty());
  EXPECT_TRUE(finst::keep_continued_ids(ids, {4, 0, 3}).empty());  // no flags: as before
  EXPECT_TRUE(finst::keep_continued_ids(ids, {4, 7, 3}, {1, 1, 1}).empty());  // the holder continues 7
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{2, 4, 3}));
  EXPECT_THROW(finst::keep_continued_ids(ids, {4, 0, 3}, {1, 0}), std::invalid_argument);
}

// Random frames against the rule itself: the IDs stay the same set, and no
// two objects are left holding each other's continued IDs; an object's ID
// changes only in such an exchange.
TEST(ContinuedIds, RandomFramesKeepTheirIdsAndLeaveNoExchangeUndone) {
  finst::Rng rng(5);
  struct {
    finst::Rng& rng;
    std::size_t operator()(std::size_t n) { return static_cast<std::size_t>(rng.next() % n); }
  } below{rng};
  std::size_t exchanges = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const std::size_t n = 1 + below(6);
    std::vector<std::uint32_t> ids(n), continued(n, 0);
    std::vector<std::uint32_t> pool{1, 2, 3, 4, 5, 6, 7, 8};
    for (std::size_t k = 0; k < n; ++k) {
      std::swap(pool[k], pool[k + below(pool.size() - k)]);
      ids[k] = pool[k];
    }
    for (auto& c : continued) c = below(3) == 0 ? 0 : static_cast<std::uint32_t>(1 + below(8));
    auto out = ids;
    finst::keep_continued_ids(out, continued);
    auto a = ids, b = out;
    std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
    ASSERT_EQ(a, b);
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t j = 0; j < n; ++j)
        ASSERT_FALSE(j != k && continued[k] == out[j] && continued[j] == out[k] && continued[k] != 0) << "trial " << trial;
      if (out[k] != ids[k]) {  // exchanged with the one that held its continued ID
        ++exchanges;
        ASSERT_EQ(out[k], continued[k]) << "trial " << trial;
      }
    }
  }
  EXPECT_GT(exchanges, 100u);  // the frames drawn hold exchanges
}

TEST(Pipeline, LabelsCoverEveryInputPointAndResetRestarts) {
  finst::Individuator<pcl::PointXYZRGBL> individuator;
  finst::sim::Renderer renderer;
  auto cloud = sliding_frame(0, renderer);
  pcl::PointCloud<pcl::PointXYZRGBL>::ConstPtr ptr(new pcl::PointCloud<pcl::PointXYZRGBL>(cloud));
  const auto first = individuator.process(ptr);
  EXPECT_EQ(first.labels.size(), 640u * 480u);
  for (const auto& o : first.objects) {
    EXPECT_EQ(o.state, finst::ObjectState::new_object);
    for (const int i : o.points) ASSERT_EQ(first.labels[static_cast<std::size_t>(i)], o.id);
  }
  const auto second = individuator.process(ptr);
  for (const auto& o : second.objects) EXPECT_EQ(o.state, finst::ObjectState::tracked);
  individuator.reset();
  const auto again = individuator.process(ptr);
  std::uint32_t smallest = ~0u;
  for (const auto& o : again.objects) smallest = std::min(smallest, o.id);
  EXPECT_EQ(smallest, 1u);
}

TEST(Pipeline, BadInputIsAClearError) {
  finst::Individuator<pcl::PointXYZ> individuator;
  EXPECT_THROW(individuator.process(pcl::PointCloud<pcl::PointXYZ>::ConstPtr()), std::invalid_argument);
  EXPECT_TRUE(individuator.process(pcl::PointCloud<pcl::PointXYZ>()).labels.empty());
  finst::IndividuatorConfig bad;
  bad.tracker.window = 0;
  EXPECT_THROW(finst::Individuator<pcl::PointXYZ>{bad}, std::invalid_argument);
  bad = {};
  bad.front_end.leaf = -1;
  EXPECT_THROW(finst::Individuator<pcl::PointXYZ>{bad}, std::invalid_argument);
}

}  // namespace

#include <thread>

namespace {

// Four streams, each its own Individuator: run in parallel threads, then one
// after another; every label of every frame must be the same.
TEST(Pipeline, ParallelStreamsEqualSequentialRuns) {
  std::vector<std::vector<pcl::PointCloud<pcl::PointXYZRGBL>>> streams(4);
  finst::sim::Renderer renderer;
  for (int s = 0; s < 4; ++s)
    for (int k = 0; k < 12; ++k) streams[static_cast<std::size_t>(s)].push_back(sliding_frame(5 * s + k, renderer));
  const auto run = [&](std::size_t s) {
    finst::Individuator<pcl::PointXYZRGBL> individuator;
    std::vector<std::vector<std::uint32_t>> labels;
    for (const auto& frame : streams[s]) labels.push_back(individuator.process(frame).labels);
    return labels;
  };
  std::vector<std::vector<std::vector<std::uint32_t>>> parallel(4), sequential(4);
  {
    std::vector<std::thread> threads;
    for (std::size_t s = 0; s < 4; ++s) threads.emplace_back([&, s] { parallel[s] = run(s); });
    for (auto& t : threads) t.join();
  }
  for (std::size_t s = 0; s < 4; ++s) sequential[s] = run(s);
  for (std::size_t s = 0; s < 4; ++s) EXPECT_TRUE(parallel[s] == sequential[s]) << "stream " << s;
}

}  // namespace

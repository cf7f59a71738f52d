// Tests of the rectification steps on hand-made voxel scenes whose answer is
// known by construction: the split of a segment by features
// (split_by_feature.hpp), the leftovers it attaches, and fragments
// (fragments.hpp) — found, joined to their segment, vetoed when it hides them.
#include "finst/rectification.hpp"
#include "point_sets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <limits>
#include <numeric>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using namespace finst_test;

struct Point {
  float x, y, z;
};
using Cloud = std::vector<Point>;

// A cloud made of labelled parts: the points of part k are label k.
struct Scene {
  Cloud cloud;
  std::vector<int> label;  // per point
  void add(const Points& pts, int part) {
    for (const auto& p : pts) {
      cloud.push_back(Point{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
      label.push_back(part);
    }
  }
};

// A scene of parts `list`: part k is list[k].
Scene parts(const std::vector<Points>& list) {
  Scene s;
  for (std::size_t k = 0; k < list.size(); ++k) s.add(list[k], static_cast<int>(k));
  return s;
}

// The box's faces `faces` (by default all but the bottom, +z away from the
// camera at the origin: the camera looks along +z, the table is at larger z)
// sampled every 3 mm.
Points box(const V3& centre, const V3& size, std::uint64_t seed, std::vector<int> faces = {0, 1, 2, 3, 4}) {
  finst::Rng rng(seed);
  return box_surface(centre, size, 0.003, rng, std::move(faces));
}

// A frame of `scene` as the front end gives it: the 10 mm voxel grid of all
// points, every voxel an object voxel, and the segments `segments` (lists of
// parts): a segment holds the voxels whose points are mostly of its parts.
finst::FrontEndFrame frame_of(const Scene& scene, const std::vector<std::vector<int>>& segments) {
  finst::FrontEndFrame f;
  std::vector<int> all(scene.cloud.size());
  std::iota(all.begin(), all.end(), 0);
  f.voxels = finst::voxelize(scene.cloud, all, 0.01f);
  const auto members = f.voxels.members();
  std::vector<int> segment_of(f.voxels.size(), -1);
  for (std::size_t v = 0; v < f.voxels.size(); ++v) {
    f.object_voxels.push_back(static_cast<int>(v));
    std::vector<int> votes(segments.size(), 0);
    for (const int i : members[v])
      for (std::size_t s = 0; s < segments.size(); ++s)
        votes[s] += std::count(segments[s].begin(), segments[s].end(), scene.label[static_cast<std::size_t>(i)]) > 0;
    const auto best = std::max_element(votes.begin(), votes.end());
    if (best != votes.end() && *best > 0) segment_of[v] = static_cast<int>(best - votes.begin());
  }
  auto points = f.voxels.points_of_parts([&](std::size_t v) { return segment_of[v]; }, segments.size());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    std::vector<int> voxels;
    for (std::size_t v = 0; v < f.voxels.size(); ++v)
      if (segment_of[v] == static_cast<int>(s)) voxels.push_back(static_cast<int>(v));
    auto g = finst::gaussian_of_voxels(f.voxels, voxels);
    f.segments.push_back(finst::Segment{std::move(voxels), std::move(points[s]), std::move(g)});
  }
  return f;
}

// The voxel centroids of points `pts` (a memory's clear view of an object).
std::vector<Eigen::Vector3f> voxel_centroids(const Points& pts) {
  Cloud c;
  for (const auto& p : pts) c.push_back(Point{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
  std::vector<int> all(c.size());
  std::iota(all.begin(), all.end(), 0);
  return finst::voxelize(c, all, 0.01f).centroids;
}

// Of the points of `individual`, how many are of part `part`.
std::size_t of_part(const finst::Individual& individual, const Scene& scene, int part) {
  return static_cast<std::size_t>(std::count_if(individual.points.begin(), individual.points.end(),
                                                 [&](int i) { return scene.label[static_cast<std::size_t>(i)] == part; }));
}
std::size_t part_size(const Scene& scene, int part) {
  return static_cast<std::size_t>(std::count(scene.label.begin(), scene.label.end(), part));
}

const V3 kSize(0.10, 0.06, 0.04);

TEST(SplitByFeature, TwoTouchingBoxesInOneSegmentGoBackToTheirObjects) {
  // Last frame: two boxes 5 mm apart; now they touch (one moved 5 mm, a
  // frame's motion of a hand-pushed box) and the front end sees one segment.
  const V3 a(0, 0, 1), b_before(0.105, 0, 1), b_now(0.10, 0, 1);
  // The faces they touch with are hidden, then and now.
  const std::vector<int> a_faces = {0, 2, 3, 4}, b_faces = {1, 2, 3, 4};
  Scene scene;
  scene.add(box(a, kSize, 1, a_faces), 0);
  scene.add(box(b_now, kSize, 2, b_faces), 1);
  finst::FrontEndFrame f = frame_of(scene, {{0, 1}});
  finst::FeatureMemory ma, mb;
  ma.observe_clear(voxel_centroids(box(a, kSize, 3, a_faces)));
  mb.observe_clear(voxel_centroids(box(b_before, kSize, 4, b_faces)));
  std::vector<finst::Individual> out;
  const auto given = finst::split_by_feature(scene.cloud, f, f.voxels.voxel_of_points(scene.cloud.size()), f.segments[0].voxels,
                                             f.segments[0].points, {&ma, &mb}, finst::RectificationParams{}, out);
  ASSERT_EQ(given, (std::vector<bool>{true, true}));
  ASSERT_EQ(out.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const auto& o = out[static_cast<std::size_t>(k)];
    EXPECT_EQ(o.rectified, finst::Rectified::split);
    EXPECT_TRUE(std::is_sorted(o.points.begin(), o.points.end()));
    // The voxels along the contact hold points of both: a few percent may go either way.
    EXPECT_GE(of_part(o, scene, k), 0.95 * part_size(scene, k)) << "object " << k;
    EXPECT_GE(of_part(o, scene, k), 0.95 * o.points.size()) << "object " << k;
    EXPECT_TRUE(o.memory.track.has_value());  // the memory moved in, with its fitted model
  }
}

TEST(SplitByFeature, WhatNoModelExplainsIsANewCandidateAndAnAbsentObjectIsOccluded) {
  // A known box, and touching it a larger box nobody has seen; an object
  // remembered 30 cm away is not in view.
  const V3 a(0, 0, 1), c(0.10, 0, 0.99), gone(0.0, 0.30, 1);
  const V3 c_size(0.10, 0.10, 0.06);
  Scene scene;
  scene.add(box(a, kSize, 5), 0);
  scene.add(box(c, c_size, 6), 1);
  finst::FrontEndFrame f = frame_of(scene, {{0, 1}});
  finst::FeatureMemory ma, md;
  ma.observe_clear(voxel_centroids(box(a, kSize, 7)));
  md.observe_clear(voxel_centroids(box(gone, kSize, 8)));
  std::vector<finst::Individual> out;
  const auto given = finst::split_by_feature(scene.cloud, f, f.voxels.voxel_of_points(scene.cloud.size()), f.segments[0].voxels,
                                             f.segments[0].points, {&ma, &md}, finst::RectificationParams{}, out);
  EXPECT_EQ(given, (std::vector<bool>{true, false}));
  EXPECT_TRUE(md.track.has_value());  // kept: the object is occluded, not lost
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].rectified, finst::Rectified::split);
  EXPECT_EQ(out[1].rectified, finst::Rectified::none);  // new
  EXPECT_GE(of_part(out[0], scene, 0), 0.85 * part_size(scene, 0));
  EXPECT_GE(of_part(out[1], scene, 1), 0.85 * part_size(scene, 1));
  EXPECT_GE(of_part(out[1], scene, 1), 0.9 * out[1].points.size());
  EXPECT_FALSE(out[1].memory.clear_points.empty());  // learnt from its voxels
}

// The known box (part 0) at `kKnown` and touching it a larger box nobody has
// seen (part 1), as in the test above.
const V3 kKnown(0, 0, 1);
Scene known_and_unknown_box() {
  Scene scene;
  scene.add(box(kKnown, kSize, 5), 0);
  scene.add(box(V3(0.10, 0, 0.99), V3(0.10, 0.10, 0.06), 6), 1);
  return scene;
}

TEST(SplitByFeature, WhatNoModelExplainsAtTheWorkspaceBoundaryIsMoreOfThePartItTouches) {
  // The scene above, cropped by a sphere whose surface passes through the
  // unknown box's far face (x = 0.15): something reaching in from outside, as
  // an arm entering. With edge_margin it joins the known box's part; without
  // (the default, the paper) it is new.
  const V3& a = kKnown;
  const Scene scene = known_and_unknown_box();
  finst::FrontEndFrame f = frame_of(scene, {{0, 1}});
  f.workspace.centre = Eigen::Vector3f(-0.30f, 0, 0.99f);
  f.workspace.radius = 0.45f;
  for (const double margin : {0.02, 0.0}) {
    finst::FeatureMemory ma;
    ma.observe_clear(voxel_centroids(box(a, kSize, 7)));
    finst::RectificationParams params;
    params.edge_margin = margin;
    std::vector<finst::Individual> out;
    const auto given = finst::split_by_feature(scene.cloud, f, f.voxels.voxel_of_points(scene.cloud.size()),
                                               f.segments[0].voxels, f.segments[0].points, {&ma}, params, out);
    EXPECT_EQ(given, std::vector<bool>{true});
    if (margin > 0) {
      ASSERT_EQ(out.size(), 1u);
      EXPECT_GE(of_part(out[0], scene, 0), 0.95 * part_size(scene, 0));
      EXPECT_GE(of_part(out[0], scene, 1), 0.95 * part_size(scene, 1));
    } else {
      ASSERT_EQ(out.size(), 2u);
      EXPECT_EQ(out[1].rectified, finst::Rectified::none);
      EXPECT_GE(of_part(out[1], scene, 1), 0.85 * part_size(scene, 1));
    }
  }
}

TEST(Workspace, NearBoundaryIsWithinTheMarginOfTheSphereOrTheBoxAndNeverWithoutACentre) {
  finst::Workspace sphere;
  EXPECT_FALSE(sphere.near_boundary(Eigen::Vector3f(0, 0, 0.6f), 0.02f));  // centre not found yet
  sphere.centre = Eigen::Vector3f(0, 0, 1);
  EXPECT_TRUE(sphere.near_boundary(Eigen::Vector3f(0.49f, 0, 1), 0.02f));
  EXPECT_TRUE(sphere.near_boundary(Eigen::Vector3f(0, -0.3f, 1.4f), 0.02f));  // |(0, -0.3, 0.4)| = 0.5
  EXPECT_FALSE(sphere.near_boundary(Eigen::Vector3f(0.47f, 0, 1), 0.02f));
  EXPECT_FALSE(sphere.near_boundary(Eigen::Vector3f(0, 0, 1), 0.02f));
  finst::Workspace box;
  box.box_min = Eigen::Vector3f(-0.2f, -0.2f, 0.5f);
  box.box_max = Eigen::Vector3f(0.2f, 0.2f, 1.5f);
  EXPECT_TRUE(box.near_boundary(Eigen::Vector3f(0.19f, 0, 1), 0.02f));
  EXPECT_TRUE(box.near_boundary(Eigen::Vector3f(0, 0, 0.51f), 0.02f));
  EXPECT_FALSE(box.near_boundary(Eigen::Vector3f(0.17f, 0.17f, 1.47f), 0.02f));
}

// The cloud of `scene` with colour: part k's points of colour `colours[k]`,
// each channel scaled by a shade in [0.4, 1] (as light falling at another
// angle: the chromaticity stays).
struct ColourPoint {
  float x, y, z;
  std::uint8_t r, g, b;
};
std::vector<ColourPoint> coloured(const Scene& scene, const std::vector<Eigen::Vector3f>& colours, std::uint64_t seed) {
  finst::Rng rng(seed);
  std::vector<ColourPoint> out;
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) {
    const Eigen::Vector3f c = colours[static_cast<std::size_t>(scene.label[i])] * static_cast<float>(rng.uniform(0.4, 1.0));
    const auto u8 = [](float v) { return static_cast<std::uint8_t>(std::lround(v)); };
    out.push_back(ColourPoint{scene.cloud[i].x, scene.cloud[i].y, scene.cloud[i].z, u8(c.x()), u8(c.y()), u8(c.z())});
  }
  return out;
}

const Eigen::Vector3f kSkin(224, 172, 135), kRed(200, 40, 40), kBlue(40, 40, 200), kGreen(40, 180, 40);

TEST(ColourSignature, HoldsTheChromaticitiesOfAtLeastItsShareAndIsNearThemWithinTheDistance) {
  // Chromaticity is (r, g, b) / (r + g + b) · 255: shading does not change it, black has none.
  EXPECT_TRUE(finst::chromaticity_of_sum(Eigen::Vector4f(200, 100, 0, 1)).isApprox(Eigen::Vector3f(170, 85, 0)));
  EXPECT_TRUE(finst::chromaticity_of_sum(Eigen::Vector4f(100, 50, 0, 3)).isApprox(Eigen::Vector3f(170, 85, 0)));
  EXPECT_FALSE(finst::chromaticity_of_sum(Eigen::Vector4f(0, 0, 0, 1)).allFinite());
  EXPECT_FALSE(finst::chromaticity_of_sum(Eigen::Vector4f::Zero()).allFinite());
  // 70 points of one colour, 29 of another, 1 of a third: a 2 % share keeps the two.
  const Eigen::Vector3f one(100, 100, 55), two(20, 200, 35), three(200, 20, 35);
  std::vector<Eigen::Vector3f> chromas(70, one);
  chromas.insert(chromas.end(), 29, two);
  chromas.push_back(three);
  chromas.push_back(Eigen::Vector3f::Constant(std::nanf("")));  // skipped
  const auto s = finst::ColourSignature::of(chromas, 0.02);
  EXPECT_EQ(s.size(), 2u);
  EXPECT_TRUE(s.near(one, 0.0));
  EXPECT_TRUE(s.near(two, 0.0));
  EXPECT_FALSE(s.near(three, 100.0));  // (200, 20) is 180 from (20, 200) and 120 from (100, 100) in (r, g)
  EXPECT_TRUE(s.near(three, 130.0));
  // Bins are 8 wide: (100, 100) lies in [96, 104) x [96, 104); (110, 100) is 6 from it.
  EXPECT_TRUE(s.near(Eigen::Vector3f(110, 100, 45), 6.0));
  EXPECT_FALSE(s.near(Eigen::Vector3f(110, 100, 45), 5.9));
  EXPECT_FALSE(s.near(Eigen::Vector3f::Constant(std::nanf("")), 1000.0));
  EXPECT_FALSE(finst::ColourSignature{}.near(one, 1000.0));
  EXPECT_TRUE(finst::ColourSignature::of({}, 0.02).empty());
}

TEST(SplitByFeature, WhatNoModelExplainsIsMoreOfThePartItTouchesWhenOfItsColour) {
  // The known box and the unknown one touching it, one segment (as above).
  // With growth_chroma the unknown one, of the known one's colour however
  // shaded, is more of it (an arm reaching further in); of another colour it
  // is new — and without colour, or with growth_chroma 0 (the paper), new.
  const V3& a = kKnown;
  const Scene scene = known_and_unknown_box();
  const finst::FrontEndFrame f = frame_of(scene, {{0, 1}});
  const auto voxel_of_point = f.voxels.voxel_of_points(scene.cloud.size());
  const auto split = [&](const auto& cloud, double growth_chroma) {
    finst::FeatureMemory ma;
    ma.observe_clear(voxel_centroids(box(a, kSize, 7)));
    finst::RectificationParams params;
    params.growth_chroma = growth_chroma;
    std::vector<finst::Individual> out;
    const auto given = finst::split_by_feature(cloud, f, voxel_of_point, f.segments[0].voxels, f.segments[0].points, {&ma}, params, out);
    EXPECT_EQ(given, std::vector<bool>{true});
    return out;
  };
  const auto same = split(coloured(scene, {kSkin, kSkin}, 1), 20.0);
  ASSERT_EQ(same.size(), 1u);
  EXPECT_GE(of_part(same[0], scene, 0), 0.95 * part_size(scene, 0));
  EXPECT_GE(of_part(same[0], scene, 1), 0.95 * part_size(scene, 1));
  for (const auto& out : {split(coloured(scene, {kSkin, kRed}, 2), 20.0), split(coloured(scene, {kSkin, kSkin}, 3), 0.0),
                          split(scene.cloud, 20.0)}) {
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[1].rectified, finst::Rectified::none);
    EXPECT_GE(of_part(out[1], scene, 1), 0.85 * part_size(scene, 1));
  }
}

// A fresh Rectifier (growth_chroma as given, no fragments) fed `first` as
// one segment in colours `c1`, then `second` with segments `segments` in
// colours `c2`: the individuals of the second frame and what the graph decided.
std::pair<std::vector<finst::Individual>, finst::GraphDecision> second_frame(const Scene& first, const std::vector<Eigen::Vector3f>& c1,
                                                                            const Scene& second, const std::vector<std::vector<int>>& segments,
                                                                            const std::vector<Eigen::Vector3f>& c2, double growth_chroma) {
  finst::RectificationParams params;
  params.growth_chroma = growth_chroma;
  params.join_fragments = false;
  finst::Rectifier rectifier(params);
  finst::FrontEndFrame f1 = frame_of(first, {{0}});
  auto one = rectifier.rectify(coloured(first, c1, 4), f1);
  EXPECT_EQ(one.size(), 1u);
  rectifier.remember(one);
  finst::FrontEndFrame f2 = frame_of(second, segments);
  finst::GraphDecision d;
  auto out = rectifier.rectify(coloured(second, c2, 5), f2, &d);
  return {std::move(out), d};
}

// Frame `first` (segments `s1`, colours `c1`: one per part) and then
// `second` through one Rectifier of `params`; the second frame's
// individuals and what the graph decided there.
std::pair<std::vector<finst::Individual>, finst::GraphDecision> two_frames(const finst::RectificationParams& params, const Scene& first,
                                                                          const std::vector<std::vector<int>>& s1,
                                                                          const std::vector<Eigen::Vector3f>& c1, const Scene& second,
                                                                          const std::vector<std::vector<int>>& s2,
                                                                          const std::vector<Eigen::Vector3f>& c2) {
  finst::Rectifier rectifier(params);
  finst::FrontEndFrame f1 = frame_of(first, s1);
  auto one = rectifier.rectify(coloured(first, c1, 4), f1);
  EXPECT_EQ(one.size(), s1.size());
  for (auto& o : one) o.id = 1 + static_cast<std::uint32_t>(&o - one.data());  // as the tracker gives them
  rectifier.remember(one);
  finst::FrontEndFrame f2 = frame_of(second, s2);
  finst::GraphDecision d;
  auto out = rectifier.rectify(coloured(second, c2, 5), f2, &d);
  return {std::move(out), d};
}

TEST(Rectifier, ABoxOfAnotherColourInAMatchedSegmentIsAnObjectOfItsOwn) {
  // Frame 1: an arm (a long skin-coloured box), one object. Frame 2: a small
  // red box nobody saw before touches its end, one segment with it, matched
  // to the arm alone. The arm's Gaussian barely changes (dKL below
  // max_change_kl), so by location and shape the arm takes the box in — a box
  // grasped by a hand becoming the hand. With growth_chroma the red voxels,
  // of a colour the arm never had, are an object of their own.
  const V3 arm(0, 0, 1), arm_size(0.30, 0.06, 0.06), small(0.17, 0, 1.0), small_size(0.04, 0.04, 0.04);
  Scene first, second;
  first.add(box(arm, arm_size, 11), 0);
  second.add(box(arm, arm_size, 12), 0);
  second.add(box(small, small_size, 13, {1, 2, 3, 4}), 1);
  // The premise: by location and shape the arm did not change.
  EXPECT_LE(finst::kl_divergence(frame_of(second, {{0, 1}}).segments[0].gaussian, frame_of(first, {{0}}).segments[0].gaussian),
            finst::RectificationParams{}.max_change_kl);
  const auto run = [&](double growth_chroma) {
    auto [out, d] = second_frame(first, {kSkin}, second, {{0, 1}}, {kSkin, kRed}, growth_chroma);
    EXPECT_EQ(d.clear, 1);  // matched one-to-one with the arm
    return out;
  };
  const auto with = run(20.0);
  ASSERT_EQ(with.size(), 2u);
  const auto& arm_object = with[0].rectified == finst::Rectified::split ? with[0] : with[1];
  const auto& box_object = with[0].rectified == finst::Rectified::split ? with[1] : with[0];
  EXPECT_EQ(arm_object.rectified, finst::Rectified::split);
  EXPECT_GE(of_part(arm_object, second, 0), 0.95 * part_size(second, 0));
  EXPECT_GE(of_part(arm_object, second, 0), 0.97 * arm_object.points.size());
  EXPECT_EQ(box_object.rectified, finst::Rectified::none);
  EXPECT_GE(of_part(box_object, second, 1), 0.8 * part_size(second, 1));
  // The voxels of the contact hold both, their colour a mix of the two: the box's.
  EXPECT_GE(of_part(box_object, second, 1), 0.85 * box_object.points.size());
  const auto without = run(0.0);
  ASSERT_EQ(without.size(), 1u);  // the arm took the box in
  EXPECT_EQ(of_part(without[0], second, 1), part_size(second, 1));
}

TEST(Rectifier, FingersOfAnotherColourOnAPartOfAnObjectSeenApartAreNotMergedIntoIt) {
  // Frame 1: a long blue box, one object. Frame 2: it is seen as two
  // segments (something cut a 3 cm strip out of view), the ambiguity
  // graph's falsely separated parts of it; on the right one rest skin-coloured
  // fingers (a small box touching its top), in that segment. Merged back
  // by location alone, the fingers become the box's; with growth_chroma their
  // voxels, of no colour the box had, are an object of their own.
  const V3 size(0.30, 0.06, 0.06), half(0.135, 0.06, 0.06);
  Scene first, second;
  first.add(box(V3(0, 0, 1), size, 21), 0);
  second.add(box(V3(-0.0825, 0, 1), half, 22), 0);
  second.add(box(V3(0.0825, 0, 1), half, 23), 1);
  second.add(box(V3(0.09, 0, 0.95), V3(0.06, 0.05, 0.04), 24, {0, 1, 2, 3, 4}), 2);
  const auto run = [&](double growth_chroma) {
    auto [out, d] = second_frame(first, {kBlue}, second, {{0}, {1, 2}}, {kBlue, kBlue, kSkin}, growth_chroma);
    EXPECT_EQ(d.falsely_separated, 1);
    EXPECT_EQ(d.separated_parts, 2);
    return out;
  };
  const auto with = run(20.0);
  ASSERT_EQ(with.size(), 2u);
  const auto& box_object = with[0].rectified == finst::Rectified::merged ? with[0] : with[1];
  const auto& fingers = with[0].rectified == finst::Rectified::merged ? with[1] : with[0];
  EXPECT_EQ(box_object.rectified, finst::Rectified::merged);
  EXPECT_GE(of_part(box_object, second, 0) + of_part(box_object, second, 1), 0.95 * (part_size(second, 0) + part_size(second, 1)));
  EXPECT_LE(of_part(box_object, second, 2), 0.15 * part_size(second, 2));  // the contact voxels hold both
  EXPECT_EQ(fingers.rectified, finst::Rectified::none);
  EXPECT_GE(of_part(fingers, second, 2), 0.85 * part_size(second, 2));
  const auto without = run(0.0);
  ASSERT_EQ(without.size(), 1u);
  EXPECT_EQ(of_part(without[0], second, 2), part_size(second, 2));
}

TEST(Rectifier, PartsOfDistinctColoursOfAnObjectSeenApartAreDistinctObjects) {
  // Frame 1: a box on a box, one segment (the front end saw the pile as
  // one), one object. Frame 2: nothing moved, and the front end sees the two
  // apart: the ambiguity graph's falsely separated parts of that object,
  // whose union is the object unchanged. In two colours they are two objects,
  // the one closer to the object keeping it; in one colour (or with
  // distinct_colour_parts off) one object, merged back as the paper does.
  const V3 low(0, 0, 1), low_size(0.10, 0.08, 0.04), high(0, 0, 0.96), high_size(0.08, 0.06, 0.04);
  const Scene first = parts({box(low, low_size, 31), box(high, high_size, 32)});
  const Scene second = parts({box(low, low_size, 33), box(high, high_size, 34)});
  const auto run = [&](const std::vector<Eigen::Vector3f>& colours, bool distinct) {
    finst::RectificationParams params;
    params.growth_chroma = 20.0;
    params.join_fragments = false;
    params.distinct_colour_parts = distinct;
    finst::Rectifier rectifier(params);
    finst::FrontEndFrame f1 = frame_of(first, {{0, 1}});
    auto one = rectifier.rectify(coloured(first, colours, 4), f1);
    EXPECT_EQ(one.size(), 1u);
    rectifier.remember(one);
    finst::FrontEndFrame f2 = frame_of(second, {{0}, {1}});
    // The premise: the union of the parts is the object unchanged.
    std::vector<int> both = f2.segments[0].voxels;
    both.insert(both.end(), f2.segments[1].voxels.begin(), f2.segments[1].voxels.end());
    EXPECT_LE(finst::kl_divergence(finst::gaussian_of_voxels(f2.voxels, both), one[0].gaussian),
              params.max_change_kl);
    finst::GraphDecision d;
    auto out = rectifier.rectify(coloured(second, colours, 5), f2, &d);
    EXPECT_EQ(d.falsely_separated, 1);
    EXPECT_EQ(d.separated_parts, 2);
    return out;
  };
  const auto two = run({kRed, kBlue}, true);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_NE(two[0].born, two[1].born);  // one continues the object, one is new
  for (const auto& o : two) {
    const int part = of_part(o, second, 0) > of_part(o, second, 1) ? 0 : 1;
    // (the voxels at the contact hold points of both: the segment of most)
    EXPECT_GE(of_part(o, second, part), 0.95 * o.points.size());
    EXPECT_GE(of_part(o, second, part), 0.95 * part_size(second, part));
  }
  // The lower box, the larger part, is closer to the object it was most of.
  const auto& heir = two[0].born ? two[1] : two[0];
  EXPECT_GE(of_part(heir, second, 0), 0.95 * part_size(second, 0));
  const auto merged = run({kRed, kBlue}, false);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].points.size(), second.cloud.size());
  const auto alike = run({kRed, kRed}, true);
  ASSERT_EQ(alike.size(), 1u);
  EXPECT_EQ(alike[0].rectified, finst::Rectified::merged);
}

TEST(Rectifier, AnObjectNoneOfWhoseColoursAFalselyMergedSegmentHoldsIsGivenNoPartOfIt) {
  // Frame 1: a flat blue box lying on a red one, two segments, two objects.
  // Frame 2: the blue box is gone (lifted out of view) and the red one is
  // seen whole, its top uncovered where the blue one lay. By location the
  // ambiguity graph finds both objects in that segment (falsely merged), and
  // the split gives the blue box the top of the red one. With
  // owners_by_colour the segment holds no voxel of the blue box's colour:
  // it is the red box's alone, matched to it, and the blue box is unobserved.
  const V3 low(0, 0, 1), low_size(0.10, 0.08, 0.04), high(0, 0, 0.97), high_size(0.08, 0.06, 0.02);
  Scene first;
  first.add(box(low, low_size, 41, {0, 1, 2, 3}), 0);  // its top hidden under the blue box
  first.add(box(high, high_size, 42), 1);
  const Scene second = parts({box(low, low_size, 43)});
  const auto run = [&](bool by_colour) {
    finst::RectificationParams params;
    params.growth_chroma = 20.0;
    params.join_fragments = false;
    params.recall_frames = 0;
    params.owners_by_colour = by_colour;
    const auto [out, d] = two_frames(params, first, {{0}, {1}}, {kRed, kBlue}, second, {{0}}, {kRed});  // the red box is ID 1
    EXPECT_EQ(d.falsely_merged, 1);  // the premise: by location both are in it
    return out;
  };
  const auto by_location = run(false);
  ASSERT_EQ(by_location.size(), 2u);  // the blue box's ID on red points
  for (const auto& o : by_location) EXPECT_GT(o.points.size(), 0u);
  const auto by_colour = run(true);
  ASSERT_EQ(by_colour.size(), 1u);
  EXPECT_EQ(by_colour[0].id, 1u);
  EXPECT_EQ(by_colour[0].points.size(), second.cloud.size());
}

// `run(rule)`: an object's colours after a frame, with a colour rule on or
// off. Off, they hold `foreign` (a colour of some of its points); on, not,
// and they hold `own`.
template <typename Run>
void expect_colour_kept_out(Run run, const Eigen::Vector3f& foreign, const Eigen::Vector3f& own) {
  const auto chroma = [](const Eigen::Vector3f& c) { return Eigen::Vector3f(c / c.sum() * 255.0f); };
  EXPECT_TRUE(run(false).near(chroma(foreign), 1.0));
  const auto kept = run(true);
  EXPECT_FALSE(kept.near(chroma(foreign), 1.0));
  EXPECT_TRUE(kept.near(chroma(own), 1.0));
}

TEST(Rectifier, AnObjectSeenInPartKeepsTheColoursItHad) {
  // Frame 1: a red box, seen whole, one object. Frame 2: the same box with
  // fewer than half of its points (every face sampled more sparsely: its
  // Gaussian the same, a clear match, as when the hand's shadow thins it
  // out), and along one edge of its front face, among its points, blue ones
  // of no object's colour (a band of something else the front end put in
  // its voxels): a fifth of the segment's points. Refreshed from that view,
  // blue would become a colour of the red box; with colours_from_full_views
  // a view of less than half its largest one keeps the colours it had.
  const V3 centre(0, 0, 1), size(0.10, 0.06, 0.04);
  const Scene first = parts({box(centre, size, 51)});
  Scene second;
  finst::Rng sparse(52);
  second.add(finst_test::box_surface(centre, size, 0.005, sparse, {0, 1, 2, 3, 4}), 0);
  second.add(box(V3(0, 0.02, 0.98), V3(0.10, 0.02, 0.0), 53, {4}), 1);  // on the front face (z = 0.98)
  const auto run = [&](bool from_full_views) {
    finst::RectificationParams params;
    params.growth_chroma = 20.0;
    params.join_fragments = false;
    params.colours_from_full_views = from_full_views;
    const auto [out, d] = two_frames(params, first, {{0}}, {kRed}, second, {{0, 1}}, {kRed, kBlue});
    EXPECT_EQ(d.clear, 1);
    EXPECT_EQ(out.size(), 1u);
    // The premise: a partial view, the strip over colour_share of it.
    EXPECT_LT(out.at(0).points.size(), finst::kFullViewShare * first.cloud.size());
    EXPECT_GT(of_part(out.at(0), second, 1), params.colour_share * out.at(0).points.size());
    return out.at(0).colour;
  };
  expect_colour_kept_out(run, kBlue, kRed);
}

TEST(Rectifier, AColourAnotherObjectOfTheFrameHadDoesNotBecomeAnObjectsOwn) {
  // Frame 1: an arm (skin) and, well apart from it, a red box: two objects.
  // Frame 2: both again, the box seen whole, and on its front face, among
  // its points, skin (fingertips the front end put in its voxels, away from
  // the arm's): a seventh of its segment's points. Refreshed from that view,
  // skin would become a colour of the box; with colours_not_of_others a
  // colour it did not have, that another object of the frame had, is not.
  const V3 arm(-0.25, 0, 1), arm_size(0.20, 0.06, 0.06), centre(0.1, 0, 1), size(0.10, 0.06, 0.04);
  const Scene first = parts({box(arm, arm_size, 61), box(centre, size, 62)});
  Scene second = parts({box(arm, arm_size, 63), box(centre, size, 64)});
  finst::Rng dense(65);  // on the front face (z = 0.98), too few voxels to be an object of their own (min_new_voxels)
  second.add(finst_test::box_surface(V3(0.1, 0.02, 0.98), V3(0.08, 0.015, 0.0), 0.002, dense, {4}), 2);
  const auto run = [&](bool not_of_others) {
    finst::RectificationParams params;
    params.growth_chroma = 20.0;
    params.join_fragments = false;
    params.colours_not_of_others = not_of_others;
    const auto [out, d] = two_frames(params, first, {{0}, {1}}, {kSkin, kRed}, second, {{0}, {1, 2}}, {kSkin, kRed, kSkin});
    EXPECT_EQ(d.clear, 2);
    EXPECT_EQ(out.size(), 2u);
    const auto& box_object = of_part(out.at(0), second, 1) > 0 ? out.at(0) : out.at(1);
    EXPECT_EQ(box_object.rectified, finst::Rectified::none);  // a clear view: its colours refreshed
    // The premise: the skin is the box's, over colour_share of it.
    EXPECT_GT(of_part(box_object, second, 2), params.colour_share * box_object.points.size());
    return box_object.colour;
  };
  expect_colour_kept_out(run, kSkin, kRed);
}

// The first frame of `first` — part 0 an arm (skin), part 1 a red box, each
// a segment — rectified in `workspace` and remembered with IDs 1 (the arm)
// and 2 (the box), as the tracker gives them. Returns how many of the two
// came in from the workspace's edge.
int remember_arm_and_box(finst::Rectifier& rectifier, const Scene& first, const finst::Workspace& workspace, std::uint64_t seed) {
  finst::FrontEndFrame f1 = frame_of(first, {{0}, {1}});
  f1.workspace = workspace;
  auto one = rectifier.rectify(coloured(first, {kSkin, kRed}, seed), f1);
  EXPECT_EQ(one.size(), 2u);
  for (auto& o : one) o.id = of_part(o, first, 0) > 0 ? 1 : 2;
  const auto entered = static_cast<int>(std::count_if(one.begin(), one.end(), [](const auto& o) { return o.entered; }));
  rectifier.remember(one);
  return entered;
}

// The workspace of those scenes: with `at_edge` the arm's left end lies at
// its boundary (the arm came in from outside); else everything lies well inside.
finst::Workspace arm_workspace(bool at_edge) {
  finst::Workspace w;
  w.centre = Eigen::Vector3f(0.1f, 0, 1);
  w.radius = at_edge ? 0.27f : 1.0f;
  return w;
}

TEST(Rectifier, ForeignVoxelsAreTheTouchingObjectsOfTheirColourOrOfAHiddenOneUnlabelled) {
  // Frame 1: an arm (skin) and, apart from it, a small red box: two objects
  // (IDs 1 and 2, as the tracker gives them). Frame 2: the hand holds the
  // box — a sliver of it shows beside the arm's end, fewer voxels than a new
  // object needs (min_new_voxels), in one segment with the arm — and a
  // sliver of a colour no object had (green: a print) lies on the arm's
  // other end. With foreign_voxels the red sliver's points are no part of the
  // arm (unlabelled), nor are two red points among the arm's own; the green
  // one's stay; without it the arm holds both.
  // Nor are they dropped when the red box is in view apart from it, an
  // object of the frame: then the sliver is no view of a hidden object. And
  // when the red box in view touches the sliver, the sliver is the box's,
  // with the red points of the arm's voxels beside it.
  const V3 arm(0, 0, 1), arm_size(0.30, 0.06, 0.06), red_at(0.2, 0, 1.0), red_size(0.04, 0.04, 0.04);
  const Scene first = parts({box(arm, arm_size, 31), box(red_at, red_size, 32)});
  Scene second = parts({box(arm, arm_size, 33),
                        box(V3(0.1625, 0, 1.0), V3(0.025, 0.02, 0.02), 34, {4}),    // the red sliver: its face to the camera
                        box(V3(-0.1625, 0, 1.0), V3(0.025, 0.02, 0.02), 35, {4})});  // the green one
  {  // two red points on the arm's face, in a voxel of its points (the box's edge between fingers)
    const auto off = [](const Point& p) { return std::hypot(p.x - 0.125f, p.y - 0.005f, p.z - 0.97f); };
    const float z = std::min_element(second.cloud.begin(), second.cloud.end(), [&](const Point& a, const Point& b) { return off(a) < off(b); })->z;
    second.add({V3(0.125, 0.005, z), V3(0.127, 0.005, z)}, 1);
  }
  // The second frame with the red box in view, `shift` beyond where it was (its points last).
  const auto with_box = [&](double shift) {
    Scene now = second;
    now.add(box(red_at + V3(shift, 0, 0), red_size, 36), 3);
    return now;
  };
  // With `at_edge` the arm's left end lies at the workspace's boundary (it came in from
  // outside), and edge_remembered is on — or, with `off_arm`, foreign_off_arm instead.
  const auto run = [&](bool drop, bool red_in_view = false, double red_shift = 0.05, bool at_edge = false, bool off_arm = false,
                       bool arm_points = false) {
    finst::RectificationParams params;
    params.join_fragments = false;
    params.foreign_voxels = drop;
    params.edge_remembered = at_edge && !off_arm;
    params.foreign_off_arm = off_arm;
    params.foreign_points_off_arm = arm_points;
    finst::Rectifier rectifier(params);
    const finst::Workspace workspace = arm_workspace(at_edge);
    remember_arm_and_box(rectifier, first, workspace, 4);
    const Scene now = red_in_view ? with_box(red_shift) : second;
    finst::FrontEndFrame f2 = frame_of(now, red_in_view ? std::vector<std::vector<int>>{{0, 1, 2}, {3}} : std::vector<std::vector<int>>{{0, 1, 2}});
    f2.workspace = workspace;
    auto out = rectifier.rectify(coloured(now, {kSkin, kRed, kGreen, kRed}, 5), f2);
    EXPECT_EQ(out.size(), red_in_view ? 2u : 1u);  // the slivers are too small to be objects of their own
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.points.size() > b.points.size(); });
    return out;
  };
  // The premise: each sliver is fewer voxels than a new object needs.
  const finst::FrontEndFrame f = frame_of(second, {{1}, {2}});
  for (const auto& s : f.segments) EXPECT_LT(s.voxels.size(), static_cast<std::size_t>(finst::RectificationParams{}.min_new_voxels));
  // The red points in voxels of red points alone (the contact voxels hold both).
  std::vector<char> red_alone(second.cloud.size(), 0);
  std::size_t alone = 0;
  const finst::FrontEndFrame whole = frame_of(second, {{0, 1, 2}});
  for (const auto& members : whole.voxels.members()) {
    const bool only_red = std::all_of(members.begin(), members.end(), [&](int i) { return second.label[static_cast<std::size_t>(i)] == 1; });
    if (only_red)
      for (const int i : members) red_alone[static_cast<std::size_t>(i)] = 1, ++alone;
  }
  EXPECT_GE(alone, part_size(second, 1) / 2);
  // And two in voxels mostly of the arm's points (of its colour, so not foreign).
  std::size_t among_skin = 0;
  for (const auto& members : whole.voxels.members()) {
    const auto red = std::count_if(members.begin(), members.end(), [&](int i) { return second.label[static_cast<std::size_t>(i)] == 1; });
    const auto skin = std::count_if(members.begin(), members.end(), [&](int i) { return second.label[static_cast<std::size_t>(i)] == 0; });
    if (red > 0 && skin > 3 * red) among_skin += static_cast<std::size_t>(red);
  }
  EXPECT_EQ(among_skin, 2u);
  const auto with = run(true);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_GE(of_part(with[0], second, 0), 0.97 * part_size(second, 0));  // the arm keeps its own points
  EXPECT_TRUE(std::none_of(with[0].points.begin(), with[0].points.end(), [&](int i) { return red_alone[static_cast<std::size_t>(i)] != 0; }));
  EXPECT_EQ(of_part(with[0], second, 1), 0u);  // nor its red points in the contact voxels, mostly skin
  EXPECT_EQ(of_part(with[0], second, 2), part_size(second, 2));
  const auto without = run(false);
  ASSERT_EQ(without.size(), 1u);
  EXPECT_EQ(of_part(without[0], second, 1), part_size(second, 1));
  EXPECT_EQ(of_part(without[0], second, 2), part_size(second, 2));
  const auto in_view = run(true, true);
  ASSERT_EQ(in_view.size(), 2u);
  EXPECT_EQ(of_part(in_view[0], with_box(0.05), 1), part_size(second, 1));  // the arm (the larger) keeps the red sliver
  // With edge_remembered the arm, which came in from the edge, holds none of the red box's
  // points, the box in view apart from it; the green print stays.
  const auto entered = run(true, true, 0.05, true);
  ASSERT_EQ(entered.size(), 2u);
  EXPECT_EQ(of_part(entered[0], with_box(0.05), 1), 0u);
  EXPECT_EQ(of_part(entered[0], with_box(0.05), 2), part_size(second, 2));
  EXPECT_GE(of_part(entered[0], with_box(0.05), 0), 0.97 * part_size(second, 0));
  // With foreign_off_arm the arm that came in from the edge keeps nothing of none of its
  // colours that is of another object's and that object does not take: neither the red
  // sliver, the red box in view apart from it, nor the two red points among its own. The
  // green print, of no object's colours, stays. An arm that never reached the edge keeps
  // them all.
  const auto off_arm = run(true, true, 0.05, true, true);
  ASSERT_EQ(off_arm.size(), 2u);
  EXPECT_EQ(of_part(off_arm[0], with_box(0.05), 1), 0u);
  EXPECT_EQ(of_part(off_arm[0], with_box(0.05), 2), part_size(second, 2));
  EXPECT_GE(of_part(off_arm[0], with_box(0.05), 0), 0.97 * part_size(second, 0));
  const auto off_inside = run(true, true, 0.05, false, true);
  ASSERT_EQ(off_inside.size(), 2u);
  EXPECT_EQ(of_part(off_inside[0], with_box(0.05), 1), part_size(second, 1));
  EXPECT_EQ(of_part(off_inside[0], with_box(0.05), 2), part_size(second, 2));
  const auto touching = run(true, true, -0.005);  // the box from x = 0.175, where the sliver ends
  ASSERT_EQ(touching.size(), 2u);
  // (The box's own points come after the second frame's in the cloud.)
  const auto red_sliver = [&](int i) { return static_cast<std::size_t>(i) < red_alone.size() && red_alone[static_cast<std::size_t>(i)] != 0; };
  EXPECT_TRUE(std::none_of(touching[0].points.begin(), touching[0].points.end(), red_sliver));
  EXPECT_EQ(static_cast<std::size_t>(std::count_if(touching[1].points.begin(), touching[1].points.end(), red_sliver)), alone);
  // Point by point, the red points in the arm's voxels beside the box's are the box's too;
  // the two on the arm's face, far from it, stay the arm's.
  const Scene touching_scene = with_box(-0.005);
  EXPECT_EQ(of_part(touching[0], touching_scene, 1), 2u);
  EXPECT_EQ(of_part(touching[1], touching_scene, 1), part_size(second, 1) - 2);
  // So they do in the arm that came in from the edge with foreign_off_arm alone: it shows
  // no foreign voxel (the sliver is the box's). With foreign_points_off_arm the two, of
  // the box's colours, are unlabelled in the arm's own voxels; the box keeps the rest and
  // the green print stays the arm's.
  const auto arm_off = run(true, true, -0.005, true, true);
  ASSERT_EQ(arm_off.size(), 2u);
  EXPECT_EQ(of_part(arm_off[0], touching_scene, 1), 2u);
  const auto arm_points = run(true, true, -0.005, true, true, true);
  ASSERT_EQ(arm_points.size(), 2u);
  EXPECT_EQ(of_part(arm_points[0], touching_scene, 1), 0u);
  EXPECT_EQ(of_part(arm_points[1], touching_scene, 1), part_size(second, 1) - 2);
  EXPECT_EQ(of_part(arm_points[0], touching_scene, 2), part_size(second, 2));
  EXPECT_GE(of_part(arm_points[0], touching_scene, 0), 0.97 * part_size(second, 0));
}

TEST(Rectifier, AFingertipInABoxSegmentNearTheArmThatCameInIsTheArms) {
  // Frame 1: an arm (skin) whose left end lies at the workspace's boundary
  // (it came in from outside), and apart from it a red box: two objects.
  // Frame 2: a fingertip (skin) rests on the box's left edge, 2.5 cm from the
  // arm's end beyond a gap of lost depth: it touches the box, not the arm,
  // and the front end gives it to the box's segment, matched one-to-one with
  // the box. Fewer voxels than a new object needs, over a tenth of the
  // segment's points (enough to be a colour of it). With the defaults (foreign_to_arm, colours_after_foreign) the
  // fingertip is the arm's and the box stays red. Without foreign_to_arm it
  // stays in the box; refreshing the box's colours first makes skin one of
  // them (it stays); and an arm that never reached the edge takes nothing.
  const V3 arm(0, 0, 1), arm_size(0.30, 0.06, 0.06), red_at(0.21, 0, 1.0), red_size(0.04, 0.04, 0.04);
  const Scene first = parts({box(arm, arm_size, 41), box(red_at, red_size, 42)});
  const Scene second = parts({box(arm, arm_size, 43), box(red_at, red_size, 44), box(V3(0.185, 0, 0.975), V3(0.02, 0.02, 0.01), 45)});
  // The premises: the fingertip is fewer voxels than a new object needs, and
  // more than a tenth of the box's segment.
  const finst::FrontEndFrame tip = frame_of(second, {{2}});
  EXPECT_LT(tip.segments[0].voxels.size(), static_cast<std::size_t>(finst::RectificationParams{}.min_new_voxels));
  EXPECT_GT(10 * part_size(second, 2), part_size(second, 1) + part_size(second, 2));
  const auto run = [&](bool at_edge, bool to_arm, bool after) {
    finst::RectificationParams params;
    params.join_fragments = false;
    params.foreign_to_arm = to_arm;
    params.colours_after_foreign = after;
    finst::Rectifier rectifier(params);
    const finst::Workspace workspace = arm_workspace(at_edge);
    EXPECT_EQ(remember_arm_and_box(rectifier, first, workspace, 6), at_edge ? 1 : 0);
    finst::FrontEndFrame f2 = frame_of(second, {{0}, {1, 2}});
    f2.workspace = workspace;
    finst::GraphDecision d;
    auto out = rectifier.rectify(coloured(second, {kSkin, kRed, kSkin}, 7), f2, &d);
    EXPECT_EQ(d.clear, 2);
    EXPECT_EQ(out.size(), 2u);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });  // the arm, then the box
    return out;
  };
  const auto with = run(true, true, true);
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(of_part(with[0], second, 0), part_size(second, 0));
  EXPECT_GE(of_part(with[0], second, 2), 0.9 * part_size(second, 2));  // (the voxels at the box's edge hold both)
  EXPECT_EQ(of_part(with[1], second, 1), part_size(second, 1));
  EXPECT_FALSE(with[1].colour.near(finst::chromaticity_of_sum(Eigen::Vector4f(kSkin.x(), kSkin.y(), kSkin.z(), 1)), 20.0));
  for (const auto& [at_edge, to_arm, after] : {std::tuple{true, false, true}, {true, true, false}, {false, true, true}}) {
    const auto out = run(at_edge, to_arm, after);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(of_part(out[1], second, 2), part_size(second, 2)) << at_edge << to_arm << after;
    EXPECT_EQ(of_part(out[0], second, 2), 0u);
  }
}

TEST(Rectifier, AVoxelTheArmTakesBringsNoPointOfAnotherObjectsColours) {
  // Frame 1: an arm (skin) whose left end lies at the workspace's boundary,
  // and apart from it a red box: two objects. Frame 2: the hand has reached
  // the box; its fingertip (skin) rests on the box's left edge and touches
  // the arm's end, and the front end gives it to the box's segment. Two red
  // points of the box's edge lie in a fingertip voxel, mostly skin. The
  // fingertip's voxels go to the arm (they touch it and are of its colours);
  // with foreign_points_off_arm the two red points do not go with them but
  // are unlabelled: by SPEC §7 one point of a box on the arm's track, the box
  // without a track of its own, makes the arm's points the box's false
  // positives. Without it the arm holds them. The box keeps its other points.
  const V3 red_at(0.21, 0, 1.0), red_size(0.04, 0.04, 0.04), tip_at(0.185, 0, 0.975);
  const Scene first = parts({box(V3(0, 0, 1), V3(0.30, 0.06, 0.06), 61), box(red_at, red_size, 62)});
  Scene second = parts({box(V3(0.0125, 0, 1), V3(0.325, 0.06, 0.06), 63), box(red_at, red_size, 64), box(tip_at, V3(0.02, 0.02, 0.01), 65)});
  second.add({V3(0.184, 0.001, 0.9701), V3(0.186, -0.001, 0.9701)}, 1);  // on the fingertip's face
  const finst::FrontEndFrame whole = frame_of(second, {{0, 1, 2}});
  const std::size_t red_among_skin = [&] {  // the premise: the two are in a voxel mostly of the fingertip's points
    std::size_t red = 0;
    for (const auto& members : whole.voxels.members()) {
      const auto of = [&](int part) { return std::count_if(members.begin(), members.end(), [&](int i) { return second.label[static_cast<std::size_t>(i)] == part; }); };
      if (of(1) > 0 && of(2) > 3 * of(1) && of(0) == 0) red += static_cast<std::size_t>(of(1));
    }
    return red;
  }();
  EXPECT_GE(red_among_skin, 2u);
  const auto run = [&](bool arm_points) {
    finst::RectificationParams params;
    params.join_fragments = false;
    params.foreign_points_off_arm = arm_points;
    finst::Rectifier rectifier(params);
    const finst::Workspace workspace = arm_workspace(true);
    EXPECT_EQ(remember_arm_and_box(rectifier, first, workspace, 10), 1);
    finst::FrontEndFrame f2 = frame_of(second, {{0}, {1, 2}});
    f2.workspace = workspace;
    auto out = rectifier.rectify(coloured(second, {kSkin, kRed, kSkin}, 11), f2);
    EXPECT_EQ(out.size(), 2u);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });  // the arm, then the box
    return out;
  };
  const auto with = run(true);
  ASSERT_EQ(with.size(), 2u);
  EXPECT_GE(of_part(with[0], second, 2), 0.9 * part_size(second, 2));  // the fingertip is the arm's
  EXPECT_EQ(of_part(with[0], second, 1), 0u);
  EXPECT_GE(of_part(with[1], second, 1), part_size(second, 1) - red_among_skin);
  const auto without = run(false);
  ASSERT_EQ(without.size(), 2u);
  EXPECT_GE(of_part(without[0], second, 2), 0.9 * part_size(second, 2));
  EXPECT_GE(of_part(without[0], second, 1), 2u);
}

TEST(Rectifier, APieceNearNoArmJoinsTheObjectOfItsColoursBesideItAndOneNearTheArmStaysNew) {
  // Frame 1: an arm (skin) and, 8 cm beyond its right end, a red box: two
  // objects. Frame 2: a red piece nobody saw before lies between them, 2.5 cm
  // from each (a segment of its own, born). Where the arm came in from the
  // workspace's edge the piece is near the arm — a box in the hand — and
  // stays new; where the arm did not, piece_beside joins it to the red box
  // beside it, and without piece_beside it stays new.
  const V3 arm(0, 0, 1), arm_size(0.30, 0.06, 0.06), red_at(0.25, 0, 1.0), red_size(0.04, 0.04, 0.04);
  const Scene first = parts({box(arm, arm_size, 51), box(red_at, red_size, 52)});
  const Scene second = parts({box(arm, arm_size, 53), box(red_at, red_size, 54), box(V3(0.19, 0, 1.0), V3(0.03, 0.03, 0.03), 55)});
  const auto run = [&](bool at_edge, bool beside) {
    finst::RectificationParams params;
    params.join_fragments = false;
    params.piece_beside = beside;
    finst::Rectifier rectifier(params);
    const finst::Workspace workspace = arm_workspace(at_edge);
    EXPECT_EQ(remember_arm_and_box(rectifier, first, workspace, 8), at_edge ? 1 : 0);
    finst::FrontEndFrame f2 = frame_of(second, {{0}, {1}, {2}});
    f2.workspace = workspace;
    finst::GraphDecision d;
    auto out = rectifier.rectify(coloured(second, {kSkin, kRed, kRed}, 9), f2, &d);
    EXPECT_EQ(d.clear, 2);  // the premise: the piece is no part of either by location
    EXPECT_EQ(d.new_objects, 1);
    return out;
  };
  const auto joined = run(false, true);
  ASSERT_EQ(joined.size(), 2u);
  const auto& box_object = joined[0].id == 2 ? joined[0] : joined[1];
  EXPECT_EQ(box_object.id, 2u);
  EXPECT_EQ(of_part(box_object, second, 2), part_size(second, 2));
  EXPECT_EQ(box_object.rectified, finst::Rectified::merged);
  for (const auto& [at_edge, beside] : {std::pair{true, true}, {false, false}}) {
    const auto out = run(at_edge, beside);
    ASSERT_EQ(out.size(), 3u) << at_edge << beside;
    const auto piece = std::find_if(out.begin(), out.end(), [](const auto& o) { return o.born; });
    ASSERT_NE(piece, out.end());
    EXPECT_EQ(of_part(*piece, second, 2), part_size(second, 2));
  }
}

TEST(Rectifier, APieceKeptApartForTheArmNearItIsTheObjectsWhenTheyAreOneSegmentSoonAfter) {
  // The scene of the test before, with the arm come in from the edge: in
  // frame 2 the red piece between them is born, kept apart from the red box
  // beside it only because the arm is near. Frame 3: the piece and the box
  // are one segment (more of the box's top uncovered), which the graph finds
  // falsely merged of the two. With held_piece_frames the piece, born within
  // that many frames as a piece of the box, is no part of it: the segment is
  // the box's, whole. Without, the split gives the piece its share.
  const V3 arm(0, 0, 1), arm_size(0.30, 0.06, 0.06), red_at(0.25, 0, 1.0), red_size(0.04, 0.04, 0.04), piece_at(0.19, 0, 1.0);
  const Scene first = parts({box(arm, arm_size, 51), box(red_at, red_size, 52)});
  const Scene second = parts({box(arm, arm_size, 53), box(red_at, red_size, 54), box(piece_at, V3(0.03, 0.03, 0.03), 55)});
  const Scene third = parts({box(arm, arm_size, 56), box(red_at, red_size, 57), box(piece_at, V3(0.03, 0.03, 0.03), 58)});
  const auto run = [&](int held_piece_frames) {
    finst::RectificationParams params;
    params.join_fragments = false;
    params.held_piece_frames = held_piece_frames;
    finst::Rectifier rectifier(params);
    const finst::Workspace workspace = arm_workspace(true);
    EXPECT_EQ(remember_arm_and_box(rectifier, first, workspace, 8), 1);
    finst::FrontEndFrame f2 = frame_of(second, {{0}, {1}, {2}});
    f2.workspace = workspace;
    auto two = rectifier.rectify(coloured(second, {kSkin, kRed, kRed}, 9), f2);
    EXPECT_EQ(two.size(), 3u);  // the piece is born (the test before)
    for (auto& o : two)
      if (o.born) o.id = 3;
    rectifier.remember(two);
    finst::FrontEndFrame f3 = frame_of(third, {{0}, {1, 2}});
    f3.workspace = workspace;
    finst::GraphDecision d;
    auto out = rectifier.rectify(coloured(third, {kSkin, kRed, kRed}, 10), f3, &d);
    EXPECT_EQ(d.falsely_merged, 1);  // the premise: by location both are in the segment
    return out;
  };
  const auto held = run(30);
  ASSERT_EQ(held.size(), 2u);
  const auto& box_object = held[0].id == 2 ? held[0] : held[1];
  EXPECT_EQ(box_object.id, 2u);
  EXPECT_EQ(of_part(box_object, third, 1) + of_part(box_object, third, 2), part_size(third, 1) + part_size(third, 2));
  const auto split = run(0);
  ASSERT_EQ(split.size(), 3u);
  EXPECT_TRUE(std::any_of(split.begin(), split.end(), [](const auto& o) { return o.id == 3 && !o.points.empty(); }));
}

TEST(SplitByFeature, LeftoverVoxelsJoinTheNearestPartWithinTheTolerance) {
  // Voxels in a row along x, 1 cm apart where they touch: part 0 at x = 0,
  // part 1 at 7 cm; unlabelled at 1, 2, 3 cm (a chain to part 0), 6 cm (beside
  // part 1) and 11 cm (4 cm from anything). Tolerance 1.5 cm: a chain joins
  // one voxel per pass, as joins take effect after the pass.
  Cloud cloud;
  for (const int x : {0, 1, 2, 3, 6, 7, 11}) cloud.push_back(Point{0.01f * x + 0.005f, 0.005f, 1.005f});
  std::vector<int> all(cloud.size());
  std::iota(all.begin(), all.end(), 0);
  const finst::VoxelGrid g = finst::voxelize(cloud, all, 0.01f);
  ASSERT_EQ(g.size(), cloud.size());  // one voxel each, in x order
  std::vector<int> part(g.size(), -1);
  part[0] = 0;
  part[5] = 1;
  std::vector<std::vector<Eigen::Vector3f>> pts(2);
  std::size_t passes = 0;
  while (finst::detail::attach_leftovers(g, all, 0.015f, part, pts, 2) > 0) ++passes;
  EXPECT_EQ(part, (std::vector<int>{0, 0, 0, 0, 1, 1, -1}));
  EXPECT_EQ(passes, 3u);
  EXPECT_EQ(pts[0].size(), 3u);
  EXPECT_EQ(pts[1].size(), 1u);
  // A part number at or past `parts` (a new candidate's) attracts nothing.
  std::vector<int> only_new(g.size(), -1);
  only_new[0] = 2;
  EXPECT_EQ(finst::detail::attach_leftovers(g, all, 0.015f, only_new, pts, 2), 0u);
}

// A board (a segment) and beside or under it a small patch (a fragment), the
// previous object being the two together.
struct FragmentScene {
  Scene scene;
  finst::FrontEndFrame f;
  finst::Gaussian<double, 3> whole{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()};
};
FragmentScene fragment_scene(const V3& patch_centre) {
  FragmentScene s;
  finst::Rng rng(11);
  s.scene.add(box_surface(V3(0, 0, 0.9), V3(0.08, 0.08, 0.0), 0.003, rng, {4}), 0);  // an 8 cm board facing the camera
  s.scene.add(box_surface(patch_centre, V3(0.03, 0.03, 0.0), 0.003, rng, {4}), 1);  // a 3 cm patch: 9-16 voxels
  s.f = frame_of(s.scene, {{0}});
  s.whole = finst::detail::voxel_gaussian(s.f.voxels.centroids, 0.01f);
  return s;
}

TEST(Fragments, APatchTooSmallToBeASegmentIsAFragmentWithItsVoxelsAndPoints) {
  FragmentScene s = fragment_scene(V3(0.08, 0, 0.9));  // 2.5 cm beyond the board's edge: apart at 2 cm
  const auto fragments = finst::fragments_of(s.f);
  ASSERT_EQ(fragments.size(), 1u);
  std::vector<int> patch;
  for (std::size_t i = 0; i < s.scene.label.size(); ++i)
    if (s.scene.label[i] == 1) patch.push_back(static_cast<int>(i));
  EXPECT_EQ(fragments[0].points, patch);
  EXPECT_LT(fragments[0].voxels.size(), s.f.clustering.min_size);
  // A frame with no loose voxels has none.
  s.f.segments[0].voxels = s.f.object_voxels;
  EXPECT_TRUE(finst::fragments_of(s.f).empty());
}

TEST(Fragments, AFragmentOfAnObjectSeenInASegmentJoinsIt) {
  FragmentScene s = fragment_scene(V3(0.08, 0, 0.9));
  const auto fragments = finst::fragments_of(s.f);
  ASSERT_EQ(fragments.size(), 1u);
  finst::Ambiguity a = finst::ambiguity_test<double>({s.whole}, {s.f.segments[0].gaussian, fragments[0].gaussian}, finst::AmbiguityParams{});
  ASSERT_EQ(a.separated[0].size(), 2u);  // the object seen as the board and the patch
  const auto joins = finst::join_fragments(s.f, fragments, Eigen::Vector3f::Zero(), a);
  EXPECT_EQ(joins, std::vector<int>{0});
  EXPECT_EQ(s.f.segments[0].points.size(), s.scene.cloud.size());
  EXPECT_TRUE(std::is_sorted(s.f.segments[0].points.begin(), s.f.segments[0].points.end()));
  EXPECT_EQ(s.f.segments[0].voxels.size(), s.f.voxels.size());
  EXPECT_NEAR((s.f.segments[0].gaussian.mean() - s.whole.mean()).norm(), 0.0, 1e-9);  // refitted on the union
  EXPECT_EQ(a.candidates[0].kind, finst::CandidateKind::matched);  // now the object's one view
}

TEST(Fragments, AFragmentItsSegmentHidesDoesNotJoin) {
  // The patch 5 cm behind the board's middle, seen from the camera at the
  // origin through it: a hole in the board, not the board.
  FragmentScene s = fragment_scene(V3(0.0, 0.0, 0.95));
  const auto fragments = finst::fragments_of(s.f);
  ASSERT_EQ(fragments.size(), 1u);
  finst::Ambiguity a = finst::ambiguity_test<double>({s.whole}, {s.f.segments[0].gaussian, fragments[0].gaussian}, finst::AmbiguityParams{});
  finst::Ambiguity unvetoed = a;
  ASSERT_EQ(finst::fold_fragments(unvetoed, 1), std::vector<int>{0});  // the graph alone would join it
  const std::size_t before = s.f.segments[0].points.size();
  EXPECT_EQ(finst::join_fragments(s.f, fragments, Eigen::Vector3f::Zero(), a), std::vector<int>{-1});
  EXPECT_EQ(s.f.segments[0].points.size(), before);
  // Seen from beside (the eye moved to the board's plane), the board hides nothing.
  FragmentScene t = fragment_scene(V3(0.0, 0.0, 0.95));
  const auto t_fragments = finst::fragments_of(t.f);
  ASSERT_EQ(t_fragments.size(), 1u);
  finst::Ambiguity b = finst::ambiguity_test<double>({t.whole}, {t.f.segments[0].gaussian, t_fragments[0].gaussian}, finst::AmbiguityParams{});
  EXPECT_EQ(finst::join_fragments(t.f, t_fragments, Eigen::Vector3f(1.0f, 0.0f, 0.9f), b), std::vector<int>{0});
}

}  // namespace

// The full view an object is remembered with: a view holding at least
// kFullViewShare of the full view's points replaces it, a smaller one (the
// hand over the object) does not; the unseen are kept for `keep` frames.
TEST(SightDepths, APointIsFreeSpaceHiddenOrAtTheSurfaceSeenAlongItsLineOfSight) {
  // What the sensor at the origin sees: a wall at z = 1 m, x and y within
  // ±0.2 m, every 5 mm. Along the line of sight to a point in front of the
  // wall it sees past the point (free space); to a point behind it, the
  // wall in front; to a point on it, the wall itself; where nothing was
  // seen, nothing is known.
  std::vector<Eigen::Vector3f> wall;
  for (int i = -40; i <= 40; ++i)
    for (int j = -40; j <= 40; ++j) wall.emplace_back(0.005f * static_cast<float>(i), 0.005f * static_cast<float>(j), 1.0f);
  const Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  const finst::SightDepths seen(wall, eye, Eigen::Vector3f(0, 0, 1), 0.01f);
  EXPECT_EQ(seen.sight(Eigen::Vector3f(0.02f, -0.03f, 0.5f), 0.02f), finst::Sight::beyond);
  EXPECT_EQ(seen.sight(Eigen::Vector3f(0.02f, -0.03f, 1.5f), 0.02f), finst::Sight::in_front);
  EXPECT_EQ(seen.sight(Eigen::Vector3f(0.1f, 0.1f, 1.01f), 0.02f), finst::Sight::at);
  // Within the margin of the wall's distance along the ray, not its z.
  const Eigen::Vector3f on_ray = Eigen::Vector3f(0.15f, 0.15f, 1.0f).normalized() * (Eigen::Vector3f(0.15f, 0.15f, 1.0f).norm() + 0.03f);
  EXPECT_EQ(seen.sight(on_ray, 0.02f), finst::Sight::in_front);
  EXPECT_EQ(seen.sight(Eigen::Vector3f(1.0f, 1.0f, 1.0f), 0.02f), finst::Sight::unknown);   // beside the wall
  EXPECT_EQ(seen.sight(Eigen::Vector3f(0.0f, 0.0f, -1.0f), 0.02f), finst::Sight::unknown);  // behind the sensor
  // Degenerate set-ups know nothing, and do not fail.
  EXPECT_EQ(finst::SightDepths({}, eye, Eigen::Vector3f(0, 0, 1), 0.01f).sight(Eigen::Vector3f(0, 0, 1), 0.02f), finst::Sight::unknown);
  EXPECT_EQ(finst::SightDepths(wall, eye, eye, 0.01f).sight(Eigen::Vector3f(0, 0, 1), 0.02f), finst::Sight::unknown);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(seen.sight(Eigen::Vector3f(nan, 0, 1), 0.02f), finst::Sight::unknown);
  // Points spread over a huge angle take coarser bins, not unbounded memory.
  std::vector<Eigen::Vector3f> wide = wall;
  wide.emplace_back(1000.0f, 1000.0f, 1e-3f);
  EXPECT_EQ(finst::SightDepths(wide, eye, Eigen::Vector3f(0, 0, 1), 0.01f).sight(Eigen::Vector3f(0, 0, 0.5f), 0.02f), finst::Sight::beyond);
}

// Frames through one Rectifier of `params`, each a scene and its segments
// (lists of parts), the individuals numbered as a tracker would (one that
// continues an object keeps its ID, a new one takes the next); the last
// frame's individuals and what the graph decided in each frame.
std::pair<std::vector<finst::Individual>, std::vector<finst::GraphDecision>> frames_through(
    const finst::RectificationParams& params, const std::vector<std::pair<Scene, std::vector<std::vector<int>>>>& frames) {
  finst::Rectifier rectifier(params);
  std::uint32_t next_id = 1;
  std::vector<finst::Individual> out;
  std::vector<finst::GraphDecision> decisions;
  for (const auto& [scene, segments] : frames) {
    finst::FrontEndFrame f = frame_of(scene, segments);
    f.workspace.centre = Eigen::Vector3f(0, 0, 1);
    decisions.emplace_back();
    out = rectifier.rectify(scene.cloud, f, &decisions.back());
    for (auto& o : out)
      if (o.id == 0) o.id = next_id++;
    auto kept = out;
    rectifier.remember(kept);
  }
  return {std::move(out), std::move(decisions)};
}

TEST(Rectifier, AnObjectHiddenAndSeenAgainInTwoPiecesAtItsPlaceIsOneObjectWithItsID) {
  // Boxes A (ID 1) and B (ID 2), seen from above, 20 cm apart, for 31
  // frames (B is older than unobserved_min_age). For 10 frames a board in
  // front hides B (B unseen: its place has the board in front, so it is no
  // parent). Then the board is gone and a pole in front of B's middle cuts
  // it into two segments: B's place is seen again, B is a parent of the
  // graph, and its two pieces are one object, B. The paper's graph (the
  // last frame's objects only) has no B: the pieces are new, and recall
  // can give B's ID to one of them only.
  const V3 a_at(-0.1, 0, 1), b_at(0.1, 0, 1), size(0.10, 0.06, 0.04);
  const auto top = [&](const V3& centre, std::uint64_t seed) { return box(centre, size, seed, {4}); };
  Points left, right;  // B's top but for the 2 cm behind the pole
  for (const auto& p : top(b_at, 3))
    if (std::abs(p.x() - b_at.x()) > 0.01) (p.x() < b_at.x() ? left : right).push_back(p);
  const Scene both = parts({top(a_at, 1), top(b_at, 2)});
  const Scene hidden = parts({top(a_at, 1), box(V3(0.1, 0, 0.9), V3(0.14, 0.10, 0.004), 4, {4})});
  const Scene cut = parts({top(a_at, 1), left, right, box(V3(0.1, 0, 0.9), V3(0.02, 0.10, 0.004), 5, {4})});
  std::vector<std::pair<Scene, std::vector<std::vector<int>>>> frames(31, {both, {{0}, {1}}});
  for (int k = 0; k < 10; ++k) frames.push_back({hidden, {{0}, {1}}});
  frames.push_back({cut, {{0}, {1}, {2}, {3}}});
  const auto run = [&](int keep) {
    finst::RectificationParams params;
    params.growth_chroma = 0;  // by location alone
    params.join_fragments = false;
    params.keep_unobserved = keep;
    return frames_through(params, frames);
  };
  const std::size_t b_points = part_size(cut, 1) + part_size(cut, 2);
  {
    const auto [out, decisions] = run(60);
    EXPECT_EQ(decisions[31].previous_objects, 2);  // A and B: the board is not B
    EXPECT_EQ(decisions[32].previous_objects, 2);  // A and the board: B hidden behind it
    EXPECT_EQ(decisions.back().previous_objects, 3);  // B's place seen again
    EXPECT_EQ(decisions.back().falsely_separated, 1);
    const auto b = std::find_if(out.begin(), out.end(), [](const finst::Individual& o) { return o.id == 2; });
    ASSERT_NE(b, out.end());
    EXPECT_EQ(b->points.size(), b_points);
    EXPECT_EQ(b->rectified, finst::Rectified::merged);
  }
  {
    const auto [out, decisions] = run(0);
    EXPECT_EQ(decisions.back().previous_objects, 2);
    for (const auto& o : out) EXPECT_TRUE(of_part(o, cut, 1) == 0 || of_part(o, cut, 2) == 0);  // no object holds both pieces
  }
}

TEST(ObjectMemory, TheLargestViewDoesNotShrinkWithAnObjectCoveredALittleMoreEveryFrame) {
  // An object seen with 100 points, then 5 % fewer every frame (a hand
  // closing over it): each view holds more than kFullViewShare of the one
  // before, so the full view walks down with it; the largest view stays at
  // 100 until a larger view comes, or until it is kLargestViewRule.max_age
  // frames old.
  const auto individual = [](std::size_t points, const finst::ObjectMemory& from) {
    finst::Individual o{finst::Gaussian<double, 3>(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()), std::vector<int>(points, 0),
                        finst::Rectified::none, {}, {}};
    if (!from.empty()) finst::continue_object(o, from.objects().front());
    return o;
  };
  finst::ObjectMemory memory;
  double points = 100;
  for (int k = 0; k < 20; ++k, points *= 0.95) {
    std::vector<finst::Individual> frame{individual(static_cast<std::size_t>(points), memory)};
    memory.remember(frame, 2);
  }
  const auto& o = memory.objects().front();
  EXPECT_LT(o.full.points, 40u);  // 100 · 0.95^19 ≈ 38
  EXPECT_EQ(o.full.points, o.points);
  EXPECT_EQ(o.largest.points, 100u);
  EXPECT_EQ(o.largest.age, 19);
  std::vector<finst::Individual> frame{individual(101, memory)};
  memory.remember(frame, 2);
  EXPECT_EQ(memory.objects().front().largest.points, 101u);
  EXPECT_EQ(memory.objects().front().largest.age, 0);
  for (int k = 0; k < finst::kLargestViewRule.max_age; ++k) {
    frame = {individual(30, memory)};
    memory.remember(frame, 2);
  }
  EXPECT_EQ(memory.objects().front().largest.points, 101u);
  frame = {individual(30, memory)};
  memory.remember(frame, 2);
  EXPECT_EQ(memory.objects().front().largest.points, 30u);  // too old: this view replaced it
}

TEST(ObjectMemory, KeepsTheFullViewThroughPartialViewsAndForgetsAfterKeepFrames) {
  const auto individual = [](std::size_t points, double spread, const finst::ObjectMemory& from) {
    finst::Individual o{finst::Gaussian<double, 3>(Eigen::Vector3d::Zero(), spread * Eigen::Matrix3d::Identity()),
                        std::vector<int>(points, 0), finst::Rectified::none, {}, {}};
    if (!from.empty()) finst::continue_object(o, from.objects().front());
    return o;
  };
  finst::ObjectMemory memory;
  std::vector<finst::Individual> frame{individual(100, 1.0, memory)};
  memory.remember(frame, 2);
  ASSERT_EQ(memory.objects().front().full.points, 100u);
  const std::size_t partial = static_cast<std::size_t>(finst::kFullViewShare * 100) - 1;
  frame = {individual(partial, 0.5, memory)};
  memory.remember(frame, 2);
  EXPECT_EQ(memory.objects().front().points, partial);
  EXPECT_EQ(memory.objects().front().full.points, 100u);
  EXPECT_DOUBLE_EQ(memory.objects().front().full.gaussian.covariance()(0, 0), 1.0);
  frame = {individual(partial + 1, 0.7, memory)};
  memory.remember(frame, 2);
  EXPECT_EQ(memory.objects().front().full.points, partial + 1);
  EXPECT_DOUBLE_EQ(memory.objects().front().full.gaussian.covariance()(0, 0), 0.7);
  // Unseen: kept for two frames, aging, then forgotten.
  frame.clear();
  memory.remember(frame, 2);
  memory.remember(frame, 2);
  ASSERT_EQ(memory.objects().size(), 1u);
  EXPECT_EQ(memory.objects().front().unseen, 2);
  EXPECT_EQ(memory.seen_within(1), 0u);
  EXPECT_EQ(memory.seen_within(2), 1u);
  memory.remember(frame, 2);
  EXPECT_TRUE(memory.empty());
}

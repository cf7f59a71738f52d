// Convex hulls and signed distances on hand-made polygons.
#include "finst/footprint.hpp"

#include "finst/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using V2 = Eigen::Vector2f;

TEST(Footprint, HullOfASquareWithInteriorPoints) {
  const std::vector<V2> pts = {V2(0, 0), V2(1, 0), V2(1, 1), V2(0, 1), V2(0.5f, 0.5f), V2(0.2f, 0.7f), V2(0.5f, 0)};
  const auto hull = finst::convex_hull(pts);
  ASSERT_EQ(hull.size(), 4u);  // collinear (0.5, 0) and interior points dropped
  float area = 0;              // shoelace: positive for counter-clockwise
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const V2& a = hull[i];
    const V2& b = hull[(i + 1) % hull.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_FLOAT_EQ(area / 2, 1.0f);
  EXPECT_FLOAT_EQ(finst::inside_distance(hull, V2(0.5f, 0.5f)), 0.5f);
  EXPECT_FLOAT_EQ(finst::inside_distance(hull, V2(0.9f, 0.5f)), 0.1f);
  EXPECT_FLOAT_EQ(finst::inside_distance(hull, V2(1.3f, 0.5f)), -0.3f);
}

TEST(Footprint, DegenerateHullsHaveNoInside) {
  EXPECT_TRUE(finst::convex_hull({}).empty());
  const auto two = finst::convex_hull({V2(0, 0), V2(1, 1)});
  EXPECT_EQ(two.size(), 2u);
  EXPECT_LT(finst::inside_distance(two, V2(0.5f, 0.5f)), 0);
}

// Voxel centroids of a box seen from above: a grid over its 10 × 6 cm top,
// and the centroids of its four side faces, each strayed off its face by up
// to ±1 mm (the noise a centroid keeps). The hull runs through the outermost
// ones, ~1 mm outside every face; the fitted footprint sits on the faces.
TEST(Footprint, FitRemovesTheHullsOutwardBiasOnAFacedBox) {
  finst::Rng rng(7);
  std::vector<V2> pts;
  const float a = 0.05f, b = 0.03f, jitter = 0.001f;
  for (float x = -0.045f; x <= 0.045f; x += 0.01f)
    for (float y = -0.025f; y <= 0.025f; y += 0.01f) pts.emplace_back(x, y);
  for (float x = -0.045f; x <= 0.0451f; x += 0.0025f) {
    pts.emplace_back(x, b + static_cast<float>(rng.uniform(-jitter, jitter)));
    pts.emplace_back(x, -b + static_cast<float>(rng.uniform(-jitter, jitter)));
  }
  for (float y = -0.025f; y <= 0.0251f; y += 0.0025f) {
    pts.emplace_back(a + static_cast<float>(rng.uniform(-jitter, jitter)), y);
    pts.emplace_back(-a + static_cast<float>(rng.uniform(-jitter, jitter)), y);
  }
  const auto hull = finst::convex_hull(pts);
  const finst::Footprint fit = finst::fit_footprint(pts, 0.004f, 10.0f);
  // Middles of the four faces: the hull is outside them by most of the jitter;
  // the fit is off by the median of 19–37 uniform strays (σ ≈ 0.2 mm).
  for (const V2& face : {V2(a, 0), V2(-a, 0), V2(0, b), V2(0, -b)}) {
    EXPECT_GT(finst::inside_distance(hull, face), 0.0005f) << face.transpose();
    EXPECT_NEAR(fit.inside_distance(face), 0.0f, 0.4f * jitter) << face.transpose();
  }
  // Inside and outside as the true box is, away from the faces.
  EXPECT_NEAR(fit.inside_distance(V2(0, 0)), b, 0.4f * jitter);
  EXPECT_NEAR(fit.inside_distance(V2(0.06f, 0)), -0.01f, 0.4f * jitter);
  // A side with fewer than three centroids within the band stays on the hull:
  // a triangle of three points is its own footprint.
  const std::vector<V2> tri = {V2(0, 0), V2(1, 0), V2(0, 1)};
  const finst::Footprint t = finst::fit_footprint(tri, 0.004f, 10.0f);
  ASSERT_EQ(t.normals.size(), 3u);
  EXPECT_NEAR(t.inside_distance(V2(0.25f, 0.25f)), 0.25f, 1e-6f);
  EXPECT_NEAR(t.inside_distance(V2(0.5f, -0.5f)), -0.5f, 1e-6f);
}

TEST(Footprint, FitOfTooFewOrCollinearPointsIsEmpty) {
  EXPECT_TRUE(finst::fit_footprint({}, 0.004f, 10.0f).normals.empty());
  EXPECT_TRUE(finst::fit_footprint({V2(0, 0), V2(1, 1)}, 0.004f, 10.0f).normals.empty());
  const finst::Footprint line = finst::fit_footprint({V2(0, 0), V2(1, 1), V2(2, 2), V2(3, 3)}, 0.004f, 10.0f);
  EXPECT_TRUE(line.normals.empty());
  EXPECT_EQ(line.inside_distance(V2(1, 1)), -std::numeric_limits<float>::infinity());
}

// A regular 64-gon (a cylinder's centroids): its edges turn by 5.6°, below a
// 10° merge angle, so runs of them become sides; the footprint still holds
// the disc's centre and not a point a radius away from the rim.
TEST(Footprint, FitOfARoundFootprintStaysRound) {
  std::vector<V2> pts;
  for (int k = 0; k < 64; ++k) {
    const float t = 2 * 3.14159265f * static_cast<float>(k) / 64;
    pts.emplace_back(0.03f * std::cos(t), 0.03f * std::sin(t));
  }
  const finst::Footprint f = finst::fit_footprint(pts, 0.004f, 10.0f);
  ASSERT_GE(f.normals.size(), 3u);
  EXPECT_GT(f.inside_distance(V2(0, 0)), 0.025f);
  for (int k = 0; k < 16; ++k) {  // the rim: within 1.5 mm of the circle, in or out
    const float t = 2 * 3.14159265f * (static_cast<float>(k) + 0.5f) / 16;
    EXPECT_NEAR(f.inside_distance(V2(0.03f * std::cos(t), 0.03f * std::sin(t))), 0.0f, 0.0015f) << k;
  }
}

}  // namespace

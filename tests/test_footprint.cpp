// Convex hulls and signed distances on hand-made polygons.
#include "finst/footprint.hpp"

#include <gtest/gtest.h>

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

}  // namespace

// Tests of normals.hpp and convex_segmentation.hpp: the convexity predicate
// on closed-form configurations; voxel normals on planes; hand-made scenes
// of boxes, a cylinder, a dish and a board, sampled on the faces the eye
// sees, whose objects are known; degenerate inputs with their defined result.
#include "finst/convex_segmentation.hpp"
#include "finst/euclidean_clustering.hpp"
#include "finst/normals.hpp"
#include "finst/stack_cuts.hpp"
#include "finst/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <vector>

namespace {

using V3 = Eigen::Vector3f;
struct P {
  float x, y, z;
};

const V3 kEye(-0.25f, -0.6f, 0.9f);  // above, in front and to the left of the scenes, z up

TEST(ConvexConnection, ConvexEdgeJoinsConcaveEdgeCutsFlatJoins) {
  const finst::ConvexParams p;
  // A box edge: top face (normal +z) and front face (normal −y) meet at the
  // line y = 0, z = 0; patches 1 cm inside each face.
  EXPECT_TRUE(finst::convex_connection(V3(0, 0.01f, 0), V3(0, 0, 1), V3(0, 0, -0.01f), V3(0, -1, 0), p));
  EXPECT_TRUE(finst::convex_connection(V3(0, 0, -0.01f), V3(0, -1, 0), V3(0, 0.01f, 0), V3(0, 0, 1), p));  // symmetric
  // A crease: table-like face (normal +z, y > 0) meeting a wall rising at y = 0 facing −y... seen as a box on
  // a box: the lower top (z = 0, y < 0, normal +z) meets the upper front face (y = 0, z > 0, normal −y).
  EXPECT_FALSE(finst::convex_connection(V3(0, -0.01f, 0), V3(0, 0, 1), V3(0, 0, 0.01f), V3(0, -1, 0), p));
  EXPECT_FALSE(finst::convex_connection(V3(0, 0, 0.01f), V3(0, -1, 0), V3(0, -0.01f, 0), V3(0, 0, 1), p));
  // Flat: same normal, any offset along the surface.
  EXPECT_TRUE(finst::convex_connection(V3(0, 0, 0), V3(0, 0, 1), V3(0.01f, 0, 0), V3(0, 0, 1), p));
  // A gentle concave bend (normals 4° apart, under concavity_deg 5) joins; 6° does not.
  const float a4 = 4.0f * 3.14159265f / 180.0f, a6 = 6.0f * 3.14159265f / 180.0f;
  EXPECT_TRUE(finst::convex_connection(V3(0.01f, 0, 0), V3(-std::sin(a4), 0, std::cos(a4)), V3(0, 0, 0), V3(0, 0, 1), p));
  EXPECT_FALSE(finst::convex_connection(V3(0.01f, 0, 0), V3(-std::sin(a6), 0, std::cos(a6)), V3(0, 0, 0), V3(0, 0, 1), p));
  // ... and bent the other way it is convex at any angle.
  EXPECT_TRUE(finst::convex_connection(V3(0.01f, 0, 0), V3(std::sin(a6), 0, std::cos(a6)), V3(0, 0, 0), V3(0, 0, 1), p));
}

TEST(ConvexConnection, SanityCriterionRejectsStepsAndNaNLeavesItToLocation) {
  finst::ConvexParams p;
  // Normals 60° apart whose crossing line (along x) is the direction between
  // the patches: convex by sign, but no edge lies between them.
  const float a = 60.0f * 3.14159265f / 180.0f;
  const V3 ns(0, -std::sin(a), std::cos(a)), nt(0, 0, 1);
  const V3 ps(0.01f, -0.0001f, 0), pt(0, 0, 0);  // d nearly along ns × nt = x
  ASSERT_GT((ns - nt).dot(ps - pt), 0.0f);
  EXPECT_FALSE(finst::convex_connection(ps, ns, pt, nt, p));
  p.sanity = false;
  EXPECT_TRUE(finst::convex_connection(ps, ns, pt, nt, p));
  const V3 nan = V3::Constant(std::nanf(""));
  EXPECT_TRUE(finst::convex_connection(ps, nan, pt, nt, p));
  EXPECT_TRUE(finst::convex_connection(ps, ns, pt, nan, p));
}

// ---- scenes
struct Box {
  V3 lo, hi;
  bool contains(const V3& q, float eps) const {
    return (q.array() > lo.array() - eps).all() && (q.array() < hi.array() + eps).all();
  }
};

struct Scene {
  std::vector<P> points;
  std::vector<int> object;  // per point
  std::vector<std::function<bool(const V3&)>> solids;  // strictly inside each object
  // Whether the ray from q to the eye passes through a solid (2 mm steps,
  // from 3 mm off the surface): a depth camera does not see q then.
  bool hidden(const V3& q) const {
    const V3 d = kEye - q;
    const float length = d.norm();
    for (float t = 0.003f; t < length; t += 0.002f)
      for (const auto& inside : solids)
        if (inside(q + (t / length) * d)) return true;
    return false;
  }
};

void add_point(Scene& s, const V3& q, int object) {
  if (s.hidden(q)) return;
  s.points.push_back({q.x(), q.y(), q.z()});
  s.object.push_back(object);
}

// The faces of `box` (not its bottom) that the eye sees, sampled every 2 mm,
// without the points inside another solid of the scene.
void add_box(Scene& s, const Box& box, int object, const std::function<bool(const V3&)>& inside_other) {
  const float step = 0.002f;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      if (axis == 2 && side == 0) continue;  // on the table
      V3 n = V3::Zero();
      n[axis] = side ? 1.0f : -1.0f;
      const float at = side ? box.hi[axis] : box.lo[axis];
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (float a = box.lo[u] + step / 2; a < box.hi[u]; a += step)
        for (float b = box.lo[v] + step / 2; b < box.hi[v]; b += step) {
          V3 q;
          q[axis] = at, q[u] = a, q[v] = b;
          if (n.dot(kEye - q) <= 0 || inside_other(q)) continue;
          add_point(s, q, object);
        }
    }
}

Scene boxes(const std::vector<Box>& list) {
  Scene s;
  for (const auto& b : list) s.solids.push_back([b](const V3& q) { return b.contains(q, -1e-4f); });
  for (std::size_t i = 0; i < list.size(); ++i)
    add_box(s, list[i], static_cast<int>(i), [&](const V3& q) {
      for (std::size_t j = 0; j < list.size(); ++j)
        if (j != i && list[j].contains(q, 1e-4f)) return true;
      return false;
    });
  return s;
}

struct Segmented {
  std::vector<std::vector<int>> regions;  // voxel lists
  finst::VoxelGrid grid;
  std::vector<int> voxel_object;  // per voxel: the object of all its points, −1 at a contact (see segment)
};

// `colour_of[o]`: the colour of object o's points (none: shape alone). With
// params.colour.mixed_chroma, a voxel whose points' chromaticities spread by
// more is NaN, as the front end marks it. `up`: the table's normal, as the
// front end gives it (the scenes stand on z = 0).
Segmented segment(const Scene& s, const finst::ConvexParams& params = {}, const std::vector<V3>& colour_of = {},
                  const V3& up = V3::UnitZ()) {
  Segmented out;
  std::vector<int> all(s.points.size());
  std::iota(all.begin(), all.end(), 0);
  out.grid = finst::voxelize(s.points, all, 0.01f);
  std::vector<int> voxels(out.grid.size());
  std::iota(voxels.begin(), voxels.end(), 0);
  const auto clusters = finst::euclidean_clusters(out.grid.centroids, finst::ClusteringParams{});
  const auto normals = finst::voxel_point_normals(s.points, out.grid, voxels, kEye, params.normals);
  std::vector<V3> colours;
  if (!colour_of.empty()) {
    colours.assign(out.grid.size(), V3::Zero());
    for (std::size_t k = 0; k < out.grid.points.size(); ++k)
      colours[static_cast<std::size_t>(out.grid.voxel_of[k])] +=
          colour_of[static_cast<std::size_t>(s.object[static_cast<std::size_t>(out.grid.points[k])])] /
          static_cast<float>(out.grid.counts[static_cast<std::size_t>(out.grid.voxel_of[k])]);
    if (params.colour.mixed_chroma > 0) {
      std::vector<V3> chroma(out.grid.size(), V3::Zero());
      std::vector<float> chroma2(out.grid.size(), 0.0f);
      for (std::size_t k = 0; k < out.grid.points.size(); ++k) {
        const auto v = static_cast<std::size_t>(out.grid.voxel_of[k]);
        const V3 c = colour_of[static_cast<std::size_t>(s.object[static_cast<std::size_t>(out.grid.points[k])])];
        const V3 h = c * (255.0f / c.sum());
        chroma[v] += h, chroma2[v] += h.squaredNorm();
      }
      for (std::size_t v = 0; v < out.grid.size(); ++v) {
        const float n = static_cast<float>(out.grid.counts[v]);
        if (chroma2[v] / n - (chroma[v] / n).squaredNorm() > params.colour.mixed_chroma * params.colour.mixed_chroma)
          colours[v] = V3::Constant(std::numeric_limits<float>::quiet_NaN());
      }
    }
  }
  out.regions = finst::convex_regions(out.grid, voxels, normals, clusters.clusters, params, 2, colours, nullptr, up);
  std::vector<std::map<int, int>> votes(out.grid.size());
  for (std::size_t k = 0; k < out.grid.points.size(); ++k) ++votes[static_cast<std::size_t>(out.grid.voxel_of[k])][s.object[static_cast<std::size_t>(out.grid.points[k])]];
  // A voxel within one cell of another object's points is at the contact:
  // its normal, from the 3×3×3 cells around it, sees both, and either side
  // is right for it.
  std::vector<std::map<int, int>> near(out.grid.size());
  for (std::size_t v = 0; v < out.grid.size(); ++v)
    for (std::size_t u = 0; u < out.grid.size(); ++u)
      if ((out.grid.cells[u] - out.grid.cells[v]).cwiseAbs().maxCoeff() <= 1)
        for (const auto& [o, n] : votes[u]) near[v][o] += n;
  for (const auto& v : near) out.voxel_object.push_back(v.size() == 1 ? v.begin()->first : -1);
  return out;
}

// `objects` regions, one per object: of the voxels away from the contact,
// at least `share` of each object's in its region, and at least `share` of
// each region's of its object.
void expect_objects(const Segmented& r, int objects, double share = 0.95) {
  ASSERT_EQ(static_cast<int>(r.regions.size()), objects);
  std::vector<int> object_size(static_cast<std::size_t>(objects), 0);
  for (const int o : r.voxel_object)
    if (o >= 0) ++object_size[static_cast<std::size_t>(o)];
  std::vector<bool> matched(static_cast<std::size_t>(objects), false);
  for (const auto& region : r.regions) {
    std::vector<int> count(static_cast<std::size_t>(objects), 0);
    int pure = 0;
    for (const int v : region) {
      const int o = r.voxel_object[static_cast<std::size_t>(v)];
      if (o >= 0) ++count[static_cast<std::size_t>(o)], ++pure;
    }
    const auto best = static_cast<std::size_t>(std::max_element(count.begin(), count.end()) - count.begin());
    EXPECT_GE(count[best], share * pure) << "a region of " << region.size() << " voxels mixes objects";
    EXPECT_GE(count[best], share * object_size[best]) << "object " << best << " is cut";
    matched[best] = true;
  }
  for (int o = 0; o < objects; ++o) EXPECT_TRUE(matched[static_cast<std::size_t>(o)]) << "object " << o << " has no region";
}

TEST(ConvexRegions, TwoTouchingBoxesSideBySideAreTwo) {
  expect_objects(segment(boxes({{V3(-0.10f, 0, 0), V3(0, 0.10f, 0.10f)}, {V3(0, 0.03f, 0), V3(0.10f, 0.13f, 0.15f)}})), 2);
}

TEST(ConvexRegions, ABoxOnALargerBoxIsTwo) {
  expect_objects(segment(boxes({{V3(-0.10f, 0, 0), V3(0.10f, 0.20f, 0.08f)}, {V3(-0.04f, 0.05f, 0.08f), V3(0.04f, 0.13f, 0.14f)}})), 2);
}

TEST(ConvexRegions, ABoxOnABoxSetBackIsTwo) {
  // The upper box 2 cm narrower and set back by 4 cm: its front and side
  // faces rise from the lower top, a concave crease all along. (Flush side
  // faces would be one plane: no shape cue can cut there.)
  expect_objects(segment(boxes({{V3(-0.06f, 0, 0), V3(0.06f, 0.12f, 0.07f)}, {V3(-0.04f, 0.04f, 0.07f), V3(0.04f, 0.16f, 0.14f)}})), 2);
}

TEST(ConvexRegions, ASingleBoxIsOneItsFacesNeverCut) {
  const auto r = segment(boxes({{V3(-0.07f, 0, 0), V3(0.07f, 0.10f, 0.12f)}}));
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
}

TEST(ConvexRegions, AThinBoardOnTheTableIsOne) {
  const auto r = segment(boxes({{V3(-0.10f, 0, 0), V3(0.10f, 0.20f, 0.015f)}}));
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
}

// Known failure of the current convex front end (issue #20 stays open): the
// cylinder and the box come out as one region.
TEST(ConvexRegions, DISABLED_ACylinderLyingAgainstABoxIsTwo) {
  // Box x ∈ [0, 0.1]; a cylinder of radius 4 cm along y, lying on the table
  // and touching the box's face x = 0.
  const Box box{V3(0, 0, 0), V3(0.10f, 0.12f, 0.10f)};
  const float r = 0.04f;
  const V3 axis_at(-r, 0, r);
  const auto in_cylinder = [&](const V3& q, float eps) {
    return q.y() > -eps && q.y() < 0.12f + eps && (V3(q.x(), 0, q.z()) - V3(axis_at.x(), 0, axis_at.z())).norm() < r + eps;
  };
  Scene s;
  s.solids = {[&](const V3& q) { return box.contains(q, -1e-4f); }, [&](const V3& q) { return in_cylinder(q, -1e-4f); }};
  add_box(s, box, 0, [&](const V3& q) { return in_cylinder(q, -1e-4f); });
  for (float y = 0.001f; y < 0.12f; y += 0.002f)
    for (float t = 0; t < 6.2831853f; t += 0.002f / r) {
      const V3 n(std::cos(t), 0, std::sin(t));
      const V3 q = axis_at + r * n + V3(0, y, 0);
      if (q.z() < 0.002f || n.dot(kEye - q) <= 0 || box.contains(q, 1e-4f)) continue;
      add_point(s, q, 1);
    }
  expect_objects(segment(s), 2);
}

TEST(ConvexRegions, AConcaveDishIsOneObject) {
  // The inside of a spherical cap (radius 12 cm, 6 cm deep) seen from above:
  // concave everywhere, gently (≈5° between neighbouring voxels).
  Scene s;
  const float R = 0.12f;
  const V3 centre(0, 0.05f, 0.12f);
  for (float x = -0.1f; x <= 0.1f; x += 0.002f)
    for (float y = -0.05f; y <= 0.15f; y += 0.002f) {
      const float dx = x - centre.x(), dy = y - centre.y();
      if (dx * dx + dy * dy > 0.0081f) continue;  // rim at 9 cm from the axis
      add_point(s, V3(x, y, centre.z() - std::sqrt(R * R - dx * dx - dy * dy)), 0);
    }
  const auto r = segment(s);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
}

TEST(ConvexRegions, ColourEdgesCutOnlyAlongACrease) {
  // Two boxes side by side whose fronts are one plane (y = 0), the right one
  // taller: by shape alone one region (the fronts join them); in different
  // colours two — the colour edge on the front plane closes the cut that the
  // crease between the left top and the right side begins (20 cm of crease
  // against 6 cm of colour edge).
  const Scene s = boxes({{V3(-0.10f, 0, 0), V3(0, 0.20f, 0.06f)}, {V3(0, 0, 0), V3(0.10f, 0.20f, 0.12f)}});
  EXPECT_EQ(segment(s).regions.size(), 1u);
  expect_objects(segment(s, {}, {V3(200, 40, 40), V3(40, 40, 200)}), 2);
  // The same colour: one region again.
  EXPECT_EQ(segment(s, {}, {V3(200, 40, 40), V3(200, 40, 40)}).regions.size(), 1u);
  // A board printed in two colours, no crease anywhere: one region.
  Scene board = boxes({{V3(-0.10f, 0, 0), V3(0, 0.20f, 0.02f)}, {V3(0, 0, 0), V3(0.10f, 0.20f, 0.02f)}});
  const auto r = segment(board, {}, {V3(200, 40, 40), V3(40, 40, 200)});
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
}

TEST(ConvexRegions, MixedVoxelsDoNotBridgeAColourEdgeAlongACrease) {
  // A box on a wider one, their fronts one plane (y = 0), 3 cm of the lower
  // top beside it on either side: concave creases up the upper box's sides,
  // a colour edge alone across the front. The voxels on the front's colour
  // edge hold points of both colours; their blended means are within
  // edge_chroma of either side and bridge the edge.
  const Scene s = boxes({{V3(-0.08f, 0, 0), V3(0.08f, 0.12f, 0.065f)}, {V3(-0.05f, 0, 0.065f), V3(0.05f, 0.12f, 0.125f)}});
  const std::vector<V3> colours{V3(200, 120, 40), V3(165, 155, 40)};  // chromaticities 35 apart (edge_chroma 30)
  finst::ConvexParams mixed, unmixed;
  mixed.colour.mixed_chroma = 10;
  mixed.colour.mixed_steps = true;  // the band's steps count as creases (the default's loss: below)
  unmixed.colour.mixed_chroma = 0;
  const auto off = segment(s, unmixed, colours);
  EXPECT_EQ(off.regions.size(), 1u);
  // Left out until the regions are made, they no longer do: two objects.
  expect_objects(segment(s, mixed, colours), 2);
  // A board printed in two colours, its colour edge all mixed voxels and no
  // crease along it: one region still.
  const Scene board = boxes({{V3(-0.10f, 0, 0), V3(0, 0.20f, 0.02f)}, {V3(0, 0, 0), V3(0.10f, 0.20f, 0.02f)}});
  const auto r = segment(board, mixed, colours);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
}

// With only concave connections counted against the band (colour.mixed_steps
// false, which keeps printed boxes on the real frames whole), the band along
// this pile's flush front meets the lower box's convex top edges in steps and
// too few creases; the lower top beside the upper box is a ledge at the
// height where the colours change, and the stacking test cuts there.
TEST(ConvexRegions, MixedVoxelsDoNotBridgeAColourEdgeWhereOnlyConcaveConnectionsCount) {
  const Scene s = boxes({{V3(-0.08f, 0, 0), V3(0.08f, 0.12f, 0.065f)}, {V3(-0.05f, 0, 0.065f), V3(0.05f, 0.12f, 0.125f)}});
  finst::ConvexParams mixed;
  mixed.colour.mixed_chroma = 10;
  const std::vector<V3> colours{V3(200, 120, 40), V3(165, 155, 40)};
  expect_objects(segment(s, mixed, colours), 2);
  mixed.colour.stack_margin = 0;
  EXPECT_EQ(segment(s, mixed, colours).regions.size(), 1u);
}

// The same pile in two oranges whose chromaticities are 39 apart (the two
// lower boxes of unstacking seed 178, one segment from frame 0 at 20, are
// 37 apart), above edge_chroma (30): a voxel of the front's colour edge
// that holds the two half and half spreads by 19.5 and lies 19.5 from
// either side. The default (16) leaves it out and the pile is two objects;
// at 20 it is no mixed voxel, bridges the edge and the pile is one region.
TEST(ConvexRegions, AVoxelBlendingTwoColoursJustOverAColourEdgeApartIsMixed) {
  const Scene s = boxes({{V3(-0.08f, 0, 0), V3(0.08f, 0.12f, 0.065f)}, {V3(-0.05f, 0, 0.065f), V3(0.05f, 0.12f, 0.125f)}});
  const std::vector<V3> colours{V3(178, 61, 27), V3(215, 130, 32)};
  const V3 a = colours[0] * (255.0f / colours[0].sum()), b = colours[1] * (255.0f / colours[1].sum());
  const float d = (a - b).norm();
  ASSERT_NEAR(d, 39.0f, 0.1f);
  ASSERT_GT(d, finst::ColourJoin{}.edge_chroma);
  ASSERT_GT(d / 2, finst::ColourJoin{}.mixed_chroma);
  expect_objects(segment(s, {}, colours), 2);
  finst::ConvexParams old;
  old.colour.mixed_chroma = 20;
  EXPECT_EQ(segment(s, old, colours).regions.size(), 1u);
}

TEST(ConvexRegions, AGentleBoundaryJoinsOnlyRegionsOfAlikeColour) {
  // A box on a box 1 cm wider (5 mm of the lower top around the upper box):
  // the strip's voxels hold points of both boxes' faces, their normals blend
  // with both, and the boundary between the two boxes is gentle on average
  // (below crease_deg).
  const Scene s = boxes({{V3(-0.06f, 0, 0), V3(0.06f, 0.10f, 0.04f)}, {V3(-0.055f, 0.005f, 0.04f), V3(0.055f, 0.095f, 0.07f)}});
  finst::ConvexParams any_gentle;
  any_gentle.colour.gentle_alike = false;
  // Of one colour the gentle boundary joins them (as a bowl's inside cut
  // voxel by voxel is joined again), whether or not colours are compared.
  const std::vector<V3> one{V3(200, 40, 40), V3(200, 40, 40)}, two{V3(200, 40, 40), V3(40, 40, 200)};
  EXPECT_EQ(segment(s, {}, one).regions.size(), 1u);
  EXPECT_EQ(segment(s, any_gentle, one).regions.size(), 1u);
  EXPECT_EQ(segment(s, any_gentle, two).regions.size(), 1u);
  // Of two colours it stands: two objects, with the colour-mixed voxels
  // (ColourJoin::mixed_chroma) left out until the regions are made or not.
  expect_objects(segment(s, {}, two), 2);
  finst::ConvexParams unmixed;
  unmixed.colour.mixed_chroma = 0;
  expect_objects(segment(s, unmixed, two), 2);
}

TEST(ConvexRegions, AColourEdgeWithoutACreaseCutsAStackNotAPrint) {
  // A box on a wider one, their fronts (y = 0), left sides (x = −6 cm) and
  // backs each one plane: the two colours meet on the faces the eye sees
  // without a crease, what a print makes. 2 cm of the lower top shows on the
  // right, a ledge facing up at the height where the colours change; the
  // upper box's right side, which would rise from it in a crease, faces
  // away from the eye.
  const Scene pile = boxes({{V3(-0.06f, 0, 0), V3(0.07f, 0.12f, 0.05f)}, {V3(-0.06f, 0, 0.05f), V3(0.05f, 0.12f, 0.09f)}});
  const std::vector<V3> two{V3(205, 127, 31), V3(50, 30, 199)}, one{V3(205, 127, 31), V3(205, 127, 31)};
  expect_objects(segment(pile, {}, two), 2);
  // The ledge is what tells a stack: without the stacking test, or with no
  // table to say where up is, the boundary is a print's and the pile one region.
  finst::ConvexParams no_stacking;
  no_stacking.colour.stack_margin = 0;
  EXPECT_EQ(segment(pile, no_stacking, two).regions.size(), 1u);
  EXPECT_EQ(segment(pile, {}, two, V3::Zero()).regions.size(), 1u);
  // One colour: nothing parts them.
  EXPECT_EQ(segment(pile, {}, one).regions.size(), 1u);
  // One box printed in two bands, the upper one over its top too: the lower
  // band ends on an upright face, no ledge: one region with every voxel.
  Scene printed = boxes({{V3(-0.06f, 0, 0), V3(0.06f, 0.13f, 0.09f)}});
  for (std::size_t k = 0; k < printed.points.size(); ++k) printed.object[k] = printed.points[k].z > 0.05f ? 1 : 0;
  const auto r = segment(printed, {}, two);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
}

// Voxels made by hand, normals set: a wall facing the eye (−y), 10 cells
// wide, of a lower box (rows z 0–3, x 0–9) with a ledge facing up on its top
// beside the upper box (z 3, one cell behind the wall, x 7–9), and an upper
// box (x 0–5) of `front_rows` rows from z 4 with the wall's normal, its rows
// above up to z `top` (exclusive) leaning `lean_deg` down.
struct WallPile {
  finst::VoxelGrid grid;
  std::vector<V3> normals, colours;
  std::vector<int> object;  // 0 the lower box, 1 the upper one
  std::vector<int> voxels;
  WallPile(float lean_deg, int front_rows, int top, const V3& lower, const V3& upper) {
    grid.leaf = 0.01f;
    const float lean = lean_deg * 3.14159265f / 180.0f;
    const V3 wall(0, -1, 0), leaning(0, -std::cos(lean), -std::sin(lean));
    for (int z = 0; z < 4; ++z)
      for (int x = 0; x < 10; ++x) add(x, 0, z, wall, lower, 0);
    for (int x = 7; x < 10; ++x) add(x, 1, 3, V3::UnitZ(), lower, 0);
    for (int z = 4; z < top; ++z)
      for (int x = 0; x < 6; ++x) add(x, 0, z, z < 4 + front_rows ? wall : leaning, upper, 1);
    voxels.resize(grid.size());
    std::iota(voxels.begin(), voxels.end(), 0);
  }
  void add(int x, int y, int z, const V3& n, const V3& c, int o) {
    grid.cells.emplace_back(x, y, z);
    grid.centroids.push_back(0.01f * (V3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) + V3::Constant(0.5f)));
    grid.counts.push_back(1);
    normals.push_back(n), colours.push_back(c), object.push_back(o);
  }
  std::vector<std::vector<int>> regions(const finst::ConvexParams& params) const {
    return finst::convex_regions(grid, voxels, normals, {voxels}, params, 2, colours, nullptr, V3::UnitZ());
  }
  // Voxels of the upper box in region `r`.
  std::ptrdiff_t upper_in(const std::vector<int>& r) const {
    return std::count_if(r.begin(), r.end(), [&](int k) { return object[static_cast<std::size_t>(k)] == 1; });
  }
};

TEST(ConvexRegions, APrintRuleJudgesTheFaceASliverBelongsTo) {
  // The lower box yellow, the upper one blue (rows 4–8): its bottom row (4)
  // has the wall's normal, its rows above lean 10° down: a gentle concave
  // crease between row 4 and row 5, within one colour.
  const WallPile pile(10.0f, 1, 9, V3(170, 190, 20), V3(30, 110, 200));
  finst::ConvexParams params;
  params.min_region = 5;
  // The print rule alone would join the lower box and the blue row (a colour
  // edge without a crease, the row no higher than the box's top): judged
  // after the gentle crease joins the row to the upper box, the boundary is
  // a stack's (the upper box rises above the ledge) and stands.
  const auto regions = pile.regions(params);
  ASSERT_EQ(regions.size(), 2u);
  for (const auto& r : regions)
    for (const int k : r) EXPECT_EQ(pile.object[static_cast<std::size_t>(k)], pile.object[static_cast<std::size_t>(r[0])]);
  params.gentle_first = false;
  EXPECT_EQ(pile.regions(params).size(), 1u);
}

TEST(ConvexRegions, ANarrowFaceTooSmallToStandJoinsTheNeighbourOfItsColour) {
  // The lower box green, the upper one orange: a narrow front (rows 4–5,
  // the wall's normal) below a face that leans 25° down (rows 6–9): a crease
  // between row 5 and row 6 too steep to be gentle. The front, 12 voxels, is
  // too small to stand (min_region 20); it touches the lower box along a
  // little more (17 voxel pairs) than the face above it (16). With
  // small_alike it joins the face of its colour: two regions, one per box;
  // without, the lower box.
  const WallPile pile(25.0f, 2, 10, V3(20, 145, 21), V3(180, 130, 27));
  finst::ConvexParams params;
  ASSERT_LT(12u, params.min_region);
  const auto regions = pile.regions(params);
  ASSERT_EQ(regions.size(), 2u);
  for (const auto& r : regions)
    for (const int k : r) EXPECT_EQ(pile.object[static_cast<std::size_t>(k)], pile.object[static_cast<std::size_t>(r[0])]);
  params.colour.small_alike = false;
  const auto touching_most = pile.regions(params);
  ASSERT_EQ(touching_most.size(), 2u);
  for (const auto& r : touching_most) {  // the front (12 voxels) is the lower box's, the face above (24) alone
    const auto upper = pile.upper_in(r);
    EXPECT_EQ(upper, static_cast<std::ptrdiff_t>(r.size()) == upper ? 24 : 12);
  }
}

// The regions of `s` (shape alone, as `segment` finds them) with stacks cut
// at their ledge; the table is z = −`raised` (0: the scenes stand on it).
Segmented cut(const Scene& s, const finst::StackCut& params = {}, float raised = 0) {
  Segmented out = segment(s);
  std::vector<int> voxels(out.grid.size());
  std::iota(voxels.begin(), voxels.end(), 0);
  const finst::ConvexParams convex;
  const auto normals = finst::voxel_point_normals(s.points, out.grid, voxels, kEye, convex.normals);
  out.regions = finst::cut_stacks(out.grid, voxels, normals, out.regions, V3::UnitZ(), raised, params, convex, convex.min_region);
  return out;
}

// A box on a wider one, of one colour, flush at the front (y = 0, the face
// the eye sees most): the fronts are one plane and join the boxes flatly.
// 2 cm of the lower top shows left, right and behind the upper box.
Scene flush_pile() { return boxes({{V3(-0.06f, 0, 0), V3(0.06f, 0.12f, 0.05f)}, {V3(-0.04f, 0, 0.05f), V3(0.04f, 0.10f, 0.09f)}}); }

TEST(CutStacks, AFlushPileOfOneColourIsCutAtItsLedge) {
  const Scene pile = flush_pile();
  ASSERT_EQ(segment(pile).regions.size(), 1u);  // what the convex regions leave
  expect_objects(cut(pile), 2);
  finst::StackCut off;
  off.enabled = false;
  EXPECT_EQ(cut(pile, off).regions.size(), 1u);
  // Fewer creases along the ledge than asked for: not cut.
  finst::StackCut demanding;
  demanding.min_creases = 1000;
  EXPECT_EQ(cut(pile, demanding).regions.size(), 1u);
}

TEST(CutStacks, APileFlushOnTheLeftAndBehindIsCutAtItsLedge) {
  // The upper box flush with the lower one on the left and at the back:
  // 2 cm of the lower top shows in front and on the right only, an L whose
  // hull holds the upper box's front right half, not its left or back.
  const Scene pile = boxes({{V3(-0.05f, 0, 0), V3(0.05f, 0.10f, 0.05f)}, {V3(-0.05f, 0.02f, 0.05f), V3(0.03f, 0.10f, 0.10f)}});
  ASSERT_EQ(segment(pile).regions.size(), 1u);
  expect_objects(cut(pile), 2);
  // Asking that half of the upper box lie within that hull leaves it whole.
  finst::StackCut half;
  half.min_cover = 0.5f;
  EXPECT_EQ(cut(pile, half).regions.size(), 1u);
}

TEST(CutStacks, APileOnABasePartedFromItIsCutAtItsLedge) {
  // A pile of one colour on a base 2 cm wider all round: the base's top
  // shows around the pile, a crease all along, and convexity parts the base;
  // the pile's upper box is set back 1 cm, too little for convexity to part
  // it, and 2 cm of the lower top shows left, right and behind it. The
  // pile's bottom is 4 cm above the table, but it rests on the base.
  const auto on_base = [](float raised) {
    return boxes({{V3(-0.08f, -0.02f, raised), V3(0.08f, 0.14f, raised + 0.04f)},
                  {V3(-0.06f, 0, raised + 0.04f), V3(0.06f, 0.12f, raised + 0.09f)},
                  {V3(-0.04f, 0.01f, raised + 0.09f), V3(0.04f, 0.10f, raised + 0.13f)}});
  };
  const Scene pile = on_base(0);
  ASSERT_EQ(segment(pile).regions.size(), 2u);
  expect_objects(cut(pile), 3);
  finst::StackCut table_only;
  table_only.on_regions = false;
  EXPECT_EQ(cut(pile, table_only).regions.size(), 2u);
  // The same on a base that itself stands on nothing (all held 10 cm up).
  const Scene held = on_base(0.10f);
  ASSERT_EQ(segment(held).regions.size(), 2u);
  EXPECT_EQ(cut(held).regions.size(), 2u);
}

TEST(CutStacks, NotCutInTheAirOrWhereTheLedgeIsToOneSide) {
  // The same pile 10 cm above the table (a hand holding it, say): its lower
  // part stands on nothing.
  EXPECT_EQ(cut(flush_pile(), {}, 0.10f).regions.size(), 1u);
  // One object in two steps, flush at the front, left and back: its ledge
  // lies beside the upper step, not around it.
  Scene step = boxes({{V3(-0.06f, 0, 0), V3(0.06f, 0.12f, 0.05f)}, {V3(-0.06f, 0, 0.05f), V3(0.01f, 0.12f, 0.09f)}});
  std::fill(step.object.begin(), step.object.end(), 0);
  ASSERT_EQ(segment(step).regions.size(), 1u);
  const auto r = cut(step);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), r.grid.size());
  // A single box: no ledge with a crease above it.
  EXPECT_EQ(cut(boxes({{V3(-0.07f, 0, 0), V3(0.07f, 0.10f, 0.12f)}})).regions.size(), 1u);
  // A solid of points (a box filled every 4 mm, as a synthetic cloud may
  // be): its underside faces up once the eye turns its normals, and walls
  // rise from it — but the voxels over it are the solid's own.
  Scene solid;
  for (float x = -0.03f; x <= 0.03f; x += 0.004f)
    for (float y = 0; y <= 0.06f; y += 0.004f)
      for (float z = 0.002f; z <= 0.06f; z += 0.004f) solid.points.push_back({x, y, z}), solid.object.push_back(0);
  ASSERT_EQ(segment(solid).regions.size(), 1u);
  EXPECT_EQ(cut(solid).regions.size(), 1u);
}

TEST(CutStacks, DegenerateInputsAndAbsurdParameters) {
  finst::VoxelGrid grid;
  const finst::ConvexParams convex;
  // No regions, no table normal, or a wrong normal count.
  EXPECT_TRUE(finst::cut_stacks(grid, {}, {}, {}, V3::UnitZ(), 0, {}, convex, 20).empty());
  grid.centroids = {V3(0.005f, 0.005f, 0.005f)};
  grid.cells = {Eigen::Vector3i(0, 0, 0)};
  grid.counts = {1};
  const std::vector<V3> nan{V3::Constant(std::nanf(""))};
  EXPECT_EQ(finst::cut_stacks(grid, {0}, nan, {{0}}, V3::Zero(), 0, {}, convex, 20), (std::vector<std::vector<int>>{{0}}));
  EXPECT_EQ(finst::cut_stacks(grid, {0}, nan, {{0}}, V3::UnitZ(), 0, {}, convex, 0), (std::vector<std::vector<int>>{{0}}));
  EXPECT_THROW(finst::cut_stacks(grid, {0}, {}, {{0}}, V3::UnitZ(), 0, {}, convex, 20), std::invalid_argument);
  finst::StackCut bad;
  bad.margin = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.min_cover = 1.5f;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.max_base = std::nanf("");
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(PlaceMixed, AGroupTwoCellsFromARegionJoinsItOneAloneIsARegion) {
  // Voxels on a line, neighbours within r cells: 0–4 one region, 5 empty,
  // 6–7 of mixed colours (joined to the cluster by its 2-cell reach only),
  // 20 mixed and alone.
  const std::size_t n = 21;
  const auto run = [&](int reach) {
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<std::vector<int>> members(n);
    for (int k = 1; k <= 4; ++k) parent[static_cast<std::size_t>(k)] = 0;
    members[0] = {0, 1, 2, 3, 4};
    std::vector<char> mixed(n, 0);
    mixed[6] = mixed[7] = mixed[20] = 1;
    const auto neighbours = [&](std::size_t k, int r, auto&& visit) {
      for (std::size_t j = 0; j < n; ++j)
        if (j != k && j != 5 && (j <= 7 || j == 20) && std::abs(static_cast<int>(j) - static_cast<int>(k)) <= r) visit(j);
    };
    finst::detail::place_mixed(mixed, parent, members, reach, neighbours);
    std::vector<std::vector<int>> regions;
    for (auto& m : members)
      if (!m.empty()) std::sort(m.begin(), m.end()), regions.push_back(m);
    std::sort(regions.begin(), regions.end());
    return regions;
  };
  // 6 joins at two cells, then 7 beside it; 20 touches nothing.
  EXPECT_EQ(run(2), (std::vector<std::vector<int>>{{0, 1, 2, 3, 4, 6, 7}, {20}}));
  // Within one cell only: 6–7 are a region of their own.
  EXPECT_EQ(run(1), (std::vector<std::vector<int>>{{0, 1, 2, 3, 4}, {6, 7}, {20}}));
}

TEST(JoinRegionsByColour, AlikeNeighboursOfOneClusterJoin) {
  // Four regions of one voxel row: 0–9 | 10–19 | 20–29 in cluster 0, and
  // 30–39 in cluster 1, touching the third.
  finst::VoxelGrid grid;
  std::vector<int> voxels, cluster_of;
  for (int i = 0; i < 40; ++i) {
    grid.centroids.push_back(V3(0.01f * static_cast<float>(i), 0, 0));
    grid.cells.emplace_back(i, 0, 0);
    grid.counts.push_back(1);
    voxels.push_back(i);
    cluster_of.push_back(i < 30 ? 0 : 1);
  }
  const auto run = [&](const std::vector<V3>& colour, finst::ColourJoin p = {}) {
    std::vector<std::vector<int>> regions(4);
    for (int i = 0; i < 40; ++i) regions[static_cast<std::size_t>(i / 10)].push_back(i);
    return finst::join_regions_by_colour(grid, voxels, regions, colour, cluster_of, p);
  };
  const V3 red(200, 40, 40), dark_red(170, 34, 34), blue(40, 40, 200);
  // Alike in RGB and hue: the first two join; the third is blue; the fourth
  // is red like the first but of another cluster.
  finst::ColourJoin one;
  one.min_contacts = 1;
  auto out = run({red, red + V3(10, 0, 0), blue, red}, one);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].size(), 20u);
  // Same hue, too different in brightness (RGB distance 36 > 30): apart.
  finst::ColourJoin strict = one;
  strict.max_rgb = 30;
  EXPECT_EQ(run({red, dark_red, blue, blue}, strict).size(), 4u);
  // A region pair touching at one voxel pair joins only when one contact is enough.
  EXPECT_EQ(run({red, blue, blue, red}, one).size(), 3u);  // 1 and 2 join; 2 and 3 are alike but of different clusters
  EXPECT_EQ(run({red, blue, blue, blue}, one).size(), 3u);
  finst::ColourJoin two;
  two.min_contacts = 2;
  EXPECT_EQ(run({red, blue, blue, blue}, two).size(), 4u);  // a row touches at one pair
  EXPECT_THROW(run({red}), std::invalid_argument);
}

TEST(ConvexRegions, DegenerateInputsHaveDefinedResults) {
  finst::VoxelGrid grid;
  grid.leaf = 0.01f;
  // No voxels: no normals, no regions.
  EXPECT_TRUE(finst::voxel_normals(grid, {}, kEye).empty());
  EXPECT_TRUE(finst::convex_regions(grid, {}, {}, {}, finst::ConvexParams{}).empty());
  // One voxel: no normal (NaN); a cluster of it is one region.
  grid.centroids = {V3(0.005f, 0.005f, 0.005f)};
  grid.cells = {Eigen::Vector3i(0, 0, 0)};
  grid.counts = {1};
  const auto one = finst::voxel_normals(grid, {0}, kEye);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_FALSE(one[0].allFinite());
  EXPECT_EQ(finst::convex_regions(grid, {0}, one, {{0}}, finst::ConvexParams{}), (std::vector<std::vector<int>>{{0}}));
  // A line of voxels: no surface, no normals; location decides — one region.
  grid = {};
  for (int i = 0; i < 40; ++i) {
    grid.centroids.push_back(V3(0.01f * static_cast<float>(i) + 0.005f, 0.005f, 0.005f));
    grid.cells.emplace_back(i, 0, 0);
    grid.counts.push_back(1);
  }
  std::vector<int> line(40);
  std::iota(line.begin(), line.end(), 0);
  const auto normals = finst::voxel_normals(grid, line, kEye);
  for (const auto& n : normals) EXPECT_FALSE(n.allFinite());
  const auto regions = finst::convex_regions(grid, line, normals, {line}, finst::ConvexParams{});
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_EQ(regions[0], line);
  // Voxels in no cluster are in no region; a wrong normal count is an error.
  EXPECT_TRUE(finst::convex_regions(grid, line, normals, {}, finst::ConvexParams{}).empty());
  EXPECT_THROW(finst::convex_regions(grid, line, {}, {line}, finst::ConvexParams{}), std::invalid_argument);
  finst::ConvexParams bad;
  bad.normals.passes = 9;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.concavity_deg = std::nanf("");
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(VoxelNormals, APlaneGivesItsNormalTurnedToTheEye) {
  Scene s;
  const V3 n = V3(0.3f, -0.2f, 1.0f).normalized();
  const V3 u = n.unitOrthogonal(), w = n.cross(u);
  for (float a = -0.05f; a <= 0.05f; a += 0.002f)
    for (float b = -0.05f; b <= 0.05f; b += 0.002f) add_point(s, V3(0, 0.1f, 0.2f) + a * u + b * w, 0);
  std::vector<int> all(s.points.size());
  std::iota(all.begin(), all.end(), 0);
  const auto grid = finst::voxelize(s.points, all, 0.01f);
  std::vector<int> voxels(grid.size());
  std::iota(voxels.begin(), voxels.end(), 0);
  for (const bool from_points : {true, false}) {
    finst::NormalParams p;
    p.from_points = from_points;
    p.passes = from_points ? 1 : 2;
    const auto normals = from_points ? finst::voxel_point_normals(s.points, grid, voxels, kEye, p) : finst::voxel_normals(grid, voxels, kEye, p);
    for (const auto& m : normals) {
      ASSERT_TRUE(m.allFinite());
      EXPECT_GT(m.dot(n), 0.999f);  // n faces the eye: (eye − p)·n > 0 here
    }
  }
}

}  // namespace

// Tests of occlusion_bridges.hpp on hand-made organized images: flat patches
// facing a pinhole camera, ray-cast in closed form, each patch a region of
// known normal; whether the regions seen on both sides of a nearer patch are
// joined — one surface behind a pole, and not two surfaces at different
// depths, at right angles, or apart with the background seen between them.
#include "finst/occlusion_bridges.hpp"
#include "finst/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace occlusion_bridges_test {

struct Pixel {
  float x, y, z;
};

// An organized cloud as the front end reads one: width × height points.
struct Image {
  std::size_t width = 0, height = 0;
  std::vector<Pixel> points;
  std::size_t size() const { return points.size(); }
  const Pixel& operator[](std::size_t i) const { return points[i]; }
};

// A rectangle at depth z facing the camera (x0..x1 × y0..y1); `region` is the
// region its voxels make (−1: none, as the table or the background).
struct Patch {
  float z, x0, x1, y0, y1;
  int region;
};

struct Scene {
  Image image;
  std::vector<int> patch_of;  // per pixel, −1: no depth
};

// Camera at the origin looking along +z, 320 × 240, f = 260 px: 3.8 mm a
// pixel at 1 m. Each pixel sees the nearest patch its ray meets.
Scene render(const std::vector<Patch>& patches) {
  Scene s;
  s.image.width = 320, s.image.height = 240;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t v = 0; v < s.image.height; ++v)
    for (std::size_t u = 0; u < s.image.width; ++u) {
      const float rx = (static_cast<float>(u) + 0.5f - 160.0f) / 260.0f, ry = (static_cast<float>(v) + 0.5f - 120.0f) / 260.0f;
      int hit = -1;
      for (std::size_t p = 0; p < patches.size(); ++p) {
        const Patch& q = patches[p];
        const float x = rx * q.z, y = ry * q.z;
        if (x >= q.x0 && x < q.x1 && y >= q.y0 && y < q.y1 && (hit < 0 || q.z < patches[static_cast<std::size_t>(hit)].z))
          hit = static_cast<int>(p);
      }
      if (hit < 0) {
        s.image.points.push_back({nan, nan, nan});
      } else {
        const float z = patches[static_cast<std::size_t>(hit)].z;
        s.image.points.push_back({rx * z, ry * z, z});
      }
      s.patch_of.push_back(hit);
    }
  return s;
}

struct Joined {
  std::vector<std::vector<int>> before, after;  // regions: positions into `voxels`
  std::vector<int> region_of_position;           // the region each position was made in
};

// Voxelizes the scene's points with depth, makes one region per `region`
// number of the patches, gives each voxel `normal_of(region)` and joins.
template <typename NormalOf>
Joined join(const Scene& s, const std::vector<Patch>& patches, NormalOf&& normal_of, const finst::OcclusionJoin& params = {},
            const Image* other = nullptr) {
  std::vector<int> with_depth;
  for (std::size_t i = 0; i < s.patch_of.size(); ++i)
    if (s.patch_of[i] >= 0) with_depth.push_back(static_cast<int>(i));
  const finst::VoxelGrid grid = finst::voxelize(s.image, with_depth, 0.01f);
  std::vector<int> region_of_voxel(grid.size(), -1);
  for (std::size_t k = 0; k < grid.points.size(); ++k)
    region_of_voxel[static_cast<std::size_t>(grid.voxel_of[k])] =
        patches[static_cast<std::size_t>(s.patch_of[static_cast<std::size_t>(grid.points[k])])].region;
  int regions = 0;
  for (const auto& p : patches) regions = std::max(regions, p.region + 1);
  Joined out;
  out.before.resize(static_cast<std::size_t>(regions));
  std::vector<int> voxels;
  std::vector<Eigen::Vector3f> normals;
  for (std::size_t v = 0; v < grid.size(); ++v) {
    if (region_of_voxel[v] < 0) continue;  // not an object: outside every region
    out.before[static_cast<std::size_t>(region_of_voxel[v])].push_back(static_cast<int>(voxels.size()));
    out.region_of_position.push_back(region_of_voxel[v]);
    voxels.push_back(static_cast<int>(v));
    normals.push_back(normal_of(region_of_voxel[v]));
  }
  out.after = finst::join_behind_occluders(other ? *other : s.image, grid, voxels, out.before, normals, Eigen::Vector3f::Zero(), params);
  return out;
}

// The regions (numbers of `before`) each region of `after` was made of.
std::vector<std::vector<int>> made_of(const Joined& j) {
  std::vector<std::vector<int>> out;
  for (const auto& r : j.after) {
    std::vector<int> parts;
    for (const int k : r) {
      const int from = j.region_of_position[static_cast<std::size_t>(k)];
      if (std::find(parts.begin(), parts.end(), from) == parts.end()) parts.push_back(from);
    }
    std::sort(parts.begin(), parts.end());
    out.push_back(parts);
  }
  std::sort(out.begin(), out.end());
  return out;
}

const Eigen::Vector3f kFacing(0, 0, -1);  // every patch faces the camera
const auto facing = [](int) { return kFacing; };

// A wall 1 m away (two regions, left and right of x = 0) behind a pole 0.7 m
// away that hides x = 0, and the pole itself: region 2.
std::vector<Patch> wall_behind_pole(float right_depth = 1.0f) {
  return {{1.0f, -0.2f, 0.0f, -0.1f, 0.1f, 0}, {right_depth, 0.0f, 0.2f, -0.1f, 0.1f, 1}, {0.7f, -0.02f, 0.02f, -0.15f, 0.15f, 2}};
}

TEST(OcclusionBridges, OneWallSeenOnBothSidesOfAPoleIsOneRegion) {
  const auto patches = wall_behind_pole();
  const Joined j = join(render(patches), patches, facing);
  ASSERT_EQ(j.before.size(), 3u);
  ASSERT_FALSE(j.before[0].empty() || j.before[1].empty() || j.before[2].empty());
  EXPECT_EQ(made_of(j), (std::vector<std::vector<int>>{{0, 1}, {2}}));
  std::size_t total = 0;
  for (const auto& r : j.after) total += r.size();
  EXPECT_EQ(total, j.before[0].size() + j.before[1].size() + j.before[2].size());  // no voxel lost or doubled
  EXPECT_GE(j.after[0].size(), j.after[1].size());  // largest first
}

TEST(OcclusionBridges, AColumnBridgesToo) {
  // The same wall cut by a horizontal bar: the bridges run down the columns.
  const std::vector<Patch> patches = {
      {1.0f, -0.1f, 0.1f, -0.2f, 0.0f, 0}, {1.0f, -0.1f, 0.1f, 0.0f, 0.2f, 1}, {0.7f, -0.15f, 0.15f, -0.02f, 0.02f, 2}};
  EXPECT_EQ(made_of(join(render(patches), patches, facing)), (std::vector<std::vector<int>>{{0, 1}, {2}}));
}

TEST(OcclusionBridges, ThreePartsBehindTwoPolesAreOne) {
  const std::vector<Patch> patches = {{1.0f, -0.2f, -0.06f, -0.1f, 0.1f, 0},  {1.0f, -0.06f, 0.06f, -0.1f, 0.1f, 1},
                                      {1.0f, 0.06f, 0.2f, -0.1f, 0.1f, 2},    {0.7f, -0.062f, -0.022f, -0.15f, 0.15f, 3},
                                      {0.7f, 0.022f, 0.062f, -0.15f, 0.15f, 4}};
  EXPECT_EQ(made_of(join(render(patches), patches, facing)), (std::vector<std::vector<int>>{{0, 1, 2}, {3}, {4}}));
}

TEST(OcclusionBridges, SurfacesAtDifferentDepthsStayApart) {
  const auto patches = wall_behind_pole(1.15f);  // the right part 15 cm behind the left
  EXPECT_EQ(made_of(join(render(patches), patches, facing)), (std::vector<std::vector<int>>{{0}, {1}, {2}}));
}

TEST(OcclusionBridges, FacesAtRightAnglesStayApart) {
  const auto patches = wall_behind_pole();
  const auto turned = [](int r) { return r == 1 ? Eigen::Vector3f(-1, 0, 0) : kFacing; };
  EXPECT_EQ(made_of(join(render(patches), patches, turned)), (std::vector<std::vector<int>>{{0}, {1}, {2}}));
}

TEST(OcclusionBridges, TwoSurfacesWithTheBackgroundSeenBetweenThemStayApart) {
  // Coplanar, but 12 cm apart, and the pole hides only the middle 4 cm of the
  // gap: the background 1.5 m away shows on both sides of it.
  const std::vector<Patch> patches = {{1.0f, -0.2f, -0.06f, -0.1f, 0.1f, 0},
                                      {1.0f, 0.06f, 0.2f, -0.1f, 0.1f, 1},
                                      {0.7f, -0.014f, 0.014f, -0.15f, 0.15f, 2},
                                      {1.5f, -1.0f, 1.0f, -1.0f, 1.0f, -1}};
  EXPECT_EQ(made_of(join(render(patches), patches, facing)), (std::vector<std::vector<int>>{{0}, {1}, {2}}));
}

TEST(OcclusionBridges, NothingToGoOnLeavesTheRegionsAsTheyAre) {
  const auto patches = wall_behind_pole();
  const Scene s = render(patches);
  const std::vector<std::vector<int>> apart = {{0}, {1}, {2}};
  // No normals.
  const auto none = [](int) { return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()); };
  EXPECT_EQ(made_of(join(s, patches, none)), apart);
  // Switched off.
  finst::OcclusionJoin off;
  off.enabled = false;
  EXPECT_EQ(made_of(join(s, patches, facing, off)), apart);
  // The same points as one row: not an image.
  Image row = s.image;
  row.width = row.points.size(), row.height = 1;
  EXPECT_EQ(made_of(join(s, patches, facing, {}, &row)), apart);
  // More bridges asked for than the wall has rows.
  finst::OcclusionJoin many;
  many.min_bridges = 10000;
  EXPECT_EQ(made_of(join(s, patches, facing, many)), apart);
}

TEST(OcclusionBridges, OneRegionOrNoneComesBackUnchanged) {
  const Image empty;
  const finst::VoxelGrid grid;
  EXPECT_TRUE(finst::join_behind_occluders(empty, grid, {}, {}, {}, Eigen::Vector3f::Zero(), {}).empty());
  const std::vector<Patch> one = {{1.0f, -0.1f, 0.1f, -0.1f, 0.1f, 0}};
  EXPECT_EQ(made_of(join(render(one), one, facing)), (std::vector<std::vector<int>>{{0}}));
}

TEST(OcclusionBridges, AbsurdParametersAndMismatchedInputsThrow) {
  const auto bad = [](auto set) {
    finst::OcclusionJoin p;
    set(p);
    return p;
  };
  const Image empty;
  const finst::VoxelGrid grid;
  const auto call = [&](const finst::OcclusionJoin& p) {
    return finst::join_behind_occluders(empty, grid, {}, {}, {}, Eigen::Vector3f::Zero(), p);
  };
  EXPECT_THROW(call(bad([](auto& p) { p.min_bridges = 0; })), std::invalid_argument);
  EXPECT_THROW(call(bad([](auto& p) { p.min_bridge_share = 1.5f; })), std::invalid_argument);
  EXPECT_THROW(call(bad([](auto& p) { p.max_angle_deg = -1; })), std::invalid_argument);
  EXPECT_THROW(call(bad([](auto& p) { p.max_offset = std::numeric_limits<float>::quiet_NaN(); })), std::invalid_argument);
  EXPECT_THROW(call(bad([](auto& p) { p.offset_slope = -0.1f; })), std::invalid_argument);
  EXPECT_THROW(call(bad([](auto& p) { p.margin = std::numeric_limits<float>::infinity(); })), std::invalid_argument);
  EXPECT_THROW(call(bad([](auto& p) { p.side = -0.01f; })), std::invalid_argument);
  EXPECT_THROW(finst::join_behind_occluders(empty, grid, {0}, {{0}}, {}, Eigen::Vector3f::Zero(), {}), std::invalid_argument);
}

}  // namespace occlusion_bridges_test

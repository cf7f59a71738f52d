// Tests of voxel_grid.hpp against brute force and closed forms: the cell key
// and its order, the hash table every grid and clustering uses, the grid of a
// workspace on both of its paths (the dense table and the hash table), one
// scratch and grid reused through frames, the neighbour index, the voxel
// variance. (The grid is also checked against pcl::VoxelGrid in
// test_front_end.cpp.)
#include "finst/preprocess.hpp"
#include "finst/rng.hpp"
#include "finst/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <random>
#include <tuple>
#include <vector>

namespace {

struct Point {
  float x, y, z;
  float pad;  // the layout of PCL's points: x, y, z and a fourth float
};
using Cloud = std::vector<Point>;

// An image-like frame: `rows` × `cols` pixels seen from the origin, hitting a
// tilted table 1 m away and a box on it, with depth noise, holes (NaN) and
// pixels far behind (outside every workspace).
Cloud frame(int rows, int cols, std::uint64_t seed) {
  finst::Rng rng(seed);
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) {
      if (rng.chance(0.05)) {
        c.push_back({nan, nan, nan, 1});
        continue;
      }
      const float u = (static_cast<float>(k) / static_cast<float>(cols) - 0.5f) * 0.9f;
      const float v = (static_cast<float>(r) / static_cast<float>(rows) - 0.5f) * 0.7f;
      float depth = 1.0f + 0.4f * v;  // the table, tilted
      if (std::abs(u) < 0.08f && std::abs(v) < 0.06f) depth -= 0.1f;  // the box
      if (rng.chance(0.03)) depth = 3.0f;                            // far behind
      depth += static_cast<float>(0.003 * rng.normal());
      c.push_back({u * depth, v * depth, depth, 1});
    }
  return c;
}

// The grid by brute force: each selected point's cell floor(p · (1 / leaf))
// per axis, the voxels in (z, y, x) order, each centroid the float sum of its
// points in input order over their count.
template <typename Select>
finst::VoxelGrid brute_force_grid(const Cloud& cloud, Select select, float leaf) {
  struct Voxel {
    float x = 0, y = 0, z = 0;
    int n = 0;
  };
  const float inv = 1.0f / leaf;
  std::map<std::tuple<int, int, int>, Voxel> voxels;
  std::vector<std::tuple<int, int, int>> cell_of;
  finst::VoxelGrid g;
  g.leaf = leaf;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!select(cloud[i])) continue;
    const auto& p = cloud[i];
    const std::tuple<int, int, int> c(static_cast<int>(std::floor(p.z * inv)), static_cast<int>(std::floor(p.y * inv)),
                                      static_cast<int>(std::floor(p.x * inv)));
    Voxel& v = voxels[c];
    v.x += p.x, v.y += p.y, v.z += p.z, ++v.n;
    cell_of.push_back(c);
    g.points.push_back(static_cast<int>(i));
  }
  std::map<std::tuple<int, int, int>, int> rank;
  for (const auto& [c, v] : voxels) {
    rank[c] = static_cast<int>(g.centroids.size());
    g.centroids.push_back(Eigen::Vector3f(v.x, v.y, v.z) / static_cast<float>(v.n));
    g.cells.emplace_back(std::get<2>(c), std::get<1>(c), std::get<0>(c));
    g.counts.push_back(v.n);
  }
  for (const auto& c : cell_of) g.voxel_of.push_back(rank[c]);
  return g;
}

void expect_same_grid(const finst::VoxelGrid& got, const finst::VoxelGrid& want) {
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(got.cells, want.cells);
  EXPECT_EQ(got.counts, want.counts);
  EXPECT_EQ(got.points, want.points);
  EXPECT_EQ(got.voxel_of, want.voxel_of);
  if (want.size() > 0) {  // memcmp of no bytes still wants two valid pointers
    EXPECT_EQ(std::memcmp(got.centroids.data(), want.centroids.data(), want.size() * sizeof(Eigen::Vector3f)), 0)
        << "centroids differ in some bit";
  }
}

TEST(VoxelGrid, CellKeysRoundTripAndSortAsZYX) {
  finst::Rng rng(3);
  std::vector<Eigen::Vector3i> cells = {{0, 0, 0}, {-1, -1, -1}, {(1 << 20) - 1, -(1 << 20), 5}, {-(1 << 20), (1 << 20) - 1, -7}};
  for (int k = 0; k < 200; ++k) cells.emplace_back(rng.integer(-50, 50), rng.integer(-50, 50), rng.integer(-50, 50));
  for (const auto& c : cells) EXPECT_EQ(finst::cell_of_key(finst::cell_key(c)), c);
  for (const auto& a : cells)
    for (const auto& b : cells) {
      const bool zyx = std::make_tuple(a.z(), a.y(), a.x()) < std::make_tuple(b.z(), b.y(), b.x());
      EXPECT_EQ(finst::cell_key(a) < finst::cell_key(b), zyx);
    }
}

TEST(VoxelGrid, CellTableKeepsIdsThroughGrowthAndEmptiesOnClear) {
  finst::detail::CellTable table(16);
  finst::Rng rng(5);
  std::vector<std::uint64_t> keys;
  std::set<std::uint64_t> unique;
  while (keys.size() < 5000) {
    const std::uint64_t k = finst::cell_key(Eigen::Vector3i(rng.integer(-300, 300), rng.integer(-300, 300), rng.integer(-300, 300)));
    if (unique.insert(k).second) keys.push_back(k);
  }
  for (std::size_t i = 0; i < keys.size(); ++i) EXPECT_EQ(table.insert(keys[i], static_cast<int>(i)), static_cast<int>(i));
  EXPECT_EQ(table.size(), keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(table.find(keys[i]), static_cast<int>(i));
    EXPECT_EQ(table.insert(keys[i], -5), static_cast<int>(i));  // there already: its id, unchanged
  }
  EXPECT_EQ(table.find(finst::cell_key(Eigen::Vector3i(1000, 1000, 1000))), -1);
  table.clear();
  EXPECT_EQ(table.size(), 0u);
  for (const auto k : keys) EXPECT_EQ(table.find(k), -1);
}

TEST(VoxelGrid, NeighboursAreThoseOfBruteForceInZYXOrder) {
  // A random set of occupied cells; the index over a random half of them.
  struct P {
    float x, y, z;
  };
  std::vector<P> cloud;
  finst::Rng rng(8);
  for (int k = 0; k < 3000; ++k)
    cloud.push_back(P{static_cast<float>(rng.uniform(-0.1, 0.1)), static_cast<float>(rng.uniform(-0.1, 0.1)),
                      static_cast<float>(rng.uniform(0.9, 1.1))});
  std::vector<int> all(cloud.size());
  std::iota(all.begin(), all.end(), 0);
  const finst::VoxelGrid g = finst::voxelize(cloud, all, 0.01f);
  std::vector<char> in(g.size());
  for (auto& b : in) b = rng.uniform() < 0.5;
  const finst::VoxelNeighbours index(g, [&](std::size_t v) { return in[v] != 0; });
  // Cubes inside the index's table, across its edges and outside it (the
  // voxels' cells, and cells beyond the voxels' box).
  for (const int reach : {0, 1, 2, 3, 5}) {
    for (const Eigen::Vector3i& shift : {Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(6, 0, 0), Eigen::Vector3i(0, -7, 4)}) {
      for (std::size_t v = 0; v < g.size(); v += 7) {
        const Eigen::Vector3i cell = g.cells[v] + shift;
        std::vector<int> got;
        index.for_each_neighbour(cell, reach, [&](int u) { got.push_back(u); });
        std::vector<int> want;
        for (std::size_t u = 0; u < g.size(); ++u)
          if (in[u] && ((g.cells[u] - cell).cwiseAbs().array() <= reach).all()) want.push_back(static_cast<int>(u));
        // The grid's voxels are in (z, y, x) order: brute force in index order is the visiting order.
        EXPECT_EQ(got, want) << "voxel " << v << " reach " << reach << " shift " << shift.transpose();
        EXPECT_EQ(index.any_neighbour(cell, reach), !want.empty());
      }
    }
  }
  // The later half of the 3×3×3 cube: the cells after the centre in (z, y, x)
  // order, in that order; over the indexed voxels, every neighbouring pair once.
  const auto later = [](const Eigen::Vector3i& d) { return d.z() > 0 || (d.z() == 0 && (d.y() > 0 || (d.y() == 0 && d.x() > 0))); };
  std::size_t pairs = 0, want_pairs = 0;
  for (const Eigen::Vector3i& shift : {Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(6, 0, 0), Eigen::Vector3i(0, -7, 4)})
    for (std::size_t v = 0; v < g.size(); ++v) {
      const Eigen::Vector3i cell = g.cells[v] + shift;
      std::vector<int> got;
      index.for_each_later_neighbour(cell, [&](int u) { got.push_back(u); });
      std::vector<int> want;
      for (std::size_t u = 0; u < g.size(); ++u) {
        const Eigen::Vector3i d = g.cells[u] - cell;
        if (in[u] && (d.cwiseAbs().array() <= 1).all() && later(d)) want.push_back(static_cast<int>(u));
      }
      EXPECT_EQ(got, want) << "voxel " << v << " shift " << shift.transpose();
      if (shift.isZero() && in[v]) {
        pairs += got.size();
        index.for_each_neighbour(g.cells[v], 1, [&](int u) { want_pairs += u != static_cast<int>(v); });
      }
    }
  EXPECT_GT(pairs, 0u);
  EXPECT_EQ(2 * pairs, want_pairs);
  // The list form indexes the same voxels.
  std::vector<int> voxels(g.size());
  std::iota(voxels.begin(), voxels.end(), 0);
  const finst::VoxelNeighbours from_list(g, voxels, [&](std::size_t v) { return in[v] != 0; });
  EXPECT_EQ(from_list.size(), index.size());
  for (std::size_t v = 0; v < g.size(); ++v) EXPECT_EQ(from_list.at(g.cells[v]), in[v] ? static_cast<int>(v) : -1);
}

TEST(VoxelGrid, WorkspaceGridIsThatOfBruteForceInBothShapes) {
  const Cloud cloud = frame(120, 160, 11);
  finst::Workspace sphere;
  sphere.centre = Eigen::Vector3f(0, 0, 1.0f);
  sphere.radius = 0.3f;
  finst::Workspace box;
  box.box_min = Eigen::Vector3f(-0.2f, -0.15f, 0.8f);
  box.box_max = Eigen::Vector3f(0.25f, 0.1f, 1.2f);
  const auto in_sphere = [&](const Point& p) {
    const float dx = p.x - 0.0f, dy = p.y - 0.0f, dz = p.z - 1.0f;
    return dx * dx + dy * dy + dz * dz <= 0.3f * 0.3f;
  };
  const auto in_box = [&](const Point& p) {
    return p.x >= -0.2f && p.x <= 0.25f && p.y >= -0.15f && p.y <= 0.1f && p.z >= 0.8f && p.z <= 1.2f;
  };
  for (const float leaf : {0.01f, 0.007f, 0.03f}) {
    SCOPED_TRACE(leaf);
    finst::detail::VoxelScratch scratch;  // its first frame takes the blocked table, the second the flat one
    const finst::VoxelGrid s = finst::voxelize_workspace(cloud, sphere, leaf, scratch);
    EXPECT_GT(s.size(), 100u);
    expect_same_grid(s, brute_force_grid(cloud, in_sphere, leaf));
    expect_same_grid(finst::voxelize_workspace(cloud, box, leaf, scratch), brute_force_grid(cloud, in_box, leaf));
    // voxelize() of the crop's indices (the hash path) gives the same grid.
    expect_same_grid(finst::voxelize(cloud, finst::crop_to_workspace(cloud, sphere), leaf), s);
  }
}

TEST(VoxelGrid, APointOutsideTheDenseBoxTakesTheHashPath) {
  const Cloud cloud = frame(60, 80, 12);
  const auto finite = [](const Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
  const finst::VoxelGrid want = brute_force_grid(cloud, finite, 0.01f);
  ASSERT_GT(want.size(), 100u);
  Eigen::Vector3i lo = want.cells.front(), hi = lo;
  for (const auto& c : want.cells) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  // A box holding every cell, one missing the last row of cells in x, and one
  // missing the first in z: the first is the dense path, the others give up
  // on it at the first point outside and start again on the hash table —
  // each on a scratch's first frame (the blocked table) and on a later one
  // (the flat table).
  finst::detail::VoxelScratch used;
  finst::VoxelGrid first;
  finst::detail::voxelize_selected(cloud, cloud.size(), [&](std::size_t i) { return finite(cloud[i]); }, 0.01f, used, first,
                                   finst::detail::CellBox{lo, hi});
  expect_same_grid(first, want);
  const Eigen::Vector3i x1(1, 0, 0), z1(0, 0, 1);
  for (const finst::detail::CellBox& box : {finst::detail::CellBox{lo, hi}, finst::detail::CellBox{lo, hi - x1},
                                            finst::detail::CellBox{lo + z1, hi}}) {
    for (const bool first_frame : {true, false}) {
      SCOPED_TRACE(first_frame);
      finst::detail::VoxelScratch fresh;
      finst::detail::VoxelScratch& scratch = first_frame ? fresh : used;
      finst::VoxelGrid got;
      finst::detail::voxelize_selected(cloud, cloud.size(), [&](std::size_t i) { return finite(cloud[i]); }, 0.01f, scratch, got, box);
      expect_same_grid(got, want);
      EXPECT_TRUE(scratch.first_dense.empty()) << "the blocked table is left empty";
      EXPECT_TRUE(std::all_of(scratch.dense.begin(), scratch.dense.end(), [](int d) { return d == 0; })) << "the flat table is left empty";
    }
  }
}

// The hash path (cells' blocks found by hash): brute force's grid for points
// spread over the whole key range, both signs, in image order and shuffled,
// runs that cross block edges back and forth, and points scattered over more
// blocks than the table holds (the per-point hash loop then, the table's
// memory bounded); a point past 2^20 cells is refused and leaves the scratch
// as it found it.
TEST(VoxelGrid, TheHashPathIsBruteForceAtAnyScaleAndRefusesTheFar) {
  finst::Rng rng(31);
  const auto scattered = [&](int seeds) {
    Cloud c;
    const float far = static_cast<float>((1 << 20) - 16);  // its neighbours below stay inside
    for (int k = 0; k < seeds; ++k) {
      const auto coord = [&] { return static_cast<float>(rng.uniform(-1.0, 1.0)) * (rng.chance(0.5) ? far : 40.0f); };
      const Point p{coord(), coord(), coord(), 1};
      c.push_back(p);
      for (int j = 0; j < 3; ++j)  // its neighbours, across the blocks' edges (16 × 4 × 8 cells) in every axis
        c.push_back({p.x + static_cast<float>(rng.uniform(-9, 9)), p.y + static_cast<float>(rng.uniform(-3, 3)),
                     p.z + static_cast<float>(rng.uniform(-5, 5)), 1});
    }
    return c;
  };
  const Cloud spread = scattered(300);  // fewer blocks than the table holds
  const Cloud wide = scattered(3000);   // more
  Cloud image = frame(90, 120, 32);
  Cloud shuffled = image;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(33));
  const auto finite = [](const Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
  finst::detail::VoxelScratch scratch;
  constexpr std::size_t kMaxEntries = finst::detail::SparseCellTable::kMaxBlocks * finst::detail::SparseCellTable::kBlock;
  const std::vector<std::pair<const Cloud*, float>> cases = {
      {&spread, 1.0f}, {&wide, 1.0f}, {&image, 0.01f}, {&shuffled, 0.01f}, {&image, 0.002f}};
  for (const auto& [cloud, leaf] : cases) {
    SCOPED_TRACE(cloud->size());
    std::vector<int> indices;
    for (std::size_t i = 0; i < cloud->size(); ++i)
      if (finite((*cloud)[i])) indices.push_back(static_cast<int>(i));
    expect_same_grid(finst::voxelize(*cloud, indices, leaf, scratch), brute_force_grid(*cloud, finite, leaf));
    EXPECT_TRUE(scratch.sparse.empty()) << "the table is left empty";
    EXPECT_GT(scratch.sparse.capacity(), 0u) << "the blocks were used";
    EXPECT_LE(scratch.sparse.capacity(), kMaxEntries);
  }
  for (const float beyond : {static_cast<float>(1 << 20), -static_cast<float>(1 << 20) - 2.0f, 1e30f}) {
    Cloud bad = image;
    bad[500] = {0.0f, beyond, 1.0f, 1};
    std::vector<int> all;
    for (std::size_t i = 0; i < bad.size(); ++i)
      if (finite(bad[i])) all.push_back(static_cast<int>(i));
    EXPECT_THROW(finst::voxelize(bad, all, 1.0f, scratch), std::invalid_argument) << beyond;
    EXPECT_TRUE(scratch.sparse.empty());
  }
  std::vector<int> indices;
  for (std::size_t i = 0; i < image.size(); ++i)
    if (finite(image[i])) indices.push_back(static_cast<int>(i));
  expect_same_grid(finst::voxelize(image, indices, 0.01f, scratch), brute_force_grid(image, finite, 0.01f));
}

TEST(VoxelGrid, OneScratchAndGridThroughFramesOfEverySize) {
  // As a stream passes them: a large frame, a small one, an empty one, all
  // NaN, a single point, a large one again; each grid that of its frame alone.
  finst::Workspace ws;
  ws.centre = Eigen::Vector3f(0, 0, 1.0f);
  const auto in_ws = [](const Point& p) {
    const float dz = p.z - 1.0f;
    return p.x * p.x + p.y * p.y + dz * dz <= 0.5f * 0.5f;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Cloud> frames = {frame(120, 160, 21), frame(12, 16, 22), Cloud{}, Cloud(500, Point{nan, nan, nan, 1}),
                                     Cloud{Point{0.01f, 0.02f, 1.0f, 1}}, frame(100, 140, 23)};
  finst::detail::VoxelScratch scratch;
  finst::VoxelGrid grid;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    SCOPED_TRACE(k);
    finst::voxelize_workspace(frames[k], ws, 0.01f, scratch, grid);
    expect_same_grid(grid, brute_force_grid(frames[k], in_ws, 0.01f));
    EXPECT_EQ(grid.leaf, 0.01f);
  }
}

TEST(VoxelGrid, VoxelVarianceIsTheWrittenLeafSquaredOverTwelve) {
  EXPECT_EQ(finst::voxel_variance(0.01f), 1e-4 / 12);  // exactly: 10 mm, not the float's 9.99999978 mm
  EXPECT_EQ(finst::voxel_variance(0.005f), 0.005 * 0.005 / 12);
  EXPECT_EQ(finst::voxel_variance(0.02f), 0.02 * 0.02 / 12);
  EXPECT_NEAR(finst::voxel_variance(0.0123f), 0.0123 * 0.0123 / 12, 1e-18);
  EXPECT_EQ(finst::cells_within(0.02f, 0.01f), 2);
  EXPECT_EQ(finst::cells_within(0.015f, 0.01f), 2);
  EXPECT_EQ(finst::cells_within(0.005f, 0.01f), 1);
}

}  // namespace

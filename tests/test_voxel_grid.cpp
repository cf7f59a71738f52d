// Tests of voxel_grid.hpp against brute force and closed forms: the cell key
// and its order, the hash table every grid and clustering uses, the neighbour
// index, the voxel variance. (The grid itself is checked against
// pcl::VoxelGrid in test_front_end.cpp.)
#include "finst/rng.hpp"
#include "finst/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>
#include <tuple>
#include <vector>

namespace {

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
  for (const int reach : {0, 1, 2}) {
    for (std::size_t v = 0; v < g.size(); v += 7) {
      std::vector<int> got;
      index.for_each_neighbour(g.cells[v], reach, [&](int u) { got.push_back(u); });
      std::vector<int> want;
      for (std::size_t u = 0; u < g.size(); ++u)
        if (in[u] && ((g.cells[u] - g.cells[v]).cwiseAbs().array() <= reach).all()) want.push_back(static_cast<int>(u));
      // The grid's voxels are in (z, y, x) order: brute force in index order is the visiting order.
      EXPECT_EQ(got, want) << "voxel " << v << " reach " << reach;
      EXPECT_EQ(index.any_neighbour(g.cells[v], reach), !want.empty());
    }
  }
  // The list form indexes the same voxels.
  std::vector<int> voxels(g.size());
  std::iota(voxels.begin(), voxels.end(), 0);
  const finst::VoxelNeighbours from_list(g, voxels, [&](std::size_t v) { return in[v] != 0; });
  EXPECT_EQ(from_list.size(), index.size());
  for (std::size_t v = 0; v < g.size(); ++v) EXPECT_EQ(from_list.at(g.cells[v]), in[v] ? static_cast<int>(v) : -1);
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

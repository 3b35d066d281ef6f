// The cells of a whole map (FindVoxelCells), found once for the components
// of many subsets: the same components as the cells each subset hashes on
// its own, for maps numbered through the occupancy bitmap (a room) and
// through the hash table (voxels far apart); and the dominant planes' piece
// extents, the 2nd to 98th percentile, to the voxel.
#include <gtest/gtest.h>

#include <random>

#include "semap/base/error.hpp"
#include "semap/objects/dominant_planes.hpp"
#include "semap/objects/voxel_components.hpp"
#include "test_clouds.hpp"

namespace semap {
namespace {

constexpr double kVoxelM = 0.01;

using test::AddPoint;

/// Random voxels in clumps around a few centres (some of them on negative
/// coordinates), plus `far` voxels `far_m` away.
VoxelMap ClumpedMap(unsigned seed, int far, double far_m) {
  std::mt19937 random(seed);
  std::normal_distribution<double> spread(0.0, 0.08);
  ColorCloud cloud;
  const Eigen::Vector3d centres[] = {{-0.3, 0.2, 0.1}, {0.4, -0.5, 0.0}, {0.45, -0.4, 0.05}, {1.0, 1.0, -0.7}};
  for (const auto& c : centres) {
    for (int k = 0; k < 3000; ++k) AddPoint(cloud, c.x() + spread(random), c.y() + spread(random), c.z() + spread(random));
  }
  for (int k = 0; k < far; ++k) AddPoint(cloud, far_m + 0.02 * k, -far_m, 0.5 * far_m);
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  return map;
}

void ExpectSameComponentsAsHashed(const VoxelMap& map, int cell_voxels, unsigned seed) {
  const VoxelCells cells = FindVoxelCells(map, cell_voxels);
  ASSERT_EQ(cells.cell_of.size(), map.size());
  ASSERT_EQ(cells.voxels.size(), map.size());
  // Each cell's voxels: increasing, and in the cell they name.
  for (size_t c = 0; c < cells.count(); ++c) {
    ASSERT_LT(cells.voxel_begin[c], cells.voxel_begin[c + 1]) << "cell " << c << " has no voxel";
    for (uint32_t j = cells.voxel_begin[c]; j < cells.voxel_begin[c + 1]; ++j) {
      ASSERT_EQ(cells.cell_of[cells.voxels[j]], c);
      if (j > cells.voxel_begin[c]) ASSERT_LT(cells.voxels[j - 1], cells.voxels[j]);
      const VoxelKey& key = map.Key(cells.voxels[j]);
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(static_cast<int>(std::floor(static_cast<double>(key[a]) / cell_voxels)),
                  cells.cells(a, static_cast<Eigen::Index>(c)));
      }
    }
  }
  // Subsets of all sizes: the components of the hashed cells, numbered alike.
  std::mt19937 random(seed);
  for (const double share : {1.0, 0.5, 0.1, 0.01}) {
    std::bernoulli_distribution pick(share);
    std::vector<uint8_t> selected(map.size());
    for (auto& s : selected) s = pick(random);
    const VoxelComponents hashed = ConnectedComponents(map, selected, cell_voxels);
    const VoxelComponents shared = ConnectedComponents(cells, selected);
    EXPECT_GT(hashed.count(), 0u);
    EXPECT_EQ(shared.sizes, hashed.sizes) << "share " << share;
    EXPECT_EQ(shared.component_of, hashed.component_of) << "share " << share;
  }
}

TEST(VoxelCells, ARoomsCellsGiveTheComponentsOfTheirOwnHashedCells) {
  const VoxelMap map = ClumpedMap(1, 0, 0.0);
  ASSERT_GT(map.size(), 5000u);
  // Cells of 3 and 7 voxels: the box of cells takes fewer than 64 bits per
  // voxel (numbered through the bitmap); of 1 voxel more (the hash table).
  for (const int cell_voxels : {1, 3, 7}) ExpectSameComponentsAsHashed(map, cell_voxels, 10 + cell_voxels);
}

TEST(VoxelCells, VoxelsFarApartGiveTheSameComponentsThroughTheHashTable) {
  // 40 voxels 300 m away: the box of cells holds far more than 64 bits per
  // voxel, so the cells are numbered through the hash table.
  const VoxelMap map = ClumpedMap(2, 40, 300.0);
  ExpectSameComponentsAsHashed(map, 3, 7);
  const VoxelCells cells = FindVoxelCells(map, 3);
  const VoxelComponents all = ConnectedComponents(cells, std::vector<uint8_t>(map.size(), 1));
  EXPECT_EQ(all.sizes.back(), 40u);  // the far row (2 cm apart: touching cells) is one component
}

TEST(VoxelCells, BadArgumentsAreErrors) {
  const VoxelMap map = ClumpedMap(3, 0, 0.0);
  EXPECT_THROW(FindVoxelCells(map, 0), Error);
  const VoxelCells cells = FindVoxelCells(map, 3);
  EXPECT_THROW(ConnectedComponents(cells, std::vector<uint8_t>(3, 1)), Error);
  EXPECT_THROW(ConnectedComponents(cells, std::vector<uint32_t>{static_cast<uint32_t>(map.size())}), Error);
  EXPECT_THROW(FindDominantPlanes(map, FindVoxelCells(map, 2), PlaneConfig{}), Error);  // not the config's cells
  const VoxelMap empty(kVoxelM);
  const VoxelCells none = FindVoxelCells(empty, 3);
  EXPECT_EQ(none.count(), 0u);
  EXPECT_EQ(ConnectedComponents(none, std::vector<uint32_t>{}).count(), 0u);
}

TEST(VoxelCells, APlanePieceIsDominantExactlyWhenItsPercentileExtentsReachTheLimit) {
  // A 1.60 x 1.00 m sheet of voxel centres at z = 0.005. Of its 16000
  // voxels, the 2nd percentile is rank 320 and the 98th rank 15679: along
  // x, columns 3 and 156 (each column 100 voxels), 1.53 m apart; along y,
  // rows 2 and 97 (160 voxels each), 0.95 m apart.
  ColorCloud cloud;
  for (int i = 0; i < 160; ++i) {
    for (int j = 0; j < 100; ++j) AddPoint(cloud, (i + 0.5) * kVoxelM, (j + 0.5) * kVoxelM, 0.005);
  }
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  ASSERT_EQ(map.size(), 16000u);
  PlaneConfig config;
  config.sample_voxels = 20000;  // RANSAC's sample is every voxel: its extents are the map's
  for (const double limit : {0.948, 0.952}) {
    config.min_extent_m = limit;
    const DominantPlanes planes = FindDominantPlanes(map, config);
    const bool dominant = !planes.planes.empty();
    EXPECT_EQ(dominant, limit < 0.95) << "limit " << limit;
    if (dominant) EXPECT_EQ(planes.voxels_on_planes, 16000u);
  }
}

}  // namespace
}  // namespace semap

// Connected components of a map's voxels: of a subset on its own cells and
// on the cells of the whole map (FindVoxelCells, found once), both equal to
// the components by their definition, whether the cells are numbered
// through an occupancy bitmap (a room; a dense subset) or a hash table
// (voxels far apart; a sparse subset); and the dominant planes' piece
// extents, the 2nd to 98th percentile, to the voxel.
#include <gtest/gtest.h>

#include <map>
#include <numeric>
#include <random>
#include <tuple>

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

/// The components by definition: selected voxels whose cells (keys /
/// cell_voxels, floored) are equal or 26-neighbours are joined; numbered by
/// first voxel. std::map and a plain union-find, nothing of the library's.
VoxelComponents ReferenceComponents(const VoxelMap& map, const std::vector<uint8_t>& selected, int cell_voxels) {
  using Cell = std::tuple<int, int, int>;
  const auto floor_div = [&](int a) { return static_cast<int>(std::floor(static_cast<double>(a) / cell_voxels)); };
  std::map<Cell, int> first_voxel;  // cell -> a voxel in it
  std::vector<int> parent(map.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int i) {
    while (parent[i] != i) i = parent[i];
    return i;
  };
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (selected[i]) first_voxel.emplace(Cell{floor_div(map.Key(i).x()), floor_div(map.Key(i).y()), floor_div(map.Key(i).z())}, i);
  }
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (!selected[i]) continue;
    const Cell c{floor_div(map.Key(i).x()), floor_div(map.Key(i).y()), floor_div(map.Key(i).z())};
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = first_voxel.find({std::get<0>(c) + dx, std::get<1>(c) + dy, std::get<2>(c) + dz});
          if (it != first_voxel.end()) parent[root(static_cast<int>(i))] = root(it->second);
        }
      }
    }
  }
  VoxelComponents out;
  out.component_of.assign(map.size(), -1);
  std::map<int, int> number;  // root -> component
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (!selected[i]) continue;
    const auto [it, added] = number.emplace(root(static_cast<int>(i)), static_cast<int>(out.sizes.size()));
    if (added) out.sizes.push_back(0);
    out.component_of[i] = it->second;
    ++out.sizes[it->second];
  }
  return out;
}

void ExpectComponentsOfTheDefinition(const VoxelMap& map, int cell_voxels, unsigned seed) {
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
    const VoxelComponents reference = ReferenceComponents(map, selected, cell_voxels);
    const VoxelComponents own = ConnectedComponents(map, selected, cell_voxels);
    const VoxelComponents shared = ConnectedComponents(cells, selected);
    EXPECT_GT(reference.count(), 0u);
    EXPECT_EQ(own.sizes, reference.sizes) << "share " << share;
    EXPECT_EQ(own.component_of, reference.component_of) << "share " << share;
    EXPECT_EQ(shared.sizes, reference.sizes) << "share " << share;
    EXPECT_EQ(shared.component_of, reference.component_of) << "share " << share;
  }
}

TEST(VoxelCells, ARoomsComponentsAreThoseOfTheirDefinition) {
  const VoxelMap map = ClumpedMap(1, 0, 0.0);
  ASSERT_GT(map.size(), 5000u);
  // Cells of 3 and 7 voxels: the box of cells takes fewer than 64 bits per
  // voxel (numbered through the bitmap); of 1 voxel more (the hash table).
  for (const int cell_voxels : {1, 3, 7}) ExpectComponentsOfTheDefinition(map, cell_voxels, 10 + cell_voxels);
}

TEST(VoxelCells, VoxelsFarApartGiveTheComponentsOfTheirDefinitionThroughTheHashTable) {
  // 40 voxels 300 m away: the box of cells holds far more than 64 bits per
  // voxel, so the cells are numbered through the hash table.
  const VoxelMap map = ClumpedMap(2, 40, 300.0);
  ExpectComponentsOfTheDefinition(map, 3, 7);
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

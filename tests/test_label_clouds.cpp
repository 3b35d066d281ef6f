#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "semap/base/error.hpp"
#include "semap/mapping/label_clouds.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace semap {
namespace {

ColorCloud Cloud(const std::vector<Eigen::Vector3f>& points) {
  ColorCloud cloud;
  for (const auto& p : points) {
    pcl::PointXYZRGB q;
    q.x = p.x(), q.y = p.y(), q.z = p.z();
    q.r = 100, q.g = 50, q.b = 0;
    cloud.push_back(q);
  }
  return cloud;
}

TEST(VoxelMap, InsertMeansAndTouched) {
  VoxelMap map(0.1);
  std::vector<uint32_t> touched;
  map.Insert(Cloud({{0.01f, 0.01f, 0.01f}, {0.03f, 0.05f, 0.07f}, {0.25f, 0, 0}, {-0.01f, 0, 0}}), &touched);
  ASSERT_EQ(map.size(), 3u);  // (0,0,0) twice, (2,0,0), (-1,0,0)
  EXPECT_EQ(touched, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_TRUE(map.Position(0).isApprox(Eigen::Vector3f(0.02f, 0.03f, 0.04f)));
  EXPECT_EQ(map.Count(0), 2u);
  EXPECT_EQ(map.Key(2), VoxelKey(-1, 0, 0));
  EXPECT_EQ(map.Find(VoxelKey(2, 0, 0)), 1);
  EXPECT_EQ(map.Find(VoxelKey(3, 0, 0)), -1);
  // A second frame touching known voxels reports each once.
  map.Insert(Cloud({{0.26f, 0, 0}, {0.27f, 0, 0}, {0.05f, 0.05f, 0.05f}}), &touched);
  EXPECT_EQ(touched, (std::vector<uint32_t>{1, 0}));
  EXPECT_EQ(map.size(), 3u);
  EXPECT_THROW(VoxelMap(0.0), UsageError);
}

TEST(VoxelMap, FromVoxelsGivesBackEachMeanAndCountExactly) {
  // A map's voxels written out and read back (cloud.pcd): every mean, colour,
  // key, count and extent as they were, in the same order.
  VoxelMap map(0.01);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  for (int frame = 0; frame < 3; ++frame) {
    ColorCloud cloud;
    for (int i = 0; i < 2000; ++i) {
      pcl::PointXYZRGB q;
      q.x = u(rng), q.y = u(rng), q.z = 0.02f * static_cast<float>(i % 5);
      q.r = static_cast<uint8_t>(i % 251), q.g = static_cast<uint8_t>(frame * 40), q.b = 7;
      cloud.push_back(q);
    }
    map.Insert(cloud);
  }
  ColorCloud means;
  std::vector<uint32_t> samples;
  for (uint32_t v = 0; v < map.size(); ++v) means.push_back(map.Point(v)), samples.push_back(map.Count(v));
  const VoxelMap restored = VoxelMap::FromVoxels(map.voxel_m(), means, samples);
  ASSERT_EQ(restored.size(), map.size());
  for (uint32_t v = 0; v < map.size(); ++v) {
    ASSERT_EQ(restored.Position(v), means[v].getVector3fMap()) << v;
    ASSERT_EQ(restored.Point(v).rgba, means[v].rgba) << v;
    ASSERT_EQ(restored.Count(v), map.Count(v)) << v;
    ASSERT_EQ(restored.Key(v), map.Key(v)) << v;
    ASSERT_EQ(restored.Find(map.Key(v)), v) << v;
  }
  EXPECT_EQ(restored.min_key(), map.min_key());
  EXPECT_EQ(restored.max_key(), map.max_key());
  ASSERT_EQ(restored.ranges(), map.ranges());
  EXPECT_EQ(restored.range_lo(0), map.range_lo(0));
  // It takes no more points; counts must match the voxels.
  EXPECT_THROW(const_cast<VoxelMap&>(restored).Insert(means), Error);
  EXPECT_THROW(VoxelMap::FromVoxels(0.01, means, std::vector<uint32_t>(3, 1)), Error);
}

TEST(VoxelMap, FromVoxelsKeepsTwoMeansOfOneVoxelApartAndCountsUnknownAsZero) {
  // Rounding can put a mean on its voxel's border, into the next voxel: both
  // stay voxels of their own, the first found by its key.
  const ColorCloud means = Cloud({{0.015f, 0.0f, 0.0f}, {0.5f, 0.5f, 0.5f}, {0.0151f, 0.0f, 0.0f}});
  const VoxelMap map = VoxelMap::FromVoxels(0.01, means, {});
  ASSERT_EQ(map.size(), 3u);
  EXPECT_EQ(map.Find(map.KeyOf(means[2].getVector3fMap())), 0);
  EXPECT_EQ(map.Position(2), means[2].getVector3fMap());
  for (uint32_t v = 0; v < 3; ++v) EXPECT_EQ(map.Count(v), 0u);  // a cloud without counts
}

TEST(VoxelMap, ManyVoxelsAcrossBlocksAndNegativeKeys) {
  VoxelMap map(0.01);
  std::vector<Eigen::Vector3f> points;
  for (int i = -60; i < 60; ++i) {
    for (int j = -60; j < 60; ++j) points.emplace_back(i * 0.01f + 0.005f, j * 0.01f + 0.005f, -0.5f);
  }
  map.Insert(Cloud(points));
  EXPECT_EQ(map.size(), 120u * 120u);
  for (int i = -60; i < 60; i += 7) {
    const int64_t v = map.Find(map.KeyOf({i * 0.01f + 0.005f, 0.005f, -0.5f}));
    ASSERT_GE(v, 0);
    EXPECT_NEAR(map.Position(static_cast<uint32_t>(v)).x(), i * 0.01f + 0.005f, 1e-5);
  }
}

// Reference: voxel sums accumulated point by point in a std::map.
struct ReferenceVoxel {
  uint32_t index = 0, count = 0;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  uint64_t r = 0, g = 0, b = 0;
};

TEST(VoxelMap, NoisyRowsAcrossBlocksGiveThePointByPointSums) {
  // Rows of points whose depth jitters across voxel and block borders (as
  // depth noise does), with random colors, over blocks that share a slot of
  // the block cache (16 blocks apart) and negative keys, in several frames.
  VoxelMap map(0.01);
  std::map<std::array<int, 3>, ReferenceVoxel> reference;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.012f, 0.012f);
  std::uniform_int_distribution<int> color(0, 255);
  std::vector<uint32_t> touched;
  for (int frame = 0; frame < 4; ++frame) {
    ColorCloud cloud;
    std::vector<uint32_t> expected_touched;
    for (int row = 0; row < 30; ++row) {
      for (int u = 0; u < 400; ++u) {
        pcl::PointXYZRGB q;
        q.x = -1.3f + u * 0.0037f + frame * 0.002f;
        q.y = -0.2f + row * 0.0041f;
        q.z = 0.64f + jitter(rng) + (u % 160 < 80 ? 0.0f : 1.28f);  // 1.28 m = 16 blocks of 8 cm
        q.r = static_cast<uint8_t>(color(rng)), q.g = static_cast<uint8_t>(color(rng));
        q.b = static_cast<uint8_t>(color(rng));
        cloud.push_back(q);
        const VoxelKey key = map.KeyOf(q.getVector3fMap());
        auto [it, added] = reference.try_emplace({key.x(), key.y(), key.z()});
        ReferenceVoxel& v = it->second;
        if (added) v.index = static_cast<uint32_t>(reference.size() - 1);
        if (std::find(expected_touched.begin(), expected_touched.end(), v.index) == expected_touched.end()) {
          expected_touched.push_back(v.index);
        }
        v.sum += q.getVector3fMap();
        v.r += q.r, v.g += q.g, v.b += q.b;
        ++v.count;
      }
    }
    map.Insert(cloud, &touched);
    EXPECT_EQ(touched, expected_touched) << "frame " << frame;
  }
  ASSERT_EQ(map.size(), reference.size());
  for (const auto& [key, v] : reference) {
    ASSERT_EQ(map.Find(VoxelKey(key[0], key[1], key[2])), v.index);
    EXPECT_EQ(map.Key(v.index), VoxelKey(key[0], key[1], key[2]));
    EXPECT_EQ(map.Count(v.index), v.count);
    EXPECT_EQ(map.Position(v.index), v.sum / static_cast<float>(v.count));  // the same sums, bit for bit
    const pcl::PointXYZRGB p = map.Point(v.index);
    EXPECT_EQ(p.r, std::lround(static_cast<float>(v.r) / static_cast<float>(v.count)));
    EXPECT_EQ(p.g, std::lround(static_cast<float>(v.g) / static_cast<float>(v.count)));
    EXPECT_EQ(p.b, std::lround(static_cast<float>(v.b) / static_cast<float>(v.count)));
  }
}

/// A 20 x 20 patch of points at voxel centres (1 cm) facing a camera at the
/// origin, at depth z.
ColorCloud Patch(float z) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) points.emplace_back(i * 0.01f + 0.005f, j * 0.01f + 0.005f, z);
  }
  return Cloud(points);
}

TEST(VoxelMap, NoisyDepthJoinsTheSurfaceSeenBeforeAlongTheRay) {
  SensorView view;  // at the origin, looking along +z; sigma(3 m) = 14 mm, sigma(1 m) = 1.9 mm
  view.merge_sigmas = 2.0f;
  {
    // 3 m away, a second view 2 cm deeper (within 2 sigma) joins the first one's voxels.
    VoxelMap map(0.01);
    std::vector<uint32_t> touched;
    map.Insert(Patch(3.005f), &touched, &view);
    ASSERT_EQ(map.size(), 400u);
    map.Insert(Patch(3.025f), &touched, &view);
    EXPECT_EQ(map.size(), 400u);
    EXPECT_EQ(touched.size(), 400u);  // the voxels the points joined
    for (uint32_t v = 0; v < map.size(); ++v) {
      ASSERT_EQ(map.Count(v), 2u);
      // The deeper point was moved 2 cm along its ray into the voxel: the mean stays inside it.
      EXPECT_NEAR(map.Position(v).z(), 3.005f, 1e-4);
      EXPECT_EQ(map.KeyOf(map.Position(v)), map.Key(v));
    }
    // 5 cm deeper is beyond 2 sigma: a surface of its own.
    map.Insert(Patch(3.055f), &touched, &view);
    EXPECT_EQ(map.size(), 800u);
    // Points of one call do not join each other: the voxels are those that existed before it.
    ColorCloud two = Patch(3.205f);
    two += Patch(3.215f);
    map.Insert(two, &touched, &view);
    EXPECT_EQ(map.size(), 1600u);
  }
  {
    // Without a view, or with merge_sigmas 0, every point goes into the voxel it falls in.
    VoxelMap plain(0.01), off(0.01);
    SensorView no_search = view;
    no_search.merge_sigmas = 0;
    for (const float z : {3.005f, 3.025f}) {
      plain.Insert(Patch(z));
      off.Insert(Patch(z), nullptr, &no_search);
    }
    EXPECT_EQ(plain.size(), 800u);
    EXPECT_EQ(off.size(), 800u);
  }
  {
    // 1 m away the noise is below half a voxel: a surface 1 cm behind stays apart.
    VoxelMap near(0.01);
    near.Insert(Patch(1.005f), nullptr, &view);
    near.Insert(Patch(1.015f), nullptr, &view);
    EXPECT_EQ(near.size(), 800u);
  }
  {
    // Behind the camera there is no depth and no search.
    VoxelMap behind(0.01);
    behind.Insert(Patch(-3.005f), nullptr, &view);
    behind.Insert(Patch(-3.025f), nullptr, &view);
    EXPECT_EQ(behind.size(), 800u);
  }
}

TEST(VoxelMap, TheRaySearchVisitsEveryVoxelTheRayCrosses) {
  SensorView view;  // at the origin, looking along +z: sigma(3 m) = 14 mm, 2 sigma = 2.8 voxels
  view.merge_sigmas = 2.0f;
  {
    // A ray along (1, 1, 1) from a point near a corner of voxel (300, 300, 300)
    // crosses (301, 300, 300) for 7 mm only; steps of one voxel along the ray
    // land in (301, 301, 300) and (302, 301, 301) and miss it.
    VoxelMap map(0.01);
    map.Insert(Cloud({{3.015f, 3.005f, 3.005f}}), nullptr, &view);
    ASSERT_EQ(map.size(), 1u);
    map.Insert(Cloud({{3.0095f, 3.0055f, 3.0015f}}), nullptr, &view);
    EXPECT_EQ(map.size(), 1u);
    EXPECT_EQ(map.Count(0), 2u);
    EXPECT_EQ(map.KeyOf(map.Position(0)), map.Key(0));  // moved along its ray into the voxel
  }
  {
    // The nearer of two voxels on the ray: the one behind the point (1.05
    // voxels away), not the one on the camera's side (1.95 voxels).
    VoxelMap map(0.01);
    map.Insert(Cloud({{0.005f, 0.005f, 3.025f}, {0.005f, 0.005f, 2.985f}}), nullptr, &view);
    ASSERT_EQ(map.size(), 2u);
    map.Insert(Cloud({{0.005f, 0.005f, 3.0095f}}), nullptr, &view);
    EXPECT_EQ(map.size(), 2u);
    EXPECT_EQ(map.Count(static_cast<uint32_t>(map.Find(map.KeyOf({0.005f, 0.005f, 3.025f})))), 2u);
  }
  {
    // Voxels are kept in blocks of 8 per side. The first point of the second
    // call starts a voxel (the one seen before is 3.5 voxels away) and with
    // it a block, which the second point's ray crosses without finding a
    // voxel that existed before (its voxels are this call's); the voxel seen
    // before, in the next block 2.45 voxels away, still takes the point.
    VoxelMap map(0.01);
    map.Insert(Cloud({{0.005f, 0.005f, 3.045f}}), nullptr, &view);  // voxel z 304: block 38
    map.Insert(Cloud({{0.005f, 0.005f, 3.005f}, {0.005f, 0.005f, 3.0155f}}), nullptr, &view);  // z 300 and 301: block 37
    EXPECT_EQ(map.size(), 2u);
    EXPECT_EQ(map.Count(0), 2u);
  }
}

TEST(VoxelMap, TheRaySearchGivesTheSameMapOnAnyNumberOfThreads) {
  // Noisy views of a wall 3 m away from three camera positions, 20 000
  // points each (ParallelFor splits from 4096 points on).
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.014f);
  std::uniform_real_distribution<float> across(-0.7f, 0.7f);
  std::vector<ColorCloud> views(3);
  std::vector<SensorView> sensors(3);
  for (size_t f = 0; f < views.size(); ++f) {
    sensors[f].merge_sigmas = 2.0f;
    sensors[f].origin_W = Eigen::Vector3f(0.3f * static_cast<float>(f), 0.0f, 0.0f);
    std::vector<Eigen::Vector3f> points;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3f on_wall(across(rng), across(rng), 3.0f);
      const Eigen::Vector3f ray = (on_wall - sensors[f].origin_W).normalized();
      points.push_back(on_wall + noise(rng) * ray);
    }
    views[f] = Cloud(points);
  }
  const auto map_on = [&](int threads) {
    VoxelMap map(0.01);
    std::vector<uint32_t> touched;
    for (size_t f = 0; f < views.size(); ++f) map.Insert(views[f], &touched, &sensors[f], threads);
    return map;
  };
  const VoxelMap one = map_on(1);
  ASSERT_LT(one.size(), 60000u);  // the later views joined voxels of the earlier ones
  for (const int threads : {2, 3, 8}) {
    const VoxelMap many = map_on(threads);
    ASSERT_EQ(many.size(), one.size()) << threads << " threads";
    for (uint32_t v = 0; v < one.size(); ++v) {
      ASSERT_EQ(many.Key(v), one.Key(v)) << threads << " threads, voxel " << v;
      ASSERT_EQ(many.Count(v), one.Count(v));
      ASSERT_EQ(many.Position(v), one.Position(v));  // the same sums in the same order
    }
  }
}

TEST(LabelClouds, AddAndCropAabb) {
  VoxelMap map(0.1);
  std::vector<uint32_t> touched;
  // A row of 10 voxels along x, centres 0.05 .. 0.95.
  std::vector<Eigen::Vector3f> row;
  for (int i = 0; i < 10; ++i) row.emplace_back(i * 0.1f + 0.05f, 0.05f, 0.05f);
  map.Insert(Cloud(row), &touched);
  LabelClouds clouds(70);  // more than 64 labels: two words per voxel
  clouds.Add(0, touched, map);
  clouds.Add(65, touched, map);
  EXPECT_EQ(clouds.PointCount(0), 10u);
  EXPECT_EQ(clouds.PointCount(65), 10u);
  // Box over x in [0.3, 0.62]: voxels 3, 4, 5 for label 0 only.
  CropRegion region;
  region.min = {0.3f, -1, -1};
  region.max = {0.62f, 1, 1};
  EXPECT_EQ(clouds.Crop({0}, region, map), 3u);
  EXPECT_EQ(clouds.PointCount(0), 7u);
  EXPECT_EQ(clouds.PointCount(65), 10u);
  EXPECT_FALSE(clouds.Contains(4, 0));
  EXPECT_TRUE(clouds.Contains(4, 65));
  EXPECT_EQ(clouds.Extract(0, map).size(), 7u);
  // Re-adding restores the members.
  clouds.Add(0, touched, map);
  EXPECT_EQ(clouds.PointCount(0), 10u);
}

TEST(LabelClouds, CropObbInCameraFrame) {
  VoxelMap map(0.1);
  std::vector<uint32_t> touched;
  // Points on the world x axis; the camera frame is rotated 90 deg about z
  // and shifted, so the box [0, 0.33] on the camera y axis selects x in
  // [1, 1.33] in the world.
  std::vector<Eigen::Vector3f> row;
  for (int i = 0; i < 20; ++i) row.emplace_back(i * 0.1f + 0.05f, 0.05f, 0.05f);
  map.Insert(Cloud(row), &touched);
  LabelClouds clouds(1);
  clouds.Add(0, touched, map);
  Eigen::Isometry3f T_W_C = Eigen::Isometry3f::Identity();
  T_W_C.linear() = Eigen::AngleAxisf(-M_PI / 2, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  T_W_C.translation() = Eigen::Vector3f(1.0f, 0, 0);
  // Camera-frame corners of the box: y from 0 to 0.33.
  const ColorCloud box_C = Cloud({{-0.2f, 0.0f, -1}, {0.2f, 0.33f, 1}});
  const CropRegion region = BoundingRegion(box_C, T_W_C);
  EXPECT_EQ(clouds.Crop({0}, region, map), 3u);  // centres 1.05 1.15 1.25
  EXPECT_FALSE(clouds.Contains(10, 0));
  EXPECT_FALSE(clouds.Contains(12, 0));
  EXPECT_TRUE(clouds.Contains(13, 0));
  EXPECT_TRUE(clouds.Contains(9, 0));
  EXPECT_TRUE(clouds.Contains(14, 0));
}

/// On maps whose voxels came in random order and sorted along x (negative
/// keys included), and on random oriented regions small and larger than the
/// map, Crop removes exactly the memberships of the voxels inside the
/// region (a check of every voxel's position), of the labels asked for and
/// no other; and it skips or takes whole the runs of voxels whose key box
/// lies outside or inside the region, many more of them in the sorted map.
TEST(LabelClouds, CropRemovesExactlyTheVoxelsInsideOrientedRegions) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> pos(-2.0f, 2.0f), unit(-1.0f, 1.0f), size(0.05f, 3.0f);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 40000; ++i) points.emplace_back(pos(rng), pos(rng), 0.5f * pos(rng));
  std::vector<Eigen::Vector3f> sorted = points;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
  CropReport by_order[2];
  for (const auto* order : {&points, &sorted}) {
    VoxelMap map(0.02);
    map.Insert(Cloud(*order));
    ASSERT_GT(map.ranges(), 5u);
    CropReport total;
    for (int trial = 0; trial < 40; ++trial) {
      LabelClouds clouds(70);  // two words of bits
      std::vector<uint32_t> all(map.size());
      for (uint32_t i = 0; i < map.size(); ++i) all[i] = i;
      clouds.Add(3, all, map);
      std::vector<uint32_t> half;
      for (uint32_t i = 0; i < map.size(); i += 2) half.push_back(i);
      clouds.Add(66, half, map);
      const Eigen::Quaternionf q = Eigen::Quaternionf(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
      Eigen::Isometry3f T_W_F = Eigen::Isometry3f::Identity();
      T_W_F.linear() = q.toRotationMatrix();
      T_W_F.translation() = Eigen::Vector3f(pos(rng), pos(rng), pos(rng));
      const float scale = trial < 30 ? 0.3f : 3.0f;  // the last ten cover most of the map or more
      const Eigen::Vector3f half_size(scale * size(rng), scale * size(rng), scale * size(rng));
      const CropRegion region = RegionOf(Eigen::AlignedBox3f(-half_size, half_size), T_W_F);
      size_t expected = 0;
      std::vector<uint8_t> inside(map.size(), 0);
      for (uint32_t v = 0; v < map.size(); ++v) {
        const Eigen::Vector3f p_F = region.T_F_W * map.Position(v);
        inside[v] = (p_F.array() >= region.min.array()).all() && (p_F.array() <= region.max.array()).all();
        expected += inside[v] * (1 + (v % 2 == 0));
      }
      CropReport report;
      EXPECT_EQ(clouds.Crop({3, 66}, region, map, &report), expected) << "trial " << trial;
      for (uint32_t v = 0; v < map.size(); ++v) {
        ASSERT_EQ(clouds.Contains(v, 3), !inside[v]) << "trial " << trial << " voxel " << v;
        ASSERT_EQ(clouds.Contains(v, 66), v % 2 == 0 && !inside[v]) << "trial " << trial << " voxel " << v;
      }
      EXPECT_EQ(clouds.PointCount(3), map.size() - std::count(inside.begin(), inside.end(), 1));
      total.runs_skipped += report.runs_skipped;
      total.runs_whole += report.runs_whole;
      total.voxels_checked += report.voxels_checked;
    }
    by_order[order == &sorted] = total;
  }
  // Runs of a random order span the map: only regions clear of the whole map
  // skip them, only regions over all of it take them whole (measured: 20
  // skipped, 40 whole, 1.35 M checks); slabs skip and take many more (155,
  // 29, 0.87 M).
  EXPECT_GT(by_order[1].runs_skipped, 3 * by_order[0].runs_skipped);
  EXPECT_LT(by_order[1].voxels_checked, 7 * by_order[0].voxels_checked / 10);
}

TEST(LabelClouds, EmptyRegionAndEmptyLabels) {
  VoxelMap map(0.1);
  LabelClouds clouds(3);
  CropRegion region = BoundingRegion(ColorCloud(), Eigen::Isometry3f::Identity());
  EXPECT_EQ(clouds.Crop({0, 1, 2}, region, map), 0u);
  EXPECT_TRUE(clouds.Extract(1, map).empty());
}

}  // namespace
}  // namespace semap

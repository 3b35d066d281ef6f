// The objects step (lib/semap/objects): connected components on literal
// voxels, dominant planes and instances on hand-built clouds (two boxes on a
// floor), k-means with a given count on two touching boxes, segment voting
// on a wall with a door in it, --expect parsing, and the step's files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "semap/base/error.hpp"
#include "semap/io/object_records.hpp"
#include "semap/objects/dominant_planes.hpp"
#include "semap/objects/label_refinement.hpp"
#include "semap/objects/map_objects.hpp"
#include "semap/objects/objects_file.hpp"
#include "semap/objects/objects_step.hpp"
#include "semap/objects/voxel_components.hpp"
#include "test_clouds.hpp"

namespace semap {
namespace {

constexpr double kVoxelM = 0.01;

using test::AddPoint;

/// The surface of an axis-aligned box [lo, hi] sampled at voxel centres (1 cm).
void AddBoxSurface(ColorCloud& cloud, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += kVoxelM) {
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += kVoxelM) {
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += kVoxelM) {
        const bool on_face = std::abs(x - lo.x()) < 1e-9 || std::abs(x - hi.x()) < 1e-9 ||
                             std::abs(y - lo.y()) < 1e-9 || std::abs(y - hi.y()) < 1e-9 ||
                             std::abs(z - lo.z()) < 1e-9 || std::abs(z - hi.z()) < 1e-9;
        if (on_face) AddPoint(cloud, x, y, z);
      }
    }
  }
}

/// A 3 x 3 m floor at z = 0.005 (voxel centres of layer 0).
void AddFloor(ColorCloud& cloud) {
  for (double x = 0.005; x < 3.0; x += kVoxelM) {
    for (double y = 0.005; y < 3.0; y += kVoxelM) AddPoint(cloud, x, y, 0.005);
  }
}

/// Every map voxel whose centre lies inside [lo, hi].
std::vector<uint32_t> VoxelsIn(const VoxelMap& map, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  std::vector<uint32_t> voxels;
  for (uint32_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3f p = map.Position(i);
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) voxels.push_back(i);
  }
  return voxels;
}

/// Every voxel of `map` in label 0.
LabelClouds AllInOneLabel(const VoxelMap& map) {
  LabelClouds clouds(1);
  std::vector<uint32_t> all(map.size());
  for (uint32_t i = 0; i < map.size(); ++i) all[i] = i;
  clouds.Add(0, all, map);
  return clouds;
}

TEST(Objects, ConnectedComponentsJoinAcrossOneCellAndSplitBeyondTwo) {
  VoxelMap map(kVoxelM);
  ColorCloud cloud;
  // x = 0, 1 (touching), 4 (a gap of two voxels), 9 (five voxels further).
  for (int x : {0, 1, 4, 9}) AddPoint(cloud, x * kVoxelM + 0.005, 0.005, 0.005);
  map.Insert(cloud);
  const std::vector<uint8_t> all(map.size(), 1);
  // 1-voxel cells: 0-1 touch; 4 and 9 are alone.
  EXPECT_EQ(ConnectedComponents(map, all, 1).count(), 3u);
  // 3-voxel cells: cells 0, 0, 1, 3 -> {0, 1, 4} joined, 9 alone.
  const VoxelComponents c3 = ConnectedComponents(map, all, 3);
  ASSERT_EQ(c3.count(), 2u);
  EXPECT_EQ(c3.sizes[0], 3u);
  EXPECT_EQ(c3.sizes[1], 1u);
  // Unselected voxels take no part and get -1.
  std::vector<uint8_t> some(map.size(), 1);
  some[map.Find(map.KeyOf(Eigen::Vector3f(0.015f, 0.005f, 0.005f)))] = 0;
  const VoxelComponents c1 = ConnectedComponents(map, some, 1);
  EXPECT_EQ(c1.count(), 3u);
  EXPECT_EQ(c1.component_of[map.Find(map.KeyOf(Eigen::Vector3f(0.015f, 0.005f, 0.005f)))], -1);
  EXPECT_THROW(ConnectedComponents(map, std::vector<uint8_t>(2, 1), 1), Error);
  VoxelMap empty(kVoxelM);
  EXPECT_EQ(ConnectedComponents(empty, std::vector<uint32_t>{}, 3).count(), 0u);
}

TEST(Objects, TwoBoxesOnAFloorAreTwoObjectsAndTheFloorIsOneDominantPlane) {
  ColorCloud cloud;
  AddFloor(cloud);
  // The boxes stand 4 cm above the floor: voxels within --plane-distance
  // (2 cm) of the floor are the floor's.
  AddBoxSurface(cloud, {0.505, 0.505, 0.045}, {0.905, 0.805, 0.445});
  AddBoxSurface(cloud, {1.805, 1.505, 0.045}, {2.305, 1.905, 0.645});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const DominantPlanes planes = FindDominantPlanes(map);
  ASSERT_EQ(planes.planes.size(), 1u);
  EXPECT_NEAR(std::abs(planes.planes[0].coefficients.z()), 1.0, 1e-3);
  EXPECT_EQ(planes.planes[0].voxels, 300u * 300u);  // the floor, nothing of the boxes
  // Off the floor: the two boxes are two segments.
  std::vector<uint8_t> off(map.size());
  for (uint32_t i = 0; i < map.size(); ++i) off[i] = planes.plane_of[i] < 0;
  const VoxelComponents segments = ConnectedComponents(map, off, 3);
  EXPECT_EQ(segments.count(), 2u);
  // Both boxes labeled "box": two objects with their centroids and boxes.
  LabelClouds clouds(1);
  std::vector<uint32_t> boxes;
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (off[i]) boxes.push_back(i);
  }
  clouds.Add(0, boxes, map);
  const std::vector<MapObject> objects = ExtractObjects(map, clouds, {"box"}, {});
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].id, 1);
  EXPECT_EQ(objects[1].id, 2);
  EXPECT_LT((objects[0].centroid_W - Eigen::Vector3f(0.705f, 0.655f, 0.245f)).norm(), 0.005);
  EXPECT_LT((objects[1].centroid_W - Eigen::Vector3f(2.055f, 1.705f, 0.345f)).norm(), 0.005);
  EXPECT_LT((objects[1].aabb_min_W - Eigen::Vector3f(1.805f, 1.505f, 0.045f)).norm(), 1e-4);
  EXPECT_LT((objects[1].aabb_max_W - Eigen::Vector3f(2.305f, 1.905f, 0.645f)).norm(), 1e-4);
  EXPECT_EQ(objects[0].voxels.size() + objects[1].voxels.size(), boxes.size());
  // The oriented box of an axis-aligned box: its sides (0.6, 0.5, 0.4) and a rotation.
  Eigen::Vector3d extents = objects[1].obb.extents_m;
  std::sort(extents.data(), extents.data() + 3);
  EXPECT_LT((extents - Eigen::Vector3d(0.4, 0.5, 0.6)).norm(), 1e-3);
  EXPECT_LT((objects[1].obb.center_W - Eigen::Vector3d(2.055, 1.705, 0.345)).norm(), 1e-3);
  EXPECT_NEAR(objects[1].obb.R_W_B.determinant(), 1.0, 1e-6);
  // A minimum size drops the smaller box (0.4 x 0.3 x 0.4 m: about 8400
  // surface voxels; the other about 15000).
  ObjectConfig big;
  big.min_points = 12000;
  EXPECT_EQ(ExtractObjects(map, clouds, {"box"}, {}, big).size(), 1u);
}

TEST(Objects, TheCentroidWeighsASurfaceThickenedByDepthNoiseByItsArea) {
  // A 0.4 m box whose front face (x = 0.505) was seen from afar: depth noise
  // spread it over four layers of voxels, in front of it. The plain mean of
  // the voxels leans 6-7 cm towards that face; the surface centroid stays
  // within 1.5 cm of the box's centre (the noisy face's layers themselves
  // are centred 1.5 cm in front of the face).
  ColorCloud cloud;
  const Eigen::Vector3d lo(0.505, 0.505, 0.505), hi(0.905, 0.905, 0.905);
  AddBoxSurface(cloud, lo, hi);
  for (int layer = 1; layer <= 3; ++layer) {
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += kVoxelM) {
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += kVoxelM) AddPoint(cloud, lo.x() - layer * kVoxelM, y, z);
    }
  }
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const std::vector<MapObject> objects = ExtractObjects(map, AllInOneLabel(map), {"box"}, {});
  ASSERT_EQ(objects.size(), 1u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (uint32_t v : objects[0].voxels) mean += map.Position(v).cast<double>();
  mean /= static_cast<double>(objects[0].voxels.size());
  const Eigen::Vector3f centre(0.705f, 0.705f, 0.705f);
  EXPECT_GT((mean.cast<float>() - centre).norm(), 0.05);  // what the plain mean gives
  EXPECT_LT((objects[0].centroid_W - centre).norm(), 0.015);
  // Across the thick face the box is symmetric, but for the 2 cm cells'
  // grid, which does not centre on it: within a voxel.
  EXPECT_NEAR(objects[0].centroid_W.y(), 0.705f, 0.005);
  EXPECT_NEAR(objects[0].centroid_W.z(), 0.705f, 0.005);
  // The boxes are the voxels', as before.
  EXPECT_LT((objects[0].aabb_min_W - Eigen::Vector3f(0.475f, 0.505f, 0.505f)).norm(), 1e-4);
}

TEST(Objects, TheCentroidLeavesOutVoxelsOfTooFewDepthSamples) {
  // A 0.4 m box seen 4 times, and depth noise 4 cm in front of its x = 0.505
  // face: single samples every 3 cm, which the object's segment took in.
  // Sparse, each noise voxel weighs as much as a patch of surface and pulls
  // the centroid towards the noise; left out (fewer than 3 samples), the
  // centroid is that of the box alone (within 5 mm of its centre: the 2 cm
  // cells' grid does not centre on it).
  ColorCloud box, noise;
  const Eigen::Vector3d lo(0.505, 0.505, 0.505), hi(0.905, 0.905, 0.905);
  AddBoxSurface(box, lo, hi);
  for (double y = lo.y(); y <= hi.y() + 1e-9; y += 3 * kVoxelM) {
    for (double z = lo.z(); z <= hi.z() + 1e-9; z += 3 * kVoxelM) AddPoint(noise, lo.x() - 4 * kVoxelM, y, z);
  }
  VoxelMap map(kVoxelM);
  for (int view = 0; view < 4; ++view) map.Insert(box);
  const Eigen::Vector3f alone = ExtractObjects(map, AllInOneLabel(map), {"box"}, {}).at(0).centroid_W;
  map.Insert(noise);
  const Eigen::Vector3f centre(0.705f, 0.705f, 0.705f);
  EXPECT_LT((alone - centre).norm(), 0.005);
  ObjectConfig config;
  const std::vector<MapObject> all = ExtractObjects(map, AllInOneLabel(map), {"box"}, {}, config);
  ASSERT_EQ(all.size(), 1u);
  ASSERT_EQ(all[0].voxels.size(), map.size());  // the noise is part of the object
  EXPECT_LT(all[0].centroid_W.x(), centre.x() - 0.02f);
  config.centroid_min_samples = 3;
  const std::vector<MapObject> surface = ExtractObjects(map, AllInOneLabel(map), {"box"}, {}, config);
  ASSERT_EQ(surface.size(), 1u);
  EXPECT_EQ(surface[0].centroid_W, alone);
  // The boxes still hold every voxel.
  EXPECT_EQ(surface[0].aabb_min_W, all[0].aabb_min_W);
  EXPECT_NEAR(surface[0].aabb_min_W.x(), 0.465f, 1e-4);
  // The map read back from its voxels (cloud.pcd), with their counts: the
  // same centroid; with one sample each, fewer than 10 qualify and every
  // voxel counts.
  ColorCloud means;
  std::vector<uint32_t> samples;
  for (uint32_t v = 0; v < map.size(); ++v) means.push_back(map.Point(v)), samples.push_back(map.Count(v));
  const VoxelMap restored = VoxelMap::FromVoxels(map.voxel_m(), means, samples);
  const std::vector<MapObject> given = ExtractObjects(restored, AllInOneLabel(restored), {"box"}, {}, config);
  ASSERT_EQ(given.size(), 1u);
  EXPECT_EQ(given[0].centroid_W, surface[0].centroid_W);
  const VoxelMap ones = VoxelMap::FromVoxels(map.voxel_m(), means, std::vector<uint32_t>(map.size(), 1));
  const std::vector<MapObject> none_enough = ExtractObjects(ones, AllInOneLabel(ones), {"box"}, {}, config);
  ASSERT_EQ(none_enough.size(), 1u);
  EXPECT_EQ(none_enough[0].centroid_W, all[0].centroid_W);
}

TEST(Objects, KMeansWithAGivenCountSplitsTwoTouchingBoxes) {
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.005, 0.005, 0.005}, {0.405, 0.405, 0.405});
  AddBoxSurface(cloud, {0.415, 0.005, 0.005}, {0.815, 0.405, 0.405});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const LabelClouds clouds = AllInOneLabel(map);
  EXPECT_EQ(ExtractObjects(map, clouds, {"box"}, {}).size(), 1u);  // touching: one component
  ObjectConfig two;
  two.expect = ParseExpect("box=2");
  std::vector<MapObject> objects = ExtractObjects(map, clouds, {"box"}, {}, two);
  ASSERT_EQ(objects.size(), 2u);
  // Each instance holds mostly one box: k-means is least squares, and the
  // two shared faces in the middle pull its split 5 cm short of x = 0.41 m
  // (measured purity 0.81 and 1.0).
  for (const MapObject& o : objects) {
    size_t left = 0;
    for (uint32_t v : o.voxels) left += map.Position(v).x() < 0.41f;
    const double purity = static_cast<double>(std::max(left, o.voxels.size() - left)) / o.voxels.size();
    EXPECT_GE(purity, 0.75) << "object " << o.id;
  }
  EXPECT_LT(std::min(objects[0].centroid_W.x(), objects[1].centroid_W.x()), 0.3);
  EXPECT_GT(std::max(objects[0].centroid_W.x(), objects[1].centroid_W.x()), 0.52);
  ObjectConfig unknown;
  unknown.expect = ParseExpect("chair=2");
  EXPECT_THROW(ExtractObjects(map, clouds, {"box"}, {}, unknown), UsageError);
}

TEST(Objects, ThreadsTakeTheLabelsAndChangeNoObject) {
  // Four boxes under three labels (one split by k-means): the same objects,
  // ids and boxes with one thread and with three.
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.005, 0.005, 0.005}, {0.405, 0.405, 0.405});
  AddBoxSurface(cloud, {0.415, 0.005, 0.005}, {0.815, 0.405, 0.405});
  AddBoxSurface(cloud, {1.505, 0.005, 0.005}, {1.805, 0.305, 0.305});
  AddBoxSurface(cloud, {2.505, 0.005, 0.005}, {2.705, 0.205, 0.605});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  LabelClouds clouds(3);
  std::vector<std::vector<uint32_t>> of_label(3);
  for (uint32_t i = 0; i < map.size(); ++i) {
    const float x = map.Position(i).x();
    of_label[x < 1.0f ? 0 : x < 2.0f ? 1 : 2].push_back(i);
  }
  for (int l = 0; l < 3; ++l) clouds.Add(l, of_label[l], map);
  ObjectConfig one, three;
  one.expect = three.expect = ParseExpect("a=2");
  one.threads = 1, three.threads = 3;
  const std::vector<MapObject> serial = ExtractObjects(map, clouds, {"a", "b", "c"}, {}, one);
  const std::vector<MapObject> parallel = ExtractObjects(map, clouds, {"a", "b", "c"}, {}, three);
  ASSERT_EQ(serial.size(), 4u);
  ASSERT_EQ(parallel.size(), serial.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(parallel[i].id, static_cast<int>(i) + 1);
    EXPECT_EQ(parallel[i].label, serial[i].label);
    EXPECT_EQ(parallel[i].voxels, serial[i].voxels);
    EXPECT_EQ(parallel[i].aabb_min_W, serial[i].aabb_min_W);
    EXPECT_EQ(parallel[i].aabb_max_W, serial[i].aabb_max_W);
  }
  EXPECT_EQ(serial[0].label, 0);
  EXPECT_EQ(serial[3].label, 2);
  ObjectConfig none;
  none.threads = 0;
  EXPECT_THROW(ExtractObjects(map, clouds, {"a", "b", "c"}, {}, none), UsageError);
}

/// Pieces of one object that the voxels leave apart (a desk's top and its
/// side panel 6 cm apart, side by side) are one object when their posts lie
/// within --object-merge.
TEST(Objects, PiecesJoinedByNearbyPostsAreOneObject) {
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.005, 0.005, 0.005}, {0.305, 0.305, 0.505});
  AddBoxSurface(cloud, {0.365, 0.005, 0.005}, {0.405, 0.305, 0.505});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const LabelClouds clouds = AllInOneLabel(map);
  EXPECT_EQ(ExtractObjects(map, clouds, {"desk"}, {}).size(), 2u);  // two pieces
  const std::vector<SupportPoint> posts = {{Eigen::Vector3f(0.305f, 0.155f, 0.305f), 0, 0.9f, 0, 0},
                                           {Eigen::Vector3f(0.405f, 0.155f, 0.305f), 0, 0.9f, 1, 0}};
  ObjectConfig wide;
  wide.post_merge_m = 0.2;
  const std::vector<MapObject> joined = ExtractObjects(map, clouds, {"desk"}, posts, wide);
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_EQ(joined[0].voxels.size(), map.size());
  ObjectConfig near_only;
  near_only.post_merge_m = 0.05;  // the posts are 10 cm apart
  EXPECT_EQ(ExtractObjects(map, clouds, {"desk"}, posts, near_only).size(), 2u);
}

namespace {

// Three pieces of one label in a row along x, 40 cm apart (no distance rule
// joins them), each with a post at its top's centre.
struct ThreePieces {
  VoxelMap map{kVoxelM};
  std::vector<Eigen::Vector3f> top;  // a point on each piece's top
  std::vector<SupportPoint> posts;
  ThreePieces() {
    ColorCloud cloud;
    for (int k = 0; k < 3; ++k) {
      const double x0 = 0.005 + 0.7 * k;
      AddBoxSurface(cloud, {x0, 0.005, 0.005}, {x0 + 0.3, 0.305, 0.405});
      top.emplace_back(static_cast<float>(x0 + 0.15), 0.155f, 0.405f);
      posts.push_back({top.back(), 0, 0.9f, static_cast<uint32_t>(k), 0});
    }
    map.Insert(cloud);
  }
  // A box of `frame` with `ends` beam ends on each of `pieces`.
  void AddBox(DetectionFootprints& fp, uint32_t frame, const std::vector<int>& pieces, int ends = 4) const {
    fp.BeginBox(0, frame);
    for (int k : pieces) {
      for (int e = 0; e < ends; ++e) fp.AddEnd(top[k] + Eigen::Vector3f(0.02f * e, 0, 0));
    }
  }
};

}  // namespace

/// Pieces of one object that no distance joins (a desk's top on both sides
/// of the chair in front of it) are one object when the same boxes reached
/// them: at least --object-box-share of the boxes that reached the one, each
/// box with 2 or more beam ends on both, and two boxes at least (one, when
/// one box alone reached the one).
TEST(Objects, PiecesTheSameBoxesReachedAreOneObject) {
  const ThreePieces s;
  const LabelClouds clouds = AllInOneLabel(s.map);
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts).size(), 3u);  // no footprints
  DetectionFootprints fp;
  for (uint32_t f = 0; f < 4; ++f) s.AddBox(fp, f, {0, 1});  // 4 boxes on pieces 0 and 1
  s.AddBox(fp, 4, {1});                                         // 1 more on piece 1: 4 of its 5
  for (uint32_t f : {5u, 7u}) s.AddBox(fp, f, {0});            // 2 more on piece 0: 4 of its 6
  s.AddBox(fp, 5, {2});
  s.AddBox(fp, 6, {1, 2}, 1);  // one end each: too few to reach them
  BoxJoinReport report;
  std::vector<MapObject> objects = ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &fp, &report);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(report.joined, 1);
  EXPECT_EQ(report.dropped + report.split, 0);
  EXPECT_NEAR(objects[0].centroid_W.x(), 0.5, 0.02);  // pieces 0 and 1
  EXPECT_NEAR(objects[1].centroid_W.x(), 1.555, 0.02);
  ObjectConfig strict;
  strict.box_share = 0.9;  // 4 of the 5 boxes that reached piece 1 (the fewer) are too few
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, strict, &fp).size(), 3u);
  ObjectConfig off;
  off.box_share = 0;
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, off, &fp).size(), 3u);
  // 4 of the 9 boxes that reached piece 2 reached piece 0 too: one object
  // by default (0.4), two with 0.5.
  DetectionFootprints some;
  for (uint32_t f = 0; f < 4; ++f) s.AddBox(some, f, {0, 2});
  for (uint32_t f = 4; f < 9; ++f) s.AddBox(some, f, {2});
  for (uint32_t f = 9; f < 18; ++f) s.AddBox(some, f, {0});
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &some).size(), 2u);
  ObjectConfig half;
  half.box_share = 0.5;
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, half, &some).size(), 3u);
  // A piece that one box alone reached, mostly, is joined to the piece that
  // box reached too; two boxes are needed once a piece was reached twice.
  DetectionFootprints once;
  for (uint32_t f = 0; f < 3; ++f) s.AddBox(once, f, {1});
  s.AddBox(once, 3, {1, 2, 2});  // 4 ends on piece 1, 8 on piece 2
  s.AddBox(once, 4, {0});
  ASSERT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &once).size(), 2u);
  s.AddBox(once, 5, {2});  // piece 2 reached twice now, with piece 1 once
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &once).size(), 3u);
  // Boxes of another label join nothing.
  DetectionFootprints other;
  for (uint32_t f = 0; f < 4; ++f) {
    other.BeginBox(1, f);
    for (int k : {0, 1}) other.AddEnd(s.top[k]), other.AddEnd(s.top[k]);
  }
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &other).size(), 3u);
}

/// The wall behind a desk, reached by a few beams of boxes that reached the
/// desk mostly: no object of its own (and too few boxes to join the desk).
TEST(Objects, APieceThatNoBoxReachedMostlyIsNoObject) {
  const ThreePieces s;
  const LabelClouds clouds = AllInOneLabel(s.map);
  DetectionFootprints fp;
  for (uint32_t f = 0; f < 4; ++f) s.AddBox(fp, f, {0}, 8);
  fp.BeginBox(0, 4);
  for (int e = 0; e < 8; ++e) fp.AddEnd(s.top[0]);
  for (int e = 0; e < 2; ++e) fp.AddEnd(s.top[2]);  // 2 of the box's 10 ends
  BoxJoinReport report;
  const std::vector<MapObject> objects = ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &fp, &report);
  ASSERT_EQ(objects.size(), 2u);  // piece 1, which no box reached, keeps its post's object
  EXPECT_EQ(report.dropped, 1);
  EXPECT_EQ(report.joined, 0);
  EXPECT_LT(objects[0].centroid_W.x(), 0.4);
  EXPECT_NEAR(objects[1].centroid_W.x(), 0.855, 0.02);
  // One box of its own makes it an object again.
  s.AddBox(fp, 5, {2});
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"desk"}, s.posts, {}, &fp).size(), 3u);
}

/// Two bookcases side by side are one piece of voxels; two boxes of one
/// frame, each with its ends on one of them, in two frames, split it in two
/// (k-means). One such frame, or two boxes whose ends lie close together
/// (a box hidden behind the object reaching it), split nothing.
TEST(Objects, APieceTwoBoxesOfAFrameReachedInTwoFramesIsSplit) {
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.005, 0.005, 0.005}, {1.605, 0.305, 0.805});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const LabelClouds clouds = AllInOneLabel(map);
  const Eigen::Vector3f left(0.4f, 0.155f, 0.805f), right(1.2f, 0.155f, 0.805f), near(0.6f, 0.155f, 0.805f);
  const std::vector<SupportPoint> posts = {{left, 0, 0.9f, 0, 0}, {right, 0, 0.9f, 1, 0}};
  auto box = [](DetectionFootprints& fp, uint32_t frame, const Eigen::Vector3f& at) {
    fp.BeginBox(0, frame);
    for (int e = 0; e < 4; ++e) fp.AddEnd(at + Eigen::Vector3f(0.02f * e, 0, 0));
  };
  DetectionFootprints one_frame;
  box(one_frame, 0, left), box(one_frame, 0, right), box(one_frame, 1, left);
  EXPECT_EQ(ExtractObjects(map, clouds, {"bookcase"}, posts, {}, &one_frame).size(), 1u);
  DetectionFootprints two_frames = one_frame;
  box(two_frames, 1, right);
  BoxJoinReport report;
  std::vector<MapObject> objects = ExtractObjects(map, clouds, {"bookcase"}, posts, {}, &two_frames, &report);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(report.split, 1);
  std::sort(objects.begin(), objects.end(),
            [](const MapObject& a, const MapObject& b) { return a.centroid_W.x() < b.centroid_W.x(); });
  EXPECT_NEAR(objects[0].centroid_W.x(), 0.4, 0.1);
  EXPECT_NEAR(objects[1].centroid_W.x(), 1.2, 0.1);
  ObjectConfig off;
  off.split_m = 0;
  EXPECT_EQ(ExtractObjects(map, clouds, {"bookcase"}, posts, off, &two_frames).size(), 1u);
  DetectionFootprints close;
  for (uint32_t f = 0; f < 2; ++f) box(close, f, left), box(close, f, near);  // 0.2 m apart
  EXPECT_EQ(ExtractObjects(map, clouds, {"bookcase"}, posts, {}, &close).size(), 1u);
}

/// Two chairs side by side: seen obliquely, one box reaches both; but a
/// frame with a box mostly on each shows two objects, and they stay two,
/// even when a third piece that boxes share with both would bridge them.
TEST(Objects, TwoBoxesOfOneFrameOnTwoPiecesKeepThemApart) {
  const ThreePieces s;
  const LabelClouds clouds = AllInOneLabel(s.map);
  DetectionFootprints shared;
  for (uint32_t f = 0; f < 3; ++f) s.AddBox(shared, f, {0, 1});
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"chair"}, s.posts, {}, &shared).size(), 2u);  // 0 and 1 joined
  DetectionFootprints apart = shared;
  s.AddBox(apart, 3, {0});
  s.AddBox(apart, 3, {1});  // frame 3: one box on each
  EXPECT_EQ(ExtractObjects(s.map, clouds, {"chair"}, s.posts, {}, &apart).size(), 3u);
  // Piece 2 shares boxes with 0 and with 1; 0 and 1 are still two objects.
  DetectionFootprints bridged = apart;
  for (uint32_t f = 4; f < 7; ++f) s.AddBox(bridged, f, {0, 2});
  for (uint32_t f = 7; f < 10; ++f) s.AddBox(bridged, f, {1, 2});
  const std::vector<MapObject> objects = ExtractObjects(s.map, clouds, {"chair"}, s.posts, {}, &bridged);
  ASSERT_EQ(objects.size(), 2u);
  for (const MapObject& o : objects) {
    const bool has0 = std::any_of(o.voxels.begin(), o.voxels.end(), [&](uint32_t v) { return s.map.Position(v).x() < 0.4; });
    const bool has1 = std::any_of(o.voxels.begin(), o.voxels.end(),
                                  [&](uint32_t v) { return std::abs(s.map.Position(v).x() - 0.855) < 0.2; });
    EXPECT_FALSE(has0 && has1);
  }
}

/// A file cabinet (0.5 x 0.4 x 1 m) whose front 0.2 m the labels call a
/// door: boxes of "file cabinet" in four frames reach its front and its
/// back; boxes of "door" in two other frames reach the front.
struct LookAlikeCabinet {
  static constexpr int kDoor = 0, kCabinet = 1;
  VoxelMap map{kVoxelM};
  LabelClouds clouds{2};
  std::vector<SupportPoint> posts;
  Eigen::Vector3f front{1.005f, 0.705f, 0.5f}, top_front{1.1f, 0.705f, 1.005f}, top_back{1.4f, 0.705f, 1.005f};

  LookAlikeCabinet() {
    ColorCloud cloud;
    AddBoxSurface(cloud, {1.005, 0.505, 0.005}, {1.505, 0.905, 1.005});
    map.Insert(cloud);
    clouds.Add(kDoor, VoxelsIn(map, {1.0f, 0.5f, 0.0f}, {1.2f, 0.91f, 1.01f}), map);
    clouds.Add(kCabinet, VoxelsIn(map, {1.2001f, 0.5f, 0.0f}, {1.51f, 0.91f, 1.01f}), map);
    posts = {{front, kDoor, 0.7f, 0, 4}, {top_front, kDoor, 0.7f, 1, 5},
             {top_back, kCabinet, 0.8f, 2, 0}, {Eigen::Vector3f(1.505f, 0.705f, 0.5f), kCabinet, 0.8f, 3, 1}};
  }
  const std::vector<std::string> names = {"door", "file cabinet"};

  void AddBox(DetectionFootprints& fp, int label, uint32_t frame, const std::vector<Eigen::Vector3f>& ends) const {
    fp.BeginBox(static_cast<uint16_t>(label), frame);
    for (const Eigen::Vector3f& e : ends) fp.AddEnd(e), fp.AddEnd(e);
  }
  /// Frames 0-3: boxes of "file cabinet" on the front and the back; frames
  /// 4-5: boxes of "door" on the front.
  DetectionFootprints SeenUnderBothLabels() const {
    DetectionFootprints fp;
    for (uint32_t f = 0; f < 4; ++f) AddBox(fp, kCabinet, f, {front, top_back});
    for (uint32_t f : {4u, 5u}) AddBox(fp, kDoor, f, {front, top_front});
    return fp;
  }
};

TEST(Objects, AnObjectSeenUnderALookAlikeLabelInOtherFramesIsOneObject) {
  const LookAlikeCabinet s;
  const std::vector<std::string>& names = s.names;
  DetectionFootprints fp = s.SeenUnderBothLabels();
  BoxJoinReport report;
  const std::vector<MapObject> objects = ExtractObjects(s.map, s.clouds, names, s.posts, {}, &fp, &report);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].label, s.kCabinet);  // its boxes reached it in 4 frames, the door's in 2
  EXPECT_EQ(objects[0].voxels.size(), s.map.size());
  EXPECT_EQ(report.look_alikes, 1);
  EXPECT_NEAR(objects[0].centroid_W.x(), 1.255, 0.01);
  // Off: the door in front of the cabinet's back (it lies mostly outside the
  // back's box, so only the boxes that reached both told they are one).
  ObjectConfig off;
  off.look_alike_share = 0;
  EXPECT_EQ(ExtractObjects(s.map, s.clouds, names, s.posts, off, &fp).size(), 2u);
  DetectionFootprints back_only;
  for (uint32_t f = 0; f < 4; ++f) s.AddBox(back_only, s.kCabinet, f, {s.top_back});
  for (uint32_t f : {4u, 5u}) s.AddBox(back_only, s.kDoor, f, {s.front, s.top_front});
  EXPECT_EQ(ExtractObjects(s.map, s.clouds, names, s.posts, {}, &back_only).size(), 2u);
  // Seen under both labels in one frame: two objects (a microwave on a table).
  s.AddBox(fp, s.kDoor, 2, {s.front, s.top_front});
  EXPECT_EQ(ExtractObjects(s.map, s.clouds, names, s.posts, {}, &fp).size(), 2u);
}

TEST(Objects, TheStepRelabelsALookAlikesVoxelsOnlyWhenItRefinesTheLabels) {
  const LookAlikeCabinet s;
  const std::vector<std::string>& names = s.names;
  DetectionFootprints fp = s.SeenUnderBothLabels();
  ObjectsStepConfig config;  // segments: the cabinet is one segment, 40 % of it "door": no label takes it whole
  config.planes.z_up = false;  // a cabinet in the air: its bottom would be the floor
  const ObjectsStepResult refined = RunObjectsStep(s.map, names, s.clouds, s.posts, {}, Intrinsics{}, config, &fp);
  ASSERT_EQ(refined.objects.size(), 1u);
  ASSERT_TRUE(refined.refined_clouds.has_value());
  EXPECT_EQ(refined.refined_clouds->PointCount(s.kDoor), 0u);
  EXPECT_EQ(refined.refined_clouds->PointCount(s.kCabinet), s.map.size());
  config.refine.mode = RefineMode::kNone;  // the labels point by point, the object merged all the same
  const ObjectsStepResult none = RunObjectsStep(s.map, names, s.clouds, s.posts, {}, Intrinsics{}, config, &fp);
  EXPECT_EQ(none.objects.size(), 1u);
  EXPECT_FALSE(none.refined_clouds.has_value());
}

/// A chair's seat and back over its base, the column between them hidden
/// by the seat: one object without any post, as the seat stands over the
/// base. The same pieces side by side stay two, and so do pieces further
/// apart in height than the stack gap.
TEST(Objects, PiecesStackedOverOneAnotherAreOneObject) {
  auto objects_of = [](const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes,
                       const ObjectConfig& config) {
    ColorCloud cloud;
    for (const auto& [lo, hi] : boxes) AddBoxSurface(cloud, lo, hi);
    VoxelMap map(kVoxelM);
    map.Insert(cloud);
    const LabelClouds clouds = AllInOneLabel(map);
    return ExtractObjects(map, clouds, {"chair"}, {}, config);
  };
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> base{{0.005, 0.005, 0.005}, {0.605, 0.605, 0.055}};
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> seat{{0.065, 0.065, 0.435}, {0.545, 0.545, 0.505}};
  const std::vector<MapObject> chair = objects_of({base, seat}, {});
  ASSERT_EQ(chair.size(), 1u);
  EXPECT_NEAR(chair[0].aabb_max_W.z(), 0.505, 1e-4);
  EXPECT_NEAR(chair[0].aabb_min_W.z(), 0.005, 1e-4);
  // Beside the base (1 m along x) at the same height: two objects.
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> beside{{1.065, 0.065, 0.435}, {1.545, 0.545, 0.505}};
  EXPECT_EQ(objects_of({base, beside}, {}).size(), 2u);
  // The seat is 0.38 m over the base's top: two with a stack gap of 0.3 m,
  // and two by default 0.85 m over it.
  ObjectConfig tight;
  tight.stack_gap_m = 0.3;
  EXPECT_EQ(objects_of({base, seat}, tight).size(), 2u);
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> high{{0.065, 0.065, 0.905}, {0.545, 0.545, 0.975}};
  EXPECT_EQ(objects_of({base, high}, {}).size(), 2u);
  // A piece whose footprint shares less than stack_overlap with the base's
  // (one 10 cm column of cells in seven) stays apart.
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> edge{{0.605, 0.005, 0.435}, {1.205, 0.605, 0.505}};
  EXPECT_EQ(objects_of({base, edge}, {}).size(), 2u);
}

/// Two chairs side by side over one base piece (their bases, joined by the
/// noise over the floor): the stacking joins the three, but a frame with a
/// box mostly on each seat, the seats 0.74 m apart, shows two objects; the
/// base is shared out by k-means on x and y.
TEST(Objects, TwoSeatsOverOneBaseAreTwoObjectsWhenAFramesBoxesKeepThemApart) {
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.005, 0.005, 0.005}, {1.305, 0.505, 0.055});
  AddBoxSurface(cloud, {0.065, 0.065, 0.435}, {0.505, 0.445, 0.505});
  AddBoxSurface(cloud, {0.805, 0.065, 0.435}, {1.245, 0.445, 0.505});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const LabelClouds clouds = AllInOneLabel(map);
  EXPECT_EQ(ExtractObjects(map, clouds, {"chair"}, {}, {}).size(), 1u);
  DetectionFootprints fp;
  for (const float x : {0.285f, 1.025f}) {
    fp.BeginBox(0, 0);
    for (int e = 0; e < 4; ++e) fp.AddEnd(Eigen::Vector3f(x + 0.02f * e, 0.255f, 0.505f));
  }
  BoxJoinReport report;
  std::vector<MapObject> objects = ExtractObjects(map, clouds, {"chair"}, {}, {}, &fp, &report);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(report.split, 1);
  std::sort(objects.begin(), objects.end(),
            [](const MapObject& a, const MapObject& b) { return a.centroid_W.x() < b.centroid_W.x(); });
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(objects[i].centroid_W.x(), i == 0 ? 0.29 : 1.02, 0.1) << "object " << i;
    EXPECT_NEAR(objects[i].aabb_min_W.z(), 0.005, 1e-4) << "object " << i << " has its part of the base";
    EXPECT_NEAR(objects[i].aabb_max_W.z(), 0.505, 1e-4) << "object " << i;
  }
  // Boxes whose ends lie closer than --object-split (a box hidden behind a
  // chair reaching its seat) keep the three one object.
  ObjectConfig far;
  far.split_m = 1.0;
  EXPECT_EQ(ExtractObjects(map, clouds, {"chair"}, {}, far, &fp).size(), 1u);
  ObjectConfig off;
  off.split_m = 0;  // --object-split 0: no split of either kind
  EXPECT_EQ(ExtractObjects(map, clouds, {"chair"}, {}, off, &fp).size(), 1u);
}

TEST(Objects, ExpectParsesLabelCountsAndNamesBadItems) {
  const auto e = ParseExpect("chair=4, desk=3,file cabinet=2");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e.at("chair"), 4);
  EXPECT_EQ(e.at("file cabinet"), 2);
  EXPECT_TRUE(ParseExpect("").empty());
  for (const char* bad : {"chair", "chair=", "chair=0", "chair=x", "=3", "chair=2,chair=3", "chair=2.5"}) {
    EXPECT_THROW(ParseExpect(bad), UsageError) << bad;
  }
}

/// A wall x = 0.005 (3 m wide in y, 2.5 m tall) on a floor; a door region
/// (y 1.0-1.9, z 0-2.0) in the wall with door posts on it; the influence
/// labeled "door" 0.3 m beyond the door on the wall (the spill). A box in
/// front of the wall, a third labeled "box" by its posts, the rest
/// unlabeled; and posts of the box's label that its detection box put on the
/// wall behind it (a minority of the box's posts), and a patch of floor
/// with its own "box" posts, which the floor does not keep.
TEST(Objects, SegmentVotingKeepsADoorInAWallAndLabelsAWholeBox) {
  ColorCloud cloud;
  AddFloor(cloud);
  for (double y = 0.005; y < 3.0; y += kVoxelM) {
    for (double z = 0.015; z < 2.5; z += kVoxelM) AddPoint(cloud, 0.005, y, z);
  }
  AddBoxSurface(cloud, {1.005, 0.305, 0.045}, {1.405, 0.705, 0.545});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const int kDoor = 0, kBox = 1;
  LabelClouds clouds(2);
  clouds.Add(kDoor, VoxelsIn(map, {0, 0.7f, 0.01f}, {0.01f, 2.2f, 2.3f}), map);  // door + 0.3 m spill
  const std::vector<uint32_t> box_voxels = VoxelsIn(map, {1.0f, 0.3f, 0.04f}, {1.41f, 0.71f, 0.55f});
  std::vector<uint32_t> box_labeled;
  for (size_t i = 0; i < box_voxels.size(); i += 3) box_labeled.push_back(box_voxels[i]);
  clouds.Add(kBox, box_labeled, map);
  std::vector<SupportPoint> support;
  uint32_t id = 0;
  for (double y = 1.05; y < 1.9; y += 0.1) {
    for (double z = 0.1; z < 2.0; z += 0.1) support.push_back({Eigen::Vector3f(0.005f, y, z), kDoor, 0.9f, id++, 0});
  }
  for (double y = 0.35; y < 0.7; y += 0.05) {
    for (double z = 0.1; z < 0.5; z += 0.05) support.push_back({Eigen::Vector3f(1.005f, y, z), kBox, 0.8f, id++, 0});
  }
  for (double y = 0.35; y < 0.7; y += 0.1) support.push_back({Eigen::Vector3f(0.005f, y, 0.3f), kBox, 0.8f, id++, 0});
  // A patch of floor labeled "box" with posts on it, apart from the box:
  // what a box's beams put on the floor in front of it.
  clouds.Add(kBox, VoxelsIn(map, {2.0f, 2.0f, 0}, {2.4f, 2.4f, 0.01f}), map);
  for (double x = 2.05; x < 2.4; x += 0.1) {
    for (double y = 2.05; y < 2.4; y += 0.1) support.push_back({Eigen::Vector3f(x, y, 0.005f), kBox, 0.8f, id++, 0});
  }
  const DominantPlanes planes = FindDominantPlanes(map);
  ASSERT_EQ(planes.planes.size(), 2u);  // the floor and the wall
  std::vector<uint8_t> off(map.size());
  for (uint32_t i = 0; i < map.size(); ++i) off[i] = planes.plane_of[i] < 0;
  const VoxelComponents segments = ConnectedComponents(map, off, 3);
  RefineConfig config;
  config.mode = RefineMode::kSegments;
  RefineReport report;
  const LabelClouds refined = RefineBySegments(map, clouds, planes, segments, support, config, &report);
  auto label_at = [&](float x, float y, float z, int label) {
    const int64_t v = map.Find(map.KeyOf(Eigen::Vector3f(x, y, z)));
    EXPECT_GE(v, 0);
    return v >= 0 && refined.Contains(static_cast<uint32_t>(v), label);
  };
  EXPECT_TRUE(label_at(0.005f, 1.45f, 1.0f, kDoor));   // the door keeps its label
  EXPECT_TRUE(label_at(0.005f, 1.02f, 1.0f, kDoor));   // to its edge (within 0.1 m of a post)
  EXPECT_FALSE(label_at(0.005f, 0.75f, 1.0f, kDoor));  // the spill onto the wall is gone
  EXPECT_FALSE(label_at(0.005f, 2.15f, 1.0f, kDoor));
  EXPECT_FALSE(label_at(0.005f, 0.5f, 0.3f, kBox));    // the box's posts on the wall keep nothing
  EXPECT_FALSE(label_at(2.205f, 2.205f, 0.005f, kBox));  // nor those on the floor
  // The whole box, a third of it labeled before, is "box" now.
  size_t box_after = 0;
  for (uint32_t v : box_voxels) box_after += refined.Contains(v, kBox);
  EXPECT_EQ(box_after, box_voxels.size());
  EXPECT_EQ(refined.PointCount(kBox), box_voxels.size());
  EXPECT_GT(report.plane_voxels_kept, 0u);
  EXPECT_EQ(report.voxels_before, clouds.PointCount(kDoor) + clouds.PointCount(kBox));
  // Labels on the floor kept on request: the floor patch keeps "box" near its posts.
  config.labels_on_floor = true;
  const LabelClouds on_floor = RefineBySegments(map, clouds, planes, segments, support, config);
  const int64_t floor_voxel = map.Find(map.KeyOf(Eigen::Vector3f(2.205f, 2.205f, 0.005f)));
  ASSERT_GE(floor_voxel, 0);
  EXPECT_TRUE(on_floor.Contains(static_cast<uint32_t>(floor_voxel), kBox));
}

// The floor is the lowest level that holds a share of the map with almost
// nothing below it: found on heights, so a floor that RANSAC missed (5-10 %
// of a room's voxels) is found all the same; a table top with chairs' legs
// under it is none.
TEST(Objects, TheFloorIsTheLowestLevelWithNothingBelowIt) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.004f);
  std::uniform_real_distribution<float> across(0.0f, 4.0f), up(0.0f, 0.7f);
  std::vector<Eigen::Vector3f> room;
  for (int i = 0; i < 10000; ++i) room.emplace_back(across(rng), across(rng), 0.75f + noise(rng));  // a table top
  std::vector<Eigen::Vector3f> with_floor = room;
  for (int i = 0; i < 1000; ++i) with_floor.emplace_back(across(rng), across(rng), 0.012f + noise(rng));
  EXPECT_NEAR(FindFloorHeight(with_floor, 0.02f), 0.012f, 0.002f);
  // Legs under the table: no level of 3 % below it, 9 % of the points under it.
  std::vector<Eigen::Vector3f> legs = room;
  for (int i = 0; i < 1000; ++i) legs.emplace_back(across(rng), across(rng), up(rng));
  EXPECT_TRUE(std::isnan(FindFloorHeight(legs, 0.02f)));
  EXPECT_TRUE(std::isnan(FindFloorHeight({}, 0.02f)));
}

// A box's label spread over the floor around it: the floor (1.2 m across,
// smaller than a dominant plane) is one segment with the box, which the
// vote gives the box's label whole; near the floor no voxel keeps it.
TEST(Objects, TheFloorKeepsNoLabelOffItsDominantPiecesEither) {
  ColorCloud cloud;
  for (double x = 0.005; x < 1.2; x += kVoxelM) {
    for (double y = 0.005; y < 1.2; y += kVoxelM) AddPoint(cloud, x, y, 0.005);
  }
  AddBoxSurface(cloud, {0.405, 0.405, 0.015}, {0.805, 0.805, 0.505});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const int kBox = 0;
  LabelClouds clouds(1);
  clouds.Add(kBox, VoxelsIn(map, {0.3f, 0.3f, 0}, {0.9f, 0.9f, 0.51f}), map);  // the box and a ring of floor
  std::vector<SupportPoint> support;
  uint32_t id = 0;
  for (double y = 0.45; y < 0.8; y += 0.05) {
    for (double z = 0.1; z < 0.5; z += 0.05) support.push_back({Eigen::Vector3f(0.405f, y, z), kBox, 0.8f, id++, 0});
  }
  const auto refine = [&](bool z_up, bool labels_on_floor, RefineReport* report) {
    PlaneConfig plane_config;
    plane_config.z_up = z_up;
    const DominantPlanes planes = FindDominantPlanes(map, plane_config);
    EXPECT_EQ(planes.voxels_on_planes, 0u);  // nothing dominant
    if (z_up) EXPECT_NEAR(planes.floor_z_m, 0.0065f, 0.0005f);  // the mean of the floor and the box's bottom row
    const VoxelComponents segments = ConnectedComponents(map, std::vector<uint8_t>(map.size(), 1), 3);
    RefineConfig config;
    config.labels_on_floor = labels_on_floor;
    return RefineBySegments(map, clouds, planes, segments, support, config, report);
  };
  const auto labeled = [&](const LabelClouds& refined, float x, float y, float z) {
    const int64_t v = map.Find(map.KeyOf(Eigen::Vector3f(x, y, z)));
    EXPECT_GE(v, 0);
    return v >= 0 && refined.Contains(static_cast<uint32_t>(v), kBox);
  };
  RefineReport report;
  const LabelClouds refined = refine(true, false, &report);
  EXPECT_TRUE(labeled(refined, 0.405f, 0.605f, 0.255f));    // the box's side
  EXPECT_TRUE(labeled(refined, 0.605f, 0.605f, 0.505f));    // and top
  EXPECT_FALSE(labeled(refined, 0.355f, 0.355f, 0.005f));   // the ring of floor
  EXPECT_FALSE(labeled(refined, 0.055f, 1.105f, 0.005f));   // the floor the vote gave the box
  EXPECT_FALSE(labeled(refined, 0.605f, 0.405f, 0.015f));   // the box's bottom row, on the floor
  EXPECT_EQ(report.floor_voxels_cleared, 120u * 120u + 41u * 41u + 2u * 41u + 2u * 39u);
  // Without the floor (a map in its first camera's frame), or with labels on
  // the floor kept, the vote's label stays on the floor.
  EXPECT_TRUE(labeled(refine(false, false, nullptr), 0.055f, 1.105f, 0.005f));
  EXPECT_TRUE(labeled(refine(true, true, nullptr), 0.355f, 0.355f, 0.005f));
}

TEST(Objects, AWallPartedByATableIsOneWallAndTableTopsStayOffPlanes) {
  ColorCloud cloud;
  // A 3 x 2.5 m wall at x = 0, a table top in front of it hiding a 10 cm
  // band: the piece under it spans 3 x 0.7 m, less than --plane-extent.
  for (double y = 0.005; y < 3.0; y += kVoxelM) {
    for (double z = 0.005; z < 2.5; z += kVoxelM) {
      if (z < 0.7 || z > 0.8) AddPoint(cloud, 0.005, y, z);
    }
  }
  // Two table tops of one height, apart: 1.6 x 1.6 m (dominant) and 0.8 x 0.8 m.
  for (double x = 0.505; x < 2.1; x += kVoxelM) {
    for (double y = 0.505; y < 2.1; y += kVoxelM) AddPoint(cloud, x, y, 0.755);
  }
  for (double x = 2.505; x < 3.3; x += kVoxelM) {
    for (double y = 0.505; y < 1.3; y += kVoxelM) AddPoint(cloud, x, y, 0.755);
  }
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const auto plane_at = [&](const DominantPlanes& planes, float x, float y, float z) {
    const int64_t v = map.Find(map.KeyOf(Eigen::Vector3f(x, y, z)));
    EXPECT_GE(v, 0);
    return v >= 0 ? planes.plane_of[static_cast<size_t>(v)] : -2;
  };
  PlaneConfig config;
  const DominantPlanes planes = FindDominantPlanes(map, config);
  const int wall = plane_at(planes, 0.005f, 1.505f, 1.505f);
  ASSERT_GE(wall, 0);
  EXPECT_NEAR(std::abs(planes.planes[wall].coefficients.x()), 1.0, 1e-3);
  EXPECT_EQ(plane_at(planes, 0.005f, 1.505f, 0.305f), wall);  // the wall under the table
  EXPECT_EQ(planes.planes[wall].voxels, 300u * 240u);
  EXPECT_GE(plane_at(planes, 1.005f, 1.005f, 0.755f), 0);   // the large top spans --plane-extent
  EXPECT_EQ(plane_at(planes, 2.805f, 0.805f, 0.755f), -1);  // the small one is a table, not a floor
  // In a map whose z is not up no plane is known to be a wall.
  config.z_up = false;
  const DominantPlanes first_camera = FindDominantPlanes(map, config);
  EXPECT_GE(plane_at(first_camera, 0.005f, 1.505f, 1.505f), 0);
  EXPECT_EQ(plane_at(first_camera, 0.005f, 1.505f, 0.305f), -1);
}

TEST(Objects, AWallIsVerticalInAMapWhoseZIsUpUnlessItLeans) {
  // A 3 x 2.5 m wall at x = 1 with depth noise across it (+-1.5 cm), and a
  // second one leaning 3 degrees (13 cm over its height) at y = 4.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.015, 0.015);
  ColorCloud cloud;
  const double lean = std::tan(3.0 * M_PI / 180.0);
  for (double y = 0.005; y < 3.0; y += kVoxelM) {
    for (double z = 0.005; z < 2.5; z += kVoxelM) AddPoint(cloud, 1.0 + noise(rng), y, z);
  }
  for (double x = 1.505; x < 4.5; x += kVoxelM) {
    for (double z = 0.005; z < 2.5; z += kVoxelM) AddPoint(cloud, x, 4.0 + lean * z, z);
  }
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const auto normal_at = [&](const DominantPlanes& planes, float x, float y, float z) {
    const int64_t v = map.Find(map.KeyOf(Eigen::Vector3f(x, y, z)));
    const int p = v >= 0 ? planes.plane_of[static_cast<size_t>(v)] : -1;
    EXPECT_GE(p, 0);
    return p >= 0 ? Eigen::Vector3f(planes.planes[p].coefficients.head<3>()) : Eigen::Vector3f::Zero();
  };
  PlaneConfig config;
  const DominantPlanes planes = FindDominantPlanes(map, config);
  EXPECT_EQ(normal_at(planes, 1.0f, 1.505f, 1.255f).z(), 0.0f);  // made vertical
  EXPECT_NEAR(std::abs(normal_at(planes, 3.005f, 4.066f, 1.255f).z()), std::sin(3.0 * M_PI / 180.0), 2e-3);
  config.z_up = false;  // no up to snap to: the noisy wall as RANSAC found it
  EXPECT_NE(normal_at(FindDominantPlanes(map, config), 1.0f, 1.505f, 1.255f).z(), 0.0f);
}

TEST(Objects, AnObjectOnAnotherWithPostsOfItsOwnKeepsItsLabels) {
  // A table top (1.2 x 0.8 m, a 2 cm slab) with a microwave box on it: one
  // segment. Most of it is labeled table, the microwave's voxels microwave,
  // and each has its posts.
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.505, 0.505, 0.705}, {1.705, 1.305, 0.725});
  AddBoxSurface(cloud, {0.805, 0.805, 0.735}, {1.105, 1.005, 0.895});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const int kTable = 0, kMicrowave = 1;
  LabelClouds clouds(2);
  const std::vector<uint32_t> microwave = VoxelsIn(map, {0.8f, 0.8f, 0.73f}, {1.11f, 1.01f, 0.9f});
  std::vector<uint8_t> is_microwave(map.size(), 0);
  for (uint32_t v : microwave) is_microwave[v] = 1;
  std::vector<uint32_t> table;
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (!is_microwave[i]) table.push_back(i);
  }
  clouds.Add(kTable, table, map);
  clouds.Add(kMicrowave, microwave, map);
  std::vector<SupportPoint> support;
  uint32_t id = 0;
  for (double x = 0.6; x < 1.7; x += 0.1) {
    for (double y = 0.6; y < 1.3; y += 0.1) support.push_back({Eigen::Vector3f(x, y, 0.725f), kTable, 0.9f, id++, 0});
  }
  for (double x = 0.85; x < 1.1; x += 0.1) {
    for (double y = 0.85; y < 1.0; y += 0.1) {
      support.push_back({Eigen::Vector3f(x, y, 0.895f), kMicrowave, 0.8f, id++, 0});
    }
  }
  ASSERT_EQ(support.size(), 77u + 6u);
  const std::vector<SupportPoint> all_support = support;
  DominantPlanes planes;  // none: the whole scene is off the planes
  planes.plane_of.assign(map.size(), -1);
  const VoxelComponents segments = ConnectedComponents(map, std::vector<uint8_t>(map.size(), 1), 3);
  ASSERT_EQ(segments.count(), 1u);
  ASSERT_GT(table.size(), (1 - 0.2) * map.size());  // table holds all but a fifth: the vote takes it whole
  RefineConfig config;
  const LabelClouds paper = RefineBySegments(map, clouds, planes, segments, support, config);
  EXPECT_EQ(paper.PointCount(kTable), map.size());
  EXPECT_EQ(paper.PointCount(kMicrowave), 0u);
  config.post_share = 0.1;  // the microwave's 6 posts against the table's 77: 0.078, below it
  EXPECT_EQ(RefineBySegments(map, clouds, planes, segments, support, config).PointCount(kMicrowave), 0u);
  config.post_share = 0.05;
  const LabelClouds kept = RefineBySegments(map, clouds, planes, segments, support, config);
  EXPECT_EQ(kept.PointCount(kMicrowave), microwave.size());
  EXPECT_EQ(kept.PointCount(kTable), table.size());
  // Two posts of another label are spill, whatever their share.
  config.post_share = 0.01;
  support.resize(support.size() - 4);
  EXPECT_EQ(RefineBySegments(map, clouds, planes, segments, support, config).PointCount(kMicrowave), 0u);
  // With its 6 posts the microwave keeps its voxels in the segment taken
  // whole when --segment-keep-posts is 6 or below; the table fills the rest.
  config.post_share = 0;
  config.keep_posts = 7;
  EXPECT_EQ(RefineBySegments(map, clouds, planes, segments, all_support, config).PointCount(kMicrowave), 0u);
  config.keep_posts = 6;
  const LabelClouds on_table = RefineBySegments(map, clouds, planes, segments, all_support, config);
  EXPECT_EQ(on_table.PointCount(kMicrowave), microwave.size());
  EXPECT_EQ(on_table.PointCount(kTable), table.size());
}

TEST(Objects, TheStepsFilesHoldEveryObject) {
  ColorCloud cloud;
  AddBoxSurface(cloud, {0.005, 0.005, 0.005}, {0.205, 0.205, 0.205});
  AddBoxSurface(cloud, {1.005, 0.005, 0.005}, {1.205, 0.205, 0.205});
  VoxelMap map(kVoxelM);
  map.Insert(cloud);
  const LabelClouds clouds = AllInOneLabel(map);
  std::vector<SupportPoint> support = {{Eigen::Vector3f(0.005f, 0.105f, 0.105f), 0, 0.5f, 7, 0},
                                       {Eigen::Vector3f(0.005f, 0.055f, 0.105f), 0, 0.7f, 9, 0}};
  // With posts, a piece that holds none is no object: only the first box.
  ASSERT_EQ(ExtractObjects(map, clouds, {"file cabinet"}, support).size(), 1u);
  support.push_back({Eigen::Vector3f(1.205f, 0.105f, 0.105f), 0, 0.4f, 3, 0});
  std::vector<MapObject> objects = ExtractObjects(map, clouds, {"file cabinet"}, support);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_NEAR(objects[0].score, 0.6, 1e-6);
  EXPECT_EQ(objects[0].support, (std::vector<uint32_t>{7, 9}));
  EXPECT_NEAR(objects[1].score, 0.4, 1e-6);
  // An object whose posts the detector scored low on average is none
  // (--min-object-score); the others are numbered from 1 again.
  std::vector<SupportPoint> weak_first = support;
  weak_first[0].score = weak_first[1].score = 0.3f;
  ObjectConfig confident;
  confident.min_score = 0.35;
  const std::vector<MapObject> kept = ExtractObjects(map, clouds, {"file cabinet"}, weak_first, confident);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].id, 1);
  EXPECT_EQ(kept[0].support, (std::vector<uint32_t>{3}));
  confident.min_score = 0;
  EXPECT_EQ(ExtractObjects(map, clouds, {"file cabinet"}, weak_first, confident).size(), 2u);
  EXPECT_EQ(ExtractObjects(map, clouds, {"file cabinet"}, weak_first).size(), 1u);  // the default 0.4
  // Without posts every piece is an object, and none has a score.
  EXPECT_EQ(ExtractObjects(map, clouds, {"file cabinet"}, {})[1].score, -1);
  // Frames: a camera at x = 0.6 looking along -x... sees the first; one looking away sees none.
  Intrinsics k;
  Eigen::Isometry3d looking_at_first = Eigen::Isometry3d::Identity();
  looking_at_first.linear() << 0, 0, -1, 1, 0, 0, 0, -1, 0;  // camera z = world -x
  looking_at_first.translation() = Eigen::Vector3d(1.0, 0.105, 0.105);
  AddViewingFrames(objects, {Eigen::Isometry3d::Identity(), looking_at_first}, k);
  EXPECT_EQ(objects[0].frames, (std::vector<int>{1}));
  const std::string dir = (std::filesystem::temp_directory_path() / "semap-test-objects").string();
  std::filesystem::remove_all(dir);
  {
    OutputDir out(dir, {"map"});
    WriteObjectFiles(out, map, objects, {"file cabinet"});
    out.Commit();
  }
  const std::vector<ObjectRecord> back = ReadObjectsJson(dir + "/objects.json");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].label, "file cabinet");
  EXPECT_EQ(back[0].points, objects[0].voxels.size());
  EXPECT_EQ(back[0].posts, (std::vector<int>{7, 9}));
  ASSERT_TRUE(back[0].score.has_value());
  EXPECT_EQ(back[1].posts, (std::vector<int>{3}));
  EXPECT_TRUE(std::filesystem::exists(dir + "/objects/file_cabinet_1.pcd"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/objects/file_cabinet_2.pcd"));
  std::ifstream csv(dir + "/objects.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(header.substr(0, 32), "id,label,centroid_x,centroid_y,c");
  EXPECT_EQ(row.substr(0, 15), "1,file cabinet,");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace semap

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/grid/grid.hpp"
#include "semap/grid/grid_file.hpp"
#include "semap/mapping/beam.hpp"
#include "semap/mapping/post_map.hpp"
#include "semap/mapping/posts_file.hpp"
#include "semap/mapping/posts_method.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

// A 64x48 camera looking down +z of W from (0.05, 0.05, 0): the centre pixel's
// ray runs through the middle of the voxel column x = y = 0 at 10 cm voxels.
Intrinsics SmallCamera() {
  Intrinsics k;
  k.fx = k.fy = 50.0;
  k.cx = 31.5;
  k.cy = 23.5;
  k.width = 64;
  k.height = 48;
  k.depth_scale = 1000.0;
  return k;
}

Eigen::Isometry3d CameraPose() {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.translation() = Eigen::Vector3d(0.05, 0.05, 0.0);
  return T_W_C;
}

RgbdImage Frame(double timestamp, uint16_t depth_mm) {
  RgbdImage frame;
  frame.timestamp = timestamp;
  frame.depth = cv::Mat(48, 64, CV_16UC1, cv::Scalar(depth_mm));
  return frame;
}

BoxDetection Box(const std::string& label, float score, float x_min, float y_min, float x_max, float y_max) {
  BoxDetection d;
  d.label = label;
  d.score = score;
  d.x_min = x_min;
  d.y_min = y_min;
  d.x_max = x_max;
  d.y_max = y_max;
  return d;
}

// Post positions are stored on the 2^-11 m lattice: equal up to half a step.
bool OnLattice(const Eigen::Vector3f& stored, const Eigen::Vector3f& expected) {
  return (stored - expected).cwiseAbs().maxCoeff() <= 0.5 * kPostLatticeM + 1e-6;
}

ColorCloud Points(const std::vector<Eigen::Vector3f>& points) {
  ColorCloud cloud;
  for (const auto& p : points) {
    pcl::PointXYZRGB q;
    q.x = p.x();
    q.y = p.y();
    q.z = p.z();
    cloud.push_back(q);
  }
  return cloud;
}

// Every post of `map` with its alternatives, in the map's order.
struct StoredPost {
  Post post;
  PostAlternatives alternatives;
};
std::vector<StoredPost> Stored(const PostMap& map) {
  std::vector<StoredPost> out;
  map.ForEachPost([&](const Post& p, const PostAlternatives& alts) { out.push_back({p, alts}); });
  return out;
}

// One beam per box and no decay unless a test sets them.
PostsConfig OneBeam() {
  PostsConfig config;
  config.beams = 1;
  config.decay = 0.0;
  return config;
}

TEST(Posts, CastBeamVisitsEveryVoxelInOrder) {
  // Two voxels off the beam span the map's extent over the whole walk.
  VoxelMap empty(0.1);
  empty.Insert(Points({{-0.05f, -0.05f, 0.05f}, {0.45f, 0.35f, 0.05f}}));
  std::vector<VoxelKey> visited;
  // Direction (1, 0.5, 0): x boundaries at s = .05, .15, .25, .35, y at .1, .3
  // (s = parameter of the unnormalized direction); 0.34 m of ray is s = 0.304.
  EXPECT_EQ(CastBeam(empty, {0.05, 0.05, 0.05}, {1.0, 0.5, 0.0}, 0.34, &visited), -1);
  const std::vector<VoxelKey> expected = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}, {3, 1, 0}, {3, 2, 0}};
  EXPECT_EQ(visited, expected);
  // Reversed from the far end: the same voxels backwards.
  visited.clear();
  const Eigen::Vector3d end = Eigen::Vector3d(0.05, 0.05, 0.05) + 0.3 * Eigen::Vector3d(1.0, 0.5, 0.0);
  CastBeam(empty, end, {-1.0, -0.5, 0.0}, 0.3354, &visited);
  EXPECT_EQ(visited, std::vector<VoxelKey>(expected.rbegin(), expected.rend()));
}

TEST(Posts, CastBeamStopsAtFirstOccupiedVoxel) {
  VoxelMap map(0.1);
  map.Insert(Points({{0.05f, 0.05f, 1.05f}, {0.05f, 0.05f, 1.55f}, {0.55f, 0.05f, 0.05f}}));
  std::vector<VoxelKey> visited;
  const int64_t hit = CastBeam(map, {0.05, 0.05, 0.0}, {0, 0, 2.0}, 8.0, &visited);
  ASSERT_GE(hit, 0);
  EXPECT_EQ(map.Key(static_cast<uint32_t>(hit)), VoxelKey(0, 0, 10));
  EXPECT_EQ(visited.size(), 11u);  // voxels z = 0 .. 10
  EXPECT_EQ(CastBeam(map, {0.05, 0.05, 0.0}, {0, 0, 1}, 0.99, nullptr), -1);  // out of range
  EXPECT_EQ(CastBeam(map, {0.05, 0.05, 0.0}, {0, 0, 0}, 8.0, nullptr), -1);   // no direction
}

// The walk is clipped to the map's extent: a camera far away or a huge range
// costs no more steps than the extent, and hits what it hit before.
TEST(Posts, CastBeamIsBoundedByTheMapsExtent) {
  VoxelMap map(0.01);
  map.Insert(Points({{0.005f, 0.005f, 2.005f}, {1.0f, 1.0f, 1.0f}}));
  std::vector<VoxelKey> visited;
  const int64_t near = CastBeam(map, {0.005, 0.005, 0.0}, {0, 0, 1}, 8.0, &visited);
  ASSERT_GE(near, 0);
  EXPECT_EQ(map.Key(static_cast<uint32_t>(near)), VoxelKey(0, 0, 200));
  EXPECT_EQ(visited.size(), 101u);  // z = 100 .. 200: the extent starts at z = 1 m
  visited.clear();
  EXPECT_EQ(CastBeam(map, {0.005, 0.005, -1e8}, {0, 0, 1}, 1e9, &visited), near);
  EXPECT_LE(visited.size(), 300u);
  visited.clear();
  EXPECT_EQ(CastBeam(map, {1e8, 1e8, 1e8}, {1, 0, 0}, 1e5, &visited), -1);  // misses the extent
  EXPECT_TRUE(visited.empty());
  EXPECT_EQ(CastBeam(VoxelMap(0.01), {0, 0, 0}, {0, 0, 1}, 8.0, nullptr), -1);  // empty map
}

TEST(Posts, BeamPixelsCentreAndGrid) {
  const BoxDetection box = Box("a", 1, 0, 0, 100, 50);
  const auto one = BeamPixels(box, 1, 0.25);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], Eigen::Vector2d(50, 25));
  // Trimmed box [25, 75] x [12.5, 37.5], 2 x 2 cells of 25 x 12.5 px.
  const auto four = BeamPixels(box, 2, 0.25);
  const std::vector<Eigen::Vector2d> expected = {{37.5, 18.75}, {62.5, 18.75}, {37.5, 31.25}, {62.5, 31.25}};
  EXPECT_EQ(four, expected);
}

TEST(Posts, AddFramePlacesPostsByHitFallbackAndCountsMisses) {
  const Intrinsics k = SmallCamera();
  VoxelMap map(0.1);
  map.Insert(Points({{0.05f, 0.05f, 1.05f}, {0.07f, 0.03f, 1.07f}}));  // voxel (0,0,10), mean (.06,.04,1.06)
  PostsConfig config = OneBeam();
  PostMap posts(config, map.voxel_m());
  // Box centre (31.5, 23.5) is the principal point: the beam runs along +z.
  const BoxDetection centre = Box("chair", 0.8f, 21.5f, 13.5f, 41.5f, 33.5f);
  PostsReport r = posts.AddFrame(map, Frame(1.0, 0), CameraPose(), k, {centre});
  EXPECT_EQ(r.beams_cast, 1);
  EXPECT_EQ(r.map_hits, 1);
  ASSERT_EQ(posts.size(), 1u);
  const Post placed = Stored(posts)[0].post;
  EXPECT_TRUE(OnLattice(placed.position_W(), Eigen::Vector3f(0.06f, 0.04f, 1.06f)));
  EXPECT_EQ(posts.labels()[placed.label], "chair");
  EXPECT_DOUBLE_EQ(posts.FrameTimestamp(placed), 1.0);

  // Miss (empty map) -> depth 1.5 m at pixel round(31.5, 23.5) = (32, 24):
  // x = y = 0.5 * 1.5 / 50 = 0.015 in C, plus the camera offset.
  const VoxelMap empty(0.1);
  PostMap fallback(config, 0.1);
  r = fallback.AddFrame(empty, Frame(1.0, 1500), CameraPose(), k, {centre});
  EXPECT_EQ(r.depth_fallbacks, 1);
  ASSERT_EQ(fallback.size(), 1u);
  EXPECT_TRUE(OnLattice(Stored(fallback)[0].post.position_W(), Eigen::Vector3f(0.065f, 0.065f, 1.5f)));

  // Hit beyond max_range also falls back to depth.
  config.max_range_m = 0.5;
  PostMap short_range(config, 0.1);
  r = short_range.AddFrame(map, Frame(1.0, 1500), CameraPose(), k, {centre});
  EXPECT_EQ(r.map_hits, 0);
  EXPECT_EQ(r.depth_fallbacks, 1);

  // Neither a hit nor depth: no post, counted.
  PostMap none(OneBeam(), 0.1);
  r = none.AddFrame(empty, Frame(1.0, 0), CameraPose(), k, {centre});
  EXPECT_EQ(r.no_post, 1);
  EXPECT_EQ(none.size(), 0u);

  // 3 x 3 beams on a wall at 1.5 m: 9 beams, 9 fallbacks, merged to fewer posts.
  config = OneBeam();
  config.beams = 3;
  PostMap grid(config, 0.1);
  r = grid.AddFrame(empty, Frame(1.0, 1500), CameraPose(), k, {Box("door", 0.5f, 0, 0, 64, 48)});
  EXPECT_EQ(r.beams_cast, 9);
  EXPECT_EQ(r.depth_fallbacks, 9);
  EXPECT_EQ(r.posts_placed + r.merged, 9);
  EXPECT_EQ(static_cast<int64_t>(grid.size()), r.posts_placed);
}

/// A box whose right third looks past the object (at 1 m) onto a wall 2 m
/// behind it: those beams place no post under the box depth gate, and do
/// with the gate off (the paper's rule).
TEST(Posts, BeamsEndingFarBehindTheirBoxsObjectPlaceNoPost) {
  const Intrinsics k = SmallCamera();
  RgbdImage frame = Frame(1.0, 1000);
  frame.depth.colRange(45, 64).setTo(cv::Scalar(3000));  // beam columns at u = 14.9, 32.0, 49.1
  const BoxDetection box = Box("chair", 0.8f, 0, 0, 64, 48);
  PostsConfig config = OneBeam();
  config.beams = 3;
  const VoxelMap empty(0.1);
  PostMap gated(config, 0.1);
  PostsReport r = gated.AddFrame(empty, frame, CameraPose(), k, {box});
  EXPECT_EQ(r.beams_cast, 9);
  EXPECT_EQ(r.behind_object, 3);
  EXPECT_EQ(r.posts_placed + r.merged, 6);
  for (const StoredPost& s : Stored(gated)) EXPECT_NEAR(s.post.position_W().z(), 1.0, 1e-3);
  config.box_depth_gate_m = 0.0;
  PostMap all(config, 0.1);
  r = all.AddFrame(empty, frame, CameraPose(), k, {box});
  EXPECT_EQ(r.behind_object, 0);
  EXPECT_EQ(r.posts_placed + r.merged, 9);
  size_t far = 0;
  for (const StoredPost& s : Stored(all)) far += s.post.position_W().z() > 2.9f;
  EXPECT_GT(far, 0u);
  // A gate wider than the wall's distance keeps them too.
  config.box_depth_gate_m = 2.5;
  PostMap wide(config, 0.1);
  EXPECT_EQ(wide.AddFrame(empty, frame, CameraPose(), k, {box}).behind_object, 0);
}

/// Each box keeps the beam ends that placed or merged its posts (the gated
/// ones not), with its label and frame; beam_ends.csv reads back to the same
/// footprints, and a malformed row is named by its line.
TEST(Posts, BoxesKeepTheirBeamEndsAndTheyReadBack) {
  const Intrinsics k = SmallCamera();
  RgbdImage frame = Frame(1.0, 1000);
  frame.depth.colRange(45, 64).setTo(cv::Scalar(3000));
  PostsConfig config = OneBeam();
  config.beams = 3;
  const VoxelMap empty(0.1);
  PostMap posts(config, 0.1);
  posts.AddFrame(empty, frame, CameraPose(), k, {Box("chair", 0.8f, 0, 0, 64, 48)});
  posts.AddFrame(empty, frame, CameraPose(), k, {Box("door", 0.8f, 0, 0, 30, 48), Box("chair", 0.8f, 0, 0, 64, 48)});
  const DetectionFootprints& fp = posts.footprints();
  ASSERT_EQ(fp.boxes(), 3u);
  EXPECT_EQ(fp.end(0) - fp.begin(0), 6u);  // 9 beams, 3 behind the chair
  EXPECT_EQ(fp.end(1) - fp.begin(1), 9u);  // the door's box does not reach the far columns
  EXPECT_EQ(fp.label(1), posts.LabelIndex("door"));
  EXPECT_EQ(fp.frame(0), 0u);
  EXPECT_EQ(fp.frame(2), 1u);
  for (size_t e = fp.begin(0); e < fp.end(0); ++e) EXPECT_NEAR(fp.ends()[e].z(), 1.0, 1e-3);

  const test::TempDir dir("beam_ends");
  WriteBeamEndsCsv(dir / "beam_ends.csv", posts);
  const DetectionFootprints back = ReadBeamEndsCsv(dir / "beam_ends.csv", posts.labels());
  ASSERT_EQ(back.boxes(), fp.boxes());
  for (size_t b = 0; b < fp.boxes(); ++b) {
    EXPECT_EQ(back.label(b), fp.label(b));
    EXPECT_EQ(back.frame(b), fp.frame(b));
    ASSERT_EQ(back.end(b) - back.begin(b), fp.end(b) - fp.begin(b));
    for (size_t e = 0; e < fp.end(b) - fp.begin(b); ++e) EXPECT_EQ(back.ends()[back.begin(b) + e], fp.ends()[fp.begin(b) + e]);
  }
  const std::string header = "box,frame,label,x,y,z\n";
  for (const auto& [rows, line] : std::vector<std::pair<std::string, int>>{{"0,0,chair,1,2,3\n2,0,chair,1,2,3\n", 3},
                                                                            {"0,0,sofa,1,2,3\n", 2},
                                                                            {"0,1,chair,1,2,3\n1,0,chair,1,2,3\n", 3},
                                                                            {"0,0,chair,1,2,3\n0,0,door,1,2,3\n", 3},
                                                                            {"0,0.5,chair,1,2,3\n", 2},
                                                                            {"0,0,chair,1,2\n", 2}}) {
    test::WriteText(dir / "bad.csv", header + rows);
    try {
      ReadBeamEndsCsv(dir / "bad.csv", posts.labels());
      ADD_FAILURE() << rows;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), line) << rows << e.what();
    }
  }
}

TEST(Posts, MergesSameLabelPostsCloserThanMergeDistance) {
  PostsConfig config = OneBeam();
  config.post_merge_m = 0.05;
  PostMap posts(config, 0.01);
  const uint16_t cup = posts.LabelIndex("cup"), book = posts.LabelIndex("book");
  EXPECT_FALSE(posts.AddPost({0, 0, 0}, cup, 0.5f, 0));
  EXPECT_TRUE(posts.AddPost({0.04f, 0, 0}, cup, 0.9f, 1, {{book, 0.1f}}));
  EXPECT_FALSE(posts.AddPost({0.02f, 0, 0}, book, 0.7f, 1));   // other label
  EXPECT_FALSE(posts.AddPost({0.08f, 0, 0}, cup, 0.7f, 2));    // 6 cm from the mean
  ASSERT_EQ(posts.size(), 3u);
  const Post merged = Stored(posts)[0].post;
  EXPECT_EQ(merged.count, 2);
  EXPECT_TRUE(OnLattice(merged.position_W(), Eigen::Vector3f(0.02f, 0, 0)));
  EXPECT_FLOAT_EQ(merged.score_max, 0.9f);
  EXPECT_FLOAT_EQ(merged.score_mean(), 0.7f);
  EXPECT_EQ(merged.frame(), 1u);
  ASSERT_EQ(Stored(posts)[0].alternatives.size(), 1u);
  EXPECT_EQ(Stored(posts)[0].alternatives[0].first, book);
  // The third cup merges into the nearest one (the one at 8 cm).
  EXPECT_TRUE(posts.AddPost({0.075f, 0, 0}, cup, 0.7f, 3));
  EXPECT_EQ(Stored(posts)[2].post.count, 2);
  EXPECT_EQ(Stored(posts)[0].post.count, 2);
}

// Reference merging, O(N^2): positions on the 2^-11 m lattice; the nearest
// same-label post strictly closer than merge_m absorbs a new one (running
// mean, rounded to the lattice), else it is a new post.
class ReferencePosts {
 public:
  struct Post {
    Eigen::Vector3f p;
    uint16_t label;
    int count;
  };
  explicit ReferencePosts(float merge_m) : merge2_(merge_m * merge_m) {}
  static Eigen::Vector3f Snap(const Eigen::Vector3d& p) {
    return ((p / kPostLatticeM).array().round() * kPostLatticeM).matrix().cast<float>();  // half away from 0
  }
  bool Add(const Eigen::Vector3f& position, uint16_t label) {
    const Eigen::Vector3f p = Snap(position.cast<double>());
    int best = -1;
    float best_d2 = merge2_;
    for (size_t i = 0; i < posts.size(); ++i) {
      const float d2 = (posts[i].p - p).squaredNorm();
      // Ties go to the lower lattice position (x, then y, then z).
      const bool tie = best >= 0 && d2 == best_d2 && PackPostPosition(posts[i].p) < PackPostPosition(posts[best].p);
      if (posts[i].label == label && (d2 < best_d2 || tie)) {
        best_d2 = d2;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) {
      posts.push_back({p, label, 1});
      return false;
    }
    Post& post = posts[best];
    post.p = Snap((post.p.cast<double>() * post.count + p.cast<double>()) / (post.count + 1.0));
    ++post.count;
    return true;
  }
  std::vector<Post> posts;

 private:
  float merge2_;
};

// (label, x, y, z, count) of every post, sorted: compares maps whose post
// order differs (removal moves the last post into the hole).
std::vector<std::tuple<int, float, float, float, int>> Sorted(const PostMap& map) {
  std::vector<std::tuple<int, float, float, float, int>> out;
  for (const StoredPost& s : Stored(map)) {
    const Eigen::Vector3f p = s.post.position_W();
    out.emplace_back(s.post.label, p.x(), p.y(), p.z(), s.post.count);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::tuple<int, float, float, float, int>> Sorted(const ReferencePosts& ref) {
  std::vector<std::tuple<int, float, float, float, int>> out;
  for (const auto& post : ref.posts) out.emplace_back(post.label, post.p.x(), post.p.y(), post.p.z(), post.count);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Posts, PositionsLiveOnTheLatticeWithinTheirRange) {
  const Eigen::Vector3f p(1.23456f, -0.5f, 511.9f);
  const Eigen::Vector3f q = UnpackPostPosition(PackPostPosition(p));
  EXPECT_LE((q - p).cwiseAbs().maxCoeff(), 0.5 * kPostLatticeM + 1e-4);
  EXPECT_EQ(q, ReferencePosts::Snap(p.cast<double>()));
  EXPECT_THROW(PackPostPosition(Eigen::Vector3f(0, 600.0f, 0)), Error);
  EXPECT_THROW(PackPostPosition(Eigen::Vector3f(-513.0f, 0, 0)), Error);
  PostMap posts(OneBeam(), 0.01);
  EXPECT_THROW(posts.AddPost({0, 0, 1000.0f}, 0, 0.5f, 0), Error);
  EXPECT_EQ(posts.size(), 0u);
}

TEST(Posts, StoredPostsCostAtMost32Bytes) {
  // 2 mm apart with a 1 mm merge: every post is stored. From 100 k posts on
  // (below, the last 96 KB chunk weighs more) the budget holds at every
  // size, including just after the merge table grew.
  PostsConfig config = OneBeam();
  config.post_merge_m = 0.001;
  PostMap posts(config, 0.01);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Vector3f p(0.002f * (i % 100), 0.002f * ((i / 100) % 100), 0.002f * (i / 10000));
    ASSERT_FALSE(posts.AddPost(p, static_cast<uint16_t>(i % 7), 0.5f, 0));
    if (i >= 100000) worst = std::max(worst, posts.MemoryBytesPerPost());
  }
  EXPECT_EQ(posts.size(), 200000u);
  EXPECT_LE(worst, 32.0);
  EXPECT_GT(worst, 24.0);  // the record alone is 24
}

TEST(Posts, MergingEqualsANaiveReferenceOnRandomPosts) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PostsConfig config = OneBeam();
  config.post_merge_m = 0.05;
  PostMap posts(config, 0.01);
  ReferencePosts ref(0.05f);
  for (int n = 0; n < 3000; ++n) {
    const Eigen::Vector3f p(u(rng), u(rng), 0.2f * u(rng));
    const uint16_t label = static_cast<uint16_t>(rng() % 3);
    ASSERT_EQ(posts.AddPost(p, label, 0.5f, 0), ref.Add(p, label)) << "post " << n;
  }
  ASSERT_EQ(posts.size(), ref.posts.size());
  EXPECT_EQ(Sorted(posts), Sorted(ref));
}

TEST(Posts, MergingEqualsANaiveReferenceAtExactDistancesAndRegionBorders) {
  // Posts on a 1 cm grid around region borders with a 2 cm merge (regions
  // of 32 cells of 4 cm: borders at x = 1.28 m and y = 0): distances of
  // exactly the merge distance (not merged), ties between equidistant posts,
  // merges and moves across regions.
  std::mt19937 rng(7);
  PostsConfig config = OneBeam();
  config.post_merge_m = 0.02;
  PostMap posts(config, 0.01);
  ReferencePosts ref(0.02f);
  for (int n = 0; n < 4000; ++n) {
    const Eigen::Vector3f p(1.18f + 0.01f * (rng() % 20), -0.1f + 0.01f * (rng() % 20), 0.01f * (rng() % 3));
    const uint16_t label = static_cast<uint16_t>(rng() % 2);
    ASSERT_EQ(posts.AddPost(p, label, 0.5f, 0), ref.Add(p, label)) << "post " << n;
  }
  EXPECT_EQ(Sorted(posts), Sorted(ref));
}

TEST(Posts, AddPostsInBatchesEqualsOneAtATimeAndTheReference) {
  // Batches of 50 posts (each post planned, and its merge cells prefetched,
  // before the ones ahead of it are added): the same merges as AddPost and
  // the naive reference, the same store in the same order. Posts on a 1 cm
  // grid across region borders, so that batches make regions and merge into
  // posts of the same batch; with a 2 cm merge (buckets of 2 x 2 x 2 cells)
  // and a 0.6 m merge (one-cell regions, one cell per bucket).
  for (const float merge : {0.02f, 0.6f}) {
    SCOPED_TRACE(merge);
    std::mt19937 rng(merge < 0.1f ? 17 : 19);
    const float step = merge < 0.1f ? 0.01f : 0.3f;
    PostsConfig config = OneBeam();
    config.post_merge_m = merge;
    PostMap batched(config, 0.01), single(config, 0.01);
    ReferencePosts ref(merge);
    std::vector<PostMap::NewPost> batch;
    size_t merged_single = 0, merged_batched = 0;
    for (int n = 0; n < 4000; ++n) {
      const Eigen::Vector3f p(1.18f + step * (rng() % 20), -0.1f + step * (rng() % 20), step * (rng() % 3));
      const uint16_t label = static_cast<uint16_t>(rng() % 2);
      const bool merged = single.AddPost(p, label, 0.5f, 0);
      ASSERT_EQ(merged, ref.Add(p, label)) << "post " << n;
      merged_single += merged;
      batch.push_back({p, label, 0.5f, 0, nullptr});
      if (batch.size() == 50) {
        merged_batched += batched.AddPosts(batch);
        batch.clear();
      }
    }
    EXPECT_GT(merged_single, 1000u);
    EXPECT_EQ(merged_batched, merged_single);
    EXPECT_EQ(Sorted(batched), Sorted(ref));
    const std::vector<StoredPost> a = Stored(batched), b = Stored(single);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].post.position_q, b[i].post.position_q) << i;
      ASSERT_EQ(a[i].post.label, b[i].post.label) << i;
      ASSERT_EQ(a[i].post.count, b[i].post.count) << i;
    }
  }
}

TEST(Posts, MergeTableStaysExactThroughDecayRemovals) {
  // Posts at z = 1 m with x < 0.6 m are seen by the frame (depth 1 m) and,
  // with decay 1, removed; the others (z = 2 m, or x > 0.9 m) survive. The
  // swap-removals must leave the merge table exact: later merges equal the
  // reference's on the survivors.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto random_post = [&](Eigen::Vector3f& p, uint16_t& label) {
    const bool visible = rng() % 2 == 0;
    p = visible ? Eigen::Vector3f(-0.4f + 0.8f * u(rng), -0.3f + 0.6f * u(rng), 1.0f)
                : (rng() % 2 ? Eigen::Vector3f(-1.5f + 3.0f * u(rng), -1.0f + 2.0f * u(rng), 2.0f)
                             : Eigen::Vector3f(0.9f + 0.6f * u(rng), -0.3f + 0.6f * u(rng), 1.0f));
    label = static_cast<uint16_t>(rng() % 3);
  };
  PostsConfig config = OneBeam();
  config.post_merge_m = 0.05;
  config.decay = 1.0;
  config.remove_below = 0.5;
  PostMap posts(config, 0.01, {"a", "b", "c"});
  ReferencePosts ref(0.05f);
  Eigen::Vector3f p;
  uint16_t label;
  for (int n = 0; n < 4000; ++n) {
    random_post(p, label);
    ASSERT_EQ(posts.AddPost(p, label, 0.5f, 0), ref.Add(p, label));
  }
  const size_t before = ref.posts.size();
  ref.posts.erase(std::remove_if(ref.posts.begin(), ref.posts.end(),
                                 [](const ReferencePosts::Post& q) { return q.p.z() < 1.5f && q.p.x() < 0.6f; }),
                  ref.posts.end());
  const PostsReport r = posts.AddFrame(VoxelMap(0.1), Frame(1.0, 1000), CameraPose(), SmallCamera(), {});
  EXPECT_GT(r.removed, 300);
  EXPECT_EQ(static_cast<size_t>(r.removed), before - ref.posts.size());
  ASSERT_EQ(Sorted(posts), Sorted(ref));
  // Survivors keep their order relative to the reference only up to the
  // swaps, so compare merges as sets after more posts.
  for (int n = 0; n < 3000; ++n) {
    random_post(p, label);
    ASSERT_EQ(posts.AddPost(p, label, 0.5f, 1), ref.Add(p, label)) << "post " << n;
  }
  EXPECT_EQ(Sorted(posts), Sorted(ref));
}

TEST(Posts, DecayVisitsOnlyTheRegionsInView) {
  // 100 posts in view at the frame's depth, 100 behind the camera and 100
  // beside the view: decay projects only the first hundred (their regions
  // meet the view) and removes exactly them.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  PostsConfig config = OneBeam();
  config.decay = 1.0;
  config.remove_below = 0.5;
  config.post_merge_m = 0.001;
  PostMap posts(config, 0.01, {"a"});
  for (int i = 0; i < 100; ++i) {
    posts.AddPost({u(rng), u(rng), 1.0f}, 0, 0.5f, 0);          // in view
    posts.AddPost({u(rng), u(rng), -1.0f}, 0, 0.5f, 0);         // behind
    posts.AddPost({5.0f + u(rng), u(rng), 1.0f}, 0, 0.5f, 0);   // beside (u > 200 px)
  }
  ASSERT_EQ(posts.size(), 300u);
  const PostsReport r = posts.AddFrame(VoxelMap(0.1), Frame(1.0, 1000), CameraPose(), SmallCamera(), {});
  EXPECT_EQ(r.decay_visited, 100);
  EXPECT_EQ(r.removed, 100);
  ASSERT_EQ(posts.size(), 200u);
  for (const StoredPost& s : Stored(posts)) EXPECT_TRUE(s.post.position_W().z() < 0 || s.post.position_W().x() > 4);
}

TEST(Posts, DecayWeakensAndRemovesUnsupportedPosts) {
  const Intrinsics k = SmallCamera();
  const VoxelMap empty(0.1);
  PostsConfig config = OneBeam();
  config.decay = 0.5;
  config.remove_below = 0.3;
  PostMap posts(config, 0.1);
  posts.AddPost({0.05f, 0.05f, 1.0f}, posts.LabelIndex("chair"), 0.9f, 0);  // centre pixel, 1 m
  posts.AddPost({0.05f, 0.05f, -1.0f}, posts.LabelIndex("chair"), 0.9f, 0);  // behind the camera
  const BoxDetection chair = Box("chair", 0.8f, 20, 15, 44, 33);  // centre (32, 24)
  const BoxDetection cup = Box("cup", 0.8f, 20, 15, 44, 33);

  // Seen at the right depth, no detection: weakened to 0.5.
  PostsReport r = posts.AddFrame(empty, Frame(1.0, 1000), CameraPose(), k, {});
  EXPECT_EQ(r.weakened, 1);
  EXPECT_FLOAT_EQ(posts.Strength(Stored(posts)[0].post), 0.5f);
  EXPECT_FLOAT_EQ(posts.Strength(Stored(posts)[1].post), 1.0f);  // not in view
  // Depth says the surface is elsewhere (2 m): not observed, unchanged.
  r = posts.AddFrame(empty, Frame(2.0, 2000), CameraPose(), k, {});
  EXPECT_EQ(r.weakened, 0);
  // A supporting chair box: not weakened, and its beam merges and restores it.
  r = posts.AddFrame(empty, Frame(3.0, 1000), CameraPose(), k, {chair});
  EXPECT_EQ(r.weakened, 0);
  EXPECT_EQ(r.merged, 1);
  EXPECT_FLOAT_EQ(posts.Strength(Stored(posts)[0].post), 1.0f);
  // A cup box over it does not support the chair: 0.5, then 0.25 < 0.3: removed.
  r = posts.AddFrame(empty, Frame(4.0, 1000), CameraPose(), k, {cup});
  EXPECT_EQ(r.weakened, 1);
  EXPECT_EQ(r.posts_placed, 1);  // the cup post
  r = posts.AddFrame(empty, Frame(5.0, 1000), CameraPose(), k, {});
  EXPECT_EQ(r.removed, 1);
  EXPECT_EQ(r.weakened, 2);  // chair and cup
  ASSERT_EQ(posts.size(), 2u);
  const uint16_t chair_label = posts.LabelIndex("chair");
  for (const StoredPost& s : Stored(posts)) {  // the 1 m chair is gone
    EXPECT_FALSE(s.post.label == chair_label && s.post.position_W().z() > 0);
  }
  EXPECT_EQ(posts.total().removed, 1);

  // decay = 0 keeps everything.
  PostMap keep(OneBeam(), 0.1);
  keep.AddPost({0.05f, 0.05f, 1.0f}, keep.LabelIndex("chair"), 0.9f, 0);
  for (int i = 0; i < 5; ++i) keep.AddFrame(empty, Frame(i, 1000), CameraPose(), k, {});
  EXPECT_EQ(keep.size(), 1u);
}

TEST(Posts, ValidateNamesTheFlag) {
  PostsConfig config = OneBeam();
  config.beams = 0;
  try {
    Validate(config);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--beams");
  }
  config = OneBeam();
  config.box_shrink = 0.5;
  EXPECT_THROW(Validate(config), UsageError);
  config = OneBeam();
  config.decay = 1.5;
  EXPECT_THROW(Validate(config), UsageError);
  // A post counts at most 255 unsupported views: a decay so small that
  // 255 views neither remove a post nor make it negligible is refused.
  config = OneBeam();
  config.decay = 0.001;
  config.remove_below = 0.25;
  try {
    Validate(config);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--post-decay");
  }
  config.decay = 0.01;  // 0.99^138 < 0.25: removed within 255 views
  EXPECT_NO_THROW(Validate(config));
}

TEST(Posts, LabelsPointsAndWritesFilesReadBack) {
  PostMap posts(OneBeam(), 0.01);
  const uint16_t cup = posts.LabelIndex("cup"), bowl = posts.LabelIndex("bowl"), book = posts.LabelIndex("book");
  posts.AddPost({0, 0, 0}, cup, 0.5f, 0, {{bowl, 0.25f}});
  posts.AddPost({1, 0, 0}, book, 1.0f, 0);
  const Labeling labeling = LabelPoints({{0.05f, 0, 0}, {1, 0.02f, 0}, {0.5f, 0, 0}}, ToInfluencePosts(posts), InfluenceConfig{});
  EXPECT_EQ(labeling.labels, (std::vector<int32_t>{0, 2, -1}));  // cup, book, none

  const test::TempDir dir("posts_files");
  RgbdImage frame = Frame(12.5, 0);
  posts.AddFrame(VoxelMap(0.1), frame, CameraPose(), SmallCamera(), {});  // frame 1 exists; posts name frame 0
  WritePostsCsv(dir / "posts.csv", posts);
  WritePostsPcd(dir / "posts.pcd", posts);
  const auto records = ReadPostsCsv(dir / "posts.csv");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].label, "cup");
  EXPECT_FLOAT_EQ(records[0].score_mean, 0.5f);
  EXPECT_EQ(records[1].position_W, Eigen::Vector3f(1, 0, 0));
  std::ifstream pcd(dir / "posts.pcd");
  std::string text((std::istreambuf_iterator<char>(pcd)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("FIELDS x y z label score count\n"), std::string::npos);
  EXPECT_NE(text.find("POINTS 2\n"), std::string::npos);
  EXPECT_NE(text.find("\n1 0 0 2 1 1\n"), std::string::npos);
  test::WriteText(dir / "bad.csv", "x,y,z,label,score_max,score_mean,count,strength,timestamp\n1,2,three,cup,1,1,1,1,0\n");
  try {
    ReadPostsCsv(dir / "bad.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

// A wall of 0.1 m voxels 1.05 m in front of a 640 x 480 camera, each voxel
// with 10 depth samples, and behind it a voxel of 3 samples and one of a
// single sample (far depth noise); one "door" post from a beam
// at the image centre, influence radius 0.3 m. The single-sample voxel takes
// no label unless --min-voxel-samples is 0; the 3-sample one takes it.
TEST(Posts, VoxelsOfTooFewDepthSamplesTakeNoLabel) {
  Intrinsics k;
  k.fx = k.fy = 500.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.depth_scale = 1000.0;
  EXPECT_EQ(MinVoxelSamples(3.0, k), 3u);
  Intrinsics half = k;
  half.width = 320, half.height = 240;
  EXPECT_EQ(MinVoxelSamples(3.0, half), 2u);  // linear in the side: 1.5
  EXPECT_EQ(MinVoxelSamples(8.0, half), 4u);
  half.width = 64, half.height = 48;
  EXPECT_EQ(MinVoxelSamples(3.0, half), 1u);  // 0.3, at least 1
  EXPECT_EQ(MinVoxelSamples(0.0, k), 0u);
  std::vector<Eigen::Vector3f> points;
  for (int x = -2; x <= 2; ++x) {
    for (int y = -2; y <= 2; ++y) {
      for (int i = 0; i < 10; ++i) points.emplace_back(0.1f * x + 0.05f + 0.001f * i, 0.1f * y + 0.05f, 1.05f);
    }
  }
  for (int i = 0; i < 3; ++i) points.emplace_back(0.05f, 0.05f, 1.15f + 0.001f * i);  // 3 samples
  points.emplace_back(0.05f, 0.15f, 1.15f);                                          // 1 sample
  VoxelMap map(0.1);
  map.Insert(Points(points));
  const std::vector<BoxDetection> boxes = {Box("door", 0.9f, 300, 220, 340, 260)};
  RgbdImage image;
  image.timestamp = 1.0;
  image.depth = cv::Mat(480, 640, CV_16UC1, cv::Scalar(1050));
  const Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  const WorldCloud cloud;
  const std::vector<uint32_t> touched;
  auto labeled = [&](double min_samples) {
    PostsConfig config = OneBeam();
    config.min_voxel_samples = min_samples;
    config.influence.radius_m = 0.3;
    PostsMethod method(k, config, map.voxel_m(), 0);
    FrameLabels labels;
    labels.boxes = &boxes;
    method.AddFrame({image, T_W_C, cloud, touched}, labels, map);
    method.Finish(map);
    EXPECT_EQ(method.label_names(), std::vector<std::string>{"door"});
    std::vector<bool> door(map.size());
    for (uint32_t v = 0; v < map.size(); ++v) door[v] = method.label_clouds().Contains(v, 0);
    return door;
  };
  const int64_t centre = map.Find(map.KeyOf({0.05f, 0.05f, 1.05f}));
  const int64_t three = map.Find(map.KeyOf({0.05f, 0.05f, 1.15f}));
  const int64_t single = map.Find(map.KeyOf({0.05f, 0.15f, 1.15f}));
  ASSERT_TRUE(centre >= 0 && three >= 0 && single >= 0);
  ASSERT_EQ(map.Count(static_cast<uint32_t>(single)), 1u);
  const std::vector<bool> filtered = labeled(3.0), all = labeled(0.0);
  EXPECT_TRUE(filtered[centre]);
  EXPECT_TRUE(filtered[three]);
  EXPECT_FALSE(filtered[single]);
  EXPECT_TRUE(all[single]);
  EXPECT_EQ(std::count(all.begin(), all.end(), true) - std::count(filtered.begin(), filtered.end(), true), 1);
}

// synth -> map --method posts -> eval semantic -> grid through the binary,
// on a small spin scene (21 frames, 320 x 240; ~5 s).
TEST(PostsEndToEnd, SynthMapEvalAndGrid) {
  namespace fs = std::filesystem;
  test::TempDir dir("posts_e2e");
  const std::string seq = dir / "seq", out = dir / "map";
  ASSERT_EQ(test::RunSemap("synth " + seq + " --frames 21 --size 320x240 --quiet"), 0);
  std::string stdout_text, stderr_text;
  ASSERT_EQ(test::RunSemap("map " + seq + " --method posts --poses groundtruth --voxel 0.02 --quiet --out " + out, &stdout_text,
                           &stderr_text),
            0)
      << stderr_text;
  EXPECT_NE(stdout_text.find("beams"), std::string::npos);
  for (const char* f : {"map.pcd", "map.ply", "classes.txt", "poses.txt", "posts.pcd", "posts.csv", "beam_ends.csv", "cloud.pcd",
                        "summary.json", "config.ini", "labels/door.pcd"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  EXPECT_EQ(summary["method"], "posts");
  EXPECT_GT(summary["posts"]["beams_cast"].get<int>(), 1000);  // 9 x 9 beams per box
  EXPECT_GT(summary["posts"]["posts_stored"].get<int>(), 100);
  EXPECT_GT(summary["posts"]["points_labeled"].get<int>(), 1000);
  EXPECT_GT(ReadPostsCsv(out + "/posts.csv").size(), 100u);

  // Measured 0.58 with the defaults (hysteresis: 0.04 on the 63-frame scene).
  ASSERT_EQ(test::RunSemap("eval semantic --pred " + out + " --gt " + seq + " --json " + (dir / "scores.json"),
                           &stdout_text),
            0);
  const double mean_iou = nlohmann::json::parse(test::ReadText(dir / "scores.json"))["mean_iou"];
  EXPECT_GE(mean_iou, 0.45) << stdout_text;

  ASSERT_EQ(test::RunSemap("grid " + out + " --out " + (dir / "grid"), &stdout_text, &stderr_text), 0) << stderr_text;
  const OccupancyGrid grid = LoadMapServer(dir / "grid/grid.yaml");
  EXPECT_GT(grid.width, 50);
  EXPECT_GT(std::count(grid.cells.begin(), grid.cells.end(), OccupancyGrid::kOccupied), 500);
  for (const char* f : {"labels.png", "labels.pgm", "classes.txt", "summary.json"}) {
    EXPECT_TRUE(fs::exists(fs::path(dir / "grid") / f)) << f;
  }
  const auto grid_summary = nlohmann::json::parse(test::ReadText(dir / "grid/summary.json"));
  EXPECT_GT(grid_summary["labeled_cells"].get<int>(), 100);

  // A bad detections.csv row: exit 1, message with file and line, no output.
  test::WriteText(seq + "/detections.csv",
                  "timestamp,label,score,x_min,y_min,x_max,y_max\n1000.0,door,-0.5,1,1,20,20\n");
  const std::string bad_out = dir / "bad";
  EXPECT_EQ(test::RunSemap("map " + seq + " --method posts --poses groundtruth --quiet --out " + bad_out, nullptr,
                           &stderr_text),
            1);
  EXPECT_NE(stderr_text.find("detections.csv:2: score is negative"), std::string::npos) << stderr_text;
  EXPECT_FALSE(fs::exists(bad_out));
  EXPECT_EQ(test::RunSemap("map " + seq + " --method nope --quiet --out " + bad_out, nullptr, &stderr_text), 2);
}

}  // namespace
}  // namespace semap

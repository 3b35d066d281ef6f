#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "semap/base/error.hpp"
#include "semap/mapping/influence.hpp"
#include "semap/mapping/post_kdtree.hpp"

namespace semap {
namespace {

// Five posts at 2, 4, 5, 6 and 8 cm from the point (as in the paper's |P| = 5
// figures).
const float kDist[5] = {0.02f, 0.04f, 0.05f, 0.06f, 0.08f};

// The paper's formulas (Sec. IV-C) written out again, independent of the
// library: for each label, P = its posts with ||x - p|| <= D (in double);
// linear (sum w (D - d) / (|P| D))^(1/|P|), gaussian (1/|P|) sum w
// exp(-(eps / sqrt|P|) d^2); the strongest label wins (ties: smaller label)
// if it reaches min_influence. `margin` receives, per point, the smallest gap
// between the winner and another label and between any d^2 and D^2 (the
// cases where float rounding in the library may decide otherwise).
Labeling Oracle(const std::vector<Eigen::Vector3f>& points, const InfluencePosts& posts, const InfluenceConfig& c,
                std::vector<double>* margin = nullptr) {
  Labeling out;
  const double D = c.radius_m;
  for (const Eigen::Vector3f& x : points) {
    std::map<int32_t, std::vector<std::pair<double, double>>> near;  // label -> (d^2, w)
    double closest = 1e9;
    for (size_t j = 0; j < posts.positions_W.size(); ++j) {
      const Eigen::Vector3d q = posts.positions_W[j].cast<double>();
      if (!q.allFinite()) continue;
      const double d2 = (q - x.cast<double>()).squaredNorm();
      closest = std::min(closest, std::abs(d2 - D * D));
      const double w = c.score_weight && !posts.weights.empty() ? posts.weights[j] : 1.0;
      if (d2 <= D * D) near[posts.labels[j]].push_back({d2, w});
    }
    int32_t best_label = -1;
    double best = -1, second = -1;
    for (const auto& [label, terms] : near) {
      const double n = static_cast<double>(terms.size());
      double sum = 0, value;
      if (c.kind == InfluenceKind::kLinear) {
        for (const auto& [d2, w] : terms) sum += w * (D - std::sqrt(d2));
        value = std::pow(std::max(0.0, sum / (n * D)), 1.0 / n);
      } else {
        for (const auto& [d2, w] : terms) sum += w * std::exp(-c.epsilon_per_m2 / std::sqrt(n) * d2);
        value = sum / n;
      }
      if (value > best) {
        second = best;
        best = value;
        best_label = label;
      } else {
        second = std::max(second, value);
      }
    }
    const bool labeled = best_label >= 0 && best >= c.min_influence;
    out.labels.push_back(labeled ? best_label : -1);
    out.influence.push_back(best_label >= 0 ? static_cast<float>(best) : 0.0f);
    out.labeled += labeled;
    if (margin) {
      double m = std::min(closest / (D * D), second >= 0 ? best - second : 1.0);
      if (best_label >= 0) m = std::min(m, std::abs(best - c.min_influence));
      margin->push_back(m);
    }
  }
  return out;
}

// Two labels around the origin: label 0 with posts at 2 and 6 cm, label 1
// with posts at 3, 5 and 8 cm (D = 0.1 m); weights 1, .5 and .5, .5, .5.
InfluencePosts TwoLabels() {
  InfluencePosts posts;
  posts.positions_W = {{0.02f, 0, 0}, {0, -0.06f, 0}, {0, 0, 0.03f}, {-0.05f, 0, 0}, {0, 0.08f, 0}};
  posts.labels = {0, 0, 1, 1, 1};
  posts.weights = {1.0f, 0.5f, 0.5f, 0.5f, 0.5f};
  return posts;
}

const PostIndexKind kIndexes[] = {PostIndexKind::kCells, PostIndexKind::kKdTree};

// LabelPoints, the function the pipeline calls, on hand-worked values.
TEST(Influence, LinearOnTheProductionPath) {
  for (const PostIndexKind index : kIndexes) {
    InfluenceConfig config;
    config.index = index;
    // Label 0: (0.08 + 0.04) / (2 * 0.1) = 0.6, ^(1/2) = 0.7745967.
    // Label 1: (0.07 + 0.05 + 0.02) / (3 * 0.1) = 0.4667, ^(1/3) = 0.7756556:
    // label 1 wins by the nth root (the plain means, 0.6 and 0.467, would not).
    const Labeling plain = LabelPoints({{0, 0, 0}, {3, 3, 3}}, TwoLabels(), config);
    EXPECT_EQ(plain.labels, (std::vector<int32_t>{1, -1})) << ToString(index);
    EXPECT_NEAR(plain.influence[0], 0.7756556, 1e-6);
    EXPECT_EQ(plain.influence[1], 0.0f);
    EXPECT_EQ(plain.labeled, 1u);
    // Weighted. Label 0: (1 * 0.08 + 0.5 * 0.04) / 0.2 = 0.5, ^(1/2) = 0.7071068.
    // Label 1: 0.5 * 0.14 / 0.3 = 0.2333, ^(1/3) = 0.6156383.
    config.score_weight = true;
    const Labeling weighted = LabelPoints({{0, 0, 0}}, TwoLabels(), config);
    EXPECT_EQ(weighted.labels[0], 0) << ToString(index);
    EXPECT_NEAR(weighted.influence[0], 0.7071068, 1e-6);
    // Threshold: 0.7071 stays below 0.75.
    config.min_influence = 0.75;
    EXPECT_EQ(LabelPoints({{0, 0, 0}}, TwoLabels(), config).labels[0], -1);
  }
}

TEST(Influence, GaussianOnTheProductionPath) {
  for (const PostIndexKind index : kIndexes) {
    InfluenceConfig config;
    config.index = index;
    config.kind = InfluenceKind::kGaussian;
    // eps = 200. Label 0: k = 200 / sqrt 2 = 141.42; exp(-k 0.0004) = 0.9450017,
    // exp(-k 0.0036) = 0.6010261; mean 0.7730139.
    // Label 1: k = 200 / sqrt 3 = 115.47; exp(-k 0.0009) = 0.9012947,
    // exp(-k 0.0025) = 0.7492556, exp(-k 0.0064) = 0.4775873; mean 0.7093792.
    const Labeling plain = LabelPoints({{0, 0, 0}}, TwoLabels(), config);
    EXPECT_EQ(plain.labels[0], 0) << ToString(index);
    EXPECT_NEAR(plain.influence[0], 0.7730139, 1e-6);
    // Weighted. Label 0: (0.9450017 + 0.5 * 0.6010261) / 2 = 0.6227574;
    // label 1: 0.5 * 0.7093792 = 0.3546896.
    config.score_weight = true;
    const Labeling weighted = LabelPoints({{0, 0, 0}}, TwoLabels(), config);
    EXPECT_EQ(weighted.labels[0], 0) << ToString(index);
    EXPECT_NEAR(weighted.influence[0], 0.6227574, 1e-6);
    // The oracle agrees on the same numbers.
    EXPECT_NEAR(Oracle({{0, 0, 0}}, TwoLabels(), config).influence[0], 0.6227574, 1e-6);
  }
}

TEST(Influence, ParseAndValidate) {
  EXPECT_EQ(ParseInfluenceKind("gaussian"), InfluenceKind::kGaussian);
  EXPECT_THROW(ParseInfluenceKind("cubic"), UsageError);
  InfluenceConfig config;
  config.radius_m = 0.0;
  EXPECT_THROW(Validate(config), UsageError);
  config = {};
  config.epsilon_per_m2 = -1.0;
  EXPECT_THROW(Validate(config), UsageError);
  EXPECT_THROW(PostIndex(InfluencePosts{}, 0.0), UsageError);
  EXPECT_EQ(ParsePostIndexKind("kdtree"), PostIndexKind::kKdTree);
  EXPECT_STREQ(ToString(ParsePostIndexKind("cells")), "cells");
  EXPECT_THROW(ParsePostIndexKind("octree"), UsageError);
  EXPECT_EQ(InfluenceConfig{}.index, PostIndexKind::kCells);
}

TEST(Influence, LabelsByStrongestInfluenceWithThresholdAndTies) {
  InfluencePosts posts;
  // label 3: one post 2 cm from the origin; label 1: five posts at kDist.
  posts.positions_W.push_back({0.02f, 0, 0});
  posts.labels.push_back(3);
  for (float d : kDist) {
    posts.positions_W.push_back({0, d, 0});
    posts.labels.push_back(1);
  }
  const PostIndex index(posts, 0.1);
  InfluenceConfig config;
  const std::vector<Eigen::Vector3f> points = {
      {0, 0, 0},        // label 3: 0.8, label 1: 0.8706 -> 1
      {0.02f, 0, 0},    // label 3: 1.0 -> 3
      {5, 5, 5},        // nothing near -> -1
      {0.10f, 0, 0.0f}, // label 3 at 8 cm: 0.2 >= 0.1 -> 3 (label 1 posts all > 0.1 m)
  };
  const Labeling result = LabelPoints(points, index, config);
  EXPECT_EQ(result.labels, (std::vector<int32_t>{1, 3, -1, 3}));
  EXPECT_NEAR(result.influence[0], 0.8705505633, 1e-5);
  EXPECT_EQ(result.labeled, 3u);
  config.min_influence = 0.25;
  EXPECT_EQ(LabelPoints(points, index, config).labels[3], -1);

  // A tie between labels 7 and 2 (mirror-image posts) goes to the smaller label.
  InfluencePosts tie;
  tie.positions_W = {{0.03f, 0, 0}, {-0.03f, 0, 0}};
  tie.labels = {7, 2};
  const PostIndex tie_index(tie, 0.1);
  EXPECT_EQ(LabelPoints({{0, 0, 0}}, tie_index, InfluenceConfig{}).labels[0], 2);
}

TEST(Influence, ScoreWeightChangesTheWinner) {
  InfluencePosts posts;
  posts.positions_W = {{0.02f, 0, 0}, {-0.03f, 0, 0}};
  posts.labels = {0, 1};
  posts.weights = {0.3f, 0.9f};
  const PostIndex index(posts, 0.1);
  InfluenceConfig config;
  EXPECT_EQ(LabelPoints({{0, 0, 0}}, index, config).labels[0], 0);  // 0.8 vs 0.7
  config.score_weight = true;
  const Labeling weighted = LabelPoints({{0, 0, 0}}, index, config);
  EXPECT_EQ(weighted.labels[0], 1);  // 0.24 vs 0.63
  EXPECT_NEAR(weighted.influence[0], 0.63, 1e-6);
}

TEST(Influence, EmptyInputs) {
  const PostIndex empty(InfluencePosts{}, 0.1);
  EXPECT_TRUE(empty.empty());
  EXPECT_TRUE(empty.RadiusSearch({0, 0, 0}, 0.1).empty());
  const Labeling none = LabelPoints({{0, 0, 0}, {1, 1, 1}}, empty, InfluenceConfig{});
  EXPECT_EQ(none.labels, (std::vector<int32_t>{-1, -1}));
  EXPECT_TRUE(LabelPoints({}, empty, InfluenceConfig{}).labels.empty());
}

/// Expects `fast` to equal the oracle on every point whose margin is above
/// 1e-5; at most 1% of the points may be that close.
void ExpectOracle(const Labeling& fast, const Labeling& oracle, const std::vector<double>& margin) {
  size_t close = 0;
  for (size_t i = 0; i < fast.labels.size(); ++i) {
    if (margin[i] < 1e-5) {
      ++close;
      continue;
    }
    ASSERT_EQ(fast.labels[i], oracle.labels[i]) << "point " << i;
    ASSERT_NEAR(fast.influence[i], oracle.influence[i], 1e-5) << "point " << i;
  }
  EXPECT_LE(close, fast.labels.size() / 100);
}

TEST(Influence, BothIndexesEqualTheOracleAndEachOtherOnRandomData) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  InfluencePosts posts;
  for (int i = 0; i < 3000; ++i) {
    posts.positions_W.push_back({u(rng), u(rng), 0.3f * u(rng)});
    posts.labels.push_back(static_cast<int32_t>(rng() % 6));
    posts.weights.push_back(0.5f + u(rng));
  }
  posts.positions_W.push_back({NAN, 0, 0});  // dropped by both
  posts.labels.push_back(0);
  posts.weights.push_back(1.0f);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 3000; ++i) points.push_back({1.2f * u(rng), 1.2f * u(rng), 0.5f * u(rng)});
  // Exact ties: mirror-image posts of labels 4 and 5 (1/32 m, exact in float)
  // around points 3000, 3001,
  // and a post exactly D from point 3002 (both indexes keep d <= D).
  posts.positions_W.insert(posts.positions_W.end(), {{5.03125f, 5, 5}, {4.96875f, 5, 5}, {-5, -5, -4.9f}});
  posts.labels.insert(posts.labels.end(), {5, 4, 2});
  posts.weights.insert(posts.weights.end(), {1, 1, 1});
  points.insert(points.end(), {{5, 5, 5}, {5, 5, 5}, {-5, -5, -5}});
  for (const double radius : {0.05, 0.1}) {
    const PostIndex index(posts, radius);
    const PostKdTree tree(posts);
    EXPECT_EQ(index.size(), 3003u);
    EXPECT_EQ(tree.size(), 3003u);
    // Radius searches equal brute force.
    for (int i = 0; i < 200; ++i) {
      std::vector<uint32_t> found = index.RadiusSearch(points[i], radius);
      std::sort(found.begin(), found.end());
      std::vector<uint32_t> expected;
      for (uint32_t j = 0; j < posts.positions_W.size(); ++j) {
        const Eigen::Vector3f e = posts.positions_W[j] - points[i];
        if (e.x() * e.x() + e.y() * e.y() + e.z() * e.z() <= static_cast<float>(radius * radius)) {
          expected.push_back(j);
        }
      }
      ASSERT_EQ(found, expected) << "point " << i;
      ASSERT_EQ(tree.RadiusSearch(points[i], radius), expected) << "point " << i;
    }
    for (const InfluenceKind kind : {InfluenceKind::kLinear, InfluenceKind::kGaussian}) {
      for (const bool weighted : {false, true}) {
        InfluenceConfig config;
        config.radius_m = radius;
        config.kind = kind;
        config.score_weight = weighted;
        const Labeling cells = LabelPoints(points, index, config);
        const Labeling kd = LabelPoints(points, tree, config);
        std::vector<double> margin;
        const Labeling oracle = Oracle(points, posts, config, &margin);
        ExpectOracle(cells, oracle, margin);
        // The two indexes agree exactly, ties and boundary included.
        EXPECT_EQ(cells.labels, kd.labels);
        EXPECT_EQ(cells.influence, kd.influence);
        EXPECT_EQ(cells.labeled, kd.labeled);
        EXPECT_EQ(cells.labels[3000], 4);  // the tie goes to the smaller label
        EXPECT_GT(cells.labeled, 500u);    // the data exercise labeling, not only misses
        config.index = PostIndexKind::kKdTree;
        EXPECT_EQ(LabelPoints(points, posts, config).labels, cells.labels);
      }
    }
  }
}

TEST(Influence, KdTreeOnEmptyAndNonFiniteInput) {
  const PostKdTree empty(InfluencePosts{});
  EXPECT_TRUE(empty.empty());
  EXPECT_TRUE(empty.RadiusSearch({0, 0, 0}, 0.1).empty());
  EXPECT_EQ(LabelPoints({{0, 0, 0}}, empty, InfluenceConfig{}).labels, (std::vector<int32_t>{-1}));
  const PostKdTree only_nan(InfluencePosts{{{NAN, 0, 0}}, {0}, {}});
  EXPECT_TRUE(only_nan.empty());
  const PostKdTree one(InfluencePosts{{{0, 0, 0}}, {3}, {}});
  const Labeling l = LabelPoints({{NAN, 0, 0}, {0.05f, 0, 0}}, one, InfluenceConfig{});
  EXPECT_EQ(l.labels, (std::vector<int32_t>{-1, 3}));
  EXPECT_NEAR(l.influence[1], 0.5, 1e-6);  // (0.1 - 0.05) / 0.1
}

TEST(Influence, SparseIndexOverAHugeBoxEqualsBruteForce) {
  // Two clusters 5 km apart: the box holds ~10^11 cells of 0.1 m, so the index
  // keeps only non-empty cells (radix sort + hash table).
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  InfluencePosts posts;
  std::vector<Eigen::Vector3f> points;
  for (const Eigen::Vector3f centre : {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(5000, -3000, 40)}) {
    for (int i = 0; i < 1000; ++i) {
      posts.positions_W.push_back(centre + Eigen::Vector3f(u(rng), u(rng), u(rng)));
      posts.labels.push_back(static_cast<int32_t>(rng() % 4));
      points.push_back(centre + Eigen::Vector3f(u(rng), u(rng), u(rng)));
    }
  }
  const PostIndex index(posts, 0.1);
  EXPECT_FALSE(index.dense());
  const PostIndex dense(InfluencePosts{{{0, 0, 0}}, {0}, {}}, 0.1);
  EXPECT_TRUE(dense.dense());
  InfluenceConfig config;
  const Labeling fast = LabelPoints(points, index, config);
  std::vector<double> margin;
  ExpectOracle(fast, Oracle(points, posts, config, &margin), margin);
  EXPECT_GT(fast.labeled, 1000u);
  EXPECT_EQ(LabelPoints(points, PostKdTree(posts), config).labels, fast.labels);
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<uint32_t> found = index.RadiusSearch(points[i], 0.1);
    size_t expected = 0;
    for (const auto& p : posts.positions_W) expected += (p - points[i]).squaredNorm() <= 0.01f;
    ASSERT_EQ(found.size(), expected);
  }
}

// A map of voxels with 1 to 4 depth samples, around posts in one corner of it
// and far from any: LabelVoxels gives each voxel of enough samples the label
// LabelPoints gives its mean position, through either index and on one or two
// threads; the posts' cell neighbourhood leaves out only voxels no post
// reaches.
TEST(Influence, VoxelsAreLabeledAsTheirMeanPositions) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  VoxelMap map(0.01);
  ColorCloud cloud;
  for (int i = 0; i < 20000; ++i) {
    pcl::PointXYZRGB p;
    p.x = 1.5f * u(rng), p.y = 1.5f * u(rng), p.z = 0.4f * u(rng);
    p.r = p.g = p.b = 100;
    const int samples = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < samples; ++k) {
      pcl::PointXYZRGB q = p;
      q.x += 0.002f * k;  // the same voxel, another mean
      cloud.push_back(q);
    }
  }
  map.Insert(cloud);
  InfluencePosts posts;
  for (int i = 0; i < 300; ++i) {
    posts.positions_W.push_back({0.5f * u(rng), 0.5f * u(rng), 0.4f * u(rng)});
    posts.labels.push_back(static_cast<int32_t>(rng() % 4));
    posts.weights.push_back(0.5f + u(rng));
  }
  const uint32_t min_samples = 2;
  std::vector<uint32_t> sampled;
  std::vector<Eigen::Vector3f> positions;
  for (uint32_t v = 0; v < map.size(); ++v) {
    if (map.Count(v) < min_samples) continue;
    sampled.push_back(v);
    positions.push_back(map.Position(v));
  }
  ASSERT_GT(sampled.size(), 5000u);
  ASSERT_LT(sampled.size(), map.size());
  // The same posts and one 5 km away: a sparse cell list, which tells no
  // cell's neighbourhood (only its box).
  InfluencePosts with_far = posts;
  with_far.positions_W.push_back({5000, 5000, 5000});
  with_far.labels.push_back(0);
  with_far.weights.push_back(1.0f);
  ASSERT_TRUE(PostIndex(posts, 0.1).dense());
  ASSERT_FALSE(PostIndex(with_far, 0.1).dense());
  for (const double radius : {0.05, 0.1}) {
    for (const PostIndexKind index : {PostIndexKind::kCells, PostIndexKind::kKdTree}) {
      for (const int threads : {1, 2}) {
        for (const InfluencePosts* set : {&posts, &with_far}) {
          InfluenceConfig config;
          config.radius_m = radius;
          config.index = index;
          config.threads = threads;
          const Labeling expected = LabelPoints(positions, *set, config);
          size_t few = 0;
          const Labeling voxels = LabelVoxels(map, min_samples, *set, config, &few);
          ASSERT_EQ(voxels.labels.size(), map.size());
          EXPECT_EQ(few, map.size() - sampled.size());
          EXPECT_EQ(voxels.labeled, expected.labeled);
          EXPECT_GT(expected.labeled, 1000u);  // the data exercise labeling
          std::vector<int32_t> labels(map.size(), -1);
          std::vector<float> influence(map.size(), 0.0f);
          for (size_t i = 0; i < sampled.size(); ++i) {
            labels[sampled[i]] = expected.labels[i];
            influence[sampled[i]] = expected.influence[i];
          }
          EXPECT_EQ(voxels.labels, labels) << "radius " << radius << ", threads " << threads;
          EXPECT_EQ(voxels.influence, influence);
        }
      }
    }
  }
  size_t few = 0;
  EXPECT_EQ(LabelVoxels(map, 1, InfluencePosts{}, InfluenceConfig{}, &few).labeled, 0u);
  EXPECT_EQ(few, 0u);
}

TEST(Influence, CellsNearPostsAreTheNonEmptyCellsGrownByTheReach) {
  InfluencePosts posts;
  posts.positions_W = {{0.05f, 0.05f, 0.05f}, {0.95f, 0.05f, 0.05f}};
  posts.labels = {0, 1};
  const PostIndex index(posts, 0.1);
  for (const int64_t reach : {1, 2}) {
    const std::vector<uint8_t> near = index.CellsNearPosts(reach);
    ASSERT_FALSE(near.empty());
    const float step = 0.1f;
    for (int x = -4; x < 14; ++x) {
      // Along the row of the two posts' cells (0 and 9), and one row off.
      for (const int y : {0, 1, 3}) {
        const Eigen::Vector3f p(x * step + 0.05f, y * step + 0.05f, 0.05f);
        const bool within = (std::abs(x) <= reach || std::abs(x - 9) <= reach) && y <= reach;
        EXPECT_EQ(index.NearPosts(p, reach, near), within) << "x " << x << ", y " << y << ", reach " << reach;
      }
    }
  }
}

}  // namespace
}  // namespace semap

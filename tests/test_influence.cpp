#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "semap/base/error.hpp"
#include "semap/mapping/influence.hpp"

namespace semap {
namespace {

// Five posts at 2, 4, 5, 6 and 8 cm from the point (as in the paper's |P| = 5
// figures), one at 4 or 5 cm for |P| = 1.
const float kDist[5] = {0.02f, 0.04f, 0.05f, 0.06f, 0.08f};

TEST(Influence, LinearSinglePost) {
  const float d = 0.04f;
  // (D - d) / D = 0.06 / 0.1
  EXPECT_NEAR(LinearInfluence(&d, nullptr, 1, 0.1), 0.6, 1e-6);
  const float at_radius = 0.1f;
  EXPECT_NEAR(LinearInfluence(&at_radius, nullptr, 1, 0.1), 0.0, 1e-6);
  EXPECT_EQ(LinearInfluence(nullptr, nullptr, 0, 0.1), 0.0);
}

TEST(Influence, LinearFivePosts) {
  // sum(D - d) = 0.25, / (5 * 0.1) = 0.5, ^(1/5) = 0.870550563
  EXPECT_NEAR(LinearInfluence(kDist, nullptr, 5, 0.1), 0.8705505633, 1e-6);
  // Score weights 1, .5, .5, 1, 1: sum = 0.08 + 0.03 + 0.025 + 0.04 + 0.02 = 0.195
  // / 0.5 = 0.39, ^(1/5) = 0.828348178
  const float w[5] = {1.0f, 0.5f, 0.5f, 1.0f, 1.0f};
  EXPECT_NEAR(LinearInfluence(kDist, w, 5, 0.1), 0.8283481782, 1e-6);
}

TEST(Influence, GaussianSingleAndFivePosts) {
  const float d2 = 0.05f * 0.05f;
  // exp(-200 * 0.0025) = exp(-0.5)
  EXPECT_NEAR(GaussianInfluence(&d2, nullptr, 1, 200.0), 0.6065306597, 1e-6);
  float d2s[5];
  for (int i = 0; i < 5; ++i) d2s[i] = kDist[i] * kDist[i];
  // eps / sqrt(5) = 89.4427; mean of exp(-89.4427 d^2) =
  // (0.96486 + 0.86666 + 0.79963 + 0.72471 + 0.56418) / 5
  EXPECT_NEAR(GaussianInfluence(d2s, nullptr, 5, 200.0), 0.7839997299, 1e-6);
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

TEST(Influence, IndexEqualsBruteForceOnRandomData) {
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
  for (const double radius : {0.05, 0.1}) {
    const PostIndex index(posts, radius);
    EXPECT_EQ(index.size(), 3000u);
    // Radius search equals brute force.
    for (int i = 0; i < 200; ++i) {
      std::vector<uint32_t> found = index.RadiusSearch(points[i], radius);
      std::sort(found.begin(), found.end());
      std::vector<uint32_t> expected;
      for (uint32_t j = 0; j < 3000; ++j) {
        if ((posts.positions_W[j] - points[i]).squaredNorm() <= static_cast<float>(radius * radius)) expected.push_back(j);
      }
      ASSERT_EQ(found, expected) << "point " << i;
    }
    for (const InfluenceKind kind : {InfluenceKind::kLinear, InfluenceKind::kGaussian}) {
      for (const bool weighted : {false, true}) {
        InfluenceConfig config;
        config.radius_m = radius;
        config.kind = kind;
        config.score_weight = weighted;
        const Labeling fast = LabelPoints(points, index, config);
        const Labeling brute = LabelPointsBruteForce(points, posts, config);
        size_t labeled = 0;
        for (size_t i = 0; i < points.size(); ++i) {
          ASSERT_NEAR(fast.influence[i], brute.influence[i], 1e-5) << "point " << i;
          ASSERT_EQ(fast.labels[i], brute.labels[i]) << "point " << i;
          labeled += fast.labels[i] >= 0;
        }
        EXPECT_EQ(fast.labeled, brute.labeled);
        EXPECT_GT(labeled, 500u);  // the data exercise labeling, not only misses
      }
    }
  }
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
  const Labeling brute = LabelPointsBruteForce(points, posts, config);
  EXPECT_GT(fast.labeled, 1000u);
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(fast.labels[i], brute.labels[i]) << "point " << i;
    ASSERT_NEAR(fast.influence[i], brute.influence[i], 1e-5);
    std::vector<uint32_t> found = index.RadiusSearch(points[i], 0.1);
    size_t expected = 0;
    for (const auto& p : posts.positions_W) expected += (p - points[i]).squaredNorm() <= 0.01f;
    ASSERT_EQ(found.size(), expected);
  }
}

}  // namespace
}  // namespace semap

// Classifier outputs as probabilities (lib/semap/network/softmax): when a row
// already is a distribution, softmax values worked out by hand, and the
// auto/on/off modes over a matrix that mixes both kinds of rows.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "semap/base/error.hpp"
#include "semap/network/softmax.hpp"

namespace semap {
namespace {

Eigen::VectorXf Vector(std::initializer_list<float> values) {
  Eigen::VectorXf v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (float value : values) v[i++] = value;
  return v;
}

TEST(NetworkSoftmax, IsDistributionNeedsNonNegativeValuesSummingToOne) {
  EXPECT_TRUE(IsDistribution(Vector({0.2f, 0.3f, 0.5f})));
  EXPECT_TRUE(IsDistribution(Vector({1.0f})));
  EXPECT_TRUE(IsDistribution(Vector({0.0f, 1.0f, 0.0f})));
  EXPECT_TRUE(IsDistribution(Vector({0.5f, 0.5005f})));       // sum 1 + 5e-4
  EXPECT_TRUE(IsDistribution(Vector({0.5f, 0.4995f})));       // sum 1 - 5e-4
  EXPECT_FALSE(IsDistribution(Vector({0.5f, 0.51f})));        // sum 1.01
  EXPECT_FALSE(IsDistribution(Vector({0.3f, 0.3f})));         // sum 0.6
  EXPECT_FALSE(IsDistribution(Vector({-0.1f, 0.6f, 0.5f})));  // sums to 1, one negative
  EXPECT_FALSE(IsDistribution(Vector({std::nanf(""), 1.0f})));
  EXPECT_FALSE(IsDistribution(Eigen::VectorXf()));
}

TEST(NetworkSoftmax, SoftmaxOfLogsIsTheNormalisedValues) {
  // exp(0), exp(ln 2), exp(ln 3) = 1, 2, 3 of 6.
  Eigen::VectorXf scores = Vector({0.0f, std::log(2.0f), std::log(3.0f)});
  Softmax(scores);
  EXPECT_NEAR(scores[0], 1.0 / 6, 1e-6);
  EXPECT_NEAR(scores[1], 2.0 / 6, 1e-6);
  EXPECT_NEAR(scores[2], 3.0 / 6, 1e-6);
  // The same shifted by 1000: exp(s - max) keeps it finite.
  Eigen::VectorXf shifted = Vector({1000.0f, 1000.0f + std::log(2.0f), 1000.0f + std::log(3.0f)});
  Softmax(shifted);
  EXPECT_TRUE(shifted.isApprox(scores, 1e-3f)) << shifted.transpose();
  Eigen::VectorXf extreme = Vector({1000.0f, 0.0f});
  Softmax(extreme);
  EXPECT_EQ(extreme[0], 1.0f);
  EXPECT_EQ(extreme[1], 0.0f);
  Eigen::VectorXf empty;
  Softmax(empty);
  EXPECT_EQ(empty.size(), 0);
}

/// Row 0 is a distribution (0.2, 0.3, 0.5), row 1 is not (0, ln 2, ln 3).
Eigen::MatrixXf MixedRows() {
  Eigen::MatrixXf m(2, 3);
  m << 0.2f, 0.3f, 0.5f, 0.0f, std::log(2.0f), std::log(3.0f);
  return m;
}

// softmax(0.2, 0.3, 0.5) = e^0.2, e^0.3, e^0.5 over their sum 4.219983.
const Eigen::RowVector3f kSoftmaxOfRow0(0.2894331f, 0.3198731f, 0.3906938f);
const Eigen::RowVector3f kSoftmaxOfRow1(1.0f / 6, 2.0f / 6, 3.0f / 6);

TEST(NetworkSoftmax, AutoAppliesToEveryRowWhenAnyRowIsNotADistribution) {
  Eigen::MatrixXf m = MixedRows();
  EXPECT_TRUE(ToProbabilities(m, SoftmaxMode::kAuto));
  EXPECT_TRUE(m.row(0).isApprox(kSoftmaxOfRow0, 1e-5f)) << m.row(0);
  EXPECT_TRUE(m.row(1).isApprox(kSoftmaxOfRow1, 1e-5f)) << m.row(1);
}

TEST(NetworkSoftmax, AutoLeavesDistributionsAlone) {
  Eigen::MatrixXf m(2, 3);
  m << 0.2f, 0.3f, 0.5f, 1.0f, 0.0f, 0.0f;
  const Eigen::MatrixXf before = m;
  EXPECT_FALSE(ToProbabilities(m, SoftmaxMode::kAuto));
  EXPECT_EQ(m, before);
}

TEST(NetworkSoftmax, OnAlwaysAppliesAndOffNever) {
  Eigen::MatrixXf on = MixedRows();
  EXPECT_TRUE(ToProbabilities(on, SoftmaxMode::kOn));
  EXPECT_TRUE(on.row(0).isApprox(kSoftmaxOfRow0, 1e-5f)) << on.row(0);
  EXPECT_TRUE(on.row(1).isApprox(kSoftmaxOfRow1, 1e-5f)) << on.row(1);
  Eigen::MatrixXf off = MixedRows();
  EXPECT_FALSE(ToProbabilities(off, SoftmaxMode::kOff));
  EXPECT_EQ(off, MixedRows());
  Eigen::MatrixXf empty(0, 3);
  EXPECT_FALSE(ToProbabilities(empty, SoftmaxMode::kAuto));
}

TEST(NetworkSoftmax, ModesParseAndPrintByName) {
  for (SoftmaxMode mode : {SoftmaxMode::kAuto, SoftmaxMode::kOn, SoftmaxMode::kOff}) {
    EXPECT_EQ(ParseSoftmaxMode(ToString(mode)), mode);
  }
  try {
    ParseSoftmaxMode("yes");
    FAIL() << "'yes' parsed";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--softmax");
  }
}

}  // namespace
}  // namespace semap

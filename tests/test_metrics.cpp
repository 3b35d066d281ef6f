#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "semap/base/error.hpp"
#include "semap/eval/semantic_eval.hpp"

namespace semap {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZL>;

/// Points at the centres of unit voxels x = x_begin .. x_end - 1 (y = z = 0).
void AddRow(Cloud& cloud, int x_begin, int x_end, uint32_t label, float shift = 0.0f) {
  for (int x = x_begin; x < x_end; ++x) {
    pcl::PointXYZL p;
    p.x = x + 0.5f + shift, p.y = 0.5f, p.z = 0.5f;
    p.label = label;
    cloud.push_back(p);
  }
}

const std::vector<std::string> kGtClasses = {"background", "chair", "door"};

TEST(Metrics, PerfectPredictionScoresOne) {
  Cloud gt, pred;
  AddRow(gt, 0, 10, 1);
  AddRow(gt, 20, 25, 2);
  AddRow(gt, 30, 40, 0);  // background: not scored
  // Prediction with its own class order: matched by name.
  AddRow(pred, 0, 10, 0);
  AddRow(pred, 20, 25, 1);
  const SemanticScores s = EvaluateSemantic(pred, {"chair", "door"}, gt, kGtClasses, 1.0);
  ASSERT_EQ(s.classes.size(), 2u);
  EXPECT_EQ(s.classes[0].name, "chair");
  EXPECT_EQ(s.classes[0].predicted_voxels, 10u);
  EXPECT_EQ(s.classes[0].gt_voxels, 10u);
  for (const ClassScore& c : s.classes) {
    EXPECT_DOUBLE_EQ(c.precision, 1.0);
    EXPECT_DOUBLE_EQ(c.recall, 1.0);
    EXPECT_DOUBLE_EQ(c.iou, 1.0);
  }
  EXPECT_DOUBLE_EQ(s.mean_iou, 1.0);
  EXPECT_EQ(s.scored_classes, 2);
}

TEST(Metrics, ShiftWithinNeighbourhoodMatchesBeyondDoesNot) {
  Cloud gt, near, far;
  AddRow(gt, 0, 10, 1);
  AddRow(near, 0, 10, 1, 0.9f);  // one voxel over: still in the 3x3x3 neighbourhood
  AddRow(far, 0, 10, 1, 12.0f);  // beyond the last gt voxel + 1
  const std::vector<std::string> pred_classes = {"background", "chair"};
  EXPECT_DOUBLE_EQ(EvaluateSemantic(near, pred_classes, gt, kGtClasses, 1.0).classes[0].iou, 1.0);
  const ClassScore s = EvaluateSemantic(far, pred_classes, gt, kGtClasses, 1.0).classes[0];
  EXPECT_DOUBLE_EQ(s.precision, 0.0);
  EXPECT_DOUBLE_EQ(s.recall, 0.0);
  EXPECT_DOUBLE_EQ(s.iou, 0.0);
}

TEST(Metrics, HalfCoveredHandComputed) {
  // gt voxels x = 0..9, predicted x = 5..24, tolerance 1 m.
  // Matched predicted: x = 5..10 (10 touches gt 9) -> P = 6 / 20 = 0.3.
  // Matched gt: x = 4..9 (4 touches pred 5)       -> R = 6 / 10 = 0.6.
  // IoU = P R / (P + R - P R) = 0.18 / 0.72 = 0.25.
  Cloud gt, pred;
  AddRow(gt, 0, 10, 1);
  AddRow(pred, 5, 25, 1);
  const ClassScore s = EvaluateSemantic(pred, {"background", "chair"}, gt, kGtClasses, 1.0).classes[0];
  EXPECT_EQ(s.predicted_voxels, 20u);
  EXPECT_EQ(s.gt_voxels, 10u);
  EXPECT_NEAR(s.precision, 0.3, 1e-12);
  EXPECT_NEAR(s.recall, 0.6, 1e-12);
  EXPECT_NEAR(s.iou, 0.25, 1e-12);
}

TEST(Metrics, VoxelizesAtTheTolerance) {
  // 3 cm voxels: 10 points 1 cm apart fill voxels 0..3 (x = 0.005 .. 0.095).
  Cloud gt, pred;
  for (int i = 0; i < 10; ++i) {
    pcl::PointXYZL p;
    p.x = 0.005f + 0.01f * i, p.y = 0.01f, p.z = 0.01f, p.label = 1;
    gt.push_back(p);
  }
  pred.push_back(gt[0]);
  const ClassScore s = EvaluateSemantic(pred, kGtClasses, gt, kGtClasses, 0.03).classes[0];
  EXPECT_EQ(s.gt_voxels, 4u);
  EXPECT_EQ(s.predicted_voxels, 1u);
  EXPECT_DOUBLE_EQ(s.precision, 1.0);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);  // gt voxels 0 and 1 are within one voxel of the prediction
}

TEST(Metrics, MissingClassScoresZeroAndCountsInTheMean) {
  Cloud gt, pred;
  AddRow(gt, 0, 10, 1);
  AddRow(gt, 20, 30, 2);
  AddRow(pred, 0, 10, 1);
  // "door" is in the predicted class list but has no points; "sofa" is not in gt.
  const SemanticScores s = EvaluateSemantic(pred, {"background", "chair", "door", "sofa"}, gt, kGtClasses, 1.0);
  EXPECT_DOUBLE_EQ(s.classes[0].iou, 1.0);
  EXPECT_EQ(s.classes[1].predicted_voxels, 0u);
  EXPECT_DOUBLE_EQ(s.classes[1].iou, 0.0);
  EXPECT_DOUBLE_EQ(s.mean_iou, 0.5);
  ASSERT_EQ(s.unmatched_predicted.size(), 1u);
  EXPECT_EQ(s.unmatched_predicted[0], "sofa");
}

TEST(Metrics, SamePositionWithSeveralLabelsCountsForEach) {
  Cloud gt, pred;
  AddRow(gt, 0, 4, 1);
  AddRow(gt, 0, 4, 2);
  AddRow(pred, 0, 4, 1);
  AddRow(pred, 0, 4, 2);
  const SemanticScores s = EvaluateSemantic(pred, kGtClasses, gt, kGtClasses, 1.0);
  EXPECT_DOUBLE_EQ(s.classes[0].iou, 1.0);
  EXPECT_DOUBLE_EQ(s.classes[1].iou, 1.0);
}

TEST(Metrics, EmptyInputs) {
  const Cloud empty;
  Cloud gt;
  AddRow(gt, 0, 10, 1);
  const SemanticScores no_pred = EvaluateSemantic(empty, kGtClasses, gt, kGtClasses, 0.03);
  EXPECT_DOUBLE_EQ(no_pred.classes[0].precision, 0.0);
  EXPECT_DOUBLE_EQ(no_pred.classes[0].iou, 0.0);
  EXPECT_DOUBLE_EQ(no_pred.mean_iou, 0.0);
  EXPECT_EQ(no_pred.scored_classes, 1);  // chair has gt, door has none

  const SemanticScores nothing = EvaluateSemantic(empty, {}, empty, {}, 0.03);
  EXPECT_TRUE(nothing.classes.empty());
  EXPECT_DOUBLE_EQ(nothing.mean_iou, 0.0);
  EXPECT_EQ(nothing.scored_classes, 0);

  const SemanticScores no_gt = EvaluateSemantic(gt, kGtClasses, empty, kGtClasses, 0.03);
  EXPECT_EQ(no_gt.scored_classes, 0);
  EXPECT_DOUBLE_EQ(no_gt.classes[0].precision, 0.0);
}

TEST(Metrics, IgnoresInvalidPointsAndRejectsBadTolerance) {
  Cloud gt, pred;
  AddRow(gt, 0, 2, 1);
  AddRow(pred, 0, 2, 1);
  pcl::PointXYZL bad;
  bad.x = std::numeric_limits<float>::quiet_NaN(), bad.y = 0, bad.z = 0, bad.label = 1;
  pred.push_back(bad);
  AddRow(pred, 5, 6, 9);  // label outside the class list
  const SemanticScores s = EvaluateSemantic(pred, kGtClasses, gt, kGtClasses, 1.0);
  EXPECT_EQ(s.ignored_points, 2u);
  EXPECT_DOUBLE_EQ(s.classes[0].iou, 1.0);
  EXPECT_THROW(EvaluateSemantic(pred, kGtClasses, gt, kGtClasses, 0.0), UsageError);
  EXPECT_THROW(EvaluateSemantic(pred, kGtClasses, gt, kGtClasses, -0.03), UsageError);
}

TEST(Metrics, ReadsClassLists) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string path = (dir / "semap_test_classes.txt").string();
  std::ofstream(path) << "background\r\nfile cabinet\ndoor\n\n";
  const std::vector<std::string> names = ReadClassList(path);
  ASSERT_EQ(names.size(), 3u);
  EXPECT_EQ(names[1], "file cabinet");
  EXPECT_THROW(ReadClassList((dir / "semap_no_such_classes.txt").string()), InputError);
  const std::string empty = (dir / "semap_test_classes_empty.txt").string();
  std::ofstream(empty) << "\n";
  EXPECT_THROW(ReadClassList(empty), InputError);
}

}  // namespace
}  // namespace semap

// Object-instance evaluation: the Hungarian assignment against brute force
// and a case greedy matching gets wrong; hand-made predictions with known
// counts and offsets; semap eval objects end to end (table, JSON, errors,
// --align on predictions moved by a known rigid motion).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

#include "semap/base/error.hpp"
#include "semap/eval/assignment.hpp"
#include "semap/eval/object_eval.hpp"
#include "semap/io/object_records.hpp"
#include "semap/io/trajectory.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

double TotalCost(const Eigen::MatrixXd& cost, const std::vector<int>& column) {
  double sum = 0.0;
  for (size_t r = 0; r < column.size(); ++r) {
    if (column[r] >= 0) sum += cost(r, column[r]);
  }
  return sum;
}

/// Least total cost over every way to pair min(rows, cols) rows and columns.
double BruteForce(const Eigen::MatrixXd& cost) {
  const bool wide = cost.rows() <= cost.cols();
  const Eigen::MatrixXd c = wide ? cost : Eigen::MatrixXd(cost.transpose());
  std::vector<int> columns(c.cols());
  std::iota(columns.begin(), columns.end(), 0);
  double best = 1e300;
  do {
    double sum = 0.0;
    for (int r = 0; r < c.rows(); ++r) sum += c(r, columns[r]);
    best = std::min(best, sum);
  } while (std::next_permutation(columns.begin(), columns.end()));
  return best;
}

TEST(Assignment, BeatsGreedyAndMatchesBruteForce) {
  Eigen::MatrixXd cost(3, 3);
  cost << 4, 1, 3,
          2, 0, 5,
          3, 2, 2;
  // Greedy takes the 0 first and ends at 6; the optimum is 1 + 2 + 2.
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{1, 0, 2}));
  Eigen::MatrixXd wide(2, 3);
  wide << 5, 1, 9,
          1, 2, 9;
  EXPECT_EQ(MinCostAssignment(wide), (std::vector<int>{1, 0}));
  EXPECT_EQ(MinCostAssignment(wide.transpose()), (std::vector<int>{1, 0, -1}));

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (const auto& [rows, cols] : {std::pair{6, 6}, std::pair{4, 7}, std::pair{7, 3}, std::pair{1, 5}}) {
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::MatrixXd c(rows, cols);
      for (int i = 0; i < c.size(); ++i) c.data()[i] = std::round(u(rng));  // ties too
      const std::vector<int> column = MinCostAssignment(c);
      ASSERT_EQ(column.size(), static_cast<size_t>(rows));
      std::vector<int> used;
      for (int col : column) {
        if (col >= 0) used.push_back(col);
      }
      EXPECT_EQ(used.size(), static_cast<size_t>(std::min(rows, cols)));
      std::sort(used.begin(), used.end());
      EXPECT_EQ(std::adjacent_find(used.begin(), used.end()), used.end());
      EXPECT_NEAR(TotalCost(c, column), BruteForce(c), 1e-9) << rows << "x" << cols << " trial " << trial;
    }
  }
}

TEST(Assignment, EmptyAndNonFinite) {
  EXPECT_TRUE(MinCostAssignment(Eigen::MatrixXd(0, 4)).empty());
  EXPECT_EQ(MinCostAssignment(Eigen::MatrixXd(3, 0)), (std::vector<int>{-1, -1, -1}));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 2);
  bad(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(MinCostAssignment(bad), Error);
}

ObjectRecord Pred(int id, const std::string& label, const Eigen::Vector3d& c) {
  ObjectRecord o;
  o.id = id;
  o.label = label;
  o.centroid_W = c;
  o.aabb_min_W = c - Eigen::Vector3d::Constant(0.2);
  o.aabb_max_W = c + Eigen::Vector3d::Constant(0.2);
  o.points = 100;
  return o;
}

GroundTruthObject Gt(int id, const std::string& label, const Eigen::Vector3d& c, size_t voxels) {
  GroundTruthObject o;
  o.id = id;
  o.label = label;
  o.centroid_W = c;
  o.aabb_min_W = c - Eigen::Vector3d::Constant(0.2);
  o.aabb_max_W = c + Eigen::Vector3d::Constant(0.2);
  o.voxels = voxels;
  return o;
}

using V = Eigen::Vector3d;

/// Chairs: two found 0.1 and 0.3 m off, the small one found, one extra;
/// desks: one found 0.2 m off, one missed; the monitor missed; a bookcase
/// that is not in the ground truth.
std::vector<GroundTruthObject> HandGt() {
  return {Gt(1, "chair", V(0, 0, 0), 1000), Gt(2, "chair", V(2, 0, 0), 1000), Gt(3, "chair", V(4, 0, 0), 100),
          Gt(4, "desk", V(0, 5, 0), 5000),  Gt(5, "desk", V(3, 5, 0), 5000),  Gt(6, "monitor", V(0, 5, 1), 800)};
}
std::vector<ObjectRecord> HandPred() {
  return {Pred(10, "chair", V(0.1, 0, 0)), Pred(11, "chair", V(2, 0.3, 0)), Pred(12, "chair", V(4, 0, 0.05)),
          Pred(13, "chair", V(8, 0, 0)),   Pred(20, "desk", V(0, 5, 0.2)),  Pred(30, "bookcase", V(9, 9, 0))};
}

TEST(ObjectEval, HandMadeCountsAndCentroidErrors) {
  const ObjectScores s = EvaluateObjects(HandPred(), HandGt(), ObjectEvalConfig{});
  ASSERT_EQ(s.labels.size(), 4u);
  const LabelObjectScore& bookcase = s.labels[0];
  const LabelObjectScore& chair = s.labels[1];
  const LabelObjectScore& desk = s.labels[2];
  const LabelObjectScore& monitor = s.labels[3];
  EXPECT_EQ(bookcase.label, "bookcase");
  EXPECT_EQ(monitor.label, "monitor");

  EXPECT_EQ(chair.gt, 2);
  EXPECT_EQ(chair.gt_small, 1);
  EXPECT_EQ(chair.predicted, 4);
  EXPECT_EQ(chair.matched, 2);
  EXPECT_EQ(chair.matched_small, 1);
  EXPECT_EQ(chair.missed, 0);
  EXPECT_EQ(chair.extra, 1);
  EXPECT_EQ(chair.count_error, 1);
  EXPECT_NEAR(chair.mean_centroid_error_m, 0.2, 1e-12);
  EXPECT_NEAR(chair.max_centroid_error_m, 0.3, 1e-12);
  ASSERT_EQ(chair.matches.size(), 3u);
  EXPECT_EQ(chair.matches[0].pred_id, 10);
  EXPECT_EQ(chair.matches[0].gt_id, 1);
  EXPECT_EQ(chair.matches[2].gt_id, 3);
  EXPECT_TRUE(chair.matches[2].small);

  EXPECT_EQ(desk.gt, 2);
  EXPECT_EQ(desk.predicted, 1);
  EXPECT_EQ(desk.matched, 1);
  EXPECT_EQ(desk.missed, 1);
  EXPECT_EQ(desk.count_error, -1);
  EXPECT_NEAR(desk.mean_centroid_error_m, 0.2, 1e-12);

  EXPECT_EQ(monitor.gt, 1);
  EXPECT_EQ(monitor.missed, 1);
  EXPECT_EQ(monitor.count_error, -1);
  EXPECT_EQ(monitor.mean_centroid_error_m, 0.0);
  EXPECT_EQ(bookcase.gt, 0);
  EXPECT_EQ(bookcase.extra, 1);
  EXPECT_EQ(bookcase.count_error, 1);

  const LabelObjectScore& t = s.total;
  EXPECT_EQ(t.gt, 5);
  EXPECT_EQ(t.gt_small, 1);
  EXPECT_EQ(t.predicted, 6);
  EXPECT_EQ(t.matched, 3);
  EXPECT_EQ(t.matched_small, 1);
  EXPECT_EQ(t.missed, 2);
  EXPECT_EQ(t.extra, 2);
  EXPECT_EQ(t.count_error, 0);
  EXPECT_EQ(s.abs_count_error, 4);
  EXPECT_NEAR(t.mean_centroid_error_m, 0.2, 1e-12);
  EXPECT_NEAR(t.max_centroid_error_m, 0.3, 1e-12);

  // Beyond the match distance nothing matches; min voxels 0 makes the small chair count.
  ObjectEvalConfig tight;
  tight.match_distance_m = 0.05;
  tight.min_voxels = 0;
  const ObjectScores t2 = EvaluateObjects(HandPred(), HandGt(), tight);
  EXPECT_EQ(t2.total.gt, 6);
  EXPECT_EQ(t2.total.matched, 1);  // only the small chair, 0.05 m off
  EXPECT_EQ(t2.labels[1].count_error, 1);
}

TEST(ObjectEval, OptimalPairingMakesMorePairsThanGreedyAndPrefersRequiredInstances) {
  // Greedy nearest-first pairs P with A (0.38 m) and leaves Q (0.45 m from A) and B alone.
  const std::vector<GroundTruthObject> gt = {Gt(1, "chair", V(0, 0, 0), 1000), Gt(2, "chair", V(0.8, 0, 0), 1000)};
  const std::vector<ObjectRecord> pred = {Pred(1, "chair", V(0.38, 0, 0)), Pred(2, "chair", V(-0.45, 0, 0))};
  const ObjectScores s = EvaluateObjects(pred, gt, ObjectEvalConfig{});
  EXPECT_EQ(s.total.matched, 2);
  EXPECT_NEAR(s.total.mean_centroid_error_m, 0.435, 1e-12);
  // One prediction between a required instance (0.09 m) and a small one (0.01 m): the required one.
  const std::vector<GroundTruthObject> both = {Gt(1, "desk", V(0, 0, 0), 1000), Gt(2, "desk", V(0.1, 0, 0), 10)};
  const ObjectScores r = EvaluateObjects({Pred(5, "desk", V(0.09, 0, 0))}, both, ObjectEvalConfig{});
  EXPECT_EQ(r.total.matched, 1);
  EXPECT_EQ(r.total.missed, 0);
  EXPECT_EQ(r.total.count_error, 0);
}

TEST(ObjectEval, EmptyInputsAndBadConfig) {
  const ObjectScores none = EvaluateObjects({}, {}, ObjectEvalConfig{});
  EXPECT_TRUE(none.labels.empty());
  EXPECT_EQ(none.total.count_error, 0);
  const ObjectScores no_pred = EvaluateObjects({}, HandGt(), ObjectEvalConfig{});
  EXPECT_EQ(no_pred.total.missed, 5);
  EXPECT_EQ(no_pred.total.count_error, -5);
  ObjectEvalConfig bad;
  bad.match_distance_m = 0.0;
  EXPECT_THROW(EvaluateObjects({}, {}, bad), UsageError);
}

// ---- semap eval objects -------------------------------------------------

Trajectory ACurve() {
  Trajectory t;
  for (int i = 0; i < 20; ++i) {
    StampedPose p;
    p.timestamp = 1000.0 + i * 0.2;
    p.T_W_C.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.T_W_C.translation() = Eigen::Vector3d(0.1 * i, 0.3 * std::sin(0.4 * i), 1.2 + 0.05 * std::cos(0.7 * i));
    t.push_back(p);
  }
  return t;
}

Eigen::Isometry3d KnownMotion() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.5, -0.4, 0.7);
  return T;
}

class EvalObjectsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* sub : {"seq", "pred", "moved"}) std::filesystem::create_directories(dir_ / sub);
    GroundTruthObjects gt;
    gt.objects = HandGt();
    WriteGroundTruthObjectsJson(dir_ / "seq/gt_objects.json", gt);
    WriteTumTrajectory(dir_ / "seq/groundtruth.txt", ACurve());
    WriteObjectsJson(dir_ / "pred/objects.json", HandPred());
    WriteTumTrajectory(dir_ / "pred/poses.txt", ACurve());
  }
  nlohmann::json Run(const std::string& pred, const std::string& extra = "") {
    std::string out, err;
    const std::string json = dir_ / "scores.json";
    EXPECT_EQ(test::RunSemap("eval objects --pred " + pred + " --gt " + (dir_ / "seq") + " --json " + json + " " +
                                 extra, &out, &err), 0) << err;
    last_out_ = out;
    return nlohmann::json::parse(test::ReadText(json));
  }
  test::TempDir dir_{"eval_objects"};
  std::string last_out_;
};

TEST_F(EvalObjectsCli, PrintsAndWritesTheFigures) {
  const nlohmann::json j = Run(dir_ / "pred");
  EXPECT_FALSE(j["alignment"]["applied"].get<bool>());
  EXPECT_EQ(j["total"]["count_error"], 0);
  EXPECT_EQ(j["abs_count_error"], 4);
  EXPECT_EQ(j["total"]["matched"], 3);
  EXPECT_NEAR(j["total"]["mean_centroid_error_m"].get<double>(), 0.2, 1e-9);
  EXPECT_EQ(j["labels"][1]["label"], "chair");
  EXPECT_EQ(j["labels"][1]["count_error"], 1);
  EXPECT_EQ(j["labels"][1]["matches"].size(), 3u);
  EXPECT_EQ(j["min_voxels"], 500);
  EXPECT_NE(last_out_.find("chair"), std::string::npos) << last_out_;
  EXPECT_NE(last_out_.find("total"), std::string::npos) << last_out_;
  // --min-voxels 0: the small chair is required and matched.
  EXPECT_EQ(Run(dir_ / "pred", "--min-voxels 0")["total"]["gt"], 6);
}

TEST_F(EvalObjectsCli, AlignAutoGivesTheSameFiguresForMovedPredictions) {
  // The same predictions in another frame: every instance and pose moved by T.
  const Eigen::Isometry3d T = KnownMotion();
  std::vector<ObjectRecord> moved;
  for (const ObjectRecord& o : HandPred()) moved.push_back(Transformed(o, T));
  WriteObjectsJson(dir_ / "moved/objects.json", moved);
  Trajectory poses = ACurve();
  for (StampedPose& p : poses) p.T_W_C = T * p.T_W_C;
  WriteTumTrajectory(dir_ / "moved/poses.txt", poses);

  const nlohmann::json a = Run(dir_ / "pred");
  const nlohmann::json b = Run(dir_ / "moved");
  ASSERT_TRUE(b["alignment"]["applied"].get<bool>());
  EXPECT_NE(last_out_.find("aligned the instances"), std::string::npos) << last_out_;
  for (const char* field : {"gt", "predicted", "matched", "matched_small", "missed", "extra", "count_error"}) {
    EXPECT_EQ(a["total"][field], b["total"][field]) << field;
  }
  // Positions are written to the micrometre: a few micrometres of difference.
  EXPECT_NEAR(a["total"]["mean_centroid_error_m"].get<double>(), b["total"]["mean_centroid_error_m"].get<double>(),
              1e-5);
  EXPECT_NEAR(a["total"]["max_centroid_error_m"].get<double>(), b["total"]["max_centroid_error_m"].get<double>(),
              1e-5);
  const nlohmann::json c = Run(dir_ / "moved", "--align none");
  EXPECT_FALSE(c["alignment"]["applied"].get<bool>());
  EXPECT_LT(c["total"]["matched"].get<int>(), 3);
}

TEST_F(EvalObjectsCli, BadInputNamesTheFileUsageErrorsExitTwo) {
  std::string err;
  const std::string gt = " --gt " + (dir_ / "seq");
  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "none") + gt, nullptr, &err), 1);
  EXPECT_NE(err.find(dir_ / "none/objects.json"), std::string::npos) << err;
  test::WriteText(dir_ / "pred/objects.json", "{\"objects\": [{\"id\": 1, \"label\": \"desk\"}");
  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "pred") + gt, nullptr, &err), 1);
  EXPECT_NE(err.find(dir_ / "pred/objects.json"), std::string::npos) << err;
  EXPECT_NE(err.find("malformed JSON"), std::string::npos) << err;
  test::WriteText(dir_ / "pred/objects.json", "{\"objects\": [{\"id\": 1, \"label\": \"desk\"}]}");
  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "pred") + gt, nullptr, &err), 1);
  EXPECT_NE(err.find("objects.json: object 0: field 'centroid' is missing"), std::string::npos) << err;
  WriteObjectsJson(dir_ / "pred/objects.json", HandPred());
  test::WriteText(dir_ / "seq/gt_objects.json", "{\"voxel_m\": 0.01}");
  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "pred") + gt, nullptr, &err), 1);
  EXPECT_NE(err.find(dir_ / "seq/gt_objects.json"), std::string::npos) << err;

  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "pred") + gt + " --match-distance 0"), 2);
  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "pred") + gt + " --align always"), 2);
  EXPECT_EQ(test::RunSemap("eval objects --pred " + (dir_ / "pred") + gt + " --min-voxels -3"), 2);
  EXPECT_EQ(test::RunSemap("eval objects" + gt), 2);
  EXPECT_EQ(test::RunSemap("eval objects --help"), 0);
}

}  // namespace
}  // namespace semap

// objects.json and gt_objects.json: what is written is read back, a record
// without its optional fields reads, and every kind of bad input is an
// InputError that names the file, the object and the field.
#include <gtest/gtest.h>

#include <cmath>

#include "semap/base/error.hpp"
#include "semap/io/object_records.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

ObjectRecord AChair() {
  ObjectRecord o;
  o.id = 7;
  o.label = "chair";
  o.centroid_W = Eigen::Vector3d(1.25, -0.5, 0.4);
  o.aabb_min_W = Eigen::Vector3d(1.0, -0.75, 0.0);
  o.aabb_max_W = Eigen::Vector3d(1.5, -0.25, 1.0);
  OrientedBox obb;
  obb.center_W = Eigen::Vector3d(1.25, -0.5, 0.5);
  obb.extents_m = Eigen::Vector3d(0.5, 0.4, 1.0);
  obb.R_W_B = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  o.obb = obb;
  o.points = 1234;
  o.frames = {3, 4, 5};
  o.score = 0.8;
  o.posts = {12, 40};
  return o;
}

std::string ReadError(const std::string& path) {
  try {
    ReadObjectsJson(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ObjectRecords, RoundTripKeepsEveryField) {
  test::TempDir dir("object_records");
  ObjectRecord bare;  // only the required fields
  bare.id = 2;
  bare.label = "trash can \"big\"";
  bare.centroid_W = Eigen::Vector3d(-3.1234564, 0.0000004, 2.5);
  bare.aabb_min_W = bare.aabb_max_W = bare.centroid_W;
  WriteObjectsJson(dir / "objects.json", {AChair(), bare});
  const std::vector<ObjectRecord> read = ReadObjectsJson(dir / "objects.json");
  ASSERT_EQ(read.size(), 2u);
  const ObjectRecord& a = read[0];
  const ObjectRecord chair = AChair();
  EXPECT_EQ(a.id, 7);
  EXPECT_EQ(a.label, "chair");
  EXPECT_EQ(a.centroid_W, chair.centroid_W);
  EXPECT_EQ(a.aabb_min_W, chair.aabb_min_W);
  EXPECT_EQ(a.aabb_max_W, chair.aabb_max_W);
  ASSERT_TRUE(a.obb.has_value());
  EXPECT_EQ(a.obb->center_W, chair.obb->center_W);
  EXPECT_EQ(a.obb->extents_m, chair.obb->extents_m);
  EXPECT_LT((a.obb->R_W_B - chair.obb->R_W_B).cwiseAbs().maxCoeff(), 1e-9);  // 10 significant digits
  EXPECT_EQ(a.points, 1234u);
  EXPECT_EQ(a.frames, (std::vector<int>{3, 4, 5}));
  ASSERT_TRUE(a.score.has_value());
  EXPECT_DOUBLE_EQ(*a.score, 0.8);
  EXPECT_EQ(a.posts, (std::vector<int>{12, 40}));
  const ObjectRecord& b = read[1];
  EXPECT_EQ(b.label, "trash can \"big\"");
  // Positions are written to the micrometre.
  EXPECT_DOUBLE_EQ(b.centroid_W.x(), -3.123456);
  EXPECT_DOUBLE_EQ(b.centroid_W.y(), 0.0);
  EXPECT_FALSE(b.obb.has_value());
  EXPECT_FALSE(b.score.has_value());
  EXPECT_TRUE(b.frames.empty());
  EXPECT_TRUE(b.posts.empty());

  // One object per line.
  const std::string text = test::ReadText(dir / "objects.json");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;
  WriteObjectsJson(dir / "empty.json", {});
  EXPECT_TRUE(ReadObjectsJson(dir / "empty.json").empty());

  ObjectRecord bad = AChair();
  bad.centroid_W.x() = NAN;
  EXPECT_THROW(WriteObjectsJson(dir / "nan.json", {bad}), Error);
}

TEST(ObjectRecords, ReadsTheMinimalFormAndIgnoresUnknownFields) {
  test::TempDir dir("object_records_min");
  test::WriteText(dir / "objects.json",
                  R"({"objects": [{"id": 1, "label": "desk", "centroid": [1, 2, 0.5], "aabb_min": [0, 1, 0],
                    "aabb_max": [2, 3, 1], "points": 10, "frames": [], "score": null, "method": "cluster"}]})");
  const std::vector<ObjectRecord> read = ReadObjectsJson(dir / "objects.json");
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].centroid_W, Eigen::Vector3d(1, 2, 0.5));
  EXPECT_FALSE(read[0].score.has_value());
  EXPECT_TRUE(read[0].frames.empty());
}

TEST(ObjectRecords, BadInputNamesTheFileTheObjectAndTheField) {
  test::TempDir dir("object_records_bad");
  const std::string path = dir / "objects.json";
  EXPECT_NE(ReadError(path).find(path), std::string::npos) << ReadError(path);  // missing file

  const std::string good =
      R"({"id": 1, "label": "desk", "centroid": [1, 2, 0.5], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 10})";
  struct Case {
    std::string second;  // the second object
    std::string expected;
  };
  const Case cases[] = {
      {R"({"id": 2, "label": "desk", "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 10})",
       "object 1: field 'centroid' is missing"},
      {R"({"id": 2, "label": "desk", "centroid": [1, 2], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 10})",
       "object 1: field 'centroid' must be an array of 3 numbers"},
      {R"({"id": 2, "label": "desk", "centroid": [1, 2, "x"], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 1})",
       "object 1: field 'centroid' must be a number"},
      {R"({"id": 2.5, "label": "desk", "centroid": [1, 2, 3], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 1})",
       "object 1: field 'id' must be an integer"},
      {R"({"id": 2, "label": 3, "centroid": [1, 2, 3], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 1})",
       "object 1: field 'label' must be a string"},
      {R"({"id": 2, "label": "desk", "centroid": [1, 2, 3], "aabb_min": [3, 1, 0], "aabb_max": [2, 3, 1], "points": 1})",
       "object 1: field 'aabb_min' exceeds aabb_max"},
      {R"({"id": 2, "label": "desk", "centroid": [1, 2, 3], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": -1})",
       "object 1: field 'points' must be a non-negative integer"},
      {R"({"id": 1, "label": "desk", "centroid": [1, 2, 3], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 1})",
       "object 1: id 1 repeats object 0"},
      {R"({"id": 2, "label": "desk", "centroid": [1, 2, 3], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 1,
          "obb": {"center": [1, 2, 3], "extents": [1, 1, 1], "rotation": [1, 0, 0]}})",
       "object 1: field 'obb': field 'rotation' must be an array of 9 numbers"},
      {R"({"id": 2, "label": "desk", "centroid": [1, 2, 3], "aabb_min": [0, 1, 0], "aabb_max": [2, 3, 1], "points": 1,
          "frames": [1, 2.5]})",
       "object 1: field 'frames' must be an array of integers"},
      {R"([1, 2])", "object 1: not a JSON object"},
  };
  for (const Case& c : cases) {
    test::WriteText(path, "{\"objects\": [" + good + ", " + c.second + "]}");
    const std::string message = ReadError(path);
    EXPECT_NE(message.find(path + ": " + c.expected), std::string::npos) << message;
  }
  for (const char* text : {"{\"objects\": [", "", "[1, 2, 3]", "{\"object\": []}"}) {
    test::WriteText(path, text);
    const std::string message = ReadError(path);
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  }
}

TEST(ObjectRecords, TransformedMovesCentroidBoxesAndRotation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(10, 0, 1);
  const ObjectRecord moved = Transformed(AChair(), T);
  // (x, y, z) -> (10 - y, x, z + 1).
  EXPECT_TRUE(moved.centroid_W.isApprox(Eigen::Vector3d(10.5, 1.25, 1.4)));
  EXPECT_TRUE(moved.aabb_min_W.isApprox(Eigen::Vector3d(10.25, 1.0, 1.0)));
  EXPECT_TRUE(moved.aabb_max_W.isApprox(Eigen::Vector3d(10.75, 1.5, 2.0)));
  EXPECT_TRUE(moved.obb->center_W.isApprox(Eigen::Vector3d(10.5, 1.25, 1.5)));
  EXPECT_TRUE(moved.obb->R_W_B.isApprox(Eigen::AngleAxisd(M_PI / 2 + 0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix()));
  EXPECT_EQ(moved.obb->extents_m, AChair().obb->extents_m);
  EXPECT_EQ(moved.frames, AChair().frames);
  // 45 degrees: the axis-aligned box grows to hold the rotated one.
  Eigen::Isometry3d R45 = Eigen::Isometry3d::Identity();
  R45.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ObjectRecord square = AChair();
  square.aabb_min_W = Eigen::Vector3d(-1, -1, 0);
  square.aabb_max_W = Eigen::Vector3d(1, 1, 1);
  const ObjectRecord turned = Transformed(square, R45);
  EXPECT_NEAR(turned.aabb_max_W.x(), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(turned.aabb_min_W.y(), -std::sqrt(2.0), 1e-12);
}

TEST(ObjectRecords, GroundTruthRoundTripAndErrors) {
  test::TempDir dir("gt_objects");
  GroundTruthObjects gt;
  gt.voxel_m = 0.01;
  GroundTruthObject o;
  o.id = 3;
  o.label = "monitor";
  o.name = "monitor 2";
  o.centroid_W = Eigen::Vector3d(1, 2, 1.1);
  o.aabb_min_W = Eigen::Vector3d(0.7, 1.95, 0.8);
  o.aabb_max_W = Eigen::Vector3d(1.3, 2.05, 1.25);
  o.voxels = 2000;
  gt.objects = {o};
  WriteGroundTruthObjectsJson(dir / "gt_objects.json", gt);
  const GroundTruthObjects read = ReadGroundTruthObjectsJson(dir / "gt_objects.json");
  EXPECT_DOUBLE_EQ(read.voxel_m, 0.01);
  ASSERT_EQ(read.objects.size(), 1u);
  EXPECT_EQ(read.objects[0].id, 3);
  EXPECT_EQ(read.objects[0].label, "monitor");
  EXPECT_EQ(read.objects[0].name, "monitor 2");
  EXPECT_EQ(read.objects[0].centroid_W, o.centroid_W);
  EXPECT_EQ(read.objects[0].aabb_max_W, o.aabb_max_W);
  EXPECT_EQ(read.objects[0].voxels, 2000u);

  test::WriteText(dir / "bad.json", R"({"objects": []})");
  EXPECT_THROW(ReadGroundTruthObjectsJson(dir / "bad.json"), InputError);  // no voxel_m
  test::WriteText(dir / "bad.json", R"({"voxel_m": 0.01, "objects": [{"id": 1, "label": "desk",
      "centroid": [0, 0, 0], "aabb_min": [0, 0, 0], "aabb_max": [0, 0, 0]}]})");
  try {
    ReadGroundTruthObjectsJson(dir / "bad.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: object 0: field 'voxels' is missing"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace semap

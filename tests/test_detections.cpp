#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "semap/io/detections.hpp"
#include "semap/base/error.hpp"

namespace semap {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("semap_test_det_" + name);
  std::ofstream(path) << text;
  return path.string();
}

const char* kHeader = "timestamp,label,score,x_min,y_min,x_max,y_max\n";

TEST(Detections, ReadsRowsAndTopK) {
  const auto path = WriteTemp("ok.csv",
                              "timestamp,label,score,x_min,y_min,x_max,y_max,label2,score2\n"
                              "1.00,chair,0.75,10,20,110,220,sofa,0.2\r\n"
                              "\n"
                              "1.03,cup,1.5,0,0,640,480,,\n");
  const std::vector<DetectionRow> rows = ReadDetections(path, Intrinsics{});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].line, 2);
  EXPECT_DOUBLE_EQ(rows[0].timestamp, 1.0);
  EXPECT_EQ(rows[0].detection.label, "chair");
  EXPECT_FLOAT_EQ(rows[0].detection.score, 0.75f);
  EXPECT_FLOAT_EQ(rows[0].detection.x_max, 110.0f);
  ASSERT_EQ(rows[0].detection.alternatives.size(), 1u);
  EXPECT_EQ(rows[0].detection.alternatives[0].label, "sofa");
  EXPECT_FLOAT_EQ(rows[0].detection.alternatives[0].score, 0.2f);
  EXPECT_EQ(rows[1].line, 4);
  EXPECT_TRUE(rows[1].detection.alternatives.empty());  // empty padding pair
  EXPECT_TRUE(ReadDetections(WriteTemp("empty.csv", kHeader), Intrinsics{}).empty());
}

TEST(Detections, RejectsBadRowsWithFileAndLine) {
  struct Case {
    const char* row;
    const char* reason;
  };
  const Case cases[] = {
      {"1.0,chair,0.5,10,20,110\n", "expected 7 columns"},
      {"1.0,chair,abc,10,20,110,220\n", "score is not a number"},
      {"1.0,chair,-0.1,10,20,110,220\n", "score is negative"},
      {"1.0,chair,nan,10,20,110,220\n", "score is not finite"},
      {"1.0,chair,0.5,10,20,641,220\n", "box outside the 640x480 image"},
      {"1.0,chair,0.5,-1,20,110,220\n", "box outside"},
      {"1.0,chair,0.5,10,20,110,481\n", "box outside"},
      {"1.0,chair,0.5,110,20,110,220\n", "x_min >= x_max"},
      {"1.0,chair,0.5,10,220,110,20\n", "y_min >= y_max"},
      {"x,chair,0.5,10,20,110,220\n", "timestamp is not a number"},
      {"1.0,,0.5,10,20,110,220\n", "label is empty"},
      {"1.0,chair,0.5,10,20,110,220,sofa\n", "pairs"},
      {"1.0,chair,0.5,10,20,110,220,sofa,-2\n", "score2 is negative"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const auto path = WriteTemp("bad" + std::to_string(i++) + ".csv",
                                std::string(kHeader) + "0.5,cup,0.9,1,1,2,2\n" + c.row);
    try {
      ReadDetections(path, Intrinsics{});
      ADD_FAILURE() << "accepted: " << c.row;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 3) << c.row;
      EXPECT_EQ(e.path(), path);
      EXPECT_NE(std::string(e.what()).find(c.reason), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path + ":3:"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadDetections(WriteTemp("hdr.csv", "time,label\n"), Intrinsics{}), InputError);
  EXPECT_THROW(ReadDetections("/nonexistent/detections.csv", Intrinsics{}), InputError);
}

TEST(Detections, GroupsByNearestFrameWithin20ms) {
  std::vector<DetectionRow> rows(5);
  const double times[5] = {0.99, 1.011, 1.019, 1.5, 2.03};
  for (int i = 0; i < 5; ++i) {
    rows[i].timestamp = times[i];
    rows[i].detection.label = "l" + std::to_string(i);
  }
  int unmatched = -1;
  const auto frames = GroupDetectionsByFrame(rows, {1.0, 1.03, 2.0}, 0.02, &unmatched);
  ASSERT_EQ(frames.size(), 3u);
  ASSERT_EQ(frames[0].size(), 2u);  // 0.99 and 1.011 are nearest to 1.0
  EXPECT_EQ(frames[0][0].label, "l0");
  EXPECT_EQ(frames[0][1].label, "l1");
  ASSERT_EQ(frames[1].size(), 1u);  // 1.019 is nearer to 1.03
  EXPECT_EQ(frames[1][0].label, "l2");
  EXPECT_TRUE(frames[2].empty());   // 2.03 is 30 ms away
  EXPECT_EQ(unmatched, 2);          // 1.5 and 2.03
  EXPECT_TRUE(GroupDetectionsByFrame({}, {}, 0.02).empty());
}

TEST(Detections, ReadsTheRealYoloFiles) {
  const std::string dir = std::string(SEMAP_SHARED_DIR) + "/data/redkitchen";
  if (!std::filesystem::exists(dir + "/detections.csv")) GTEST_SKIP() << "no shared data";
  const auto rows = ReadDetections(dir + "/detections.csv", Intrinsics{});
  EXPECT_EQ(rows.size(), 438u);
}

}  // namespace
}  // namespace semap

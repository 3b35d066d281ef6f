#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "semap/base/error.hpp"
#include "semap/io/sequence.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

std::vector<TimedPath> Times(std::initializer_list<double> ts) {
  std::vector<TimedPath> out;
  for (double t : ts) out.push_back({t, "x", 0});
  return out;
}

TEST(Associate, NearestWithinWindowGreedy) {
  // color 1.00 1.10 1.20 ; depth 1.005 1.09 1.15 1.205
  const auto pairs = AssociateByTime(Times({1.00, 1.10, 1.20}), Times({1.005, 1.09, 1.15, 1.205}), 0.02);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0], std::make_pair(0, 0));
  EXPECT_EQ(pairs[1], std::make_pair(1, 1));
  EXPECT_EQ(pairs[2], std::make_pair(2, 3));
}

TEST(Associate, EachDepthUsedOnceAndOutsideWindowDropped) {
  // Both colors are nearest to depth 1.01; the closer (1.015) wins it.
  const auto pairs = AssociateByTime(Times({1.00, 1.015, 2.0}), Times({1.01}), 0.02);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(1, 0));
  EXPECT_TRUE(AssociateByTime(Times({1.0}), Times({1.05}), 0.02).empty());
  EXPECT_TRUE(AssociateByTime({}, Times({1.0}), 0.02).empty());
}

TEST(TimedPathList, ParsesAndRejectsWithLine) {
  test::TempDir dir("list");
  test::WriteText(dir / "ok.txt", "# comment\n1.0 rgb/a.png\n\n2.5 rgb/b.png\n");
  const auto list = ReadTimedPathList(dir / "ok.txt");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].path, "rgb/b.png");
  EXPECT_EQ(list[1].line, 4);
  test::WriteText(dir / "bad.txt", "1.0 a.png\nnotanumber b.png\n");
  try {
    ReadTimedPathList(dir / "bad.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
  test::WriteText(dir / "empty.txt", "# nothing\n");
  EXPECT_THROW(ReadTimedPathList(dir / "empty.txt"), InputError);
  EXPECT_THROW(ReadTimedPathList(dir / "missing.txt"), InputError);
}

TEST(OpenSequence, TumLayout) {
  test::TempDir dir("tum");
  test::WriteTinySequence(dir.path().string(), 4);
  const Sequence seq = OpenSequence(dir.path().string());
  EXPECT_EQ(seq.layout, SequenceLayout::kTum);
  ASSERT_EQ(seq.frames.size(), 4u);
  EXPECT_NEAR(seq.frames[1].depth_timestamp - seq.frames[1].timestamp, 0.001, 1e-9);
  ASSERT_TRUE(seq.groundtruth.has_value());
  EXPECT_EQ(seq.groundtruth->size(), 4u);
  EXPECT_EQ(seq.intrinsics.width, 32);
}

TEST(OpenSequence, SevenScenesAndRedwoodLayouts) {
  test::TempDir dir("layouts");
  const std::string seven = dir / "seven";
  const std::string redwood = dir / "redwood";
  std::filesystem::create_directories(seven);
  std::filesystem::create_directories(redwood + "/color");
  std::filesystem::create_directories(redwood + "/depth");
  for (int i = 0; i < 3; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame-%06d", i);
    cv::imwrite(seven + "/" + stem + ".color.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)));
    cv::imwrite(seven + "/" + stem + ".depth.png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000)));
    test::WriteText(seven + "/" + stem + ".pose.txt",
                    "1 0 0 " + std::to_string(0.1 * i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    char name[32];
    std::snprintf(name, sizeof name, "%06d", i);
    cv::imwrite(redwood + "/color/" + name + ".jpg", cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)));
    cv::imwrite(redwood + "/depth/" + name + ".png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000)));
  }
  // Open3D's convention: block i has the header "i i i+1", the third number
  // the 1-based frame number. All three frames, so the last block names frame 3.
  test::WriteText(redwood + "/trajectory.log",
                  "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
                  "1 1 2\n1 0 0 0.5\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
                  "2 2 3\n1 0 0 0.7\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const Sequence s7 = OpenSequence(seven);
  EXPECT_EQ(s7.layout, SequenceLayout::kSevenScenes);
  ASSERT_EQ(s7.frames.size(), 3u);
  ASSERT_TRUE(s7.groundtruth.has_value());
  EXPECT_NEAR((*s7.groundtruth)[2].T_W_C.translation().x(), 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(s7.intrinsics.fx, 585.0);
  const Sequence sr = OpenSequence(redwood);
  EXPECT_EQ(sr.layout, SequenceLayout::kRedwood);
  ASSERT_EQ(sr.frames.size(), 3u);
  ASSERT_EQ(sr.groundtruth->size(), 3u);
  // Pose k belongs to frame k (0-based): the first to the first image.
  for (size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ((*sr.groundtruth)[k].timestamp, sr.frames[k].timestamp);
  EXPECT_NEAR((*sr.groundtruth)[1].T_W_C.translation().x(), 0.5, 1e-9);
  EXPECT_NEAR((*sr.groundtruth)[2].T_W_C.translation().x(), 0.7, 1e-9);
  EXPECT_NEAR((*sr.groundtruth)[2].timestamp, 2 / 30.0, 1e-9);
  // Frame numbers are 1-based: 0 and 4 are not in a three-frame color/.
  for (const char* header : {"0 0 0\n", "3 3 4\n"}) {
    test::WriteText(redwood + "/trajectory.log", std::string(header) + "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    EXPECT_THROW(OpenSequence(redwood), InputError) << header;
  }
}

TEST(OpenSequence, Errors) {
  test::TempDir dir("seqerr");
  EXPECT_THROW(OpenSequence(dir / "nope"), InputError);
  EXPECT_THROW(OpenSequence(dir.path().string()), InputError);  // no rgb.txt
  test::WriteTinySequence(dir.path().string(), 3);
  // Depth timestamps far from color: nothing associates -> empty sequence.
  test::WriteText(dir / "depth.txt", "500.0 depth/000000.png\n");
  try {
    OpenSequence(dir.path().string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty sequence"), std::string::npos);
  }
}

}  // namespace
}  // namespace semap

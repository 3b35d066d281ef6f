// Detector output decoding (lib/semap/network/detector): YOLO and SSD rows
// made by hand into image-pixel boxes, the score threshold, the top-k class
// ranking, non-maximum suppression on boxes of known IoU (across classes and
// per class), and clipping to the image.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "semap/network/detector.hpp"

namespace semap {
namespace {

/// A CV_32F matrix with one row per initializer list.
cv::Mat Rows(std::initializer_list<std::initializer_list<float>> rows) {
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(rows.begin()->size()), CV_32F);
  int r = 0;
  for (const auto& row : rows) {
    int c = 0;
    for (float value : row) m.at<float>(r, c++) = value;
    ++r;
  }
  return m;
}

using Ranked = std::vector<std::pair<int, float>>;

const Preprocess kInput320{320, 320, 1.0 / 255, {0, 0, 0}, true, false};

// Centre (0.5, 0.5), size (0.25, 0.5) of a 320x320 input: blob box
// (120, 80)-(200, 240); in a 640x480 image x doubles and y scales by 1.5:
// (240, 120)-(400, 360).
TEST(NetworkDecode, YoloRowsBecomeImagePixelBoxes) {
  const cv::Mat rows = Rows({{0.5f, 0.5f, 0.25f, 0.5f, 0.9f, 0.1f, 0.8f, 0.3f}});
  const std::vector<Candidate> c = DecodeYoloRows(rows, cv::Size(640, 480), kInput320, 0.25f, 2);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].box, cv::Rect2f(240, 120, 160, 240));
  EXPECT_EQ(c[0].class_index, 1);
  EXPECT_EQ(c[0].score, 0.8f);
  EXPECT_EQ(c[0].ranked, (Ranked{{1, 0.8f}, {2, 0.3f}}));
}

// 640x480 into 240x240 with crop: the blob shows columns 80..560 of the
// image at half scale; a box over the whole blob is that centre square.
TEST(NetworkDecode, YoloBoxesOfACroppedInputLieInTheCentre) {
  const Preprocess crop{240, 240, 1.0 / 255, {0, 0, 0}, true, true};
  const cv::Mat rows = Rows({{0.5f, 0.5f, 1.0f, 1.0f, 1.0f, 0.9f}});
  const std::vector<Candidate> c = DecodeYoloRows(rows, cv::Size(640, 480), crop, 0.25f, 1);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].box, cv::Rect2f(80, 0, 480, 480));
}

TEST(NetworkDecode, YoloKeepsOnlyScoresAboveTheThreshold) {
  // Objectness does not count: the region layer already multiplied it in.
  const cv::Mat rows = Rows({{0.5f, 0.5f, 0.1f, 0.1f, 0.99f, 0.25f, 0.0f},    // == conf: dropped
                             {0.5f, 0.5f, 0.1f, 0.1f, 0.10f, 0.0f, 0.2501f},  // just above: kept
                             {0.5f, 0.5f, 0.1f, 0.1f, 0.99f, 0.1f, 0.2f}});   // below
  const std::vector<Candidate> c = DecodeYoloRows(rows, cv::Size(320, 320), kInput320, 0.25f, 3);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].class_index, 1);
  EXPECT_EQ(c[0].score, 0.2501f);
}

TEST(NetworkDecode, YoloRanksTheTopKClassesBestFirstWithoutZeros) {
  const cv::Mat rows = Rows({{0.5f, 0.5f, 0.1f, 0.1f, 1.0f, 0.3f, 0.9f, 0.5f, 0.0f, 0.5f}});
  const cv::Size image(320, 320);
  EXPECT_EQ(DecodeYoloRows(rows, image, kInput320, 0.25f, 1).at(0).ranked, (Ranked{{1, 0.9f}}));
  // Ties by class index.
  EXPECT_EQ(DecodeYoloRows(rows, image, kInput320, 0.25f, 3).at(0).ranked, (Ranked{{1, 0.9f}, {2, 0.5f}, {4, 0.5f}}));
  // More than there are classes: every class that scored.
  EXPECT_EQ(DecodeYoloRows(rows, image, kInput320, 0.25f, 20).at(0).ranked,
            (Ranked{{1, 0.9f}, {2, 0.5f}, {4, 0.5f}, {0, 0.3f}}));
}

TEST(NetworkDecode, YoloOfNoRowsOrNoClassColumnIsEmpty) {
  EXPECT_TRUE(DecodeYoloRows(cv::Mat(), cv::Size(320, 320), kInput320, 0.25f, 3).empty());
  EXPECT_TRUE(DecodeYoloRows(cv::Mat(0, 85, CV_32F), cv::Size(320, 320), kInput320, 0.25f, 3).empty());
  EXPECT_TRUE(DecodeYoloRows(Rows({{0.5f, 0.5f, 0.1f, 0.1f, 1.0f}}), cv::Size(320, 320), kInput320, 0.25f, 3).empty());
}

// SSD rows [image, class id, score, x_min, y_min, x_max, y_max] of a 320x160
// image; class id 0 is the background (offset 1), 20 classes.
TEST(NetworkDecode, SsdRowsDropTheBackgroundAndUnknownIds) {
  const cv::Mat rows = Rows({{0, 0, 0.90f, 0.0f, 0.0f, 1.0f, 1.0f},      // background
                             {0, 1, 0.80f, 0.125f, 0.25f, 0.5f, 0.75f},  // class 0
                             {0, 3, 0.70f, 0.0f, 0.5f, 1.0f, 1.0f},      // class 2
                             {0, 21, 0.90f, 0.0f, 0.0f, 0.5f, 0.5f},     // id 21 - 1 = 20: no such class
                             {0, 2, 0.25f, 0.0f, 0.0f, 0.5f, 0.5f},      // == conf
                             {0, 2, 0.20f, 0.0f, 0.0f, 0.5f, 0.5f}});    // below
  const std::vector<Candidate> c = DecodeSsdRows(rows, cv::Size(320, 160), 1, 20, 0.25f);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].class_index, 0);
  EXPECT_EQ(c[0].score, 0.8f);
  EXPECT_EQ(c[0].box, cv::Rect2f(40, 40, 120, 80));
  EXPECT_EQ(c[0].ranked, (Ranked{{0, 0.8f}}));
  EXPECT_EQ(c[1].class_index, 2);
  EXPECT_EQ(c[1].box, cv::Rect2f(0, 80, 320, 80));
  // Without an offset, id 0 is the first class.
  const std::vector<Candidate> plain = DecodeSsdRows(rows, cv::Size(320, 160), 0, 20, 0.25f);
  ASSERT_EQ(plain.size(), 3u);
  EXPECT_EQ(plain[0].class_index, 0);
  EXPECT_EQ(plain[0].score, 0.9f);
  EXPECT_TRUE(DecodeSsdRows(cv::Mat(0, 7, CV_32F), cv::Size(320, 160), 1, 20, 0.25f).empty());
}

Candidate Box(float x, float y, float w, float h, int class_index, float score) {
  Candidate c;
  c.box = cv::Rect2f(x, y, w, h);
  c.class_index = class_index;
  c.score = score;
  c.ranked = {{class_index, score}};
  return c;
}

std::vector<float> Scores(const std::vector<Candidate>& candidates) {
  std::vector<float> scores;
  for (const Candidate& c : candidates) scores.push_back(c.score);
  return scores;
}

// IoU(a, b) = 50 / 150 = 1/3 (different classes); IoU(a, c) = 90 / 110 = 0.82
// (same class); IoU(b, c) = 60 / 140 = 0.43; d overlaps nothing.
const Candidate kA = Box(0, 0, 10, 10, 0, 0.9f), kB = Box(5, 0, 10, 10, 1, 0.8f), kC = Box(1, 0, 10, 10, 0, 0.7f),
                kD = Box(100, 100, 10, 10, 1, 0.6f);

TEST(NetworkDecode, SuppressionAcrossClassesDropsEveryBoxOverlappingABetterOne) {
  const std::vector<Candidate> shuffled = {kD, kC, kB, kA};
  EXPECT_EQ(Scores(SuppressOverlaps(shuffled, 0.45f, false)), (std::vector<float>{0.9f, 0.8f, 0.6f}));
  EXPECT_EQ(Scores(SuppressOverlaps(shuffled, 0.3f, false)), (std::vector<float>{0.9f, 0.6f}));
  EXPECT_EQ(Scores(SuppressOverlaps(shuffled, 0.9f, false)), (std::vector<float>{0.9f, 0.8f, 0.7f, 0.6f}));
}

TEST(NetworkDecode, SuppressionPerClassKeepsOverlapsOfDifferentClasses) {
  const std::vector<Candidate> kept = SuppressOverlaps({kD, kC, kB, kA}, 0.3f, true);
  EXPECT_EQ(Scores(kept), (std::vector<float>{0.9f, 0.8f, 0.6f}));  // best first across the classes
  EXPECT_EQ(kept[1].box, kB.box);
  EXPECT_TRUE(SuppressOverlaps({}, 0.45f, true).empty());
  EXPECT_TRUE(SuppressOverlaps({}, 0.45f, false).empty());
}

TEST(NetworkDecode, BoxesAreClippedToTheImageAndDroppedWhenUnderAPixel) {
  const std::vector<std::string> names = {"cat", "dog", "cow"};
  Candidate corner = Box(-10, -5, 30, 20, 0, 0.9f);
  corner.ranked = {{0, 0.9f}, {2, 0.4f}, {1, 0.1f}};
  const std::vector<Candidate> candidates = {
      corner,
      Box(95, 10, 20, 10, 1, 0.8f),     // 5 px left inside
      Box(99.5f, 10, 10, 10, 2, 0.7f),  // 0.5 px inside: dropped
      Box(120, 10, 10, 10, 2, 0.7f),    // outside: dropped
      Box(10, 49.2f, 10, 10, 2, 0.7f),  // 0.8 px high inside: dropped
      Box(10, 10, 1, 1, 2, 0.6f),       // exactly a pixel
  };
  const std::vector<BoxDetection> boxes = ToBoxDetections(candidates, cv::Size(100, 50), names);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[0].label, "cat");
  EXPECT_EQ(boxes[0].score, 0.9f);
  EXPECT_EQ(cv::Vec4f(boxes[0].x_min, boxes[0].y_min, boxes[0].x_max, boxes[0].y_max), cv::Vec4f(0, 0, 20, 15));
  ASSERT_EQ(boxes[0].alternatives.size(), 2u);
  EXPECT_EQ(boxes[0].alternatives[0].label, "cow");
  EXPECT_EQ(boxes[0].alternatives[0].score, 0.4f);
  EXPECT_EQ(boxes[0].alternatives[1].label, "dog");
  EXPECT_EQ(boxes[1].label, "dog");
  EXPECT_EQ(cv::Vec4f(boxes[1].x_min, boxes[1].y_min, boxes[1].x_max, boxes[1].y_max), cv::Vec4f(95, 10, 100, 20));
  EXPECT_TRUE(boxes[1].alternatives.empty());
  EXPECT_EQ(cv::Vec4f(boxes[2].x_min, boxes[2].y_min, boxes[2].x_max, boxes[2].y_max), cv::Vec4f(10, 10, 11, 11));
  EXPECT_TRUE(ToBoxDetections({}, cv::Size(100, 50), names).empty());
}

}  // namespace
}  // namespace semap

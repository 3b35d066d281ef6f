// Blob building (lib/semap/network/preprocess): MakeBlob on small hand-made
// images against hand-computed NCHW values (mean, scale, swap-rb, resize,
// centre crop, batches), BlobToImage with and without the crop, and the
// --size / --mean parsers.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <vector>

#include "semap/base/error.hpp"
#include "semap/network/preprocess.hpp"

namespace semap {
namespace {

/// The blob's values in memory order (N, C, H, W).
std::vector<float> Values(const cv::Mat& blob) {
  EXPECT_TRUE(blob.isContinuous());
  const float* data = blob.ptr<float>();
  return std::vector<float>(data, data + blob.total());
}

std::vector<int> Shape(const cv::Mat& blob) { return std::vector<int>(blob.size.p, blob.size.p + blob.dims); }

/// 4 wide, 2 high: pixel (x, y) is B = 10 (x + 1) + y, G = 100 + 10 x + y, R = 200 + 10 x + y.
cv::Mat Gradient4x2() {
  cv::Mat image(2, 4, CV_8UC3);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x)
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(10 * (x + 1) + y, 100 + 10 * x + y, 200 + 10 * x + y);
  }
  return image;
}

/// Three vertical bands of equal width: blue (left), green (centre), red (right).
cv::Mat Bands(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  const int band = width / 3;
  image.colRange(0, band).setTo(cv::Scalar(255, 0, 0));
  image.colRange(band, 2 * band).setTo(cv::Scalar(0, 255, 0));
  image.colRange(2 * band, width).setTo(cv::Scalar(0, 0, 255));
  return image;
}

Preprocess Plain(int width, int height) { return Preprocess{width, height, 1.0, {0, 0, 0}, false, false}; }

TEST(NetworkPreprocess, SameSizeSubtractsTheMeanThenScales) {
  Preprocess p = Plain(4, 2);
  p.mean = {2, 4, 6};
  p.scale = 0.5;
  const cv::Mat blob = MakeBlob({Gradient4x2()}, p);
  EXPECT_EQ(Shape(blob), (std::vector<int>{1, 3, 2, 4}));
  // (B - 2) / 2, then (G - 4) / 2, then (R - 6) / 2, row by row.
  const std::vector<float> expected = {4,  9,   14,  19,  4.5,  9.5,   14.5,  19.5,  //
                                       48, 53,  58,  63,  48.5, 53.5,  58.5,  63.5,  //
                                       97, 102, 107, 112, 97.5, 102.5, 107.5, 112.5};
  EXPECT_EQ(Values(blob), expected);
}

TEST(NetworkPreprocess, SwapRbPutsTheRedChannelFirst) {
  Preprocess p = Plain(4, 2);
  p.swap_rb = true;
  const std::vector<float> expected = {200, 210, 220, 230, 201, 211, 221, 231,  //
                                       100, 110, 120, 130, 101, 111, 121, 131,  //
                                       10,  20,  30,  40,  11,  21,  31,  41};
  EXPECT_EQ(Values(MakeBlob({Gradient4x2()}, p)), expected);
}

// Preprocess::mean is in the blob's channel order, after the swap (as
// cv::dnn::blobFromImage takes it): with swap-rb the red plane (first) loses
// mean[0], the blue plane (last) mean[2].
TEST(NetworkPreprocess, SwapRbTakesTheMeanInTheBlobsChannelOrder) {
  Preprocess p = Plain(4, 2);
  p.mean = {2, 4, 6};  // r, g, b
  p.scale = 0.5;
  p.swap_rb = true;
  const std::vector<float> expected = {99, 104, 109, 114, 99.5, 104.5, 109.5, 114.5,  // (R - 2) / 2
                                       48, 53,  58,  63,  48.5, 53.5,  58.5,  63.5,   // (G - 4) / 2
                                       2,  7,   12,  17,  2.5,  7.5,   12.5,  17.5};  // (B - 6) / 2
  EXPECT_EQ(Values(MakeBlob({Gradient4x2()}, p)), expected);
}

TEST(NetworkPreprocess, ResizingAUniformImageKeepsItsValues) {
  const cv::Mat image(3, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  for (const cv::Size size : {cv::Size(6, 4), cv::Size(2, 2), cv::Size(7, 1)}) {
    Preprocess p = Plain(size.width, size.height);
    const cv::Mat blob = MakeBlob({image}, p);
    ASSERT_EQ(Shape(blob), (std::vector<int>{1, 3, size.height, size.width}));
    std::vector<float> expected;
    for (float value : {10.0f, 20.0f, 30.0f}) expected.insert(expected.end(), size.area(), value);
    EXPECT_EQ(Values(blob), expected) << size;
  }
}

// 6x2 bands into a 2x2 input. Without crop, INTER_LINEAR samples source
// columns (x + 0.5) * 3 - 0.5 = 1 and 4: blue and red. With crop the scale is
// max(2/6, 2/2) = 1 and the centre columns 2..3 (green) are kept.
TEST(NetworkPreprocess, CropKeepsTheCentreAndPlainResizeSquashesTheEdgesIn) {
  const cv::Mat image = Bands(6, 2);
  Preprocess p = Plain(2, 2);
  const std::vector<float> squashed = {255, 0, 255, 0, 0, 0, 0, 0, 0, 255, 0, 255};
  EXPECT_EQ(Values(MakeBlob({image}, p)), squashed);
  p.crop = true;
  const std::vector<float> centre = {0, 0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0};
  EXPECT_EQ(Values(MakeBlob({image}, p)), centre);
}

// 12x4 bands into 2x2 with crop: halved to 6x2 (each output column averages
// two columns of one band), then the centre 2 columns: green only.
TEST(NetworkPreprocess, CropResizesByTheLargerFactorFirst) {
  Preprocess p = Plain(2, 2);
  p.crop = true;
  const std::vector<float> centre = {0, 0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0};
  EXPECT_EQ(Values(MakeBlob({Bands(12, 4)}, p)), centre);
}

TEST(NetworkPreprocess, ABatchStacksImagesAlongTheFirstAxis) {
  const cv::Mat dark(2, 3, CV_8UC3, cv::Scalar(1, 2, 3)), light(5, 4, CV_8UC3, cv::Scalar(7, 8, 9));
  const cv::Mat blob = MakeBlob({dark, light}, Plain(1, 1));
  EXPECT_EQ(Shape(blob), (std::vector<int>{2, 3, 1, 1}));
  EXPECT_EQ(Values(blob), (std::vector<float>{1, 2, 3, 7, 8, 9}));
}

TEST(NetworkPreprocess, BlobToImageUndoesAPlainResize) {
  const Preprocess p = Plain(320, 320);
  const cv::Size image(640, 480);
  EXPECT_EQ(BlobToImage({0, 0}, image, p), cv::Point2f(0, 0));
  EXPECT_EQ(BlobToImage({160, 80}, image, p), cv::Point2f(320, 120));
  EXPECT_EQ(BlobToImage({320, 320}, image, p), cv::Point2f(640, 480));
}

// 640x480 into 240x240 with crop: scale max(240/640, 240/480) = 0.5 gives
// 320x240, of which columns 40..280 are kept.
TEST(NetworkPreprocess, BlobToImageUndoesTheCentreCrop) {
  Preprocess p = Plain(240, 240);
  p.crop = true;
  const cv::Size image(640, 480);
  EXPECT_EQ(BlobToImage({0, 0}, image, p), cv::Point2f(80, 0));
  EXPECT_EQ(BlobToImage({120, 120}, image, p), cv::Point2f(320, 240));
  EXPECT_EQ(BlobToImage({240, 240}, image, p), cv::Point2f(560, 480));
  // A tall image is cropped at the top and bottom instead: 240x640 -> 240x640, rows 200..440.
  EXPECT_EQ(BlobToImage({0, 0}, cv::Size(240, 640), p), cv::Point2f(0, 200));
}

/// The flag a UsageError from `call` names ("" when it does not throw one).
template <typename Call>
std::string FlagOfUsageError(Call call) {
  try {
    call();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(e.field() + ": ", 0), 0u) << e.what();
    return e.field();
  }
  return "";
}

TEST(NetworkPreprocess, ParseSizeReadsWidthByHeight) {
  EXPECT_EQ(ParseSize("320x240", "--size"), std::make_pair(320, 240));
  EXPECT_EQ(ParseSize("64X32", "--size"), std::make_pair(64, 32));
  EXPECT_EQ(ParseSize(" 1x1 ", "--size"), std::make_pair(1, 1));
  for (const char* bad :
       {"0x10", "10x0", "-1x5", "320", "x240", "320x", "3.5x4", "320x240x3", "axb", "", "320 x 240"}) {
    EXPECT_EQ(FlagOfUsageError([&] { ParseSize(bad, "--detector-size"); }), "--detector-size") << "'" << bad << "'";
  }
}

TEST(NetworkPreprocess, ParseMeanReadsThreeNumbersOrOne) {
  EXPECT_EQ(ParseMean("104,117,123", "--mean"), (std::array<double, 3>{104, 117, 123}));
  EXPECT_EQ(ParseMean(" 1.5 , -2 , 3e1 ", "--mean"), (std::array<double, 3>{1.5, -2, 30}));
  EXPECT_EQ(ParseMean("127.5", "--mean"), (std::array<double, 3>{127.5, 127.5, 127.5}));
  for (const char* bad : {"1,2", "1,2,3,4", "1,,3", "a,b,c", "", ",", "1,2,", "nan", "1,inf,2"}) {
    EXPECT_EQ(FlagOfUsageError([&] { ParseMean(bad, "--mean"); }), "--mean") << "'" << bad << "'";
  }
}

TEST(NetworkPreprocess, ValidateNamesThePrefixedFlag) {
  Preprocess p = Plain(0, 10);
  EXPECT_EQ(FlagOfUsageError([&] { Validate(p, "detector-"); }), "--detector-size");
  p = Plain(8, 8);
  p.scale = 0;
  EXPECT_EQ(FlagOfUsageError([&] { Validate(p); }), "--scale");
  p.scale = 1;
  EXPECT_EQ(FlagOfUsageError([&] { Validate(p); }), "");
}

}  // namespace
}  // namespace semap

// Image files through libspng and TurboJPEG: the pixels cv::imread gives for
// the same files (the test links OpenCV's imgcodecs; semap does not), PNG
// and PGM round trips, and one clear error naming the file for each kind of
// damage.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <zlib.h>

#include "semap/base/error.hpp"
#include "semap/io/image_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

cv::Mat Noise(int rows, int cols, int type, uint32_t seed) {
  cv::Mat m(rows, cols, type);
  cv::theRNG().state = seed;
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(m.depth() == CV_16U ? 65535 : 255));
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::countNonZero(diff.reshape(1)) == 0;
}

std::vector<uint8_t> Encode(const char* ext, const cv::Mat& m, std::vector<int> params = {}) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, m, bytes, params));
  return bytes;
}

TEST(ImageFile, DecodesWhatOpenCvWritesAsCvImreadDoes) {
  const std::vector<cv::Mat> images = {Noise(7, 9, CV_8UC1, 1), Noise(7, 9, CV_8UC3, 2), Noise(7, 9, CV_8UC4, 3),
                                       Noise(7, 9, CV_16UC1, 4), Noise(7, 9, CV_16UC3, 5)};
  const std::pair<ImageRead, int> modes[] = {{ImageRead::kUnchanged, cv::IMREAD_UNCHANGED},
                                             {ImageRead::kColor, cv::IMREAD_COLOR}};
  for (const cv::Mat& image : images) {
    const std::vector<uint8_t> png = Encode(".png", image);
    for (auto [mode, flags] : modes) {
      EXPECT_TRUE(Same(DecodeImage(png, mode, "x.png"), cv::imdecode(png, flags)))
          << "PNG type " << image.type() << " mode " << flags;
    }
    // Gray from color: OpenCV's own conversion rounds alike within one level.
    const cv::Mat gray = DecodeImage(png, ImageRead::kGray, "x.png"), cv_gray = cv::imdecode(png, cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(gray.type(), CV_8UC1);
    cv::Mat diff;
    cv::absdiff(gray, cv_gray, diff);
    double worst = 0;
    cv::minMaxLoc(diff, nullptr, &worst);
    EXPECT_LE(worst, 1.0) << "PNG type " << image.type();
  }
  // JPEG: the same decoder library, the same pixels.
  cv::Mat smooth(48, 64, CV_8UC3);
  for (int r = 0; r < smooth.rows; ++r)
    for (int c = 0; c < smooth.cols; ++c) smooth.at<cv::Vec3b>(r, c) = cv::Vec3b(4 * c, 5 * r, 200 - 2 * c);
  for (const cv::Mat& image : {smooth, Noise(48, 64, CV_8UC1, 6)}) {
    const std::vector<uint8_t> jpg = Encode(".jpg", image, {cv::IMWRITE_JPEG_QUALITY, 90});
    for (auto [mode, flags] : {std::pair{ImageRead::kUnchanged, cv::IMREAD_UNCHANGED},
                               {ImageRead::kColor, cv::IMREAD_COLOR}, {ImageRead::kGray, cv::IMREAD_GRAYSCALE}}) {
      EXPECT_TRUE(Same(DecodeImage(jpg, mode, "x.jpg"), cv::imdecode(jpg, flags)))
          << "JPEG channels " << image.channels() << " mode " << flags;
    }
  }
  // Binary PGM and PPM, 8 and 16 bits.
  for (const cv::Mat& image : {Noise(5, 6, CV_8UC1, 7), Noise(5, 6, CV_16UC1, 8), Noise(5, 6, CV_8UC3, 9)}) {
    const std::vector<uint8_t> pnm = Encode(image.channels() == 1 ? ".pgm" : ".ppm", image);
    EXPECT_TRUE(Same(DecodeImage(pnm, ImageRead::kUnchanged, "x.pgm"), cv::imdecode(pnm, cv::IMREAD_UNCHANGED)));
    EXPECT_TRUE(Same(DecodeImage(pnm, ImageRead::kColor, "x.pgm"), cv::imdecode(pnm, cv::IMREAD_COLOR)));
  }
}

// The filter type byte of each row of an 8-bit 3-channel PNG (its IDAT
// chunks inflated).
std::vector<int> RowFilters(const std::vector<uint8_t>& png, int rows, int cols) {
  std::vector<uint8_t> deflated;
  for (size_t at = 8; at + 12 <= png.size();) {  // chunks after the signature: length, type, data, CRC
    const uint32_t length = (uint32_t{png[at]} << 24) | (uint32_t{png[at + 1]} << 16) | (uint32_t{png[at + 2]} << 8) | png[at + 3];
    if (std::string(png.begin() + at + 4, png.begin() + at + 8) == "IDAT") {
      deflated.insert(deflated.end(), png.begin() + at + 8, png.begin() + at + 8 + length);
    }
    at += 12 + length;
  }
  const size_t stride = 1 + 3 * static_cast<size_t>(cols);
  std::vector<uint8_t> raw(stride * rows);
  uLongf size = raw.size();
  EXPECT_EQ(uncompress(raw.data(), &size, deflated.data(), deflated.size()), Z_OK);
  std::vector<int> filters;
  for (int r = 0; r < rows; ++r) filters.push_back(raw[r * stride]);
  return filters;
}

TEST(ImageFile, PicturesAreWrittenWithTheUpFilterAndPhotosWithTheAdaptiveOne) {
  // A drawn picture: flat areas and a diagonal edge.
  cv::Mat picture(40, 50, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < 40; ++r) picture(cv::Rect(0, r, r + 5, 1)).setTo(cv::Scalar(30, 120, 200));
  const std::vector<uint8_t> up = EncodePng(picture, 1, PngFilter::kUp);
  EXPECT_EQ(RowFilters(up, 40, 50), std::vector<int>(40, 2));  // 2: the difference from the row above
  EXPECT_TRUE(Same(DecodeImage(up, ImageRead::kUnchanged, "x.png"), picture));
  test::TempDir dir("image_file_filter");
  WritePngAtomic(dir / "p.png", picture);
  std::ifstream in(dir / "p.png", std::ios::binary);
  EXPECT_EQ(std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {}), up);  // the pictures' default
  // Noise: the adaptive choice takes other filters for some rows.
  const std::vector<int> adaptive = RowFilters(EncodePng(Noise(40, 50, CV_8UC3, 9), 1), 40, 50);
  EXPECT_NE(adaptive, std::vector<int>(40, 2));
}

TEST(ImageFile, PngAndPgmRoundTripAndOpenCvReadsThem) {
  for (const cv::Mat& image : {Noise(11, 13, CV_8UC1, 1), Noise(11, 13, CV_8UC3, 2), Noise(11, 13, CV_8UC4, 3),
                               Noise(11, 13, CV_16UC1, 4), Noise(11, 13, CV_16UC3, 5)}) {
    for (int level : {0, 1, 9}) {
      for (const PngFilter filter : {PngFilter::kAdaptive, PngFilter::kUp}) {
        const std::vector<uint8_t> png = EncodePng(image, level, filter);
        EXPECT_TRUE(Same(DecodeImage(png, ImageRead::kUnchanged, "x.png"), image)) << image.type();
        EXPECT_TRUE(Same(cv::imdecode(png, cv::IMREAD_UNCHANGED), image)) << image.type();
      }
    }
  }
  // A region of a larger image (rows not contiguous).
  const cv::Mat big = Noise(20, 30, CV_8UC3, 6);
  EXPECT_TRUE(Same(DecodeImage(EncodePng(big(cv::Rect(3, 4, 10, 9))), ImageRead::kUnchanged, "x"), big(cv::Rect(3, 4, 10, 9))));
  for (const cv::Mat& image : {Noise(4, 5, CV_8UC1, 7), Noise(4, 5, CV_16UC1, 8)}) {
    const std::vector<uint8_t> pgm = EncodePgm(image);
    EXPECT_TRUE(Same(DecodeImage(pgm, ImageRead::kUnchanged, "x.pgm"), image));
    EXPECT_TRUE(Same(cv::imdecode(pgm, cv::IMREAD_UNCHANGED), image));
  }
  // A PGM header with comments, as other tools write it.
  const std::string text = "P5\n# made by hand\n3 2\n# max\n255\n";
  std::vector<uint8_t> pgm(text.begin(), text.end());
  for (uint8_t v : {1, 2, 3, 4, 5, 6}) pgm.push_back(v);
  const cv::Mat read = DecodeImage(pgm, ImageRead::kUnchanged, "x.pgm");
  ASSERT_EQ(read.size(), cv::Size(3, 2));
  EXPECT_EQ(read.at<uint8_t>(1, 2), 6);
  EXPECT_THROW(EncodePng(cv::Mat(2, 2, CV_32FC1)), Error);
  EXPECT_THROW(EncodePgm(cv::Mat(2, 2, CV_8UC3)), Error);

  test::TempDir dir("image_file");
  WritePngAtomic(dir / "a.png", big);
  WritePgmAtomic(dir / "a.pgm", Noise(4, 5, CV_8UC1, 7));
  EXPECT_TRUE(Same(ReadImage(dir / "a.png", ImageRead::kUnchanged), big));
  EXPECT_TRUE(Same(ReadImage(dir / "a.pgm", ImageRead::kUnchanged), Noise(4, 5, CV_8UC1, 7)));
  EXPECT_THROW(WritePngAtomic(dir / "b.png", cv::Mat()), Error);
  EXPECT_THROW(WritePgmAtomic(dir / "b.pgm", big), Error);  // three channels
  EXPECT_FALSE(fs::exists(dir / "b.png"));
  EXPECT_FALSE(fs::exists(dir / "b.pgm"));
}

/// The error DecodeImage throws ("" when it decodes).
std::string DecodeError(const std::vector<uint8_t>& bytes, const cv::Size& expected) {
  try {
    DecodeImage(bytes, ImageRead::kUnchanged, "frame", expected);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A frame of the wrong size is refused on its header: a PNG that declares
// 16384 x 16384 pixels (805 MB decoded) but holds 2 KB fails on its size,
// not after its pixels were allocated and inflated.
TEST(ImageFile, AnotherSizeThanTheCamerasIsRefusedOnTheHeader) {
  std::vector<uint8_t> png = Encode(".png", Noise(40, 50, CV_16UC1, 3));
  ASSERT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  for (int at : {16, 20}) png[at] = 0, png[at + 1] = 0, png[at + 2] = 0x40, png[at + 3] = 0;  // 16384
  const uint32_t crc = static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), png.data() + 12, 17));
  for (int i = 0; i < 4; ++i) png[29 + i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
  EXPECT_NE(DecodeError(png, {}).find("cannot decode the image"), std::string::npos) << DecodeError(png, {});
  EXPECT_NE(DecodeError(png, {50, 40}).find("image is 16384x16384 but the camera is 50x40"), std::string::npos)
      << DecodeError(png, {50, 40});
  const std::vector<uint8_t> jpg = Encode(".jpg", Noise(40, 50, CV_8UC3, 4));
  EXPECT_EQ(DecodeError(jpg, {50, 40}), "");
  EXPECT_NE(DecodeError(jpg, {64, 48}).find("image is 50x40 but the camera is 64x48"), std::string::npos);
  const std::string pgm = "P5\n16000 12000\n255\n";  // no samples
  const std::vector<uint8_t> header(pgm.begin(), pgm.end());
  EXPECT_NE(DecodeError(header, {}).find("truncated"), std::string::npos);
  EXPECT_NE(DecodeError(header, {640, 480}).find("image is 16000x12000 but the camera is 640x480"),
            std::string::npos);
}

TEST(ImageFile, DamageGetsOneErrorNamingTheFile) {
  const std::vector<uint8_t> png = Encode(".png", Noise(40, 50, CV_16UC1, 1));
  const std::vector<uint8_t> jpg = Encode(".jpg", Noise(40, 50, CV_8UC3, 2));
  std::vector<uint8_t> bad_crc = png;
  bad_crc[bad_crc.size() / 2] ^= 0x5a;
  const std::string big_ppm = "P6\n20000 20000\n255\n";
  const std::string cases[][2] = {{"half.png", "PNG"}, {"crc.png", "PNG"}, {"half.jpg", "JPEG"},
                                  {"text.png", "not a PNG"}, {"header.pgm", "malformed"},
                                  {"short.pgm", "truncated"}, {"big.ppm", "16384"}, {"empty.png", "not a PNG"}};
  const std::vector<std::vector<uint8_t>> bytes = {
      {png.begin(), png.begin() + png.size() / 2}, bad_crc, {jpg.begin(), jpg.begin() + jpg.size() / 2},
      {'h', 'e', 'l', 'l', 'o'}, {'P', '5', '\n', 'x', '\n'}, {'P', '5', ' ', '4', ' ', '4', ' ', '2', '5', '5', '\n', 1, 2},
      {big_ppm.begin(), big_ppm.end()}, {}};
  for (size_t i = 0; i < bytes.size(); ++i) {
    const std::string& file = cases[i][0];
    try {
      DecodeImage(bytes[i], ImageRead::kUnchanged, file);
      ADD_FAILURE() << "no error for " << file;
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), file);
      EXPECT_NE(std::string(e.what()).find("cannot decode the image"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(cases[i][1]), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadImage("/nonexistent/x.png", ImageRead::kColor), InputError);
}

TEST(ImageFile, TheSharedSequencesDecodeAsCvImreadDecodesThem) {
  const fs::path data = fs::path(SEMAP_SHARED_DIR) / "data";
  if (!fs::is_directory(data)) GTEST_SKIP() << "../shared/data not available";
  int checked = 0;
  for (const auto& sequence : fs::directory_iterator(data)) {
    for (const char* folder : {"rgb", "depth"}) {
      const fs::path dir = sequence.path() / folder;
      if (!fs::is_directory(dir)) continue;
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(dir)) files.push_back(f.path());
      std::sort(files.begin(), files.end());
      for (size_t i = 0; i < files.size() && i < 3; ++i) {
        const std::string path = files[i].string();
        const ImageRead mode = std::string(folder) == "rgb" ? ImageRead::kColor : ImageRead::kUnchanged;
        const int flags = mode == ImageRead::kColor ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED;
        EXPECT_TRUE(Same(ReadImage(path, mode), cv::imread(path, flags))) << path;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace semap

#include "semap/io/image_file.hpp"

#include <spng.h>
#include <turbojpeg.h>
#include <zlib.h>

#include <cctype>
#include <cstring>
#include <fstream>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/atomic_file.hpp"

namespace semap {

namespace {

constexpr uint32_t kMaxSide = 16384;  // bounds the decoded image: at most 2 GB (RGBA, 16 bits)

bool StartsWith(const std::vector<uint8_t>& bytes, const char* magic, size_t n) {
  return bytes.size() >= n && std::memcmp(bytes.data(), magic, n) == 0;
}

/// BGR or gray from an 8-bit image of 1, 3 (BGR) or 4 (BGRA) channels, as
/// the mode asks.
cv::Mat AsMode(cv::Mat image, ImageRead mode) {
  if (mode == ImageRead::kUnchanged) return image;
  if (mode == ImageRead::kColor) {
    if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
    if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  } else {
    if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
    if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
  }
  return image;
}

/// 16-bit samples to 8 by their high byte (as libpng's strip_16 does;
/// convertTo would round).
cv::Mat Shift8(const cv::Mat& image16) {
  cv::Mat out(image16.size(), CV_MAKETYPE(CV_8U, image16.channels()));
  const size_t n = image16.total() * image16.channels();
  const uint16_t* in = image16.ptr<uint16_t>();
  uint8_t* o = out.ptr<uint8_t>();
  for (size_t i = 0; i < n; ++i) o[i] = static_cast<uint8_t>(in[i] >> 8);
  return out;
}

uint32_t BigEndian32(const uint8_t* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

/// "" when a PNG file's chunks are whole and their CRCs match, else what is
/// wrong, in words a user can act on.
std::string PngDamage(const std::vector<uint8_t>& png) {
  size_t at = 8;  // after the signature
  while (at + 12 <= png.size()) {
    const uint32_t length = BigEndian32(&png[at]);
    if (length > png.size() - at - 12) return "truncated (a chunk runs past the end of the file)";
    const uint8_t* type = &png[at + 4];
    const uint32_t crc = static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), type, length + 4));
    if (crc != BigEndian32(type + 4 + length)) {
      return "damaged (CRC error in the " + std::string(reinterpret_cast<const char*>(type), 4) + " chunk)";
    }
    if (std::memcmp(type, "IEND", 4) == 0) return "";
    at += 12 + length;
  }
  return "truncated (no IEND chunk)";
}

/// Throws InputError unless the header's size is `expected` (any when empty):
/// checked before the pixels are allocated.
void CheckDeclaredSize(int cols, int rows, const cv::Size& expected, const std::string& path) {
  if (expected.empty() || (cols == expected.width && rows == expected.height)) return;
  throw InputError(path, "image is " + std::to_string(cols) + "x" + std::to_string(rows) + " but the camera is " +
                             std::to_string(expected.width) + "x" + std::to_string(expected.height));
}

cv::Mat DecodePng(const std::vector<uint8_t>& bytes, ImageRead mode, const std::string& path,
                  const cv::Size& expected) {
  if (const std::string damage = PngDamage(bytes); !damage.empty()) {
    throw InputError(path, "cannot decode the image: PNG file is " + damage);
  }
  const std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(0), spng_ctx_free);
  if (!ctx) throw Error("cannot allocate a PNG decoder");
  const auto fail = [&](int error) {
    return InputError(path, std::string("cannot decode the image (PNG): ") + spng_strerror(error));
  };
  spng_set_image_limits(ctx.get(), kMaxSide, kMaxSide);
  if (int e = spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size())) throw fail(e);
  spng_ihdr ihdr{};
  if (int e = spng_get_ihdr(ctx.get(), &ihdr)) throw fail(e);
  const int rows = static_cast<int>(ihdr.height), cols = static_cast<int>(ihdr.width);
  CheckDeclaredSize(cols, rows, expected, path);
  const bool sixteen = ihdr.bit_depth == 16;
  int format = SPNG_FMT_RGB8, type = CV_8UC3;
  if (ihdr.color_type == SPNG_COLOR_TYPE_GRAYSCALE) {
    format = sixteen ? SPNG_FMT_PNG : SPNG_FMT_G8, type = sixteen ? CV_16UC1 : CV_8UC1;
  } else if (ihdr.color_type == SPNG_COLOR_TYPE_TRUECOLOR && sixteen) {
    format = SPNG_FMT_PNG, type = CV_16UC3;
  } else if (ihdr.color_type == SPNG_COLOR_TYPE_TRUECOLOR_ALPHA ||
             ihdr.color_type == SPNG_COLOR_TYPE_GRAYSCALE_ALPHA) {
    format = sixteen ? SPNG_FMT_RGBA16 : SPNG_FMT_RGBA8, type = sixteen ? CV_16UC4 : CV_8UC4;
  }
  if (mode == ImageRead::kColor && !sixteen) format = SPNG_FMT_RGB8, type = CV_8UC3;  // drops alpha
  cv::Mat image(rows, cols, type);
  size_t size = 0;
  if (int e = spng_decoded_image_size(ctx.get(), format, &size)) throw fail(e);
  if (size != image.total() * image.elemSize()) throw InputError(path, "cannot decode the image (PNG): unexpected size");
  if (int e = spng_decode_image(ctx.get(), image.data, size, format, 0)) throw fail(e);
  if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_RGBA2BGRA);
  if (sixteen && mode != ImageRead::kUnchanged) image = Shift8(image);
  return AsMode(image, mode);
}

cv::Mat DecodeJpeg(const std::vector<uint8_t>& bytes, ImageRead mode, const std::string& path,
                   const cv::Size& expected) {
  const std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitDecompress(), tjDestroy);
  if (!tj) throw Error("cannot allocate a JPEG decoder");
  const auto fail = [&] {
    return InputError(path, std::string("cannot decode the image (JPEG): ") + tjGetErrorStr2(tj.get()));
  };
  int cols = 0, rows = 0, subsampling = 0, colorspace = 0;
  if (tjDecompressHeader3(tj.get(), bytes.data(), bytes.size(), &cols, &rows, &subsampling, &colorspace) != 0) {
    throw fail();
  }
  if (cols <= 0 || rows <= 0 || cols > static_cast<int>(kMaxSide) || rows > static_cast<int>(kMaxSide)) {
    throw InputError(path, "cannot decode the image: a JPEG of " + std::to_string(cols) + " x " + std::to_string(rows) +
                               " pixels (at most 16384 on a side)");
  }
  CheckDeclaredSize(cols, rows, expected, path);
  const bool gray = mode == ImageRead::kGray || (mode == ImageRead::kUnchanged && colorspace == TJCS_GRAY);
  cv::Mat image(rows, cols, gray ? CV_8UC1 : CV_8UC3);
  // The default (accurate) DCT and smooth upsampling, as cv::imread decodes.
  // A warning is no error (stray bytes between markers are common in camera
  // files), but for a file that ends before its last row.
  if (tjDecompress2(tj.get(), bytes.data(), bytes.size(), image.data, cols, 0, rows, gray ? TJPF_GRAY : TJPF_BGR,
                    0) != 0) {
    const std::string why = tjGetErrorStr2(tj.get());
    if (tjGetErrorCode(tj.get()) == TJERR_FATAL || why.find("Premature end") != std::string::npos) throw fail();
  }
  return image;
}

/// The next header field of a PNM file: a number after whitespace and
/// comments; -1 when there is none.
long PnmField(const std::vector<uint8_t>& bytes, size_t& at) {
  for (;;) {
    while (at < bytes.size() && std::isspace(bytes[at])) ++at;
    if (at < bytes.size() && bytes[at] == '#') {
      while (at < bytes.size() && bytes[at] != '\n') ++at;
      continue;
    }
    break;
  }
  long value = 0;
  const size_t start = at;
  while (at < bytes.size() && std::isdigit(bytes[at]) && value <= 1 << 20) value = value * 10 + (bytes[at++] - '0');
  return at == start ? -1 : value;
}

cv::Mat DecodePnm(const std::vector<uint8_t>& bytes, ImageRead mode, const std::string& path,
                  const cv::Size& expected) {
  const int channels = bytes[1] == '5' ? 1 : 3;
  size_t at = 2;
  const long cols = PnmField(bytes, at), rows = PnmField(bytes, at), max = PnmField(bytes, at);
  if (cols <= 0 || rows <= 0 || max <= 0 || max > 65535 || at >= bytes.size() || !std::isspace(bytes[at])) {
    throw InputError(path, "cannot decode the image: malformed PGM/PPM header (width, height, maximum value)");
  }
  if (cols > kMaxSide || rows > kMaxSide) throw InputError(path, "cannot decode the image: a PGM/PPM larger than 16384 on a side");
  CheckDeclaredSize(static_cast<int>(cols), static_cast<int>(rows), expected, path);
  ++at;  // the single whitespace before the samples
  const int sample_bytes = max > 255 ? 2 : 1;
  const size_t need = static_cast<size_t>(cols) * rows * channels * sample_bytes;
  if (bytes.size() - at < need) throw InputError(path, "cannot decode the image: truncated PGM/PPM (fewer samples than its header says)");
  cv::Mat image(static_cast<int>(rows), static_cast<int>(cols),
                CV_MAKETYPE(sample_bytes == 2 ? CV_16U : CV_8U, channels));
  if (sample_bytes == 1) {
    std::memcpy(image.data, bytes.data() + at, need);
  } else {
    uint16_t* out = image.ptr<uint16_t>();
    for (size_t i = 0; i < need / 2; ++i) out[i] = static_cast<uint16_t>(bytes[at + 2 * i] << 8 | bytes[at + 2 * i + 1]);
  }
  if (channels == 3) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  if (sample_bytes == 2 && mode != ImageRead::kUnchanged) image = Shift8(image);
  return AsMode(image, mode);
}

}  // namespace

cv::Mat DecodeImage(const std::vector<uint8_t>& bytes, ImageRead mode, const std::string& path,
                    const cv::Size& expected) {
  if (StartsWith(bytes, "\x89PNG\r\n\x1a\n", 8)) return DecodePng(bytes, mode, path, expected);
  if (StartsWith(bytes, "\xff\xd8\xff", 3)) return DecodeJpeg(bytes, mode, path, expected);
  if (StartsWith(bytes, "P5", 2) || StartsWith(bytes, "P6", 2)) return DecodePnm(bytes, mode, path, expected);
  throw InputError(path, "cannot decode the image: not a PNG, JPEG or binary PGM/PPM file (the formats semap reads)");
}

cv::Mat ReadImage(const std::string& path, ImageRead mode, const std::string& what, const cv::Size& expected) {
  RequireRegularFile(path, what);
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (!in || size < 0) throw InputError(path, "cannot read " + what);
  if (size > (std::streamoff(1) << 30)) throw InputError(path, what + " is larger than 1 GB");  // no image is near
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (in.gcount() != size) throw InputError(path, "cannot read " + what);
  return DecodeImage(bytes, mode, path, expected);
}

std::vector<uint8_t> EncodePng(const cv::Mat& image, int compression, PngFilter filter) {
  const int channels = image.channels();
  const bool sixteen = image.depth() == CV_16U;
  if (image.empty() || (image.depth() != CV_8U && !sixteen) || channels == 2 || channels > 4 ||
      (sixteen && channels == 4)) {
    throw Error("EncodePng: expected an 8-bit 1/3/4-channel or 16-bit 1/3-channel image");
  }
  cv::Mat rgb;  // PNG order, continuous
  if (channels == 3) cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  else if (channels == 4) cv::cvtColor(image, rgb, cv::COLOR_BGRA2RGBA);
  else rgb = image.isContinuous() ? image : image.clone();
  const std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(SPNG_CTX_ENCODER), spng_ctx_free);
  if (!ctx) throw Error("cannot allocate a PNG encoder");
  spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
  spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, compression);
  if (filter == PngFilter::kUp) spng_set_option(ctx.get(), SPNG_FILTER_CHOICE, SPNG_FILTER_CHOICE_UP);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<uint32_t>(image.cols);
  ihdr.height = static_cast<uint32_t>(image.rows);
  ihdr.bit_depth = sixteen ? 16 : 8;
  ihdr.color_type = channels == 1   ? SPNG_COLOR_TYPE_GRAYSCALE
                    : channels == 3 ? SPNG_COLOR_TYPE_TRUECOLOR
                                    : SPNG_COLOR_TYPE_TRUECOLOR_ALPHA;
  const auto fail = [](int e) { return Error(std::string("cannot encode the PNG image: ") + spng_strerror(e)); };
  if (int e = spng_set_ihdr(ctx.get(), &ihdr)) throw fail(e);
  // SPNG_FMT_PNG: samples in the PNG's layout, host-endian.
  if (int e = spng_encode_image(ctx.get(), rgb.data, rgb.total() * rgb.elemSize(), SPNG_FMT_PNG,
                                SPNG_ENCODE_FINALIZE)) {
    throw fail(e);
  }
  size_t length = 0;
  int error = 0;
  const std::unique_ptr<uint8_t, void (*)(void*)> png(
      static_cast<uint8_t*>(spng_get_png_buffer(ctx.get(), &length, &error)), std::free);
  if (!png) throw fail(error);
  return std::vector<uint8_t>(png.get(), png.get() + length);
}

std::vector<uint8_t> EncodePgm(const cv::Mat& image) {
  if (image.empty() || image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U)) {
    throw Error("EncodePgm: expected an 8- or 16-bit single-channel image");
  }
  const bool sixteen = image.depth() == CV_16U;
  const std::string header = "P5\n" + std::to_string(image.cols) + " " + std::to_string(image.rows) + "\n" +
                             (sixteen ? "65535" : "255") + "\n";
  std::vector<uint8_t> out(header.begin(), header.end());
  out.reserve(header.size() + image.total() * image.elemSize());
  for (int r = 0; r < image.rows; ++r) {
    if (!sixteen) {
      const uint8_t* row = image.ptr<uint8_t>(r);
      out.insert(out.end(), row, row + image.cols);
    } else {
      const uint16_t* row = image.ptr<uint16_t>(r);
      for (int c = 0; c < image.cols; ++c) out.push_back(static_cast<uint8_t>(row[c] >> 8)), out.push_back(row[c] & 0xff);
    }
  }
  return out;
}

namespace {

void WriteBytesAtomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  WriteFileAtomic(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace

void WritePngAtomic(const std::string& path, const cv::Mat& image, int compression, PngFilter filter) {
  if (image.empty()) throw Error(path + ": cannot encode an empty PNG image");
  WriteBytesAtomic(path, EncodePng(image, compression, filter));
}

void WritePgmAtomic(const std::string& path, const cv::Mat& image) { WriteBytesAtomic(path, EncodePgm(image)); }

}  // namespace semap

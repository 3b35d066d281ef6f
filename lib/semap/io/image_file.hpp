// Image files: PNG through libspng, JPEG through TurboJPEG (libjpeg-turbo),
// binary PGM/PPM by hand. semap does not link OpenCV's imgcodecs, whose
// GDAL dependency chain (about 120 shared libraries) cost every semap
// process some 80 ms of dynamic linking at start-up. Pixels come out as
// cv::Mat in OpenCV's conventions (BGR channel order, 8 or 16 bits, as
// cv::imread gives them for these files).
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace semap {

enum class ImageRead {
  kUnchanged,  ///< as stored: 8 or 16 bits; gray, BGR or BGRA (gray + alpha gives BGRA)
  kColor,      ///< 8-bit BGR (16-bit samples keep their high byte, alpha is dropped)
  kGray,       ///< 8-bit gray (color converted as cv::cvtColor BGR2GRAY does)
};

/// The image in `bytes`, which were read from `path` (named in errors). A
/// PNG (its chunks and CRCs checked first), JPEG or binary PGM/PPM (P5/P6)
/// of at most 16384 x 16384 pixels.
/// Throws InputError(path, reason) for a damaged, truncated or unsupported
/// file; never returns an empty image. With an `expected` size (a camera's),
/// an image whose header declares another size is refused before its pixels
/// are allocated ("image is 16384x16384 but the camera is 640x480").
cv::Mat DecodeImage(const std::vector<uint8_t>& bytes, ImageRead mode, const std::string& path,
                    const cv::Size& expected = cv::Size());

/// DecodeImage() of the file's contents (a regular file of at most 1 GB);
/// InputError naming it as `what` when it cannot be read.
cv::Mat ReadImage(const std::string& path, ImageRead mode, const std::string& what = "image",
                  const cv::Size& expected = cv::Size());

/// How a PNG's rows are filtered before compression: libspng's adaptive
/// choice among the five filters per row (for photographs and depth), or
/// each row as its difference from the row above (for drawn pictures of flat
/// colours: topdown.png of a room in 9 ms instead of 63, and a smaller file).
enum class PngFilter { kAdaptive, kUp };

/// A PNG of `image`: 8-bit with 1, 3 (BGR) or 4 (BGRA) channels, or 16-bit
/// with 1 or 3; zlib `compression` level 0-9. Throws Error otherwise.
std::vector<uint8_t> EncodePng(const cv::Mat& image, int compression = 6, PngFilter filter = PngFilter::kAdaptive);

/// A binary PGM (P5) of an 8- or 16-bit single-channel image.
std::vector<uint8_t> EncodePgm(const cv::Mat& image);

/// EncodePng(image, compression, filter) / EncodePgm(image) written to
/// `path` atomically. Throws Error with the path. The pictures use level 1,
/// as cv::imwrite's default, and the up filter: they are written by every run.
void WritePngAtomic(const std::string& path, const cv::Mat& image, int compression = 1,
                    PngFilter filter = PngFilter::kUp);
void WritePgmAtomic(const std::string& path, const cv::Mat& image);

}  // namespace semap

// How an image becomes a network's input blob: resize (or resize and centre
// crop) to the input size, subtract a per-channel mean, multiply by a scale,
// optionally swap the red and blue channels: the parameters of
// cv::dnn::blobFromImage, which MakeBlob calls. Images are 8-bit BGR.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "semap/base/settings.hpp"

namespace semap {

struct Preprocess {
  int width = 224;                     ///< network input width [px]
  int height = 224;                    ///< network input height [px]
  double scale = 1.0;                  ///< multiplies each value after the mean is subtracted
  std::array<double, 3> mean{0, 0, 0}; ///< subtracted per channel of the blob (after swap_rb, as blobFromImage)
  bool swap_rb = false;                ///< BGR image to an RGB blob
  bool crop = false;                   ///< resize keeping the aspect ratio, then crop the centre
};

/// Throws UsageError naming the flag (a size not positive, a scale not finite).
void Validate(const Preprocess& preprocess, const std::string& prefix = "");

/// An NCHW float blob of the images, as cv::dnn::blobFromImages(images,
/// scale, size, mean, swap_rb, crop) builds it. Throws Error without images.
cv::Mat MakeBlob(const std::vector<cv::Mat>& images, const Preprocess& preprocess);

/// Where a blob pixel (x, y) [px of the blob] lies in an image of
/// `image_size`: undoes the resize (and the centre crop).
cv::Point2f BlobToImage(const cv::Point2f& blob_xy, const cv::Size& image_size, const Preprocess& preprocess);

/// "WxH" -> (W, H); throws UsageError(flag) unless both are positive integers.
std::pair<int, int> ParseSize(const std::string& text, const std::string& flag);
/// "m0,m1,m2" (or one number for all three) -> the mean; throws UsageError(flag).
std::array<double, 3> ParseMean(const std::string& text, const std::string& flag);

/// The settings rows of `p` (size, mean, scale, swap-rb, crop), their flags
/// prefixed with `prefix` ("detector-").
SettingTable Settings(Preprocess& p, const std::string& prefix = "");

}  // namespace semap

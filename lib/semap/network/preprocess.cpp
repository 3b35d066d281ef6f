#include "semap/network/preprocess.hpp"

#include <charconv>
#include <cmath>
#include <opencv2/dnn.hpp>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

namespace {

bool ParseInt(const std::string& text, int* value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return !text.empty() && error == std::errc() && end == text.data() + text.size();
}

bool ParseDouble(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return *end == '\0' && std::isfinite(*value);
}

}  // namespace

void Validate(const Preprocess& p, const std::string& prefix) {
  if (p.width < 1 || p.height < 1) {
    throw UsageError("--" + prefix + "size", "must be positive, not " + std::to_string(p.width) + "x" +
                                                 std::to_string(p.height));
  }
  if (!std::isfinite(p.scale) || p.scale == 0) throw UsageError("--" + prefix + "scale", "must be finite and not 0");
  for (double m : p.mean) {
    if (!std::isfinite(m)) throw UsageError("--" + prefix + "mean", "must be finite");
  }
}

cv::Mat MakeBlob(const std::vector<cv::Mat>& images, const Preprocess& p) {
  if (images.empty()) throw Error("MakeBlob: no image");
  return cv::dnn::blobFromImages(images, p.scale, cv::Size(p.width, p.height),
                                 cv::Scalar(p.mean[0], p.mean[1], p.mean[2]), p.swap_rb, p.crop, CV_32F);
}

cv::Point2f BlobToImage(const cv::Point2f& blob_xy, const cv::Size& image_size, const Preprocess& p) {
  if (!p.crop) {
    return {blob_xy.x * image_size.width / p.width, blob_xy.y * image_size.height / p.height};
  }
  // blobFromImage with crop: resize by the larger factor, then cut the centre.
  const double factor = std::max(static_cast<double>(p.width) / image_size.width,
                                 static_cast<double>(p.height) / image_size.height);
  const double resized_w = image_size.width * factor, resized_h = image_size.height * factor;
  const double x0 = (resized_w - p.width) / 2, y0 = (resized_h - p.height) / 2;
  return {static_cast<float>((blob_xy.x + x0) / factor), static_cast<float>((blob_xy.y + y0) / factor)};
}

std::pair<int, int> ParseSize(const std::string& text, const std::string& flag) {
  const std::string t = Trim(text);
  const auto x = t.find_first_of("xX");
  int w = 0, h = 0;
  if (x == std::string::npos || !ParseInt(t.substr(0, x), &w) || !ParseInt(t.substr(x + 1), &h)) {
    throw UsageError(flag, "must be WxH in pixels (e.g. 320x320), not '" + text + "'");
  }
  if (w < 1 || h < 1) throw UsageError(flag, "must be positive, not '" + text + "'");
  return {w, h};
}

std::array<double, 3> ParseMean(const std::string& text, const std::string& flag) {
  std::vector<double> values;
  size_t start = 0;
  const std::string t = Trim(text);
  while (start <= t.size()) {
    const size_t comma = std::min(t.find(',', start), t.size());
    double v = 0;
    if (!ParseDouble(Trim(t.substr(start, comma - start)), &v)) {
      throw UsageError(flag, "must be three numbers (or one for all three), not '" + text + "'");
    }
    values.push_back(v);
    start = comma + 1;
  }
  if (values.size() == 1) return {values[0], values[0], values[0]};
  if (values.size() != 3) {
    throw UsageError(flag, "must be three numbers (or one for all three), not " + std::to_string(values.size()) +
                               " ('" + text + "')");
  }
  return {values[0], values[1], values[2]};
}

SettingTable Settings(Preprocess& p, const std::string& prefix) {
  const std::string size_flag = "--" + prefix + "size", mean_flag = "--" + prefix + "mean";
  ChoiceField size{[&p] { return std::to_string(p.width) + "x" + std::to_string(p.height); },
                   [&p, size_flag](const std::string& text) { std::tie(p.width, p.height) = ParseSize(text, size_flag); }};
  ChoiceField mean{[&p] { return FormatReal(p.mean[0]) + "," + FormatReal(p.mean[1]) + "," + FormatReal(p.mean[2]); },
                   [&p, mean_flag](const std::string& text) { p.mean = ParseMean(text, mean_flag); }};
  Setting size_row = Choice(prefix + "size", size, "network input width x height in pixels");
  size_row.unit = "WxH";
  Setting mean_row = Choice(prefix + "mean", mean,
                            "per-channel mean subtracted after the resize, in the network's channel order "
                            "(after --swap-rb); one number for all three");
  mean_row.unit = "M0,M1,M2";
  return {
      size_row,
      mean_row,
      Real(prefix + "scale", &p.scale, "", "factor applied after the mean (1/255 = 0.00392156862745098)"),
      Switch(prefix + "swap-rb", &p.swap_rb, "swap red and blue (the network takes RGB)"),
      Switch(prefix + "crop", &p.crop, "resize keeping the aspect ratio and crop the centre"),
  };
}

}  // namespace semap

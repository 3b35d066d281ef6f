#include "semap/rgbd.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

#include "semap/error.hpp"

namespace semap {

namespace {

void CheckSize(const cv::Mat& image, const Intrinsics& k, const std::string& path) {
  if (image.cols != k.width || image.rows != k.height) {
    throw InputError(path, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                               " but the camera is " + std::to_string(k.width) + "x" +
                               std::to_string(k.height));
  }
}

cv::Mat Read(const std::string& path, int flags, const char* what) {
  if (!std::filesystem::exists(path)) throw InputError(path, std::string(what) + " image is missing");
  cv::Mat image = cv::imread(path, flags);
  if (image.empty()) throw InputError(path, std::string("cannot decode ") + what + " image (corrupt or not an image)");
  return image;
}

}  // namespace

RgbdImage LoadRgbd(const FrameEntry& entry, const Intrinsics& intrinsics) {
  RgbdImage frame;
  frame.timestamp = entry.timestamp;
  frame.depth = Read(entry.depth_path, cv::IMREAD_UNCHANGED, "depth");
  if (frame.depth.type() != CV_16UC1) {
    throw InputError(entry.depth_path, frame.depth.depth() == CV_8U
                                           ? "depth image is 8-bit; expected 16-bit single channel"
                                           : "depth image is not 16-bit single channel");
  }
  CheckSize(frame.depth, intrinsics, entry.depth_path);
  frame.color = Read(entry.color_path, cv::IMREAD_COLOR, "color");
  CheckSize(frame.color, intrinsics, entry.color_path);
  return frame;
}

void Validate(const BackProjectConfig& c) {
  if (!(c.min_depth_m >= 0) || !std::isfinite(c.min_depth_m)) throw UsageError("--min-depth", "must be >= 0 m");
  if (!(c.max_depth_m > c.min_depth_m) || !std::isfinite(c.max_depth_m)) {
    throw UsageError("--max-depth", "must be finite and greater than --min-depth");
  }
  if (c.stride < 1) throw UsageError("--stride", "must be at least 1");
}

void BackProject(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& k,
                 const BackProjectConfig& config, ColorCloud& points_C) {
  points_C.clear();
  if (depth.empty()) return;
  const bool has_color = !color.empty() && color.size == depth.size && color.type() == CV_8UC3;
  const float inv_scale = static_cast<float>(1.0 / k.depth_scale);
  const float fx_inv = static_cast<float>(1.0 / k.fx), fy_inv = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  // Depth range as raw units, so the inner loop compares integers.
  const double lo = std::max(1.0, std::ceil(config.min_depth_m * k.depth_scale));
  const double hi = std::min(65535.0, std::floor(config.max_depth_m * k.depth_scale));
  const uint16_t min_raw = static_cast<uint16_t>(lo), max_raw = static_cast<uint16_t>(std::max(lo, hi));
  const int stride = std::max(1, config.stride);
  points_C.reserve(static_cast<size_t>(depth.rows / stride + 1) * (depth.cols / stride + 1));
  for (int v = 0; v < depth.rows; v += stride) {
    const uint16_t* d_row = depth.ptr<uint16_t>(v);
    const cv::Vec3b* c_row = has_color ? color.ptr<cv::Vec3b>(v) : nullptr;
    const float y_over_z = (v - cy) * fy_inv;
    for (int u = 0; u < depth.cols; u += stride) {
      const uint16_t d = d_row[u];
      if (d < min_raw || d > max_raw) continue;
      pcl::PointXYZRGB p;
      p.z = d * inv_scale;
      p.x = (u - cx) * fx_inv * p.z;
      p.y = y_over_z * p.z;
      if (c_row) {
        p.b = c_row[u][0], p.g = c_row[u][1], p.r = c_row[u][2];
      } else {
        p.r = p.g = p.b = 255;
      }
      p.a = 255;
      points_C.push_back(p);
    }
  }
  points_C.width = static_cast<uint32_t>(points_C.size());
  points_C.height = 1;
  points_C.is_dense = true;
}

}  // namespace semap

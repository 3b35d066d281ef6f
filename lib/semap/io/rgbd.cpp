#include "semap/io/rgbd.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>
#include <limits>
#include <filesystem>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/image_file.hpp"
#include "semap/io/io_settings.hpp"

namespace semap {

namespace {

void CheckSize(const cv::Mat& image, const Intrinsics& k, const std::string& path) {
  if (image.cols != k.width || image.rows != k.height) {
    throw InputError(path, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                               " but the camera is " + std::to_string(k.width) + "x" +
                               std::to_string(k.height));
  }
}

}  // namespace

RgbdImage LoadRgbd(const FrameEntry& entry, const Intrinsics& intrinsics) {
  RgbdImage frame;
  frame.timestamp = entry.timestamp;
  frame.depth = ReadImage(entry.depth_path, ImageRead::kUnchanged, "depth image");
  if (frame.depth.type() != CV_16UC1) {
    throw InputError(entry.depth_path, frame.depth.depth() == CV_8U
                                           ? "depth image is 8-bit; expected 16-bit single channel"
                                           : "depth image is not 16-bit single channel");
  }
  CheckSize(frame.depth, intrinsics, entry.depth_path);
  frame.color = ReadImage(entry.color_path, ImageRead::kColor, "color image");
  CheckSize(frame.color, intrinsics, entry.color_path);
  return frame;
}

void Validate(const BackProjectConfig& c) {
  BackProjectConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));
  if (!(c.max_depth_m > c.min_depth_m)) {
    throw UsageError("--max-depth", "must be finite and greater than --min-depth");
  }
}

namespace {

/// The pixel loop of both back-projections; `emit(p_C, pixel_color)`.
template <typename Emit>
void ForEachDepthPixel(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& k,
                       const BackProjectConfig& config, Emit&& emit) {
  const bool has_color = !color.empty() && color.size == depth.size && color.type() == CV_8UC3;
  const float inv_scale = static_cast<float>(1.0 / k.depth_scale);
  const float fx_inv = static_cast<float>(1.0 / k.fx), fy_inv = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  // Depth range as raw units, so the inner loop compares integers.
  const double lo = std::max(1.0, std::ceil(config.min_depth_m * k.depth_scale));
  const double hi = std::min(65535.0, std::floor(config.max_depth_m * k.depth_scale));
  const uint16_t min_raw = static_cast<uint16_t>(lo), max_raw = static_cast<uint16_t>(std::max(lo, hi));
  const int stride = std::max(1, config.stride);
  static const cv::Vec3b kWhite(255, 255, 255);
  for (int v = 0; v < depth.rows; v += stride) {
    const uint16_t* d_row = depth.ptr<uint16_t>(v);
    const cv::Vec3b* c_row = has_color ? color.ptr<cv::Vec3b>(v) : nullptr;
    const float y_over_z = (v - cy) * fy_inv;
    for (int u = 0; u < depth.cols; u += stride) {
      const uint16_t d = d_row[u];
      if (d < min_raw || d > max_raw) continue;
      const float z = d * inv_scale;
      emit(Eigen::Vector3f((u - cx) * fx_inv * z, y_over_z * z, z), c_row ? c_row[u] : kWhite);
    }
  }
}

pcl::PointXYZRGB MakePoint(const Eigen::Vector3f& p, const cv::Vec3b& bgr) {
  pcl::PointXYZRGB q;
  q.x = p.x(), q.y = p.y(), q.z = p.z();
  q.b = bgr[0], q.g = bgr[1], q.r = bgr[2], q.a = 255;
  return q;
}

void Finish(ColorCloud& cloud) {
  cloud.width = static_cast<uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
}

}  // namespace

void BackProject(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& k,
                 const BackProjectConfig& config, ColorCloud& points_C) {
  points_C.clear();
  if (depth.empty()) return;
  const int stride = std::max(1, config.stride);
  points_C.reserve(static_cast<size_t>(depth.rows / stride + 1) * (depth.cols / stride + 1));
  ForEachDepthPixel(depth, color, k, config,
                    [&](const Eigen::Vector3f& p_C, const cv::Vec3b& bgr) { points_C.push_back(MakePoint(p_C, bgr)); });
  Finish(points_C);
}

void BackProjectToWorld(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& k,
                        const BackProjectConfig& config, const Eigen::Isometry3f& T_W_C, WorldCloud& cloud) {
  cloud.points_W.clear();
  cloud.bounds_C.setEmpty();
  cloud.bounds_W.setEmpty();
  if (depth.empty()) return;
  const int stride = std::max(1, config.stride);
  cloud.points_W.reserve(static_cast<size_t>(depth.rows / stride + 1) * (depth.cols / stride + 1));
  const Eigen::Matrix3f R = T_W_C.linear();
  const Eigen::Vector3f t = T_W_C.translation();
  Eigen::Vector3f lo_C = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi_C = -lo_C;
  Eigen::Vector3f lo_W = lo_C, hi_W = hi_C;
  ForEachDepthPixel(depth, color, k, config, [&](const Eigen::Vector3f& p_C, const cv::Vec3b& bgr) {
    const Eigen::Vector3f p_W = R * p_C + t;
    lo_C = lo_C.cwiseMin(p_C), hi_C = hi_C.cwiseMax(p_C);
    lo_W = lo_W.cwiseMin(p_W), hi_W = hi_W.cwiseMax(p_W);
    cloud.points_W.push_back(MakePoint(p_W, bgr));
  });
  Finish(cloud.points_W);
  if (!cloud.points_W.empty()) {
    cloud.bounds_C = Eigen::AlignedBox3f(lo_C, hi_C);
    cloud.bounds_W = Eigen::AlignedBox3f(lo_W, hi_W);
  }
}

}  // namespace semap

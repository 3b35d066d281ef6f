#include "semap/io/rgbd.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>
#include <limits>
#include <filesystem>

#include "semap/base/error.hpp"
#include "semap/base/lanes.hpp"
#include "semap/base/text.hpp"
#include "semap/io/image_file.hpp"
#include "semap/io/io_settings.hpp"

namespace semap {

RgbdImage LoadRgbd(const FrameEntry& entry, const Intrinsics& intrinsics) {
  RgbdImage frame;
  frame.timestamp = entry.timestamp;
  // The camera's size is checked on each file's header, before its pixels are allocated.
  const cv::Size camera(intrinsics.width, intrinsics.height);
  frame.depth = ReadImage(entry.depth_path, ImageRead::kUnchanged, "depth image", camera);
  if (frame.depth.type() != CV_16UC1) {
    throw InputError(entry.depth_path, frame.depth.depth() == CV_8U
                                           ? "depth image is 8-bit; expected 16-bit single channel"
                                           : "depth image is not 16-bit single channel");
  }
  frame.color = ReadImage(entry.color_path, ImageRead::kColor, "color image", camera);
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

void Finish(ColorCloud& cloud) {
  cloud.width = static_cast<uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
}

}  // namespace

void BackProjectToWorld(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& k,
                        const BackProjectConfig& config, const Eigen::Isometry3f& T_W_C, WorldCloud& cloud) {
  cloud.points_W.clear();
  cloud.bounds_C.setEmpty();
  cloud.bounds_W.setEmpty();
  if (depth.empty()) return;
  const bool has_color = !color.empty() && color.size == depth.size && color.type() == CV_8UC3;
  const float inv_scale = static_cast<float>(1.0 / k.depth_scale);
  const float fx_inv = static_cast<float>(1.0 / k.fx), fy_inv = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const double lo = std::max(1.0, std::ceil(config.min_depth_m * k.depth_scale));
  const double hi = std::min(65535.0, std::floor(config.max_depth_m * k.depth_scale));
  const uint16_t min_raw = static_cast<uint16_t>(lo), max_raw = static_cast<uint16_t>(std::max(lo, hi));
  const int stride = std::max(1, config.stride);
  // The points of a row are written in place: each row first makes room for
  // all its pixels (the buffer keeps its memory from frame to frame), then
  // gives back what its invalid pixels left.
  auto& points = cloud.points_W.points;
  const size_t row_pixels = static_cast<size_t>((depth.cols + stride - 1) / stride);
  points.reserve(static_cast<size_t>((depth.rows + stride - 1) / stride) * row_pixels);
  const Eigen::Matrix3f R = T_W_C.linear();
  const Eigen::Vector3f t = T_W_C.translation();
  const Float4 r0 = {R(0, 0), R(1, 0), R(2, 0), 0.0f}, r1 = {R(0, 1), R(1, 1), R(2, 1), 0.0f},
               r2 = {R(0, 2), R(1, 2), R(2, 2), 0.0f}, t_W = {t.x(), t.y(), t.z(), 1.0f};
  constexpr float kBig = std::numeric_limits<float>::max();
  Float4 lo_C = {kBig, kBig, kBig, kBig}, hi_C = -lo_C, lo_W = lo_C, hi_W = hi_C;
  static const uint8_t kWhite[3] = {255, 255, 255};
  for (int v = 0; v < depth.rows; v += stride) {
    const uint16_t* d_row = depth.ptr<uint16_t>(v);
    const uint8_t* c_row = has_color ? color.ptr<uint8_t>(v) : nullptr;
    const float y_over_z = (static_cast<float>(v) - cy) * fy_inv;
    const size_t before = points.size();
    points.resize(before + row_pixels);
    pcl::PointXYZRGB* const out = points.data() + before;
    size_t written = 0;
    for (int u = 0; u < depth.cols; u += stride) {
      const uint16_t d = d_row[u];
      if (d < min_raw || d > max_raw) continue;
      const float z = static_cast<float>(d) * inv_scale;
      const float x = (static_cast<float>(u) - cx) * fx_inv * z, y = y_over_z * z;
      const Float4 p_C = {x, y, z, 0.0f};
      // Summed as Eigen sums R * p_C (x + (y + z)): the same points to the bit.
      const Float4 p_W = r0 * x + (r1 * y + r2 * z) + t_W;  // lane 3 is 1, PCL's padding
      lo_C = Min(lo_C, p_C), hi_C = Max(hi_C, p_C);
      lo_W = Min(lo_W, p_W), hi_W = Max(hi_W, p_W);
      pcl::PointXYZRGB& q = out[written++];
      std::memcpy(q.data, &p_W, sizeof(p_W));
      const uint8_t* bgr = c_row ? c_row + 3 * u : kWhite;
      q.b = bgr[0], q.g = bgr[1], q.r = bgr[2], q.a = 255;
    }
    points.resize(before + written);
  }
  Finish(cloud.points_W);
  if (!points.empty()) {
    cloud.bounds_C = Eigen::AlignedBox3f(Eigen::Vector3f(lo_C[0], lo_C[1], lo_C[2]),
                                         Eigen::Vector3f(hi_C[0], hi_C[1], hi_C[2]));
    cloud.bounds_W = Eigen::AlignedBox3f(Eigen::Vector3f(lo_W[0], lo_W[1], lo_W[2]),
                                         Eigen::Vector3f(hi_W[0], hi_W[1], hi_W[2]));
  }
}

void BackProject(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& k,
                 const BackProjectConfig& config, ColorCloud& points_C) {
  // The identity leaves every coordinate exact (1 x + 0 y + 0 z + 0 = x).
  WorldCloud cloud;
  cloud.points_W.swap(points_C);  // keeps the caller's memory
  BackProjectToWorld(depth, color, k, config, Eigen::Isometry3f::Identity(), cloud);
  points_C.swap(cloud.points_W);
}

}  // namespace semap

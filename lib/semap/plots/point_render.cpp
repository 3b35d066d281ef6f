#include "semap/plots/point_render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "semap/base/error.hpp"
#include "semap/plots/canvas.hpp"

namespace semap {
namespace {

/// Perspective eye: 35 deg above the horizon, from the front-left.
constexpr double kElevationRad = 35.0 * M_PI / 180.0;

}  // namespace

RenderView ParseRenderView(const std::string& text) {
  if (text == "top") return RenderView::kTop;
  if (text == "front") return RenderView::kFront;
  if (text == "perspective") return RenderView::kPerspective;
  throw UsageError("--view", "expected top, front or perspective, got '" + text + "'");
}

const char* ToString(RenderView view) {
  switch (view) {
    case RenderView::kTop: return "top";
    case RenderView::kFront: return "front";
    case RenderView::kPerspective: return "perspective";
  }
  return "?";
}

void Validate(const RenderConfig& config) {
  if (config.width_px < 200 || config.width_px > 8000) throw UsageError("--width", "must be in [200, 8000]");
  if (config.point_radius_px < 0 || config.point_radius_px > 10) {
    throw UsageError("point_radius_px", "must be in [0, 10]");
  }
  if (!(config.fov_deg > 1 && config.fov_deg < 170)) throw UsageError("fov_deg", "must be in (1, 170)");
  if (!(config.margin >= 0 && config.margin < 0.45)) throw UsageError("margin", "must be in [0, 0.45)");
}

ViewCamera::ViewCamera(const std::vector<Eigen::Vector3f>& points_W, const RenderConfig& config)
    : view_(config.view) {
  Validate(config);
  size_ = {config.width_px, config.width_px * 3 / 4};
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : points_W) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  if (points_W.empty()) lo = hi = Eigen::Vector3d::Zero();
  const Eigen::Vector3d centre = (lo + hi) / 2;
  const ViewAxes axes = ViewAxesOf(config.up);
  const Eigen::Vector3d right = axes.right_W.cast<double>(), forward = axes.forward_W.cast<double>(),
                        up = axes.up_W.cast<double>();
  // Rows: image right, image down, viewing direction (OpenCV camera axes).
  Eigen::Vector3d view_dir;
  if (view_ == RenderView::kTop) view_dir = -up;
  else if (view_ == RenderView::kFront) view_dir = forward;
  else view_dir = -((-0.6 * right - 0.8 * forward) * std::cos(kElevationRad) + up * std::sin(kElevationRad));
  const Eigen::Vector3d image_right = view_ == RenderView::kTop ? right : view_dir.cross(up).normalized();
  R_V_W_.row(0) = image_right.transpose();
  R_V_W_.row(1) = view_dir.cross(image_right).transpose();
  R_V_W_.row(2) = view_dir.transpose();

  const double usable = 1.0 - 2.0 * config.margin;
  if (view_ != RenderView::kPerspective) {
    centre_W_ = centre;
    double ext_x = 0, ext_y = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
      const Eigen::Vector3d q = R_V_W_ * (c - centre);
      ext_x = std::max(ext_x, 2 * std::abs(q.x()));
      ext_y = std::max(ext_y, 2 * std::abs(q.y()));
    }
    ext_x = std::max(ext_x, 1e-3), ext_y = std::max(ext_y, 1e-3);
    px_per_m_ = std::min(size_.width * usable / ext_x, size_.height * usable / ext_y);
  } else {
    const double half_fov = config.fov_deg * M_PI / 360.0;
    focal_px_ = size_.width / 2.0 / std::tan(half_fov);
    const double half_fov_v = std::atan(size_.height / 2.0 / focal_px_);
    const double radius = std::max(0.5 * (hi - lo).norm(), 1e-3);
    const double distance = radius / std::sin(std::min(half_fov, half_fov_v) * usable);
    centre_W_ = centre - view_dir * distance;
  }
}

Projection ViewCamera::Project(const Eigen::Vector3f& p_W) const {
  const Eigen::Vector3d q = R_V_W_ * (p_W.cast<double>() - centre_W_);
  Projection out;
  if (view_ != RenderView::kPerspective) {
    out.pixel = {size_.width / 2.0 + q.x() * px_per_m_, size_.height / 2.0 + q.y() * px_per_m_};
    out.depth_m = q.z();
    return out;
  }
  out.depth_m = q.z();
  out.visible = q.z() > 1e-6;
  if (out.visible) out.pixel = {size_.width / 2.0 + focal_px_ * q.x() / q.z(), size_.height / 2.0 + focal_px_ * q.y() / q.z()};
  return out;
}

cv::Mat RenderPoints(const std::vector<Eigen::Vector3f>& points_W,
                     const std::vector<std::array<uint8_t, 3>>& colors_rgb, const RenderConfig& config) {
  if (colors_rgb.size() != points_W.size()) {
    throw Error("render: " + std::to_string(colors_rgb.size()) + " colours for " + std::to_string(points_W.size()) +
                " points");
  }
  const ViewCamera camera(points_W, config);
  const cv::Size size = camera.size_px();
  cv::Mat image = WhiteCanvas(size);
  cv::Mat depth(size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const int r = config.point_radius_px;
  for (size_t i = 0; i < points_W.size(); ++i) {
    const Projection p = camera.Project(points_W[i]);
    if (!p.visible) continue;
    const int u = static_cast<int>(std::floor(p.pixel.x)), v = static_cast<int>(std::floor(p.pixel.y));
    if (u + r < 0 || v + r < 0 || u - r >= size.width || v - r >= size.height) continue;
    const float d = static_cast<float>(p.depth_m);
    const cv::Vec3b color(colors_rgb[i][2], colors_rgb[i][1], colors_rgb[i][0]);
    for (int y = std::max(0, v - r); y <= std::min(size.height - 1, v + r); ++y) {
      float* depth_row = depth.ptr<float>(y);
      cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
      for (int x = std::max(0, u - r); x <= std::min(size.width - 1, u + r); ++x) {
        if (d < depth_row[x]) {
          depth_row[x] = d;
          row[x] = color;
        }
      }
    }
  }
  return image;
}

}  // namespace semap

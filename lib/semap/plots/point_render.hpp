// Views of a coloured point cloud without a display (semap render): points
// projected into a virtual camera and splatted as small squares, the nearest
// point of each pixel kept (a z-buffer), on a white background. Three views
// of the cloud's bounding box, up being the world's up axis (world_view.hpp):
// top (orthographic, looking down, as topdown.png), front (orthographic,
// looking along the forward axis) and perspective (a pinhole camera up and
// to the front-left, looking at the box's centre).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "semap/plots/world_view.hpp"

namespace semap {

enum class RenderView { kTop, kFront, kPerspective };

/// "top" | "front" | "perspective"; throws UsageError("--view", ...).
RenderView ParseRenderView(const std::string& text);
const char* ToString(RenderView view);

struct RenderConfig {
  RenderView view = RenderView::kTop;
  WorldUp up = WorldUp::kPlusZ;
  int width_px = 1200;         ///< picture width [px], [200, 8000]; height 3/4 of it
  int point_radius_px = 1;     ///< a point covers a (2r+1)^2 square [px], [0, 10]
  double fov_deg = 50.0;       ///< perspective: horizontal field of view [deg]
  double margin = 0.05;        ///< share of the picture left free around the cloud
};

/// Throws UsageError naming the field ("--width" for width_px).
void Validate(const RenderConfig& config);

/// Where a world point lands: pixel (column, row) and its depth along the
/// view [m] (larger is farther); `visible` false behind a perspective camera.
struct Projection {
  cv::Point2d pixel;
  double depth_m = 0.0;
  bool visible = true;
};

/// The virtual camera of `config.view` fitted to `points_W`' bounding box.
class ViewCamera {
 public:
  ViewCamera(const std::vector<Eigen::Vector3f>& points_W, const RenderConfig& config);
  Projection Project(const Eigen::Vector3f& p_W) const;
  cv::Size size_px() const { return size_; }

 private:
  RenderView view_;
  cv::Size size_;
  Eigen::Matrix3d R_V_W_;        // rows: image right, image down, viewing direction
  Eigen::Vector3d centre_W_;     // orthographic: the box centre; perspective: the eye
  double px_per_m_ = 1.0;        // orthographic scale
  double focal_px_ = 1.0;        // perspective focal length
};

/// The picture: `colors_rgb[i]` is point i's colour (r, g, b). Throws Error
/// when the counts differ.
cv::Mat RenderPoints(const std::vector<Eigen::Vector3f>& points_W,
                     const std::vector<std::array<uint8_t, 3>>& colors_rgb, const RenderConfig& config);

}  // namespace semap

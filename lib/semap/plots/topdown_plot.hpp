// topdown.png: a bird's-eye view of a labeled map, looking down the world's
// up axis (world_view.hpp: +z, or -y for a map in its first camera's frame).
// Points take their label's map colour (the palette of map.ply), unlabeled
// points grey; where several fall on one pixel the highest is shown. On top:
// the camera trajectory as a black polyline (start: open circle, end: filled
// dot), object boxes outlined in their label's colour with their id, a metre
// scale bar and a legend of the labels present.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "semap/plots/world_view.hpp"

namespace semap {

/// An object's axis-aligned box in the world, drawn as its outline from above.
struct ObjectBox2D {
  int id = 0;
  int label = 0;  ///< class index (palette colour, legend name)
  Eigen::Vector3f min_W = Eigen::Vector3f::Zero(), max_W = Eigen::Vector3f::Zero();  ///< [m]
};

struct TopdownData {
  std::string title;
  std::vector<Eigen::Vector3f> points_W;  ///< [m]
  std::vector<int> labels;                ///< per point: class index, or -1 unlabeled
  std::vector<std::string> label_names;   ///< class index -> name (legend)
  std::vector<Eigen::Vector3f> trajectory_W;  ///< camera positions in order [m]
  std::vector<ObjectBox2D> boxes;         ///< may be empty
  WorldUp up = WorldUp::kPlusZ;
  double voxel_m = 0.0;                   ///< the points' spacing: each covers at least its square [m]
};

struct TopdownConfig {
  int long_side_px = 1200;   ///< the picture's longer side [px], >= 800
  int point_radius_px = 1;   ///< a point covers at least a (2r+1)^2 square [px], 0..10
  int threads = 1;           ///< threads for the passes over the points [-], >= 1 (the same picture)
};

/// Throws UsageError naming the field.
void Validate(const TopdownConfig& config);

/// Where DrawTopdown puts things: the map area and its metric scale.
struct TopdownLayout {
  cv::Size size_px;
  cv::Rect map_px;              ///< the drawn region of the world
  double px_per_m = 1.0;
  Eigen::Vector2d min_m{0, 0};  ///< (right, forward) coordinates of the map area's bottom-left [m]
  ViewAxes axes;
  cv::Rect legend_px;
  /// Pixel (column, row) of a world point.
  cv::Point2d ToPixel(const Eigen::Vector3f& p_W) const;
};

/// The area spans every point, trajectory position and box with a 5 %
/// margin (at least 1 m across).
TopdownLayout LayoutTopdown(const TopdownData& data, const TopdownConfig& config);

/// The picture. Throws Error when labels and points differ in count.
cv::Mat DrawTopdown(const TopdownData& data, const TopdownConfig& config = {});

/// DrawTopdown written atomically as a PNG.
void SaveTopdownPng(const std::string& path, const TopdownData& data, const TopdownConfig& config = {});

}  // namespace semap

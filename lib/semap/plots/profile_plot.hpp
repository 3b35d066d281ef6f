// profile.png: one value per frame and label, drawn as one panel per label
// stacked over a shared frame axis (Fig. 3 of Escalona et al.): the label's
// series as a line in its map colour, dashed threshold levels (Th1, Th2) and
// the frames where its cycle is open shaded in a light tint of that colour.
// The hysteresis method gives probabilities, the posts method detections.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "semap/plots/canvas.hpp"

namespace semap {

/// One label's values over the frames.
struct ProfileSeries {
  std::string name;
  int color_index = 0;         ///< palette index: the label's index in map.ply
  std::vector<double> values;  ///< one per frame
  std::vector<bool> open;      ///< per frame, whether its cycle is open (shaded); empty: no shading
};

/// A level drawn across every panel (a threshold).
struct ProfileLevel {
  std::string name;  ///< "Th1 0.4"
  double value = 0.0;
};

struct ProfileData {
  std::string title;
  std::string value_name;             ///< the y axis: "probability", "detections"
  std::vector<double> frames_x;       ///< x of each frame (frame numbers); the values' length
  std::vector<ProfileSeries> series;  ///< one panel each
  std::vector<ProfileLevel> levels;
  double y_max = 0.0;                 ///< top of every panel; 0: the largest value (at least 1)
};

struct ProfilePlotConfig {
  int width_px = 1200;        ///< image width [px], >= 800
  int panel_height_px = 130;  ///< height of one label's plot area [px], >= 40
};

/// Where DrawProfile puts things: one Axes per series (data x = frame x,
/// y = value from 0 to the panels' top), the legend's box and the image size.
/// Frame i covers the columns from halfway to its neighbours' x.
struct ProfileLayout {
  cv::Size size_px;
  std::vector<Axes> panels;
  cv::Rect legend_px;
};

/// Throws UsageError naming the field (width_px < 800, panel_height_px < 40).
void Validate(const ProfilePlotConfig& config);

ProfileLayout LayoutProfile(const ProfileData& data, const ProfilePlotConfig& config);

/// The picture. Without series or frames it still has its title and the
/// note "no labels" / "no frames". Throws Error when a series' length differs
/// from frames_x.
cv::Mat DrawProfile(const ProfileData& data, const ProfilePlotConfig& config = {});

/// DrawProfile written atomically as a PNG.
void SaveProfilePng(const std::string& path, const ProfileData& data, const ProfilePlotConfig& config = {});

}  // namespace semap

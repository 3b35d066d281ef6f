// Drawing helpers shared by semap's pictures (profile.png, topdown.png, the
// grid's labels.png, semap render): label colours, data-to-pixel axes with
// 1-2-5 ticks, a legend of swatches and lines, titles and a metre scale bar.
// Images are 8-bit BGR (OpenCV order) on a white background; pixel row 0 is
// the top of the picture.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace semap {

/// BGR colour of class index `label`: the palette of map.ply (PaletteColor).
cv::Scalar LabelColorBgr(int label);
/// Colour of points without a label.
cv::Scalar UnlabeledColorBgr();

/// A white 8-bit BGR image.
cv::Mat WhiteCanvas(cv::Size size_px);

/// The step of about `raw` of the form 1, 2 or 5 x 10^k (raw > 0).
double NiceStep(double raw);
/// Tick values: multiples of a NiceStep inside [lo, hi], at most `max_ticks`
/// of them (at least 2 when lo < hi). lo == hi gives {lo}.
std::vector<double> NiceTicks(double lo, double hi, int max_ticks);
/// A tick value as text with the decimals its step needs ("0.5", "20").
std::string TickText(double value, double step);

/// A linear map from data (x right, y up) to the pixels of `area_px`.
struct Axes {
  cv::Rect area_px;                 ///< plot area; data y_max is its top row
  double x_min = 0.0, x_max = 1.0;  ///< data range across the area
  double y_min = 0.0, y_max = 1.0;  ///< data range up the area
  double X(double x) const;         ///< pixel column of data x (fractional)
  double Y(double y) const;         ///< pixel row of data y (fractional)
};

/// Frame, ticks with their values and the axis names around `axes`.
void DrawAxes(cv::Mat& image, const Axes& axes, const std::string& x_name, const std::string& y_name,
              int max_x_ticks, int max_y_ticks);

/// A horizontal dashed line across the area at data y.
void DrawDashedLevel(cv::Mat& image, const Axes& axes, double y, const cv::Scalar& color_bgr, int thickness_px);

/// How a legend row shows its colour.
enum class LegendMark { kSwatch, kLine, kDashedLine, kOutline };

struct LegendEntry {
  std::string text;
  cv::Scalar color_bgr;
  LegendMark mark = LegendMark::kSwatch;
};

/// Pixel size of the legend box of `entries` (0 x 0 when empty).
cv::Size LegendSize(const std::vector<LegendEntry>& entries);
/// The legend box (framed, one row per entry) with its top-left at `top_left_px`.
void DrawLegend(cv::Mat& image, const std::vector<LegendEntry>& entries, cv::Point top_left_px);

/// `text` centred horizontally at `baseline_y_px`, larger than tick text.
void DrawTitle(cv::Mat& image, const std::string& text, int baseline_y_px);
/// Height of a title line [px], baseline included.
int TitleHeight();

/// A scale bar of a 1-2-5 length in metres no longer than `max_length_px`,
/// its left end at `left_px` (the bar's bottom row), labelled "0.5 m".
/// Returns the bar's length [px] (0 when even 1 mm is longer).
int DrawScaleBar(cv::Mat& image, double px_per_m, cv::Point left_px, int max_length_px);


}  // namespace semap

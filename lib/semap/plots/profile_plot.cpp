#include "semap/plots/profile_plot.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"
#include "semap/io/image_file.hpp"

namespace semap {
namespace {

// Margins [px]: y ticks and name on the left, x ticks and name below.
constexpr int kLeft = 84, kRight = 16, kBelow = 64, kGap = 16, kLegendGap = 16;

std::vector<LegendEntry> Legend(const ProfileData& data) {
  std::vector<LegendEntry> entries;
  for (const ProfileSeries& s : data.series) entries.push_back({s.name, LabelColorBgr(s.color_index)});
  const cv::Scalar level_colors[] = {cv::Scalar(0, 0, 0), cv::Scalar(110, 110, 110)};
  for (size_t k = 0; k < data.levels.size(); ++k) {
    entries.push_back({data.levels[k].name, level_colors[std::min<size_t>(k, 1)], LegendMark::kDashedLine});
  }
  const bool shaded = std::any_of(data.series.begin(), data.series.end(), [](const ProfileSeries& s) {
    return std::find(s.open.begin(), s.open.end(), true) != s.open.end();
  });
  if (shaded) entries.push_back({"cycle open (shaded)", cv::Scalar(215, 215, 215)});
  return entries;
}

/// Light tint of a label colour for its open cycles.
cv::Scalar Tint(const cv::Scalar& c) {
  constexpr double kStrength = 0.3;
  return cv::Scalar(255 - (255 - c[0]) * kStrength, 255 - (255 - c[1]) * kStrength, 255 - (255 - c[2]) * kStrength);
}

/// Half-open column range [begin, end) of frame i.
std::pair<int, int> FrameColumns(const Axes& axes, const std::vector<double>& x, size_t i) {
  const double lo = i > 0 ? (x[i - 1] + x[i]) / 2 : axes.x_min;
  const double hi = i + 1 < x.size() ? (x[i] + x[i + 1]) / 2 : axes.x_max;
  return {cvRound(axes.X(lo)), std::max(cvRound(axes.X(lo)) + 1, cvRound(axes.X(hi)))};
}

}  // namespace

void Validate(const ProfilePlotConfig& config) {
  if (config.width_px < 800) throw UsageError("width_px", "must be >= 800");
  if (config.panel_height_px < 40) throw UsageError("panel_height_px", "must be >= 40");
}

ProfileLayout LayoutProfile(const ProfileData& data, const ProfilePlotConfig& config) {
  Validate(config);
  ProfileLayout layout;
  const cv::Size legend = LegendSize(Legend(data));
  const int top = TitleHeight() + 8;
  const int panels = static_cast<int>(data.series.size());
  const int plot_w =
      std::max(200, config.width_px - kLeft - kRight - (legend.width > 0 ? legend.width + kLegendGap : 0));
  const int stack_h = std::max(panels * config.panel_height_px + std::max(0, panels - 1) * kGap, config.panel_height_px);
  layout.size_px = {config.width_px, std::max(top + stack_h + kBelow, top + legend.height + 8)};
  layout.legend_px = cv::Rect(cv::Point(kLeft + plot_w + kLegendGap, top), legend);

  const std::vector<double>& x = data.frames_x;
  double x_min = 0, x_max = 1;
  if (!x.empty()) {
    const double first_gap = x.size() > 1 ? x[1] - x[0] : 1.0, last_gap = x.size() > 1 ? x.back() - x[x.size() - 2] : 1.0;
    x_min = x.front() - first_gap / 2;
    x_max = x.back() + last_gap / 2;
  }
  double y_max = data.y_max;
  if (!(y_max > 0)) {
    y_max = 1.0;
    for (const ProfileSeries& s : data.series)
      for (double v : s.values) y_max = std::max(y_max, v);
  }
  for (int i = 0; i < panels; ++i) {
    Axes axes;
    axes.area_px = cv::Rect(kLeft, top + i * (config.panel_height_px + kGap), plot_w, config.panel_height_px);
    axes.x_min = x_min, axes.x_max = x_max, axes.y_min = 0.0, axes.y_max = y_max;
    layout.panels.push_back(axes);
  }
  return layout;
}

cv::Mat DrawProfile(const ProfileData& data, const ProfilePlotConfig& config) {
  const std::vector<double>& x = data.frames_x;
  for (const ProfileSeries& s : data.series) {
    if (s.values.size() != x.size() || (!s.open.empty() && s.open.size() != x.size())) {
      throw Error("profile of '" + s.name + "': " + std::to_string(s.values.size()) + " values for " +
                  std::to_string(x.size()) + " frames");
    }
  }
  const ProfileLayout layout = LayoutProfile(data, config);
  cv::Mat image = WhiteCanvas(layout.size_px);
  DrawTitle(image, data.title, TitleHeight() - 4);
  if (data.series.empty() || x.empty()) {
    const std::string note = data.series.empty() ? "no labels" : "no frames";
    cv::putText(image, note, {84, TitleHeight() + 60}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  const cv::Scalar level_colors[] = {cv::Scalar(0, 0, 0), cv::Scalar(110, 110, 110)};
  for (size_t i = 0; i < data.series.size() && !x.empty(); ++i) {
    const ProfileSeries& s = data.series[i];
    const Axes& axes = layout.panels[i];
    const cv::Scalar color = LabelColorBgr(s.color_index);
    // Open cycles first, under everything else.
    const cv::Scalar tint = Tint(color);
    for (size_t f = 0; f < s.open.size(); ++f) {
      if (!s.open[f]) continue;
      const auto [begin, end] = FrameColumns(axes, x, f);
      cv::rectangle(image, cv::Rect(begin, axes.area_px.y, end - begin, axes.area_px.height), tint, cv::FILLED);
    }
    const bool last = i + 1 == data.series.size();
    DrawAxes(image, axes, last ? "frame" : "", data.value_name, last ? 12 : 0, 3);
    for (size_t k = 0; k < data.levels.size(); ++k) {
      DrawDashedLevel(image, axes, data.levels[k].value, level_colors[std::min<size_t>(k, 1)], 1);
    }
    std::vector<cv::Point> line;
    line.reserve(x.size());
    for (size_t f = 0; f < x.size(); ++f) {
      const double v = std::clamp(s.values[f], axes.y_min, axes.y_max);
      line.emplace_back(cvRound(axes.X(x[f])), cvRound(axes.Y(v)));
    }
    if (line.size() == 1) line.push_back(line.front());
    cv::polylines(image, line, false, color, 2, cv::LINE_8);
    cv::putText(image, s.name, {axes.area_px.x + 6, axes.area_px.y + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  DrawLegend(image, Legend(data), layout.legend_px.tl());
  return image;
}

void SaveProfilePng(const std::string& path, const ProfileData& data, const ProfilePlotConfig& config) {
  WritePngAtomic(path, DrawProfile(data, config));
}

}  // namespace semap

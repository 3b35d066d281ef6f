#include "semap/plots/canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "semap/base/error.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/image_file.hpp"
#include "semap/io/palette.hpp"

namespace semap {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.45;
constexpr double kTitleScale = 0.65;
const cv::Scalar kInk(0, 0, 0);
const cv::Scalar kGridInk(225, 225, 225);

// Legend geometry [px].
constexpr int kLegendRow = 20, kLegendMark = 22, kLegendPad = 8;

cv::Size TextSize(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

void PutText(cv::Mat& image, const std::string& text, cv::Point org, double scale = kTextScale, int thickness = 1) {
  cv::putText(image, text, org, kFont, scale, kInk, thickness, cv::LINE_AA);
}

void DashedSegment(cv::Mat& image, cv::Point2d a, cv::Point2d b, const cv::Scalar& color, int thickness) {
  constexpr double kDash = 8, kGap = 5;
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  if (length <= 0) return;
  const cv::Point2d d = (b - a) / length;
  for (double s = 0; s < length; s += kDash + kGap) {
    const cv::Point2d p = a + d * s, q = a + d * std::min(length, s + kDash);
    cv::line(image, cv::Point(cvRound(p.x), cvRound(p.y)), cv::Point(cvRound(q.x), cvRound(q.y)), color, thickness);
  }
}

}  // namespace

cv::Scalar LabelColorBgr(int label) {
  const auto rgb = PaletteColor(label);
  return cv::Scalar(rgb[2], rgb[1], rgb[0]);
}

cv::Scalar UnlabeledColorBgr() { return cv::Scalar(170, 170, 170); }

cv::Mat WhiteCanvas(cv::Size size_px) { return cv::Mat(size_px, CV_8UC3, cv::Scalar(255, 255, 255)); }

double NiceStep(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * magnitude;
}

std::vector<double> NiceTicks(double lo, double hi, int max_ticks) {
  if (!(hi > lo)) return {lo};
  max_ticks = std::max(2, max_ticks);
  double step = NiceStep((hi - lo) / (max_ticks - 1));
  std::vector<double> ticks;
  for (;;) {
    ticks.clear();
    const double first = std::ceil(lo / step - 1e-9) * step;
    for (double t = first; t <= hi + step * 1e-9; t += step) ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    if (static_cast<int>(ticks.size()) <= max_ticks) break;
    step = NiceStep(step * 1.5);
  }
  if (ticks.size() < 2) ticks = {lo, hi};  // a range narrower than its step: its ends
  return ticks;
}

std::string TickText(double value, double step) {
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

double Axes::X(double x) const {
  const double span = x_max - x_min;
  const double t = span > 0 ? (x - x_min) / span : 0.5;
  return area_px.x + t * (area_px.width - 1);
}

double Axes::Y(double y) const {
  const double span = y_max - y_min;
  const double t = span > 0 ? (y - y_min) / span : 0.5;
  return area_px.y + (1.0 - t) * (area_px.height - 1);
}

void DrawAxes(cv::Mat& image, const Axes& axes, const std::string& x_name, const std::string& y_name,
              int max_x_ticks, int max_y_ticks) {
  const cv::Rect& a = axes.area_px;
  constexpr int kTick = 5;
  if (max_x_ticks > 0) {
    const auto ticks = NiceTicks(axes.x_min, axes.x_max, max_x_ticks);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    for (double t : ticks) {
      const int x = cvRound(axes.X(t));
      cv::line(image, {x, a.y + a.height - 1}, {x, a.y + a.height - 1 + kTick}, kInk, 1);
      const std::string text = TickText(t, step);
      const cv::Size s = TextSize(text, kTextScale);
      PutText(image, text, {x - s.width / 2, a.y + a.height + kTick + s.height + 3});
    }
  }
  if (max_y_ticks > 0) {
    const auto ticks = NiceTicks(axes.y_min, axes.y_max, max_y_ticks);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    for (double t : ticks) {
      const int y = cvRound(axes.Y(t));
      cv::line(image, {a.x + 1, y}, {a.x + a.width - 2, y}, kGridInk, 1);
      cv::line(image, {a.x - kTick, y}, {a.x, y}, kInk, 1);
      const std::string text = TickText(t, step);
      const cv::Size s = TextSize(text, kTextScale);
      PutText(image, text, {a.x - kTick - 4 - s.width, y + s.height / 2});
    }
  }
  cv::rectangle(image, a, kInk, 1);
  if (!x_name.empty()) {
    const cv::Size s = TextSize(x_name, kTextScale);
    PutText(image, x_name, {a.x + (a.width - s.width) / 2, a.y + a.height + kTick + 2 * s.height + 12});
  }
  if (!y_name.empty()) {
    // Vertical text: drawn horizontally, then rotated into place.
    const cv::Size s = TextSize(y_name, kTextScale);
    cv::Mat text = WhiteCanvas({s.width + 4, s.height + 6});
    PutText(text, y_name, {2, s.height + 1});
    cv::Mat rotated;
    cv::rotate(text, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = std::max(0, a.x - 58), y = a.y + (a.height - rotated.rows) / 2;
    const cv::Rect target(x, std::max(0, y), rotated.cols, rotated.rows);
    if ((target & cv::Rect(0, 0, image.cols, image.rows)) == target) {
      cv::Mat roi = image(target);
      cv::min(roi, rotated, roi);  // ink over the background
    }
  }
}

void DrawDashedLevel(cv::Mat& image, const Axes& axes, double y, const cv::Scalar& color_bgr, int thickness_px) {
  const double row = std::round(axes.Y(y));
  DashedSegment(image, {static_cast<double>(axes.area_px.x + 1), row},
                {static_cast<double>(axes.area_px.x + axes.area_px.width - 2), row}, color_bgr, thickness_px);
}

cv::Size LegendSize(const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return {0, 0};
  int text_w = 0;
  for (const LegendEntry& e : entries) text_w = std::max(text_w, TextSize(e.text, kTextScale).width);
  return {2 * kLegendPad + kLegendMark + 6 + text_w, 2 * kLegendPad + static_cast<int>(entries.size()) * kLegendRow};
}

void DrawLegend(cv::Mat& image, const std::vector<LegendEntry>& entries, cv::Point top_left_px) {
  if (entries.empty()) return;
  const cv::Rect box(top_left_px, LegendSize(entries));
  cv::rectangle(image, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, box, cv::Scalar(120, 120, 120), 1);
  for (size_t k = 0; k < entries.size(); ++k) {
    const LegendEntry& e = entries[k];
    const int x0 = box.x + kLegendPad, y0 = box.y + kLegendPad + static_cast<int>(k) * kLegendRow;
    const int mid = y0 + kLegendRow / 2;
    switch (e.mark) {
      case LegendMark::kSwatch:
        cv::rectangle(image, cv::Rect(x0 + 4, mid - 6, 13, 13), e.color_bgr, cv::FILLED);
        break;
      case LegendMark::kLine:
        cv::line(image, {x0, mid}, {x0 + kLegendMark, mid}, e.color_bgr, 2);
        break;
      case LegendMark::kDashedLine:
        DashedSegment(image, {static_cast<double>(x0), static_cast<double>(mid)},
                      {static_cast<double>(x0 + kLegendMark), static_cast<double>(mid)}, e.color_bgr, 2);
        break;
      case LegendMark::kOutline:
        cv::rectangle(image, cv::Rect(x0 + 3, mid - 6, 15, 13), e.color_bgr, 2);
        break;
    }
    PutText(image, e.text, {x0 + kLegendMark + 6, mid + 5});
  }
}

int TitleHeight() { return TextSize("Ag", kTitleScale).height + 16; }

void DrawTitle(cv::Mat& image, const std::string& text, int baseline_y_px) {
  const cv::Size s = TextSize(text, kTitleScale);
  PutText(image, text, {std::max(4, (image.cols - s.width) / 2), baseline_y_px}, kTitleScale, 1);
}

int DrawScaleBar(cv::Mat& image, double px_per_m, cv::Point left_px, int max_length_px) {
  if (!(px_per_m > 0) || max_length_px <= 0) return 0;
  double length_m = NiceStep(max_length_px / px_per_m);
  if (length_m * px_per_m > max_length_px) length_m = NiceStep(length_m / 2.5);
  while (length_m * px_per_m > max_length_px && length_m > 1e-3) length_m /= 2;
  const int length_px = cvRound(length_m * px_per_m);
  if (length_px > max_length_px || length_px < 1) return 0;
  const cv::Point right = left_px + cv::Point(length_px, 0);
  cv::rectangle(image, cv::Rect(left_px.x, left_px.y - 4, length_px, 5), kInk, cv::FILLED);
  cv::line(image, left_px + cv::Point(0, -10), left_px + cv::Point(0, 0), kInk, 1);
  cv::line(image, right + cv::Point(0, -10), right, kInk, 1);
  char buf[32];
  if (length_m >= 1) {
    std::snprintf(buf, sizeof buf, "%g m", length_m);
  } else {
    std::snprintf(buf, sizeof buf, "%g cm", length_m * 100);
  }
  PutText(image, buf, left_px + cv::Point(length_px + 8, 0));
  return length_px;
}

}  // namespace semap

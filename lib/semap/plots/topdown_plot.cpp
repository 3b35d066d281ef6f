#include "semap/plots/topdown_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"
#include "semap/base/parallel_for.hpp"
#include "semap/io/image_file.hpp"
#include "semap/plots/canvas.hpp"

namespace semap {
namespace {

constexpr int kMargin = 16, kBelow = 44, kLegendGap = 16;
const cv::Scalar kPathInk(0, 0, 0);

/// (right, forward) coordinates of a world point [m].
Eigen::Vector2d Plane(const ViewAxes& axes, const Eigen::Vector3f& p_W) {
  return {axes.right_W.dot(p_W), axes.forward_W.dot(p_W)};
}

std::vector<LegendEntry> Legend(const TopdownData& data) {
  std::vector<char> seen;  // by label
  bool unlabeled = false;
  for (int l : data.labels) {
    if (l < 0) {
      unlabeled = true;
    } else {
      if (static_cast<size_t>(l) >= seen.size()) seen.resize(static_cast<size_t>(l) + 1, 0);
      seen[static_cast<size_t>(l)] = 1;
    }
  }
  std::vector<LegendEntry> entries;
  for (int l = 0; l < static_cast<int>(seen.size()); ++l) {
    if (!seen[static_cast<size_t>(l)]) continue;
    const std::string name = l < static_cast<int>(data.label_names.size()) ? data.label_names[l] : std::to_string(l);
    entries.push_back({name, LabelColorBgr(l)});
  }
  if (unlabeled) entries.push_back({"unlabeled", UnlabeledColorBgr()});
  if (!data.trajectory_W.empty()) entries.push_back({"camera path", kPathInk, LegendMark::kLine});
  if (!data.boxes.empty()) entries.push_back({"object box (id)", cv::Scalar(80, 80, 80), LegendMark::kOutline});
  return entries;
}

/// The 8 corners of a box.
std::array<Eigen::Vector3f, 8> Corners(const ObjectBox2D& box) {
  std::array<Eigen::Vector3f, 8> c;
  for (int k = 0; k < 8; ++k) {
    c[k] = {(k & 1) ? box.max_W.x() : box.min_W.x(), (k & 2) ? box.max_W.y() : box.min_W.y(),
            (k & 4) ? box.max_W.z() : box.min_W.z()};
  }
  return c;
}

/// The highest point whose pixel is in a cell (of equal ones the first):
/// index into the points, or kNone.
struct HighestPoints {
  static constexpr uint32_t kNone = UINT32_MAX;
  int width = 0, height = 0;
  std::vector<float> h;
  std::vector<uint32_t> index;

  HighestPoints(int w, int hgt) { Reset(w, hgt); }
  /// Empty cells of a w x hgt grid (the memory held is reused).
  void Reset(int w, int hgt) {
    width = w, height = hgt;
    h.assign(static_cast<size_t>(w) * hgt, -std::numeric_limits<float>::infinity());
    index.assign(static_cast<size_t>(w) * hgt, kNone);
  }
  /// Cell `to` takes what cell `from` of `other` holds when that is higher,
  /// or as high and earlier: a total order, so the passes may come in any order.
  void Take(size_t to, const HighestPoints& other, size_t from) {
    if (other.h[from] > h[to] || (other.h[from] == h[to] && other.index[from] < index[to])) {
      h[to] = other.h[from];
      index[to] = other.index[from];
    }
  }
};

/// Paints each pixel of `map` (the map area) in the colour of the highest
/// point within r pixels of it, as painting every point's square in turn
/// over a height buffer would, in O(points + pixels x r): each point goes
/// into its own pixel, then a maximum over the square in two passes (rows,
/// then columns).
void PaintHighest(const TopdownData& data, const TopdownLayout& layout, int r, int threads, cv::Mat map) {
  const cv::Rect& area = layout.map_px;
  // Pixels of the points, with an r-pixel border around the area: a point
  // just outside still covers pixels inside.
  const int w = area.width + 2 * r, hgt = area.height + 2 * r;
  // ToPixel() in scalars (the same arithmetic, kept in registers). Each
  // thread takes a contiguous part of the points into a grid of its own;
  // the grids then merge by the same order (Take), so the picture does not
  // depend on the threads.
  const Eigen::Vector3f& right = layout.axes.right_W;
  const Eigen::Vector3f& forward = layout.axes.forward_W;
  const double x0 = layout.map_px.x, y0 = layout.map_px.y + layout.map_px.height, ppm = layout.px_per_m;
  const double min_x = layout.min_m.x(), min_y = layout.min_m.y();
  std::vector<HighestPoints> parts(static_cast<size_t>(threads), HighestPoints(0, 0));
  ParallelFor(threads, data.points_W.size(), [&](int part, size_t begin, size_t end) {
    HighestPoints& own = parts[static_cast<size_t>(part)];
    own.Reset(w, hgt);
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f& p = data.points_W[i];
      const double px = x0 + (static_cast<double>(right.dot(p)) - min_x) * ppm;
      const double py = y0 - (static_cast<double>(forward.dot(p)) - min_y) * ppm;
      const int u = static_cast<int>(std::floor(px)) - area.x + r, v = static_cast<int>(std::floor(py)) - area.y + r;
      if (u < 0 || v < 0 || u >= w || v >= hgt) continue;
      const float h = layout.axes.up_W.dot(data.points_W[i]);
      const size_t cell = static_cast<size_t>(v) * w + u;
      if (h > own.h[cell]) own.h[cell] = h, own.index[cell] = static_cast<uint32_t>(i);
    }
  });
  HighestPoints& own = parts[0];  // part 0 always runs
  for (size_t t = 1; t < parts.size(); ++t) {
    if (parts[t].h.empty()) continue;
    for (size_t cell = 0; cell < own.h.size(); ++cell) own.Take(cell, parts[t], cell);
  }
  HighestPoints rows(area.width, hgt);  // over [x - r, x + r] of each row
  for (int v = 0; v < hgt; ++v) {
    for (int x = 0; x < area.width; ++x) {
      for (int u = x; u <= x + 2 * r; ++u) rows.Take(static_cast<size_t>(v) * area.width + x, own, static_cast<size_t>(v) * w + u);
    }
  }
  HighestPoints& square = own;  // ... and [y - r, y + r], in the memory of the points' grid
  square.Reset(area.width, area.height);
  for (int y = 0; y < area.height; ++y) {
    for (int x = 0; x < area.width; ++x) {
      for (int v = y; v <= y + 2 * r; ++v) square.Take(static_cast<size_t>(y) * area.width + x, rows, static_cast<size_t>(v) * area.width + x);
    }
  }
  std::vector<cv::Vec3b> colors;  // per label, then unlabeled
  for (int l = 0; l < static_cast<int>(data.label_names.size()); ++l) {
    const cv::Scalar c = LabelColorBgr(l);
    colors.emplace_back(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
  }
  const cv::Scalar unlabeled = UnlabeledColorBgr();
  const auto color_of = [&](int label) {
    if (label >= 0 && label < static_cast<int>(colors.size())) return colors[label];
    const cv::Scalar c = label >= 0 ? LabelColorBgr(label) : unlabeled;
    return cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
  };
  for (int y = 0; y < area.height; ++y) {
    cv::Vec3b* row = map.ptr<cv::Vec3b>(y);
    for (int x = 0; x < area.width; ++x) {
      const uint32_t i = square.index[static_cast<size_t>(y) * area.width + x];
      if (i != HighestPoints::kNone) row[x] = color_of(data.labels[i]);
    }
  }
}

}  // namespace

void Validate(const TopdownConfig& config) {
  if (config.long_side_px < 800) throw UsageError("long_side_px", "must be >= 800");
  if (config.point_radius_px < 0 || config.point_radius_px > 10) {
    throw UsageError("point_radius_px", "must be in [0, 10]");
  }
  if (config.threads < 1) throw UsageError("threads", "must be >= 1");
}

cv::Point2d TopdownLayout::ToPixel(const Eigen::Vector3f& p_W) const {
  const Eigen::Vector2d q = Plane(axes, p_W) - min_m;
  return {map_px.x + q.x() * px_per_m, map_px.y + map_px.height - q.y() * px_per_m};
}

TopdownLayout LayoutTopdown(const TopdownData& data, const TopdownConfig& config) {
  Validate(config);
  TopdownLayout layout;
  layout.axes = ViewAxesOf(data.up);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  auto extend = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector2d q = Plane(layout.axes, p);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  };
  // The points' extent in scalars (the same arithmetic as extend, in
  // registers), over contiguous parts of the points.
  std::vector<Eigen::Vector4d> part_box(static_cast<size_t>(config.threads), {lo.x(), lo.y(), hi.x(), hi.y()});
  ParallelFor(config.threads, data.points_W.size(), [&](int part, size_t begin, size_t end) {
    Eigen::Vector4d& box = part_box[static_cast<size_t>(part)];
    double lo_x = box[0], lo_y = box[1], hi_x = box[2], hi_y = box[3];
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f& p = data.points_W[i];
      const double x = layout.axes.right_W.dot(p), y = layout.axes.forward_W.dot(p);
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
      lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
    box = {lo_x, lo_y, hi_x, hi_y};
  });
  for (const Eigen::Vector4d& box : part_box) {
    lo = lo.cwiseMin(box.head<2>());
    hi = hi.cwiseMax(box.tail<2>());
  }
  for (const auto& p : data.trajectory_W) extend(p);
  for (const auto& b : data.boxes)
    for (const auto& c : Corners(b)) extend(c);
  if (!(lo.x() <= hi.x())) lo = hi = Eigen::Vector2d::Zero();
  // 5 % margin, at least 1 m across.
  Eigen::Vector2d span = (hi - lo) * 1.1;
  span = span.cwiseMax(Eigen::Vector2d::Constant(1.0));
  const Eigen::Vector2d centre = (lo + hi) / 2;
  layout.min_m = centre - span / 2;

  const cv::Size legend = LegendSize(Legend(data));
  const int top = TitleHeight() + 4;
  const int side = legend.width > 0 ? legend.width + kLegendGap : 0;
  const int long_px = config.long_side_px;
  // The scale that fits both sides: the binding one fills the long side.
  const int avail_w = long_px - 2 * kMargin - side, avail_h = long_px - top - kBelow;
  layout.px_per_m = std::min(avail_w / span.x(), avail_h / span.y());
  const int map_w = std::clamp(static_cast<int>(std::lround(span.x() * layout.px_per_m)), 1, avail_w);
  const int map_h = std::clamp(static_cast<int>(std::lround(span.y() * layout.px_per_m)), 1, avail_h);
  layout.map_px = cv::Rect(kMargin, top, map_w, map_h);
  const int width = std::max(layout.map_px.x + layout.map_px.width + kMargin + side, 360);
  const int height = std::max(top + layout.map_px.height + kBelow, top + legend.height + kMargin);
  layout.size_px = {width, height};
  layout.legend_px = cv::Rect(cv::Point(layout.map_px.x + layout.map_px.width + kLegendGap, top), legend);
  return layout;
}

cv::Mat DrawTopdown(const TopdownData& data, const TopdownConfig& config) {
  if (data.labels.size() != data.points_W.size()) {
    throw Error("top-down view: " + std::to_string(data.labels.size()) + " labels for " +
                std::to_string(data.points_W.size()) + " points");
  }
  const TopdownLayout layout = LayoutTopdown(data, config);
  cv::Mat image = WhiteCanvas(layout.size_px);
  DrawTitle(image, data.title, TitleHeight() - 4);
  const cv::Rect& area = layout.map_px;
  cv::rectangle(image, cv::Rect(area.x - 1, area.y - 1, area.width + 2, area.height + 2), cv::Scalar(200, 200, 200), 1);

  // Points: the highest one of each pixel wins (of equal ones the first), and
  // a point covers at least its voxel's square, (2r + 1)^2 pixels.
  const int r = std::max(config.point_radius_px, static_cast<int>(std::ceil(data.voxel_m * layout.px_per_m / 2 - 0.5)));
  PaintHighest(data, layout, r, config.threads, image(area));

  // Object boxes with their ids.
  for (const ObjectBox2D& box : data.boxes) {
    cv::Point2d lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& c : Corners(box)) {
      const cv::Point2d p = layout.ToPixel(c);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    const cv::Point a(cvRound(lo.x), cvRound(lo.y)), b(cvRound(hi.x), cvRound(hi.y));
    cv::rectangle(image, a - cv::Point(1, 1), b + cv::Point(1, 1), cv::Scalar(60, 60, 60), 1);
    cv::rectangle(image, a, b, LabelColorBgr(box.label), 2);
    const std::string id = "#" + std::to_string(box.id);
    int base = 0;
    const cv::Size s = cv::getTextSize(id, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
    const cv::Rect tag(a.x, std::max(0, a.y - s.height - 6), s.width + 6, s.height + 6);
    cv::rectangle(image, tag, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::putText(image, id, {tag.x + 3, tag.y + s.height + 2}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }

  // The camera trajectory.
  if (!data.trajectory_W.empty()) {
    std::vector<cv::Point> path;
    for (const auto& p : data.trajectory_W) {
      const cv::Point2d q = layout.ToPixel(p);
      path.emplace_back(cvRound(q.x), cvRound(q.y));
    }
    cv::polylines(image, path, false, kPathInk, 2, cv::LINE_8);
    cv::circle(image, path.front(), 6, kPathInk, 2, cv::LINE_AA);
    cv::circle(image, path.back(), 4, kPathInk, cv::FILLED, cv::LINE_AA);
  }

  DrawScaleBar(image, layout.px_per_m, {area.x + 8, area.y + area.height + 26}, std::max(40, area.width / 4));
  DrawLegend(image, Legend(data), layout.legend_px.tl());
  return image;
}

void SaveTopdownPng(const std::string& path, const TopdownData& data, const TopdownConfig& config) {
  WritePngAtomic(path, DrawTopdown(data, config));
}

}  // namespace semap

#include "semap/registration/color_registration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"

namespace semap {

void Validate(const ColorRegistrationConfig& c) {
  ColorRegistrationConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));
  if (c.max_offset_px > c.max_shift_px) {
    throw UsageError("--color-check-max-offset", "must not exceed --color-check-max-shift");
  }
}

SettingTable Settings(ColorRegistrationConfig& c) {
  return {
      Integer("color-check-max-shift", &c.max_shift_px, "px",
              "colour registration check: shifts searched in u and v at the analysis resolution", "[1, 64]"),
      Integer("color-check-downsample", &c.downsample, "px", "... input pixels per analysis pixel", "[1, 8]"),
      Real("color-check-depth-jump", &c.depth_jump_ratio, "",
           "... a depth edge is a jump between neighbours of more than this fraction of depth", "(0, 1)"),
      Integer("color-check-max-hole", &c.max_hole_px, "px",
              "... depths on both sides of up to this many invalid pixels still make a jump (analysis resolution)",
              "[0, 64]"),
      Integer("color-check-min-contour", &c.min_contour_px, "px",
              "... depth-edge pieces of fewer connected pixels are speckle and dropped (analysis resolution)",
              "[1, 1000]"),
      Integer("color-check-max-offset", &c.max_offset_px, "px",
              "... registered only if the best shift is within this of zero (analysis resolution)", "[0, 64]"),
      Real("color-check-min-peak-ratio", &c.min_peak_ratio, "",
           "... registered only if the score at zero shift is this many times the median score", ">= 1"),
      Integer("color-check-min-edge-pixels", &c.min_edge_pixels, "px",
              "... no verdict with fewer depth-edge pixels of either direction over all frames", ">= 1"),
  };
}

namespace {

void CheckPair(const cv::Mat& depth_m, const cv::Mat& color, size_t index) {
  const std::string frame = "colour registration check, frame " + std::to_string(index) + ": ";
  if (depth_m.size() != color.size()) {
    throw Error(frame + "depth is " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
                " but colour " + std::to_string(color.cols) + "x" + std::to_string(color.rows));
  }
  if (depth_m.empty()) return;
  if (depth_m.type() != CV_32FC1) throw Error(frame + "depth is not CV_32FC1 (metres)");
  if (color.type() != CV_8UC1 && color.type() != CV_8UC3) throw Error(frame + "colour is not CV_8UC1 or CV_8UC3");
}

/// Depth at the analysis resolution: the nearest valid depth of each block,
/// 0 if none. A block that a contour crosses takes the occluding surface, as
/// the edge rule below marks it, and the colour block there is the mixed one
/// where the gradient peaks: no half-pixel bias (a mean would also blur edges
/// into ramps).
cv::Mat AnalysisDepth(const cv::Mat& depth_m, int downsample) {
  cv::Mat out = cv::Mat::zeros(depth_m.rows / downsample, depth_m.cols / downsample, CV_32FC1);
  for (int v = 0; v < out.rows * downsample; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* o = out.ptr<float>(v / downsample);
    for (int u = 0; u < out.cols * downsample; ++u) {
      float& z = o[u / downsample];
      if (in[u] > 0 && (z == 0 || in[u] < z)) z = in[u];
    }
  }
  return out;
}

/// |dI/du| and |dI/dv| of the grey image at the analysis resolution (block
/// means), 3x3 Sobel, each divided by its mean over the image (1 = average
/// contrast; left empty when the image is flat).
struct Gradients {
  cv::Mat along_u, along_v;  ///< CV_32FC1, continuous
};

Gradients AnalysisGradients(const cv::Mat& color, int downsample) {
  const cv::Size size(color.cols / downsample, color.rows / downsample);
  const cv::Mat cropped = color(cv::Rect(0, 0, size.width * downsample, size.height * downsample));
  cv::Mat grey, small;
  if (cropped.channels() == 3) cv::cvtColor(cropped, grey, cv::COLOR_BGR2GRAY);
  else grey = cropped;
  if (downsample > 1) cv::resize(grey, small, size, 0, 0, cv::INTER_AREA);
  else small = grey;
  Gradients g;
  const auto derivative = [&small](int du, int dv) {
    cv::Mat d;
    cv::Sobel(small, d, CV_32F, du, dv, 3, 1, 0, cv::BORDER_REPLICATE);
    d = cv::abs(d);
    const double mean = cv::mean(d)[0];
    return mean > 0 ? cv::Mat(d / mean) : cv::Mat();
  };
  g.along_u = derivative(1, 0);
  g.along_v = derivative(0, 1);
  return g;
}

/// Marks the occluding side of each depth jump along a line (row or
/// column): consecutive valid pixels, with at most max_hole invalid ones
/// between them (the shadow a depth camera leaves beside a contour), whose
/// depths differ by more than `ratio` of the nearer one mark the nearer
/// pixel. The contour's colour edge lies there; the far side of a shadow is
/// no edge in colour.
class JumpMarker {
 public:
  JumpMarker(float ratio, int max_hole) : ratio_(ratio), max_hole_(max_hole) {}
  /// The line's state: its last valid pixel.
  struct Line {
    int index = -1;
    float z = 0.0f;
    uint8_t* mark = nullptr;
  };
  /// Next pixel (index, depth z, its mark) of the line.
  void Step(int index, float z, uint8_t* mark, Line& line) const {
    if (z <= 0) return;
    if (line.index >= 0 && index - line.index - 1 <= max_hole_ && std::abs(z - line.z) > ratio_ * std::min(z, line.z)) {
      *(z < line.z ? mark : line.mark) = 1;
    }
    line = {index, z, mark};
  }

 private:
  float ratio_;
  int max_hole_;
};

/// Row-major indices of the depth-edge pixels at least `margin` from the
/// border (so every shift scores the same pixels), by the direction they
/// fix: a jump between horizontal neighbours (a contour across the row)
/// places the image in u, one between vertical neighbours in v.
struct DepthEdges {
  std::vector<int> across_u, across_v;
};

DepthEdges FindDepthEdges(const cv::Mat& depth, const ColorRegistrationConfig& config, int margin) {
  cv::Mat jump_u = cv::Mat::zeros(depth.size(), CV_8UC1), jump_v = jump_u.clone();
  const JumpMarker marker(static_cast<float>(config.depth_jump_ratio), config.max_hole_px);
  std::vector<JumpMarker::Line> columns(depth.cols);  // columns are scanned row by row
  for (int v = 0; v < depth.rows; ++v) {
    const float* z = depth.ptr<float>(v);
    uint8_t* mark_u = jump_u.ptr<uint8_t>(v);
    uint8_t* mark_v = jump_v.ptr<uint8_t>(v);
    JumpMarker::Line row;
    for (int u = 0; u < depth.cols; ++u) {
      marker.Step(u, z[u], mark_u + u, row);
      marker.Step(v, z[u], mark_v + u, columns[u]);
    }
  }
  // Speckle (a lone wrong reading, common on shiny surfaces) makes tiny
  // closed contours; a surface contour is a longer connected piece.
  cv::Mat component, stats, centroids;
  cv::connectedComponentsWithStats(jump_u | jump_v, component, stats, centroids, 8, CV_32S);
  DepthEdges edges;
  for (int v = margin; v < depth.rows - margin; ++v) {
    const int* label = component.ptr<int>(v);
    const uint8_t* mark_u = jump_u.ptr<uint8_t>(v);
    const uint8_t* mark_v = jump_v.ptr<uint8_t>(v);
    for (int u = margin; u < depth.cols - margin; ++u) {
      if (label[u] == 0 || stats.at<int>(label[u], cv::CC_STAT_AREA) < config.min_contour_px) continue;
      if (mark_u[u]) edges.across_u.push_back(v * depth.cols + u);
      if (mark_v[u]) edges.across_v.push_back(v * depth.cols + u);
    }
  }
  return edges;
}

/// Sums over the frames, per direction, of the normalised gradient at the
/// edges moved by each shift, at [(dv + s) * (2s + 1) + du + s].
struct ScoreSums {
  std::vector<double> along_u, along_v;
  int edges_u = 0, edges_v = 0;
};

void Accumulate(const cv::Mat& gradient, const std::vector<int>& edges, int max_shift, std::vector<double>& sums) {
  const int side = 2 * max_shift + 1;
  const int cols = gradient.cols;
  const float* g = gradient.ptr<float>(0);
  std::vector<float> frame(sums.size(), 0.0f);
  for (int p : edges) {
    for (int dv = -max_shift; dv <= max_shift; ++dv) {
      const float* row = g + p + dv * cols - max_shift;
      float* out = frame.data() + (dv + max_shift) * side;
      for (int k = 0; k < side; ++k) out[k] += row[k];
    }
  }
  for (size_t i = 0; i < sums.size(); ++i) sums[i] += frame[i];
}

/// Adds one frame; false if it has no depth edge or a flat image.
bool AddFrame(const cv::Mat& depth_m, const cv::Mat& color, const ColorRegistrationConfig& config, ScoreSums& sums) {
  const Gradients gradients = AnalysisGradients(color, config.downsample);
  if (gradients.along_u.empty() || gradients.along_v.empty()) return false;
  const DepthEdges edges = FindDepthEdges(AnalysisDepth(depth_m, config.downsample), config, config.max_shift_px + 1);
  if (edges.across_u.empty() && edges.across_v.empty()) return false;
  Accumulate(gradients.along_u, edges.across_u, config.max_shift_px, sums.along_u);
  Accumulate(gradients.along_v, edges.across_v, config.max_shift_px, sums.along_v);
  sums.edges_u += static_cast<int>(edges.across_u.size());
  sums.edges_v += static_cast<int>(edges.across_v.size());
  return true;
}

std::string Fixed(double value, int digits = 2) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

/// Verdict and reason from the accumulated scores.
void Decide(const std::vector<double>& scores, const ColorRegistrationConfig& config, ColorRegistrationCheck& check) {
  const int s = config.max_shift_px, side = 2 * s + 1;
  const int zero = s * side + s;
  int best = static_cast<int>(std::max_element(scores.begin(), scores.end()) - scores.begin());
  if (scores[zero] >= scores[best]) best = zero;  // a tie is no evidence of a shift
  const int best_du = best % side - s, best_dv = best / side - s;
  std::vector<double> sorted = scores;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  check.median_score = sorted[sorted.size() / 2];
  check.score_at_zero = scores[zero];
  check.best_score = scores[best];
  check.best_shift_u_px = best_du * config.downsample;
  check.best_shift_v_px = best_dv * config.downsample;
  // A median of 0: no texture anywhere but at the contours (a clean render).
  const double peak_ratio = check.median_score > 0 ? check.score_at_zero / check.median_score
                            : check.score_at_zero > 0 ? std::numeric_limits<double>::infinity()
                                                      : 0.0;
  const bool near_zero = std::abs(best_du) <= config.max_offset_px && std::abs(best_dv) <= config.max_offset_px;
  const bool stands_out = peak_ratio >= config.min_peak_ratio;
  check.registered = near_zero && stands_out;
  const std::string ratio = Fixed(peak_ratio) + "x the median over shifts";
  if (!near_zero) {
    check.reason = "colour edges agree best with depth edges at shift (" + std::to_string(check.best_shift_u_px) +
                   ", " + std::to_string(check.best_shift_v_px) + ") px, not at zero (score " +
                   Fixed(check.best_score) + " there, " + Fixed(check.score_at_zero) + " at zero: " + ratio + ")";
  } else if (!stands_out) {
    check.reason = "colour edges do not stand out at depth edges (score " + Fixed(check.score_at_zero) +
                   " at zero shift: " + ratio + ", need " + Fixed(config.min_peak_ratio) + ")";
  } else {
    check.reason = "colour edges line up with depth edges at zero shift (score " + Fixed(check.score_at_zero) + ": " +
                   ratio + ")";
  }
}

}  // namespace

ColorRegistrationCheck CheckColorRegistration(const std::vector<cv::Mat>& depth_m, const std::vector<cv::Mat>& color,
                                              const ColorRegistrationConfig& config) {
  Validate(config);
  if (depth_m.size() != color.size()) {
    throw Error("colour registration check: " + std::to_string(depth_m.size()) + " depth images but " +
                std::to_string(color.size()) + " colour images");
  }
  for (size_t i = 0; i < depth_m.size(); ++i) CheckPair(depth_m[i], color[i], i);

  ColorRegistrationCheck check;
  if (depth_m.empty()) {
    check.reason = "colour registration not checked: no frames";
    return check;
  }
  const int side = 2 * config.max_shift_px + 1;
  ScoreSums sums{std::vector<double>(side * side, 0.0), std::vector<double>(side * side, 0.0)};
  for (size_t i = 0; i < depth_m.size(); ++i) {
    if (!depth_m[i].empty() && AddFrame(depth_m[i], color[i], config, sums)) check.frames_used += 1;
  }
  check.edge_pixels_u = sums.edges_u;
  check.edge_pixels_v = sums.edges_v;
  if (std::min(sums.edges_u, sums.edges_v) < config.min_edge_pixels) {
    check.reason = "colour registration not checked: " + std::to_string(sums.edges_u) + " + " +
                   std::to_string(sums.edges_v) + " depth-edge pixels (u, v) in " + std::to_string(check.frames_used) +
                   " frames, need " + std::to_string(config.min_edge_pixels) + " of each";
    return check;
  }
  // Each direction weighs the same, however many edges it has: a scene of
  // tall contours would otherwise leave the v shift to chance.
  std::vector<double> scores(side * side);
  for (int i = 0; i < side * side; ++i) {
    scores[i] = 0.5 * (sums.along_u[i] / sums.edges_u + sums.along_v[i] / sums.edges_v);
  }
  Decide(scores, config, check);
  return check;
}

}  // namespace semap

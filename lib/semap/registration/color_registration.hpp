// Is the colour image registered to the depth image (pixel (u, v) of both
// sees the same surface)? Depth contours are compared with the colour
// image's gradient under every integer shift: registered images agree best
// at zero shift, a second camera's (7-Scenes) elsewhere or nowhere.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "semap/base/settings.hpp"

namespace semap {

struct ColorRegistrationConfig {
  int max_shift_px = 12;  ///< shifts searched in u and v, at the analysis resolution [px]
  int downsample = 2;     ///< input pixels per analysis pixel in u and v (2: 640x480 -> 320x240) [px]
  /// A depth edge: consecutive valid pixels of a row or a column (analysis
  /// resolution) whose depths differ by more than this fraction of the
  /// nearer one; the nearer (occluding) pixel is the edge [-]
  double depth_jump_ratio = 0.05;
  /// ... with up to this many invalid pixels between them: the shadow a
  /// depth camera leaves beside a contour, or the gaps of depth reprojected
  /// into the colour camera [px, analysis resolution]
  int max_hole_px = 12;
  /// Connected (8-neighbour) depth-edge pieces of fewer pixels are dropped:
  /// speckle, lone wrong readings on shiny or dark surfaces [px, analysis resolution]
  int min_contour_px = 8;
  /// Registered only if the best shift is within this of zero in u and in v [px, analysis resolution]
  int max_offset_px = 1;
  /// Registered only if score_at_zero / median_score reaches this. Chance
  /// peaks (depth and colour of unrelated frames, 5 at a time) reach 1.75,
  /// registered recordings (ICL-NUIM, synthetic) start at 2.8 [-]
  double min_peak_ratio = 2.0;
  /// Fewer depth-edge pixels of either direction over all frames: no verdict (not registered) [px]
  int min_edge_pixels = 250;
};

/// Throws UsageError naming the flag of the first field out of bounds.
void Validate(const ColorRegistrationConfig& config);

/// The fields as settings ("color-check-max-shift", ...), with units and bounds.
SettingTable Settings(ColorRegistrationConfig& config);

/// The score of a shift (du, dv) compares depth pixel (u, v) with colour
/// pixel (u + du, v + dv): the mean |dI/du| of the grey image at the depth
/// edges between horizontal neighbours and the mean |dI/dv| at those between
/// vertical ones, averaged; each derivative is divided by its mean over the
/// image. 1 = depth edges see no more colour contrast than anywhere else.
struct ColorRegistrationCheck {
  bool registered = false;  ///< colour edges line up with depth edges at zero shift
  int best_shift_u_px = 0;  ///< shift of best agreement, input-image pixels (analysis shift x downsample) [px]
  int best_shift_v_px = 0;  ///< ... [px]
  double score_at_zero = 0;  ///< score of shift (0, 0) [-]
  double best_score = 0;     ///< score of the best shift [-]
  double median_score = 0;   ///< median score over the searched shifts: the level of chance agreement [-]
  int frames_used = 0;       ///< frames with depth edges and colour contrast
  int edge_pixels_u = 0;     ///< depth-edge pixels between horizontal neighbours (they fix du), all frames [px]
  int edge_pixels_v = 0;     ///< ... between vertical neighbours (they fix dv) [px]
  /// One line for the run summary, e.g. "colour edges agree best with depth
  /// edges at shift (8, -2) px, not at zero (...)"
  std::string reason;
};

/// depth_m: CV_32FC1 depth in metres (0 = invalid); color: CV_8UC1 grey or
/// CV_8UC3 BGR of the same size. Accumulates the scores of the given frames
/// (a handful, e.g. 5 spread over the start of a sequence); a pair of empty
/// images is skipped. Without frames, or with too few depth edges, the
/// result is not registered and the reason says why. Throws Error when the
/// lists' lengths, a pair's sizes or an image's type disagree, UsageError on
/// an invalid config. About 2 ms per 640x480 frame.
ColorRegistrationCheck CheckColorRegistration(const std::vector<cv::Mat>& depth_m, const std::vector<cv::Mat>& color,
                                              const ColorRegistrationConfig& config = {});

}  // namespace semap

// A recorded RGB-D sequence on disk. Layouts read:
//  - TUM RGB-D: rgb.txt, depth.txt ("timestamp relative/path"), optional
//    groundtruth.txt, camera.yaml; color and depth associated by nearest time.
//  - 7-Scenes: frame-XXXXXX.color.{png,jpg} / .depth.png / .pose.txt.
//  - Redwood/Open3D: color/, depth/ image folders and trajectory.log (blocks
//    "i i n" + 4x4 T_W_C; n is the 1-based frame number, as Open3D writes it).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/io/trajectory.hpp"

namespace semap {

/// One line of rgb.txt / depth.txt.
struct TimedPath {
  double timestamp = 0.0;  ///< [s]
  std::string path;        ///< absolute or relative to the sequence directory
  int line = 0;            ///< 1-based line in the list file (0 if none)
};

/// A color image associated with a depth image.
struct FrameEntry {
  double timestamp = 0.0;        ///< color time [s]; the frame's time
  double depth_timestamp = 0.0;  ///< [s]
  std::string color_path;        ///< full path
  std::string depth_path;        ///< full path
};

enum class SequenceLayout { kTum, kSevenScenes, kRedwood };

struct Sequence {
  std::string dir;
  SequenceLayout layout = SequenceLayout::kTum;
  Intrinsics intrinsics;
  std::string intrinsics_source;          ///< "camera.yaml", "given", "the ... default (no camera.yaml)", ...
  bool intrinsics_defaulted = false;      ///< a preset or the layout's default filled some of them
  std::vector<FrameEntry> frames;         ///< in time order
  std::optional<Trajectory> groundtruth;  ///< camera-to-world, if the layout has one
  int unmatched_color = 0;                ///< color images with no depth within max_dt
  std::vector<double> color_timestamps;   ///< times of all color images, matched or not [s]
};

struct SequenceOptions {
  double max_dt_s = 0.02;                 ///< color/depth association window [s]
  std::optional<Intrinsics> intrinsics;   ///< overrides camera.yaml when set
  std::string intrinsics_source = "given";  ///< what `intrinsics` came from, for the summary
};

/// Reads a "timestamp path" list (TUM rgb.txt/depth.txt). Throws InputError
/// with file and line on a malformed line; an empty list is an InputError.
std::vector<TimedPath> ReadTimedPathList(const std::string& path);

/// TUM associate.py: each color entry takes the nearest unused depth entry
/// within max_dt (greedy by smallest time difference). Result in color order.
/// Pairs are (color index, depth index).
std::vector<std::pair<int, int>> AssociateByTime(const std::vector<TimedPath>& color,
                                                 const std::vector<TimedPath>& depth,
                                                 double max_dt_s);

/// Detects the layout of `dir` and reads it. Throws InputError when the
/// directory or a list file is missing, malformed or yields no frame.
Sequence OpenSequence(const std::string& dir, const SequenceOptions& options = {});

const char* ToString(SequenceLayout layout);

}  // namespace semap

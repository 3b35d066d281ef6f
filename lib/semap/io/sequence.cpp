#include "semap/io/sequence.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

namespace fs = std::filesystem;

namespace {

bool IsBlank(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

std::string Join(const std::string& dir, const std::string& path) {
  return fs::path(path).is_absolute() ? path : (fs::path(dir) / path).string();
}

/// The intrinsics of a sequence and where they come from: the caller's,
/// camera.yaml, or the layout's default when there is no camera.yaml.
void ResolveIntrinsics(const std::string& dir, const SequenceOptions& options, const Intrinsics& layout_default,
                       const std::string& layout_name, Sequence& seq) {
  if (options.intrinsics) {
    Validate(*options.intrinsics);
    seq.intrinsics = *options.intrinsics;
    seq.intrinsics_source = options.intrinsics_source;
    return;
  }
  const std::string yaml = (fs::path(dir) / "camera.yaml").string();
  if (fs::exists(yaml)) {
    std::string filled;
    seq.intrinsics = LoadIntrinsics(yaml, &filled);
    seq.intrinsics_source = filled.empty() ? "camera.yaml" : "camera.yaml (" + filled + ")";
    seq.intrinsics_defaulted = !filled.empty();
    return;
  }
  seq.intrinsics = layout_default;
  seq.intrinsics_source = "the " + layout_name + " default (no camera.yaml)";
  seq.intrinsics_defaulted = true;
}

/// Reads a 4x4 camera-to-world matrix (7-Scenes .pose.txt, 4 lines of 4).
Eigen::Isometry3d ReadMatrix(std::istream& in, const std::string& path, int& line_no) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    std::string line;
    do {
      if (!std::getline(in, line)) throw InputError(path, line_no, "expected 4 rows of a 4x4 pose matrix");
      ++line_no;
    } while (IsBlank(line));
    std::istringstream words(line);
    for (int c = 0; c < 4; ++c) {
      if (!(words >> m(r, c)) || !std::isfinite(m(r, c))) {
        throw InputError(path, line_no, "expected 4 finite numbers of a pose matrix row");
      }
    }
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Re-orthonormalize: stored matrices carry rounding and KinectFusion drift.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) throw InputError(path, line_no, "pose matrix is not a rotation");
  T.linear() = R;
  T.translation() = m.block<3, 1>(0, 3);
  const std::string implausible = ImplausiblePosition(T.translation());
  if (!implausible.empty()) throw InputError(path, line_no, implausible);
  return T;
}

std::vector<fs::path> SortedFiles(const fs::path& dir, const std::regex& pattern) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), pattern)) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

constexpr double kSevenScenesRate = 30.0;  // Hz; the frames carry no timestamps

Sequence OpenSevenScenes(const std::string& dir, const SequenceOptions& options) {
  Sequence seq;
  seq.dir = dir;
  seq.layout = SequenceLayout::kSevenScenes;
  // 7-Scenes: Kinect v1 depth camera, depth in mm (65535 = no reading).
  ResolveIntrinsics(dir, options, Intrinsics{585, 585, 320, 240, 640, 480, 1000}, "7-Scenes layout", seq);
  const auto colors = SortedFiles(dir, std::regex(R"(frame-\d+\.color\.(png|jpg))"));
  Trajectory gt;
  for (const auto& color : colors) {
    const std::string name = color.filename().string();
    const std::string stem = name.substr(0, name.find(".color"));
    int index = 0;
    const std::string digits = stem.substr(6);
    if (std::from_chars(digits.data(), digits.data() + digits.size(), index).ec != std::errc()) {
      throw InputError(color.string(), "frame number " + Excerpt(digits) + " is out of range");
    }
    FrameEntry f;
    f.timestamp = f.depth_timestamp = index / kSevenScenesRate;
    f.color_path = color.string();
    f.depth_path = (fs::path(dir) / (stem + ".depth.png")).string();
    if (!fs::exists(f.depth_path)) {
      ++seq.unmatched_color;
      continue;
    }
    const std::string pose_path = (fs::path(dir) / (stem + ".pose.txt")).string();
    if (fs::exists(pose_path)) {
      std::ifstream in = OpenText(pose_path, "pose file");
      int line_no = 0;
      gt.push_back({f.timestamp, ReadMatrix(in, pose_path, line_no)});
    }
    seq.frames.push_back(f);
  }
  if (!gt.empty()) seq.groundtruth = gt;
  return seq;
}

constexpr double kRedwoodRate = 30.0;  // Hz

Sequence OpenRedwood(const std::string& dir, const SequenceOptions& options) {
  Sequence seq;
  seq.dir = dir;
  seq.layout = SequenceLayout::kRedwood;
  // Redwood / Open3D: PrimeSense defaults, depth in mm.
  ResolveIntrinsics(dir, options, Intrinsics{525, 525, 319.5, 239.5, 640, 480, 1000}, "Redwood layout", seq);
  const auto colors = SortedFiles(fs::path(dir) / "color", std::regex(R"(.*\.(png|jpg|jpeg))"));
  const auto depths = SortedFiles(fs::path(dir) / "depth", std::regex(R"(.*\.png)"));
  if (colors.size() != depths.size()) {
    throw InputError(dir, "color/ has " + std::to_string(colors.size()) + " images but depth/ has " +
                              std::to_string(depths.size()));
  }
  for (size_t i = 0; i < colors.size(); ++i) {
    FrameEntry f;
    f.timestamp = f.depth_timestamp = static_cast<double>(i) / kRedwoodRate;
    f.color_path = colors[i].string();
    f.depth_path = depths[i].string();
    seq.frames.push_back(f);
  }
  const std::string log = (fs::path(dir) / "trajectory.log").string();
  if (fs::exists(log)) {
    std::ifstream in = OpenText(log, "trajectory log");
    Trajectory gt;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (IsBlank(line)) continue;
      std::istringstream words(line);
      // Open3D writes block i as "i i i+1": the third number is the 1-based
      // frame number (the i+1-th image of color/).
      long a = 0, b = 0, frame = 0;
      if (!(words >> a >> b >> frame)) throw InputError(log, line_no, "expected 'id id frame' header line");
      const Eigen::Isometry3d T = ReadMatrix(in, log, line_no);
      if (frame < 1 || frame > static_cast<long>(seq.frames.size())) {
        throw InputError(log, line_no, "frame " + std::to_string(frame) + " is not in color/ (frames are 1 to " +
                                           std::to_string(seq.frames.size()) + ")");
      }
      gt.push_back({seq.frames[frame - 1].timestamp, T});
    }
    std::sort(gt.begin(), gt.end(), [](auto& x, auto& y) { return x.timestamp < y.timestamp; });
    if (!gt.empty()) seq.groundtruth = gt;
  }
  return seq;
}

Sequence OpenTum(const std::string& dir, const SequenceOptions& options) {
  Sequence seq;
  seq.dir = dir;
  seq.layout = SequenceLayout::kTum;
  ResolveIntrinsics(dir, options, Intrinsics{}, "'default' preset", seq);
  const std::string rgb_list = (fs::path(dir) / "rgb.txt").string();
  const std::string depth_list = (fs::path(dir) / "depth.txt").string();
  if (!fs::exists(depth_list)) throw InputError(depth_list, "missing (TUM layout needs rgb.txt and depth.txt)");
  const auto color = ReadTimedPathList(rgb_list);
  const auto depth = ReadTimedPathList(depth_list);
  const auto pairs = AssociateByTime(color, depth, options.max_dt_s);
  seq.unmatched_color = static_cast<int>(color.size() - pairs.size());
  for (const auto& c : color) seq.color_timestamps.push_back(c.timestamp);
  // Every listed image is checked now, so that a missing file, a link loop
  // or a FIFO is one message naming the list's line, before any work.
  auto checked = [](const std::string& list, const TimedPath& entry, const std::string& path, const char* what) {
    try {
      RequireRegularFile(path, what);
    } catch (const InputError& e) {
      throw InputError(list, entry.line, e.what());
    }
    return path;
  };
  for (const auto& [ci, di] : pairs) {
    FrameEntry f;
    f.timestamp = color[ci].timestamp;
    f.depth_timestamp = depth[di].timestamp;
    f.color_path = checked(rgb_list, color[ci], Join(dir, color[ci].path), "color image");
    f.depth_path = checked(depth_list, depth[di], Join(dir, depth[di].path), "depth image");
    seq.frames.push_back(f);
  }
  const std::string gt = (fs::path(dir) / "groundtruth.txt").string();
  if (fs::exists(gt)) seq.groundtruth = ReadTumTrajectory(gt);
  return seq;
}

}  // namespace

std::vector<TimedPath> ReadTimedPathList(const std::string& path) {
  std::ifstream in = OpenText(path, "list file");
  std::vector<TimedPath> entries;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (IsBlank(line)) continue;
    std::istringstream words(line);
    TimedPath e;
    e.line = line_no;
    if (!(words >> e.timestamp >> e.path)) throw InputError(path, line_no, "expected 'timestamp path'");
    if (!std::isfinite(e.timestamp)) throw InputError(path, line_no, "timestamp is not finite");
    if (!entries.empty() && e.timestamp <= entries.back().timestamp) {
      throw InputError(path, line_no, "timestamps must increase");
    }
    entries.push_back(e);
  }
  if (entries.empty()) throw InputError(path, "list has no entries (empty sequence)");
  return entries;
}

std::vector<std::pair<int, int>> AssociateByTime(const std::vector<TimedPath>& color,
                                                 const std::vector<TimedPath>& depth, double max_dt_s) {
  // As TUM's associate.py: all candidate pairs within max_dt, taken greedily
  // by increasing time difference, each entry used at most once.
  struct Candidate {
    double dt;
    int c, d;
  };
  std::vector<Candidate> candidates;
  size_t start = 0;
  for (size_t c = 0; c < color.size(); ++c) {
    const double t = color[c].timestamp;
    while (start < depth.size() && depth[start].timestamp < t - max_dt_s) ++start;
    for (size_t d = start; d < depth.size() && depth[d].timestamp <= t + max_dt_s; ++d) {
      candidates.push_back({std::abs(depth[d].timestamp - t), static_cast<int>(c), static_cast<int>(d)});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.dt < b.dt; });
  std::vector<char> color_used(color.size(), 0), depth_used(depth.size(), 0);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& cand : candidates) {
    if (color_used[cand.c] || depth_used[cand.d]) continue;
    color_used[cand.c] = depth_used[cand.d] = 1;
    pairs.emplace_back(cand.c, cand.d);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

Sequence OpenSequence(const std::string& dir, const SequenceOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "sequence directory does not exist");
  Sequence seq;
  if (fs::exists(fs::path(dir) / "rgb.txt")) {
    seq = OpenTum(dir, options);
  } else if (fs::is_directory(fs::path(dir) / "color") && fs::is_directory(fs::path(dir) / "depth")) {
    seq = OpenRedwood(dir, options);
  } else if (!SortedFiles(dir, std::regex(R"(frame-\d+\.color\.(png|jpg))")).empty()) {
    seq = OpenSevenScenes(dir, options);
  } else {
    throw InputError((fs::path(dir) / "rgb.txt").string(),
                     "missing: not a TUM (rgb.txt, depth.txt), 7-Scenes (frame-*.color.png) or "
                     "Redwood (color/, depth/) sequence");
  }
  if (seq.color_timestamps.empty()) {
    for (const auto& f : seq.frames) seq.color_timestamps.push_back(f.timestamp);
  }
  if (seq.frames.empty()) {
    throw InputError(dir, "no color frame has a depth frame within " + std::to_string(options.max_dt_s) +
                              " s (empty sequence)");
  }
  return seq;
}

const char* ToString(SequenceLayout layout) {
  switch (layout) {
    case SequenceLayout::kTum: return "tum";
    case SequenceLayout::kSevenScenes: return "7scenes";
    case SequenceLayout::kRedwood: return "redwood";
  }
  return "?";
}

}  // namespace semap

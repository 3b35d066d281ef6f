#include "semap/io/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

std::string ImplausiblePosition(const Eigen::Vector3d& t_W_C) {
  const double distance_m = t_W_C.norm();
  if (!(distance_m <= kMaxPoseDistanceM)) {
    char text[160];
    std::snprintf(text, sizeof text, "camera position is %.3g m from the origin; semap accepts at most %.0f m",
                  distance_m, kMaxPoseDistanceM);
    return text;
  }
  return "";
}

std::string PoseFromValues(const double (&v)[7], Eigen::Isometry3d& T_W_C) {
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  const double norm = q.norm();
  if (norm < 1e-6) return "quaternion has zero length";
  if (std::abs(norm - 1.0) > 1e-2) return "quaternion is not unit length (norm " + std::to_string(norm) + ")";
  const Eigen::Vector3d t_W_C(v[0], v[1], v[2]);
  if (std::string implausible = ImplausiblePosition(t_W_C); !implausible.empty()) return implausible;
  T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.linear() = q.normalized().toRotationMatrix();
  T_W_C.translation() = t_W_C;
  return "";
}

Trajectory ReadTumTrajectory(const std::string& path) {
  std::ifstream in = OpenText(path, "trajectory");
  Trajectory trajectory;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') {
      continue;
    }
    for (char& c : line) {
      if (c == ',') c = ' ';
    }
    std::istringstream words(line);
    double v[8];
    for (double& x : v) {
      if (!(words >> x)) {
        throw InputError(path, line_no, "expected 'timestamp tx ty tz qx qy qz qw'");
      }
      if (!std::isfinite(x)) throw InputError(path, line_no, "value is not finite");
    }
    std::string extra;
    if (words >> extra) throw InputError(path, line_no, "more than 8 values on the line");
    StampedPose pose;
    pose.timestamp = v[0];
    const double values[7] = {v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
    if (const std::string why = PoseFromValues(values, pose.T_W_C); !why.empty()) {
      throw InputError(path, line_no, why);
    }
    trajectory.push_back(pose);
  }
  std::stable_sort(trajectory.begin(), trajectory.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  for (size_t i = 1; i < trajectory.size(); ++i) {
    if (trajectory[i].timestamp == trajectory[i - 1].timestamp) {
      throw InputError(path, "timestamp " + std::to_string(trajectory[i].timestamp) + " appears twice");
    }
  }
  return trajectory;
}

void WriteTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw (camera to world)\n";
    char buf[256];
    for (const auto& p : trajectory) {
      const Eigen::Quaterniond q(p.T_W_C.rotation());
      const Eigen::Vector3d t = p.T_W_C.translation();
      std::snprintf(buf, sizeof buf, "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", p.timestamp,
                    t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
      out << buf;
    }
  });
}

std::optional<Eigen::Isometry3d> InterpolatePose(const Trajectory& trajectory, double t,
                                                 double max_gap_s) {
  if (trajectory.empty() || !std::isfinite(t)) return std::nullopt;
  if (t <= trajectory.front().timestamp) {
    if (trajectory.front().timestamp - t <= max_gap_s) return trajectory.front().T_W_C;
    return std::nullopt;
  }
  if (t >= trajectory.back().timestamp) {
    if (t - trajectory.back().timestamp <= max_gap_s) return trajectory.back().T_W_C;
    return std::nullopt;
  }
  const auto after = std::lower_bound(
      trajectory.begin(), trajectory.end(), t,
      [](const StampedPose& p, double time) { return p.timestamp < time; });
  const auto before = after - 1;
  if (after->timestamp == t) return after->T_W_C;
  const double a = (t - before->timestamp) / (after->timestamp - before->timestamp);
  const Eigen::Quaterniond q0(before->T_W_C.rotation()), q1(after->T_W_C.rotation());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q0.slerp(a, q1).toRotationMatrix();
  T.translation() = (1 - a) * before->T_W_C.translation() + a * after->T_W_C.translation();
  return T;
}

bool CamerasUpright(const Trajectory& trajectory, const Eigen::Vector3d& up_W) {
  if (trajectory.empty()) return true;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const StampedPose& p : trajectory) up -= p.T_W_C.linear().col(1);
  return up.normalized().dot(up_W) >= std::cos(30.0 * M_PI / 180.0);
}

}  // namespace semap

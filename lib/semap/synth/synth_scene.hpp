// A synthetic indoor world built in code: a box-shaped room (walls, floor,
// ceiling) holding labeled objects made of boxes and vertical cylinders, and
// the camera trajectories that film it. World frame W: z up, floor at z = 0,
// metres. Cameras follow the OpenCV/TUM convention (+z forward, +y down).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "semap/io/trajectory.hpp"

namespace semap {

enum class ShapeKind { kBox, kCylinder };

/// Surface pattern that modulates a shape's albedo (gives images texture).
enum class Pattern { kPlain, kChecker, kStripes, kPanels, kGrain };

/// One primitive. A box is centred at `center_W`, rotated by `yaw_rad` about
/// the world z axis, with half extents `half_m` in its own frame. A cylinder
/// has a vertical axis through `center_W`, radius half_m.x() and half height
/// half_m.z().
struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d half_m = Eigen::Vector3d::Constant(0.5);  ///< [m]
  double yaw_rad = 0.0;                                ///< about world z [rad]
  int object = -1;  ///< index into SynthScene::objects; -1 = room fixture (background)
  Eigen::Vector3f albedo_rgb = Eigen::Vector3f::Constant(0.7f);  ///< [0, 1]
  Pattern pattern = Pattern::kPlain;
  double pattern_m = 0.1;  ///< pattern period [m]
};

/// A labeled object instance (several shapes may belong to it).
struct SynthObject {
  std::string name;  ///< e.g. "desk 1"
  int label = 0;     ///< index into SynthScene::classes (never 0)
};

struct SynthScene {
  std::string name;
  Eigen::AlignedBox3d room_W;        ///< room interior [m]
  Eigen::Vector3f wall_rgb = {0.80f, 0.78f, 0.72f};
  Eigen::Vector3f floor_rgb = {0.55f, 0.45f, 0.35f};
  Eigen::Vector3f ceiling_rgb = {0.92f, 0.92f, 0.90f};
  std::vector<std::string> classes;  ///< classes[0] = "background", then object classes
  std::vector<SynthObject> objects;
  std::vector<Shape> shapes;
  Eigen::Vector3d spin_center_W = Eigen::Vector3d::Zero();  ///< where the camera turns [m]
  double start_yaw_rad = 0.0;  ///< initial viewing direction, from world x towards y [rad]
  double walk_scale = 1.0;     ///< the walk's loop is this much wider and slower (same speed), for big rooms
};

/// Names accepted by MakeScene: "office" (default) and "kitchen", one or
/// two instances per class; "open-office" and "classroom", several desks,
/// chairs, monitors, trash cans and bookcases each (for instance tests:
/// tune on one, hold the other out).
std::vector<std::string> SceneNames();

/// Builds a named scene. Throws UsageError("--scene") for an unknown name.
SynthScene MakeScene(const std::string& name);

/// The room with no objects (classes = {"background"}): analytic ground truth
/// for tests.
SynthScene MakeEmptyRoom(const Eigen::AlignedBox3d& room_W);

/// Names accepted by MakeTrajectory: "spin" (default) and "walk".
std::vector<std::string> TrajectoryNames();

/// Frames of a trajectory when none are requested: spin 63 (the paper's 360
/// degree turn), walk 300 (10 s at 30 Hz).
int DefaultFrames(const std::string& trajectory);

/// Camera poses T_W_C at `rate_hz` starting at `t0_s`.
///  - "spin": a 360 degree in-place turn about the vertical through
///    spin_center_W (1.3 m high) in `frames` steps, with a small hand-held
///    wobble (pitch about -5 degrees, roll and sway of a few degrees / cm).
///  - "walk": a smooth 6-DoF loop around the room centre (Lissajous path
///    1.8 x 1.2 m times scene.walk_scale, speed <= 0.45 m/s, turn rate <= 30
///    deg/s, small roll, looking about 12 degrees down so the floor stays in
///    view), so frame-to-frame ICP can track it.
/// Throws UsageError("--trajectory") for an unknown name, UsageError("--frames")
/// when frames < 1.
Trajectory MakeTrajectory(const SynthScene& scene, const std::string& kind, int frames,
                          double t0_s = 1000.0, double rate_hz = 30.0);

/// Camera-to-world pose of a camera at `position_W` looking along `yaw_rad`
/// (0 = world +x) tilted up by `pitch_rad` and rolled by `roll_rad`.
Eigen::Isometry3d LookPose(const Eigen::Vector3d& position_W, double yaw_rad, double pitch_rad = 0.0,
                           double roll_rad = 0.0);

}  // namespace semap

#include "semap/synth/synth_scene.hpp"

#include <cmath>

#include "semap/base/error.hpp"
#include "semap/synth/scene_parts.hpp"

namespace semap {

namespace scene_parts {

// Room fixtures give every wall geometric structure (baseboards, frames,
// radiators, columns) so point-to-plane ICP is never reduced to one plane.
void AddBaseboards(SceneBuilder& b, const Eigen::AlignedBox3d& r) {
  const Look skirting{{0.85f, 0.85f, 0.82f}, Pattern::kPlain, 0.1};
  const double t = 0.015, h = 0.08;
  const V lo = r.min(), hi = r.max();
  b.Box(-1, V(lo.x(), lo.y(), 0), V(hi.x(), lo.y() + t, h), skirting);
  b.Box(-1, V(lo.x(), hi.y() - t, 0), V(hi.x(), hi.y(), h), skirting);
  b.Box(-1, V(lo.x(), lo.y(), 0), V(lo.x() + t, hi.y(), h), skirting);
  b.Box(-1, V(hi.x() - t, lo.y(), 0), V(hi.x(), hi.y(), h), skirting);
}

/// A door leaf in the wall y = y_wall (facing +y when `facing` > 0), with a
/// frame (background) and a handle.
void AddDoorOnYWall(SceneBuilder& b, double x0, double width, double y_wall, double facing,
                    const Look& leaf) {
  const int door = b.Object("door");
  const double s = facing;
  const Look frame{{0.92f, 0.92f, 0.90f}, Pattern::kPlain, 0.1};
  b.Box(door, V(x0, y_wall, 0.0), V(x0 + width, y_wall + s * 0.04, 2.05), leaf);
  b.Box(door, V(x0 + width - 0.16, y_wall + s * 0.04, 1.0), V(x0 + width - 0.06, y_wall + s * 0.07, 1.03),
        kMetalGrey);
  b.Box(-1, V(x0 - 0.07, y_wall, 0.0), V(x0, y_wall + s * 0.06, 2.12), frame);
  b.Box(-1, V(x0 + width, y_wall, 0.0), V(x0 + width + 0.07, y_wall + s * 0.06, 2.12), frame);
  b.Box(-1, V(x0 - 0.07, y_wall, 2.05), V(x0 + width + 0.07, y_wall + s * 0.06, 2.12), frame);
}

/// A window on the wall x = x_wall: protruding frame, glass and sill.
void AddWindowOnXWall(SceneBuilder& b, double x_wall, double facing, double y0, double width,
                      double z0, double height) {
  const double s = facing;
  const Look glass{{0.45f, 0.60f, 0.75f}, Pattern::kPlain, 0.1};
  b.Box(-1, V(x_wall, y0, z0), V(x_wall + s * 0.01, y0 + width, z0 + height), glass);
  b.Box(-1, V(x_wall, y0 - 0.06, z0 - 0.06), V(x_wall + s * 0.05, y0, z0 + height + 0.06), kFrame);
  b.Box(-1, V(x_wall, y0 + width, z0 - 0.06), V(x_wall + s * 0.05, y0 + width + 0.06, z0 + height + 0.06),
        kFrame);
  b.Box(-1, V(x_wall, y0, z0 + height), V(x_wall + s * 0.05, y0 + width, z0 + height + 0.06), kFrame);
  b.Box(-1, V(x_wall, y0 - 0.1, z0 - 0.08), V(x_wall + s * 0.2, y0 + width + 0.1, z0 - 0.04), kFrame);
  b.Box(-1, V(x_wall, y0 + 0.1, 0.25), V(x_wall + s * 0.1, y0 + width - 0.1, 0.75),
        Look{{0.90f, 0.90f, 0.88f}, Pattern::kStripes, 0.05});
  b.Box(-1, V(x_wall, y0 + 0.5 * width - 0.02, z0), V(x_wall + s * 0.05, y0 + 0.5 * width + 0.02, z0 + height),
        kFrame);
}

void AddChair(SceneBuilder& b, const Placement& at) {
  const int chair = b.Object("chair");
  const Look fabric{{0.15f, 0.25f, 0.45f}, Pattern::kGrain, 0.02};
  b.Cylinder(chair, V(0, 0, 0.0), 0.30, 0.05, kBlack, at);
  b.Cylinder(chair, V(0, 0, 0.05), 0.03, 0.38, kMetalGrey, at);
  b.Box(chair, V(-0.24, -0.24, 0.43), V(0.24, 0.24, 0.50), fabric, at);
  b.Box(chair, V(-0.22, -0.27, 0.55), V(0.22, -0.22, 1.00), fabric, at);
  b.Box(chair, V(-0.02, -0.26, 0.45), V(0.02, -0.22, 0.56), kMetalGrey, at);
}

void AddBookcase(SceneBuilder& b, const Placement& at, double width, double depth, double height) {
  const int bookcase = b.Object("bookcase");
  const double t = 0.025;
  b.Box(bookcase, V(0, 0, 0), V(t, depth, height), kWood, at);
  b.Box(bookcase, V(width - t, 0, 0), V(width, depth, height), kWood, at);
  b.Box(bookcase, V(t, depth - 0.01, 0), V(width - t, depth, height), kDarkWood, at);
  const int shelves = 5;
  const Look colors[] = {{{0.6f, 0.1f, 0.1f}, Pattern::kStripes, 0.03},
                         {{0.1f, 0.4f, 0.2f}, Pattern::kStripes, 0.025},
                         {{0.8f, 0.7f, 0.3f}, Pattern::kStripes, 0.035},
                         {{0.2f, 0.3f, 0.6f}, Pattern::kStripes, 0.02}};
  for (int i = 0; i <= shelves; ++i) {
    const double z = i * (height - t) / shelves;
    b.Box(bookcase, V(t, 0, z), V(width - t, depth - 0.01, z + t), kWood, at);
    if (i == shelves) break;
    // A row of books that fills part of the shelf, set back by a varying amount.
    const double fill = 0.45 + 0.1 * (i % 3);
    const double books_h = 0.22 + 0.03 * (i % 2);
    b.Box(bookcase, V(t + 0.02, 0.04 + 0.02 * (i % 2), z + t), V(t + 0.02 + fill * width, depth - 0.02, z + t + books_h),
          colors[i % 4], at);
  }
}

namespace {

SynthScene MakeOffice() {
  const Eigen::AlignedBox3d room(V(0, 0, 0), V(6.0, 5.0, 2.8));
  SceneBuilder b("office", room);
  AddBaseboards(b, room);

  // South wall (y = 0): door, file cabinet, refrigerator.
  AddDoorOnYWall(b, 0.6, 0.9, 0.0, +1.0, Look{{0.62f, 0.45f, 0.28f}, Pattern::kGrain, 0.05});
  const int cabinet = b.Object("file cabinet");
  const Look steel{{0.50f, 0.52f, 0.55f}, Pattern::kPlain, 0.1};
  b.Box(cabinet, V(1.85, 0.0, 0.0), V(2.35, 0.62, 1.32), steel);
  for (int i = 0; i < 4; ++i) {
    const double z = 0.05 + i * 0.32;
    b.Box(cabinet, V(1.87, 0.62, z), V(2.33, 0.64, z + 0.29), Look{{0.58f, 0.60f, 0.63f}, Pattern::kPlain, 0.1});
    b.Box(cabinet, V(2.04, 0.64, z + 0.2), V(2.16, 0.67, z + 0.23), kBlack);
  }
  const int fridge = b.Object("refrigerator");
  b.Box(fridge, V(4.85, 0.02, 0.0), V(5.55, 0.72, 1.80), kWhite);
  b.Box(fridge, V(4.86, 0.72, 1.12), V(5.54, 0.74, 1.79), kWhite);
  b.Box(fridge, V(4.86, 0.72, 0.02), V(5.54, 0.74, 1.10), kWhite);
  b.Box(fridge, V(4.92, 0.74, 1.20), V(4.95, 0.78, 1.55), kMetalGrey);
  b.Box(fridge, V(4.92, 0.74, 0.70), V(4.95, 0.78, 1.05), kMetalGrey);

  // East wall (x = 6): table with a microwave, trash can, window.
  const int table = b.Object("table");
  b.Box(table, V(5.20, 1.30, 0.86), V(5.95, 2.50, 0.90), Look{{0.85f, 0.82f, 0.75f}, Pattern::kGrain, 0.08});
  for (double x : {5.25, 5.90}) {
    for (double y : {1.35, 2.45}) b.Cylinder(table, V(x, y, 0.0), 0.025, 0.86, kMetalGrey);
  }
  const int microwave = b.Object("microwave");
  b.Box(microwave, V(5.45, 1.50, 0.90), V(5.90, 2.02, 1.20), Look{{0.20f, 0.20f, 0.22f}, Pattern::kPlain, 0.1});
  b.Box(microwave, V(5.43, 1.53, 0.93), V(5.45, 1.86, 1.17), Look{{0.05f, 0.06f, 0.08f}, Pattern::kPanels, 0.01});
  b.Box(microwave, V(5.43, 1.89, 0.93), V(5.45, 1.99, 1.17), Look{{0.6f, 0.6f, 0.62f}, Pattern::kStripes, 0.02});
  const int trash = b.Object("trash can");
  b.Cylinder(trash, V(5.65, 3.0, 0.0), 0.18, 0.45, Look{{0.25f, 0.45f, 0.30f}, Pattern::kStripes, 0.05});
  AddWindowOnXWall(b, 6.0, -1.0, 2.9, 1.4, 1.0, 1.3);

  // North wall (y = 5): desk with monitor and chair, a column in the corner.
  const int desk = b.Object("desk");
  b.Box(desk, V(2.2, 4.2, 0.71), V(3.8, 4.95, 0.75), kWood);
  b.Box(desk, V(2.22, 4.22, 0.0), V(2.26, 4.93, 0.71), kWood);
  b.Box(desk, V(3.74, 4.22, 0.0), V(3.78, 4.93, 0.71), kWood);
  b.Box(desk, V(2.26, 4.90, 0.30), V(3.74, 4.93, 0.71), kDarkWood);
  b.Box(desk, V(3.30, 4.25, 0.45), V(3.74, 4.90, 0.71), kWood);
  const int monitor = b.Object("monitor");
  b.Box(monitor, V(2.68, 4.62, 0.87), V(3.32, 4.67, 1.25), kBlack);
  b.Box(monitor, V(2.70, 4.615, 0.89), V(3.30, 4.62, 1.23), Look{{0.15f, 0.25f, 0.40f}, Pattern::kPanels, 0.05});
  b.Cylinder(monitor, V(3.0, 4.70, 0.75), 0.03, 0.14, kBlack);
  b.Box(monitor, V(2.88, 4.60, 0.75), V(3.12, 4.80, 0.77), kBlack);
  const int keyboard_desk = desk;  // a keyboard is part of the desk surface
  b.Box(keyboard_desk, V(2.75, 4.30, 0.75), V(3.20, 4.46, 0.77), Look{{0.3f, 0.3f, 0.32f}, Pattern::kPanels, 0.02});
  AddChair(b, Placement{V(3.0, 4.0, 0.0), 12.0 * kDeg});
  b.Box(-1, V(5.6, 4.6, 0.0), V(6.0, 5.0, 2.8), Look{{0.78f, 0.76f, 0.70f}, Pattern::kPlain, 0.1});
  // Whiteboard above the desk.
  b.Box(-1, V(2.1, 4.98, 1.35), V(3.9, 5.0, 2.2), Look{{0.97f, 0.97f, 0.97f}, Pattern::kPanels, 0.45});

  // West wall (x = 0): bookcase and sofa.
  AddBookcase(b, Placement{V(0.35, 1.5, 0.0), 90.0 * kDeg}, 1.0, 0.35, 1.9);
  const int sofa = b.Object("sofa");
  const Look leather{{0.45f, 0.20f, 0.15f}, Pattern::kGrain, 0.03};
  b.Box(sofa, V(0.05, 3.2, 0.0), V(0.85, 4.8, 0.42), leather);
  b.Box(sofa, V(0.05, 3.2, 0.42), V(0.28, 4.8, 0.85), leather);
  b.Box(sofa, V(0.28, 3.2, 0.42), V(0.85, 3.38, 0.62), leather);
  b.Box(sofa, V(0.28, 4.62, 0.42), V(0.85, 4.8, 0.62), leather);
  b.Box(-1, V(0.0, 3.4, 1.2), V(0.03, 4.6, 1.9), Look{{0.3f, 0.5f, 0.6f}, Pattern::kChecker, 0.2});

  // Ceiling lights (background).
  for (double x : {1.8, 4.2}) {
    b.Box(-1, V(x - 0.3, 2.2, 2.77), V(x + 0.3, 2.8, 2.8), Look{{1.0f, 1.0f, 0.97f}, Pattern::kPanels, 0.1});
  }
  SynthScene scene = b.scene();
  scene.start_yaw_rad = -90.0 * kDeg;  // start facing the door / file cabinet wall
  return scene;
}

SynthScene MakeKitchen() {
  const Eigen::AlignedBox3d room(V(0, 0, 0), V(5.0, 4.0, 2.6));
  SceneBuilder b("kitchen", room);
  AddBaseboards(b, room);
  AddDoorOnYWall(b, 3.6, 0.85, 0.0, +1.0, Look{{0.85f, 0.85f, 0.80f}, Pattern::kPanels, 0.35});
  // Counter along the north wall with a microwave, fridge in the corner.
  const int counter = b.Object("table");
  b.Box(counter, V(0.8, 3.35, 0.0), V(3.4, 4.0, 0.86), Look{{0.75f, 0.72f, 0.65f}, Pattern::kPanels, 0.6});
  b.Box(counter, V(0.78, 3.33, 0.86), V(3.42, 4.0, 0.90), Look{{0.3f, 0.3f, 0.3f}, Pattern::kGrain, 0.02});
  // Upper cabinets (background) with gaps: their sides face along x.
  for (double x : {0.8, 1.7, 2.6}) {
    b.Box(-1, V(x, 3.62, 1.45), V(x + 0.8, 4.0, 2.15), Look{{0.80f, 0.76f, 0.66f}, Pattern::kPanels, 0.4});
  }
  b.Box(-1, V(3.5, 3.8, 0.9), V(3.9, 4.0, 1.9), Look{{0.4f, 0.3f, 0.25f}, Pattern::kStripes, 0.1});
  const int microwave = b.Object("microwave");
  b.Box(microwave, V(1.2, 3.50, 0.90), V(1.72, 3.95, 1.20), kWhite);
  b.Box(microwave, V(1.23, 3.48, 0.93), V(1.56, 3.50, 1.17), Look{{0.05f, 0.06f, 0.08f}, Pattern::kPanels, 0.01});
  const int fridge = b.Object("refrigerator");
  b.Box(fridge, V(4.2, 3.2, 0.0), V(4.95, 3.95, 1.85), Look{{0.7f, 0.72f, 0.74f}, Pattern::kPlain, 0.1});
  b.Box(fridge, V(4.22, 3.18, 0.02), V(4.93, 3.2, 1.83), Look{{0.75f, 0.77f, 0.79f}, Pattern::kPlain, 0.1});
  b.Box(fridge, V(4.30, 3.14, 0.9), V(4.33, 3.18, 1.5), kBlack);
  const int trash = b.Object("trash can");
  b.Cylinder(trash, V(3.7, 3.6, 0.0), 0.16, 0.5, kMetalGrey);
  // Dining table with two chairs in the west half.
  const int table = b.Object("table");
  b.Box(table, V(0.4, 1.1, 0.72), V(1.3, 2.3, 0.76), kWood);
  for (double x : {0.45, 1.25}) {
    for (double y : {1.15, 2.25}) b.Box(table, V(x - 0.025, y - 0.025, 0.0), V(x + 0.025, y + 0.025, 0.72), kWood);
  }
  AddChair(b, Placement{V(0.85, 0.75, 0.0), 0.0});
  AddChair(b, Placement{V(0.85, 2.65, 0.0), 180.0 * kDeg});
  // Office corner: desk, monitor, file cabinet on the east wall.
  const int desk = b.Object("desk");
  b.Box(desk, V(4.3, 0.8, 0.72), V(4.98, 2.0, 0.76), kWood);
  b.Box(desk, V(4.32, 0.82, 0.0), V(4.96, 0.86, 0.72), kWood);
  b.Box(desk, V(4.32, 1.94, 0.0), V(4.96, 1.98, 0.72), kWood);
  const int monitor = b.Object("monitor");
  b.Box(monitor, V(4.70, 1.1, 0.88), V(4.75, 1.7, 1.22), kBlack);
  b.Cylinder(monitor, V(4.78, 1.4, 0.76), 0.03, 0.13, kBlack);
  const int cabinet = b.Object("file cabinet");
  b.Box(cabinet, V(4.4, 2.3, 0.0), V(4.98, 2.75, 1.0), Look{{0.5f, 0.5f, 0.55f}, Pattern::kStripes, 0.33});
  AddWindowOnXWall(b, 0.0, +1.0, 2.6, 1.0, 1.0, 1.1);
  // Bookcase against the south wall (y = 0), open towards +y.
  AddBookcase(b, Placement{V(2.5, 0.35, 0.0), 180.0 * kDeg}, 1.0, 0.35, 1.9);
  b.Box(-1, V(0.0, 0.0, 0.0), V(0.35, 0.35, 2.6), Look{{0.78f, 0.76f, 0.70f}, Pattern::kPlain, 0.1});
  SynthScene scene = b.scene();
  scene.wall_rgb = {0.85f, 0.80f, 0.65f};
  scene.floor_rgb = {0.7f, 0.7f, 0.68f};
  scene.spin_center_W = V(2.6, 1.9, 1.3);
  return scene;
}

}  // namespace

}  // namespace scene_parts

using scene_parts::kDeg;
using scene_parts::kPi;
using scene_parts::SceneBuilder;

std::vector<std::string> SceneNames() { return {"office", "kitchen", "open-office", "classroom"}; }

SynthScene MakeScene(const std::string& name) {
  if (name == "office") return scene_parts::MakeOffice();
  if (name == "kitchen") return scene_parts::MakeKitchen();
  if (name == "open-office") return scene_parts::MakeOpenOffice();
  if (name == "classroom") return scene_parts::MakeClassroom();
  throw UsageError("--scene", "unknown scene '" + name + "' (known: office, kitchen, open-office, classroom)");
}

SynthScene MakeEmptyRoom(const Eigen::AlignedBox3d& room_W) {
  SceneBuilder b("empty", room_W);
  return b.scene();
}

std::vector<std::string> TrajectoryNames() { return {"spin", "walk"}; }

int DefaultFrames(const std::string& trajectory) { return trajectory == "walk" ? 300 : 63; }

Eigen::Isometry3d LookPose(const Eigen::Vector3d& position_W, double yaw_rad, double pitch_rad,
                           double roll_rad) {
  // Level camera looking along yaw: x_C right, y_C down, z_C forward.
  Eigen::Matrix3d R_W_level;
  R_W_level.col(0) = Eigen::Vector3d(std::sin(yaw_rad), -std::cos(yaw_rad), 0.0);
  R_W_level.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);
  R_W_level.col(2) = Eigen::Vector3d(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  // Rotating about x_C by +pitch moves z_C towards -y_C, i.e. up.
  const Eigen::Matrix3d R_W_C = R_W_level * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.linear() = R_W_C;
  T_W_C.translation() = position_W;
  return T_W_C;
}

Trajectory MakeTrajectory(const SynthScene& scene, const std::string& kind, int frames, double t0_s,
                          double rate_hz) {
  if (kind != "spin" && kind != "walk") {
    throw UsageError("--trajectory", "unknown trajectory '" + kind + "' (known: spin, walk)");
  }
  if (frames < 1) throw UsageError("--frames", "must be at least 1");
  if (!(rate_hz > 0.0)) throw UsageError("rate_hz", "must be positive");
  Trajectory trajectory;
  trajectory.reserve(frames);
  const Eigen::Vector3d c = scene.spin_center_W;
  for (int k = 0; k < frames; ++k) {
    StampedPose pose;
    pose.timestamp = t0_s + k / rate_hz;
    if (kind == "spin") {
      // Escalona et al. Sec. IV: one full turn on the spot in 63 frames.
      const double a = 2.0 * kPi * k / frames;
      const Eigen::Vector3d sway(0.03 * std::cos(2 * a), 0.03 * std::sin(3 * a), 0.02 * std::sin(5 * a));
      pose.T_W_C = LookPose(c + sway, scene.start_yaw_rad + a, (-5.0 + 2.0 * std::sin(3 * a)) * kDeg,
                            1.5 * kDeg * std::sin(4 * a));
    } else {
      const double t = k / rate_hz;
      // walk_scale 1 gives exactly the products of the unscaled loop.
      const double w = scene.walk_scale;
      const Eigen::Vector3d p(c.x() + 0.9 * w * std::sin(2 * kPi * t / (20.0 * w)),
                              c.y() + 0.6 * w * std::sin(2 * kPi * t / (13.0 * w)),
                              c.z() + 0.06 * std::sin(2 * kPi * t / 4.0));
      const double yaw = scene.start_yaw_rad + 0.40 * t + 0.05 * std::sin(2 * kPi * t / 6.0);
      const double pitch = (-12.0 + 4.0 * std::sin(2 * kPi * t / 7.0)) * kDeg;
      const double roll = 2.5 * kDeg * std::sin(2 * kPi * t / 5.0);
      pose.T_W_C = LookPose(p, yaw, pitch, roll);
    }
    trajectory.push_back(pose);
  }
  return trajectory;
}

}  // namespace semap

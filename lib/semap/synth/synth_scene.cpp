#include "semap/synth/synth_scene.hpp"

#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct Look {
  Eigen::Vector3f rgb = Eigen::Vector3f::Constant(0.7f);
  Pattern pattern = Pattern::kPlain;
  double period_m = 0.1;
};

/// Where a group of parts stands: parts are given in a local frame that is
/// rotated by `yaw_rad` about z and placed at `origin_W`.
struct Placement {
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

/// Assembles a scene; objects of the same class share one label.
class SceneBuilder {
 public:
  SceneBuilder(const std::string& name, const Eigen::AlignedBox3d& room_W) {
    scene_.name = name;
    scene_.room_W = room_W;
    scene_.classes = {"background"};
    scene_.spin_center_W = room_W.center();
    scene_.spin_center_W.z() = 1.3;
  }

  int Object(const std::string& class_name) {
    int label = 0;
    for (size_t i = 1; i < scene_.classes.size(); ++i) {
      if (scene_.classes[i] == class_name) label = static_cast<int>(i);
    }
    if (label == 0) {
      scene_.classes.push_back(class_name);
      label = static_cast<int>(scene_.classes.size()) - 1;
    }
    int same = 0;
    for (const SynthObject& o : scene_.objects) same += o.label == label;
    scene_.objects.push_back({class_name + " " + std::to_string(same + 1), label});
    return static_cast<int>(scene_.objects.size()) - 1;
  }

  /// Box spanning [lo, hi] in the placement's local frame.
  void Box(int object, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Look& look,
           const Placement& at = {}) {
    Shape s = Make(object, look, at, 0.5 * (lo + hi));
    s.kind = ShapeKind::kBox;
    s.half_m = 0.5 * (hi - lo).cwiseAbs();
    scene_.shapes.push_back(s);
  }

  /// Vertical cylinder with its base centre at `base` (local frame).
  void Cylinder(int object, const Eigen::Vector3d& base, double radius_m, double height_m,
                const Look& look, const Placement& at = {}) {
    Shape s = Make(object, look, at, base + Eigen::Vector3d(0, 0, 0.5 * height_m));
    s.kind = ShapeKind::kCylinder;
    s.half_m = Eigen::Vector3d(radius_m, radius_m, 0.5 * height_m);
    scene_.shapes.push_back(s);
  }

  SynthScene& scene() { return scene_; }

 private:
  static Shape Make(int object, const Look& look, const Placement& at,
                    const Eigen::Vector3d& center_local) {
    Shape s;
    s.object = object;
    s.albedo_rgb = look.rgb;
    s.pattern = look.pattern;
    s.pattern_m = look.period_m;
    s.yaw_rad = at.yaw_rad;
    s.center_W = at.origin_W + Eigen::AngleAxisd(at.yaw_rad, Eigen::Vector3d::UnitZ()) * center_local;
    return s;
  }

  SynthScene scene_;
};

using V = Eigen::Vector3d;
const Look kWood{{0.55f, 0.38f, 0.22f}, Pattern::kGrain, 0.04};
const Look kDarkWood{{0.35f, 0.24f, 0.15f}, Pattern::kGrain, 0.05};
const Look kMetalGrey{{0.55f, 0.57f, 0.60f}, Pattern::kPlain, 0.1};
const Look kBlack{{0.08f, 0.08f, 0.09f}, Pattern::kPlain, 0.1};
const Look kWhite{{0.90f, 0.90f, 0.88f}, Pattern::kPlain, 0.1};
const Look kFrame{{0.95f, 0.95f, 0.95f}, Pattern::kPlain, 0.1};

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

// Parts of the multi-instance scenes. Each piece of furniture is one object
// (instance) of several shapes, given in a local frame: x along its width, a
// user sits on the -y side looking along +y, z up from the floor.

const Look kLaminate{{0.80f, 0.76f, 0.68f}, Pattern::kGrain, 0.06};
const Look kGreyTop{{0.62f, 0.63f, 0.64f}, Pattern::kGrain, 0.03};
const Look kScreen{{0.15f, 0.25f, 0.40f}, Pattern::kPanels, 0.05};

/// A desk width x depth: top (0.71 .. 0.75 m), two side panels, a modesty
/// panel at the back and, when `drawers`, a drawer pedestal on the right.
void AddDesk(SceneBuilder& b, const Placement& at, double width, double depth, const Look& top, bool drawers) {
  const int desk = b.Object("desk");
  b.Box(desk, V(0, 0, 0.71), V(width, depth, 0.75), top, at);
  b.Box(desk, V(0.02, 0.02, 0.0), V(0.06, depth - 0.02, 0.71), kMetalGrey, at);
  b.Box(desk, V(width - 0.06, 0.02, 0.0), V(width - 0.02, depth - 0.02, 0.71), kMetalGrey, at);
  b.Box(desk, V(0.06, depth - 0.05, 0.30), V(width - 0.06, depth - 0.02, 0.71), top, at);
  if (drawers) b.Box(desk, V(width - 0.48, 0.06, 0.05), V(width - 0.06, depth - 0.05, 0.71), kMetalGrey, at);
}

/// A monitor standing at the origin of `at` (on a desk top), its screen
/// facing -y: panel, screen, neck and foot.
void AddMonitor(SceneBuilder& b, const Placement& at) {
  const int monitor = b.Object("monitor");
  b.Box(monitor, V(-0.30, 0.0, 0.12), V(0.30, 0.05, 0.48), kBlack, at);
  b.Box(monitor, V(-0.28, -0.005, 0.14), V(0.28, 0.0, 0.46), kScreen, at);
  b.Box(monitor, V(-0.03, 0.05, 0.0), V(0.03, 0.08, 0.14), kBlack, at);
  b.Box(monitor, V(-0.12, -0.05, 0.0), V(0.12, 0.13, 0.02), kBlack, at);
}

void AddTrashCan(SceneBuilder& b, const V& base_W, double radius_m, double height_m, const Look& look) {
  const int trash = b.Object("trash can");
  b.Cylinder(trash, base_W, radius_m, height_m, look);
  b.Cylinder(trash, base_W + V(0, 0, height_m), radius_m + 0.01, 0.02, kBlack);
}

/// A workstation: desk, monitor in the middle towards the back, chair in
/// front of it.
void AddWorkstation(SceneBuilder& b, const Placement& at, double width, double depth, const Look& top,
                    bool drawers) {
  const Eigen::AngleAxisd R(at.yaw_rad, Eigen::Vector3d::UnitZ());
  AddDesk(b, at, width, depth, top, drawers);
  AddMonitor(b, Placement{at.origin_W + R * V(0.5 * width, depth - 0.18, 0.75), at.yaw_rad});
  AddChair(b, Placement{at.origin_W + R * V(0.5 * width, -0.42, 0.0), at.yaw_rad});
}

/// An open-plan office 10 x 7 m: four pairs of face-to-face workstations
/// beside the central aisle (each desk shows the aisle a side panel), a
/// meeting table, a kitchenette, bookcases and file cabinets.
SynthScene MakeOpenOffice() {
  const Eigen::AlignedBox3d room(V(0, 0, 0), V(10.0, 7.0, 3.0));
  SceneBuilder b("open-office", room);
  AddBaseboards(b, room);

  // Pairs west and east of the aisle: desk A faces north, desk B south.
  for (double x : {0.8, 8.0}) {
    for (double y : {1.2, 4.4}) {
      const bool west = x < 5.0;
      AddWorkstation(b, Placement{V(x, y, 0.0), 0.0}, 1.2, 0.7, west ? kLaminate : kGreyTop, !west);
      AddWorkstation(b, Placement{V(x + 1.2, y + 1.4, 0.0), 180.0 * kDeg}, 1.2, 0.7, west ? kGreyTop : kLaminate,
                     west);
      // Low screen between the two desks (background), below the monitors' screens.
      b.Box(-1, V(x, y + 0.69, 0.75), V(x + 1.2, y + 0.71, 0.90), Look{{0.35f, 0.45f, 0.40f}, Pattern::kGrain, 0.02});
    }
  }

  // South wall (y = 0): door, kitchenette, file cabinets.
  AddDoorOnYWall(b, 0.8, 0.9, 0.0, +1.0, Look{{0.62f, 0.45f, 0.28f}, Pattern::kGrain, 0.05});
  const int counter = b.Object("table");
  b.Box(counter, V(3.0, 0.0, 0.0), V(4.6, 0.62, 0.86), Look{{0.75f, 0.72f, 0.65f}, Pattern::kPanels, 0.4});
  b.Box(counter, V(2.98, 0.0, 0.86), V(4.62, 0.65, 0.90), Look{{0.3f, 0.3f, 0.3f}, Pattern::kGrain, 0.02});
  const int microwave = b.Object("microwave");
  b.Box(microwave, V(3.3, 0.08, 0.90), V(3.82, 0.53, 1.20), kWhite);
  b.Box(microwave, V(3.33, 0.53, 0.93), V(3.66, 0.55, 1.17), Look{{0.05f, 0.06f, 0.08f}, Pattern::kPanels, 0.01});
  const int fridge = b.Object("refrigerator");
  b.Box(fridge, V(4.8, 0.02, 0.0), V(5.5, 0.72, 1.80), Look{{0.7f, 0.72f, 0.74f}, Pattern::kPlain, 0.1});
  b.Box(fridge, V(4.82, 0.72, 0.02), V(5.48, 0.74, 1.78), Look{{0.75f, 0.77f, 0.79f}, Pattern::kPlain, 0.1});
  b.Box(fridge, V(4.88, 0.74, 0.9), V(4.91, 0.78, 1.5), kBlack);
  AddTrashCan(b, V(5.9, 0.3, 0.0), 0.18, 0.45, Look{{0.25f, 0.45f, 0.30f}, Pattern::kStripes, 0.05});
  for (double x : {6.4, 7.0}) {
    const int cabinet = b.Object("file cabinet");
    b.Box(cabinet, V(x, 0.0, 0.0), V(x + 0.5, 0.62, 1.32), Look{{0.50f, 0.52f, 0.55f}, Pattern::kPlain, 0.1});
    for (int i = 0; i < 4; ++i) {
      const double z = 0.05 + i * 0.32;
      b.Box(cabinet, V(x + 0.02, 0.62, z), V(x + 0.48, 0.64, z + 0.29),
            Look{{0.58f, 0.60f, 0.63f}, Pattern::kPlain, 0.1});
      b.Box(cabinet, V(x + 0.19, 0.64, z + 0.2), V(x + 0.31, 0.67, z + 0.23), kBlack);
    }
  }

  // North wall (y = 7): bookcases, a meeting table with four chairs.
  for (double x : {2.3, 3.4}) AddBookcase(b, Placement{V(x, 6.65, 0.0), 0.0}, 1.0, 0.35, 1.9);
  AddTrashCan(b, V(4.62, 6.8, 0.0), 0.16, 0.5, kMetalGrey);
  const int table = b.Object("table");
  b.Box(table, V(5.2, 5.8, 0.72), V(7.0, 6.6, 0.76), kWood);
  for (double x : {5.3, 6.9}) {
    for (double y : {5.9, 6.5}) b.Cylinder(table, V(x, y, 0.0), 0.03, 0.72, kMetalGrey);
  }
  AddChair(b, Placement{V(5.65, 5.4, 0.0), 0.0});
  AddChair(b, Placement{V(6.55, 5.4, 0.0), 10.0 * kDeg});
  AddChair(b, Placement{V(4.8, 6.2, 0.0), -90.0 * kDeg});
  AddChair(b, Placement{V(7.4, 6.2, 0.0), 90.0 * kDeg});
  b.Box(-1, V(5.3, 6.98, 1.0), V(6.9, 7.0, 2.0), Look{{0.97f, 0.97f, 0.97f}, Pattern::kPanels, 0.5});

  // West wall: a bookcase between the pairs; trash cans beside the pairs; windows east.
  AddBookcase(b, Placement{V(0.35, 2.9, 0.0), 90.0 * kDeg}, 1.0, 0.35, 1.6);
  AddTrashCan(b, V(2.5, 3.5, 0.0), 0.17, 0.42, Look{{0.3f, 0.3f, 0.35f}, Pattern::kStripes, 0.04});
  AddTrashCan(b, V(9.6, 3.5, 0.0), 0.17, 0.42, Look{{0.3f, 0.3f, 0.35f}, Pattern::kStripes, 0.04});
  AddWindowOnXWall(b, 10.0, -1.0, 1.2, 1.6, 1.0, 1.3);
  AddWindowOnXWall(b, 10.0, -1.0, 3.9, 1.6, 1.0, 1.3);
  b.Box(-1, V(9.6, 6.6, 0.0), V(10.0, 7.0, 3.0), Look{{0.78f, 0.76f, 0.70f}, Pattern::kPlain, 0.1});
  for (double x : {2.5, 5.0, 7.5}) {
    b.Box(-1, V(x - 0.3, 3.2, 2.97), V(x + 0.3, 3.8, 3.0), Look{{1.0f, 1.0f, 0.97f}, Pattern::kPanels, 0.1});
  }
  SynthScene scene = b.scene();
  scene.wall_rgb = {0.82f, 0.80f, 0.76f};
  scene.start_yaw_rad = -90.0 * kDeg;
  scene.walk_scale = 1.35;
  return scene;
}

/// A classroom 9 x 8 m: two blocks of double student desks facing the front
/// (north) wall, the teacher's desk, a computer row at the back, bookcases.
SynthScene MakeClassroom() {
  const Eigen::AlignedBox3d room(V(0, 0, 0), V(9.0, 8.0, 3.0));
  SceneBuilder b("classroom", room);
  AddBaseboards(b, room);

  // Student desks (1.6 x 0.6 m, two chairs each) in three rows.
  for (double x : {0.9, 6.5}) {
    for (double y : {1.6, 3.2, 4.8}) {
      const Placement at{V(x, y, 0.0), 0.0};
      AddDesk(b, at, 1.6, 0.6, y == 3.2 ? kGreyTop : kLaminate, false);
      AddChair(b, Placement{V(x + 0.4, y - 0.4, 0.0), 0.0});
      AddChair(b, Placement{V(x + 1.2, y - 0.4, 0.0), 0.0});
    }
  }
  // The teacher's desk faces the class; the teacher sits on its north side.
  AddWorkstation(b, Placement{V(5.3, 7.2, 0.0), 180.0 * kDeg}, 1.6, 0.7, kWood, true);
  const int cabinet = b.Object("file cabinet");
  b.Box(cabinet, V(6.9, 7.4, 0.0), V(7.4, 8.0, 1.0), Look{{0.5f, 0.5f, 0.55f}, Pattern::kStripes, 0.33});
  b.Box(cabinet, V(7.08, 7.37, 0.75), V(7.22, 7.4, 0.78), kBlack);
  AddTrashCan(b, V(6.1, 7.7, 0.0), 0.16, 0.4, kMetalGrey);
  AddDoorOnYWall(b, 0.6, 0.9, 8.0, -1.0, Look{{0.85f, 0.85f, 0.80f}, Pattern::kPanels, 0.35});
  b.Box(-1, V(2.6, 7.97, 0.95), V(6.2, 8.0, 2.2), Look{{0.97f, 0.97f, 0.97f}, Pattern::kPanels, 0.6});
  // Pilasters beside the whiteboard: the front view needs surfaces facing along x.
  for (double x : {2.2, 6.45}) b.Box(-1, V(x, 7.7, 0.0), V(x + 0.3, 8.0, 3.0), Look{{0.80f, 0.78f, 0.70f}, Pattern::kPlain, 0.1});

  // Computer row at the back wall (y = 0), users facing the wall.
  for (double x : {3.0, 4.8}) AddWorkstation(b, Placement{V(x + 1.2, 0.7, 0.0), 180.0 * kDeg}, 1.2, 0.7, kGreyTop, false);
  // Bookcases: two on the west wall, one on the east wall.
  AddBookcase(b, Placement{V(0.35, 5.8, 0.0), 90.0 * kDeg}, 1.0, 0.35, 1.9);
  AddBookcase(b, Placement{V(0.35, 6.9, 0.0), 90.0 * kDeg}, 1.0, 0.35, 1.6);
  AddBookcase(b, Placement{V(8.65, 6.8, 0.0), -90.0 * kDeg}, 1.0, 0.35, 1.9);
  AddTrashCan(b, V(2.75, 0.35, 0.0), 0.18, 0.5, Look{{0.25f, 0.45f, 0.30f}, Pattern::kStripes, 0.05});
  AddTrashCan(b, V(8.55, 7.55, 0.0), 0.18, 0.5, Look{{0.55f, 0.25f, 0.20f}, Pattern::kStripes, 0.05});
  AddWindowOnXWall(b, 9.0, -1.0, 1.5, 2.2, 1.0, 1.4);
  AddWindowOnXWall(b, 0.0, +1.0, 1.8, 1.6, 1.0, 1.4);
  for (double x : {3.0, 6.0}) {
    for (double y : {2.5, 5.5}) {
      b.Box(-1, V(x - 0.3, y - 0.3, 2.97), V(x + 0.3, y + 0.3, 3.0), Look{{1.0f, 1.0f, 0.97f}, Pattern::kPanels, 0.1});
    }
  }
  SynthScene scene = b.scene();
  scene.wall_rgb = {0.86f, 0.84f, 0.74f};
  scene.floor_rgb = {0.50f, 0.50f, 0.55f};
  scene.start_yaw_rad = 90.0 * kDeg;  // start facing the front
  scene.walk_scale = 1.3;
  return scene;
}

}  // namespace

std::vector<std::string> SceneNames() { return {"office", "kitchen", "open-office", "classroom"}; }

SynthScene MakeScene(const std::string& name) {
  if (name == "office") return MakeOffice();
  if (name == "kitchen") return MakeKitchen();
  if (name == "open-office") return MakeOpenOffice();
  if (name == "classroom") return MakeClassroom();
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

#include <cmath>

#include "semap/synth/scene_parts.hpp"

namespace semap::scene_parts {

namespace {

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

}  // namespace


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

}  // namespace semap::scene_parts

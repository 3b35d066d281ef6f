// The building blocks of the synthetic scenes (synth_scene.cpp: office and
// kitchen; synth_multi_scenes.cpp: the multi-instance rooms): a scene
// builder that numbers objects and their shapes, placements in a local
// frame, surface looks, and the furniture both kinds of scene share.
// Internal to the synth subsystem.
#pragma once

#include <string>

#include "semap/synth/synth_scene.hpp"

namespace semap::scene_parts {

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
inline const Look kWood{{0.55f, 0.38f, 0.22f}, Pattern::kGrain, 0.04};
inline const Look kDarkWood{{0.35f, 0.24f, 0.15f}, Pattern::kGrain, 0.05};
inline const Look kMetalGrey{{0.55f, 0.57f, 0.60f}, Pattern::kPlain, 0.1};
inline const Look kBlack{{0.08f, 0.08f, 0.09f}, Pattern::kPlain, 0.1};
inline const Look kWhite{{0.90f, 0.90f, 0.88f}, Pattern::kPlain, 0.1};
inline const Look kFrame{{0.95f, 0.95f, 0.95f}, Pattern::kPlain, 0.1};

/// Room fixtures: baseboards, door and window frames, radiators.
void AddBaseboards(SceneBuilder& b, const Eigen::AlignedBox3d& r);
void AddDoorOnYWall(SceneBuilder& b, double x0, double width, double y_wall, double facing, const Look& leaf);
void AddWindowOnXWall(SceneBuilder& b, double x_wall, double facing, double y0, double width, double z0,
                      double height);
void AddChair(SceneBuilder& b, const Placement& at);
void AddBookcase(SceneBuilder& b, const Placement& at, double width, double depth, double height);

/// The multi-instance rooms (synth_multi_scenes.cpp).
SynthScene MakeOpenOffice();
SynthScene MakeClassroom();

}  // namespace semap::scene_parts

#include "semap/mapping/mapping_settings.hpp"

#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/io/io_settings.hpp"
#include "semap/mapping/pipeline.hpp"
#include "semap/registration/registration_settings.hpp"

namespace semap {

SettingTable Settings(HysteresisConfig& c) {
  return {
      Real("th1", &c.th1, "", "probability that opens a label's cycle (Algorithm 1)", "[0, 1]"),
      Real("th2", &c.th2, "", "probability the label must exceed to stay in its cycle; <= th1", "[0, 1]"),
      Choice("crop", &c.crop, ParseCropBox, ToString, "crop box: aabb (world axes), obb (camera axes), none"),
      Choice("crop-when", &c.crop_when, ParseCropWhen, ToString,
             "exit: crop when a cycle ends (paper text); always: on every frame outside a cycle (Algorithm 1)"),
  };
}

SettingTable Settings(InfluenceConfig& c) {
  return {
      Real("radius", &c.radius_m, "m", "D: influence radius of a post", "> 0"),
      Choice("influence", &c.kind, ParseInfluenceKind, ToString, "linear (nth-root formula) or gaussian (RBF)"),
      Real("epsilon", &c.epsilon_per_m2, "1/m^2", "eps of the gaussian formula", "> 0"),
      Switch("score-weight", &c.score_weight, "weight each post's term by its detection score"),
      Real("min-influence", &c.min_influence, "", "points below this stay unlabeled", ">= 0"),
      Choice("post-index", &c.index, ParsePostIndexKind, ToString,
             "radius search of the labeling: cells (a cell list, default) or kdtree"),
  };
}

SettingTable Settings(PostsConfig& c) {
  SettingTable table = {
      Integer("beams", &c.beams, "", "K: a K x K grid of beams per box (1 = the box centre)", "[1, 64]"),
      Real("box-shrink", &c.box_shrink, "", "share of the box trimmed on each side for K > 1", "[0, 0.5)"),
      Real("box-depth-gate", &c.box_depth_gate_m, "m",
           "a beam ending this far behind its box's median beam hit the background: no post; 0 = off", ">= 0"),
      Real("max-range", &c.max_range_m, "m", "beam length before falling back to the frame's depth", "> 0"),
      Real("post-merge", &c.post_merge_m, "m", "same-label posts closer than this merge; 0 = one voxel", ">= 0"),
      Real("post-decay", &c.decay, "", "strength lost per unsupported view (0 = keep all posts)", "[0, 1]"),
      Real("post-remove-below", &c.remove_below, "", "a post whose strength falls below this is removed", "[0, 1]"),
      Real("min-voxel-samples", &c.min_voxel_samples, "",
           "a voxel with fewer depth samples (at 640x480; scaled with the image's side) takes no label "
           "and counts in no object's centroid: depth noise; 0 = every voxel",
           "[0, 1000]"),
  };
  Append(table, Settings(c.influence));
  return table;
}

SettingTable Settings(MapConfig& c) {
  std::string* method = &c.method;
  SettingTable table = {
      Choice("method",
             ChoiceField{[method] { return *method; },
                         [method](const std::string& name) { *method = FindLabelingMethod(name).name; }},
             "hysteresis (classifier labels.csv) or posts (detector detections.csv)"),
      Real("voxel", &c.voxel_m, "m", "voxel size of the clouds", "(0.0005, 10)"),
      Real("noise-merge", &c.noise_merge_sigmas, "sigma",
           "a point whose voxel is empty joins a voxel seen before on its viewing ray within this many sigma "
           "of the depth noise (Kinect v1 model: 1.2 mm + 1.9 mm/m2 x (z - 0.4 m)^2), so views of a surface "
           "seen again do not thicken it; 0 = every point into its own voxel",
           "[0, 5]"),
      Real("max-dt", &c.max_dt_s, "s", "time window matching depth, labels and poses to color frames", ">= 0"),
      Integer("threads", &c.threads, "",
              "worker threads of influence labeling and of the --noise-merge ray search, and above 1 the pictures "
              "drawn while the files are written "
              "(decoding and registration always run in their own stages); results do not depend "
              "on it",
              "[1, 256]"),
      Switch("no-plots", &c.no_plots, "do not draw profile.png and topdown.png"),
      Choice("formats",
             ChoiceField{[&c] { return ToString(c.formats); },
                         [&c](const std::string& text) { c.formats = ParseCloudFormats(text); }},
             "pcd,ply (default), pcd or ply: the formats of labels/<label> and map (cloud.pcd is always PCD)"),
  };
  Append(table, Settings(c.cloud));
  Append(table, Settings(c.preselect));
  Append(table, Settings(c.hysteresis));
  Append(table, Settings(c.posts));
  return table;
}

SettingTable Settings(PoseConfig& c) {
  bool* integrate = &c.integrate_failed;
  SettingTable table = {
      Text("poses", &c.source, "SRC",
           "camera poses: icp (register the frames), groundtruth (groundtruth.txt of the sequence), "
           "or a TUM trajectory FILE"),
      Text("init-poses", &c.init_poses, "FILE",
           "TUM trajectory used as the motion prior (external odometry) instead of constant velocity"),
      Text("initial-pose", &c.initial_pose, "POSE",
           "icp: the first camera's pose, which fixes the map's frame: identity, groundtruth, or "
           "\"tx ty tz qx qy qz qw\""),
      Choice("on-icp-failure",
             ChoiceField{[integrate] { return std::string(*integrate ? "integrate" : "skip"); },
                         [integrate](const std::string& text) {
                           if (text != "skip" && text != "integrate") {
                             throw UsageError("--on-icp-failure", "expected skip or integrate, got '" + text + "'");
                           }
                           *integrate = text == "integrate";
                         }},
             "skip: failed frames are not integrated; integrate: they are"),
  };
  Append(table, Settings(c.registration));
  return table;
}

SettingTable MapSettings(MapConfig& config, PoseConfig& poses) {
  SettingTable table = Settings(config);
  Append(table, Settings(poses));
  return table;
}

nlohmann::json MapSettingsJson(MapConfig config, PoseConfig poses) {
  return SettingsJson(MapSettings(config, poses));
}

nlohmann::json SettingsJson(const SettingTable& table) {
  struct Visit {
    nlohmann::json operator()(double* v) const { return *v; }
    nlohmann::json operator()(int* v) const { return *v; }
    nlohmann::json operator()(bool* v) const { return *v; }
    nlohmann::json operator()(std::string* v) const { return *v; }
    nlohmann::json operator()(std::vector<std::string>* v) const { return *v; }
    nlohmann::json operator()(const ChoiceField& c) const { return c.get(); }
  };
  nlohmann::json object = nlohmann::json::object();
  for (const Setting& s : table) object[s.flag] = std::visit(Visit{}, s.field);
  return object;
}

}  // namespace semap

// semap grid: projects the map of a `semap map` output directory to a 2D
// occupancy grid (ROS map_server files) and labels its occupied cells by the
// influence of the map's posts placed on the grid by 2D beams (Sec. IV-B,
// IV-D, Appendix A of the posts paper).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/grid/grid.hpp"
#include "semap/grid/grid_file.hpp"
#include "semap/grid/grid_settings.hpp"
#include "semap/eval/semantic_eval.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/mapping/posts_file.hpp"
#include "semap/io/trajectory.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap map seq --method posts --out out/seq && semap grid out/seq\n"
    "  semap grid out/seq --resolution 0.02 --z-min 0.05 --z-max 1.8 --out out/seq_grid\n"
    "  semap grid out/seq --posts-2d project --radius 0.3 --influence gaussian\n";

struct PlacedPosts {
  std::vector<Post2D> posts;
  int beam_hits = 0;    ///< posts moved to the first occupied cell of a 2D beam
  int projected = 0;    ///< posts kept at their own x-y (no pose or no hit)
};

/// Sec. IV-B in 2D: a beam from the robot position (the pose at the post's
/// frame) towards the post, walked over the grid; the first occupied cell
/// becomes the 2D post. Without a pose or a hit the post's own x-y is used.
PlacedPosts PlacePosts(const OccupancyGrid& grid, const std::vector<PostRecord>& records,
                       const std::vector<int>& class_of, const Trajectory& poses, bool beams,
                       double slack_m) {
  PlacedPosts out;
  for (size_t i = 0; i < records.size(); ++i) {
    const PostRecord& r = records[i];
    Post2D post;
    post.position_W = r.position_W.head<2>().cast<double>();
    post.label = class_of[i];
    post.weight = r.score_mean * r.strength;
    const auto T_W_C = beams && !poses.empty() ? InterpolatePose(poses, r.timestamp, 0.05) : std::nullopt;
    bool hit = false;
    if (T_W_C) {
      const Eigen::Vector2d robot = T_W_C->translation().head<2>();
      const Eigen::Vector2d to_post = post.position_W - robot;
      if (to_post.norm() > 1e-6) {
        const auto cell =
            CastBeam2D(grid, robot, std::atan2(to_post.y(), to_post.x()), to_post.norm() + slack_m);
        if (cell) {
          post.position_W = grid.CenterOf(*cell);
          hit = true;
        }
      }
    }
    ++(hit ? out.beam_hits : out.projected);
    out.posts.push_back(post);
  }
  return out;
}

}  // namespace

int RunGrid(int argc, char** argv) {
  const Command command{"grid", "semap grid MAP_OUT_DIR [options]", kExamples};
  std::string map_dir, out_dir, posts_2d = "beam";
  GridConfig grid_config;
  InfluenceConfig influence_config;
  influence_config.radius_m = 0.25;  // the grid's default D: cells are coarser than map voxels
  double slack_m = 0.5;
  po::options_description options("Grid options");
  options.add_options()
      ("map-dir", po::value(&map_dir)->required()->value_name("DIR"),
       "output directory of semap map (cloud.pcd or map.pcd, classes.txt, poses.txt, posts.csv)")
      ("out", po::value(&out_dir)->value_name("DIR"), "output directory [default: MAP_OUT_DIR/grid]");
  SettingTable settings = Settings(grid_config);
  Append(settings, {
      Choice("posts-2d",
             ChoiceField{[&posts_2d] { return posts_2d; },
                         [&posts_2d](const std::string& text) {
                           if (text != "beam" && text != "project") {
                             throw UsageError("--posts-2d", "expected 'beam' or 'project'");
                           }
                           posts_2d = text;
                         }},
             "2D posts: 'beam' (first occupied cell on the beam from the pose at the post's frame towards it) "
             "or 'project' (the post's own x-y)"),
      Real("beam-slack", &slack_m, "m", "the 2D beam walks this far past the 3D post", ">= 0"),
  });
  for (const Setting& row : Settings(influence_config)) {
    if (row.flag != "post-index") settings.push_back(row);  // the grid labels cells by disks, no index
  }
  AddSettings(options, settings);
  po::positional_options_description positional;
  positional.add("map-dir", 1);
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  CheckSettings(settings);
  Validate(grid_config);
  Validate(influence_config);
  if (out_dir.empty()) out_dir = (fs::path(map_dir) / "grid").string();
  if (!fs::is_directory(map_dir)) throw InputError(map_dir, "not a directory");

  // 1. Inputs: the registered map (cloud.pcd, all voxels, when the method
  //    wrote it; else the labeled map.pcd), its classes, poses and posts.
  std::string map_path = (fs::path(map_dir) / "cloud.pcd").string();
  if (!fs::exists(map_path)) map_path = (fs::path(map_dir) / "map.pcd").string();
  pcl::PointCloud<pcl::PointXYZ> map;
  LoadCloud(map_path, map);
  std::vector<Eigen::Vector3f> points_W;
  points_W.reserve(map.size());
  for (const auto& p : map) points_W.emplace_back(p.x, p.y, p.z);
  std::vector<std::string> classes;
  const fs::path classes_path = fs::path(map_dir) / "classes.txt";
  if (fs::exists(classes_path)) classes = ReadClassList(classes_path.string());
  Trajectory poses;
  const fs::path poses_path = fs::path(map_dir) / "poses.txt";
  if (fs::exists(poses_path)) poses = ReadTumTrajectory(poses_path.string());
  std::vector<PostRecord> records;
  const fs::path posts_path = fs::path(map_dir) / "posts.csv";
  if (fs::exists(posts_path)) records = ReadPostsCsv(posts_path.string());
  std::vector<int> class_of;
  for (const PostRecord& r : records) {
    auto it = std::find(classes.begin(), classes.end(), r.label);
    if (it == classes.end()) it = classes.insert(classes.end(), r.label);
    class_of.push_back(static_cast<int>(it - classes.begin()));
  }

  // 2. Occupancy grid, 2D posts, grid labeling.
  const OccupancyGrid grid = BuildOccupancyGrid(points_W, grid_config);
  if (grid.width == 0) throw InputError(map_path, "no map points below --z-max: empty grid");
  const PlacedPosts placed = PlacePosts(grid, records, class_of, poses, posts_2d == "beam", slack_m);
  const GridLabeling labeling = LabelGrid(grid, placed.posts, influence_config);

  // 3. Outputs, assembled in a staging directory.
  OutputDir out(out_dir, {"grid", "--out", {}, {map_dir}});
  SaveMapServer(out.Path("grid.pgm"), out.Path("grid.yaml"), grid);
  SaveLabelPng(out.Path("labels.png"), grid, labeling, classes);
  SaveLabelPgm(out.Path("labels.pgm"), grid, labeling, classes.size());
  std::ostringstream class_text;
  for (const std::string& c : classes) class_text << c << "\n";
  WriteTextAtomic(out.Path("classes.txt"), class_text.str());
  size_t occupied = 0, free = 0;
  for (int8_t v : grid.cells) {
    occupied += v == OccupancyGrid::kOccupied;
    free += v == OccupancyGrid::kFree;
  }
  nlohmann::json summary;
  summary["map_dir"] = map_dir;
  summary["map_cloud"] = map_path;
  summary["grid"] = {{"width", grid.width},          {"height", grid.height},
                     {"resolution_m", grid.resolution_m}, {"origin_m", {grid.origin_m.x(), grid.origin_m.y()}},
                     {"occupied_cells", occupied},   {"free_cells", free}};
  summary["posts"] = {{"read", records.size()}, {"beam_hits", placed.beam_hits}, {"projected", placed.projected}};
  summary["labeled_cells"] = labeling.labeled;
  summary["config"] = SettingsJson(settings);
  WriteTextAtomic(out.Path("summary.json"), summary.dump(2) + "\n");
  ThrowIfInterrupted();
  out.Commit();
  std::printf("grid %d x %d cells at %.3f m: %zu occupied, %zu free; %zu posts (%d by 2D beam, %d projected); "
              "%zu cells labeled\n",
              grid.width, grid.height, grid.resolution_m, occupied, free, records.size(), placed.beam_hits,
              placed.projected, labeling.labeled);
  std::printf("outputs in %s (grid.pgm, grid.yaml, labels.png, labels.pgm, classes.txt, summary.json)\n",
              out_dir.c_str());
  return kOk;
}

}  // namespace semap::cli

// semap render: a picture of the merged map of a `semap map` output (map.pcd,
// else map.ply) from above, the front or in perspective, drawn without a
// display by z-buffered point splatting (plots/point_render.hpp), with a
// legend of the labels present.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "semap/base/error.hpp"
#include "semap/eval/semantic_eval.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/image_file.hpp"
#include "semap/plots/canvas.hpp"
#include "semap/plots/point_render.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap render out/seq --view top --out top.png\n"
    "  semap render out/seq --view perspective --out persp.png --width 1600\n"
    "  semap render out/seq --view front --up -y --out front.png   # a map in its first camera's frame\n";

/// The up axis `auto` resolves to: from the run's poses in summary.json
/// (ICP with --initial-pose identity: -y) and poses.txt (cameras upright
/// along -y, not +z: -y), +z without them.
WorldUp UpOfOutput(const fs::path& dir) {
  const fs::path summary = dir / "summary.json";
  if (!fs::exists(summary)) return WorldUp::kPlusZ;
  std::ifstream in(summary);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw InputError(summary.string(), "not valid JSON");
  const auto config = j.find("config");
  if (config == j.end() || !config->is_object()) return WorldUp::kPlusZ;
  const fs::path poses = dir / "poses.txt";
  return WorldUpOfRun(config->value("poses", std::string()), config->value("initial-pose", std::string()),
                      fs::exists(poses) ? ReadTumTrajectory(poses.string()) : Trajectory{});
}

/// Throws UsageError("--out") unless `out` is a .png outside `dir` (semap
/// replaces an output directory only while it holds nothing but its own
/// files) that is none of `inputs`.
void CheckOutPath(const fs::path& out, const fs::path& dir, const std::vector<fs::path>& inputs) {
  if (out.extension() != ".png") throw UsageError("--out", "must name a .png file, got '" + out.string() + "'");
  const fs::path out_abs = fs::weakly_canonical(fs::absolute(out));
  const fs::path dir_abs = fs::weakly_canonical(fs::absolute(dir));
  for (const fs::path& input : inputs) {
    if (fs::exists(input) && fs::exists(out) && fs::equivalent(input, out)) {
      throw UsageError("--out", "'" + out.string() + "' is an input of the render");
    }
  }
  auto rel = out_abs.lexically_relative(dir_abs);
  if (!rel.empty() && *rel.begin() != "..") {
    throw UsageError("--out", "'" + out.string() + "' lies inside " + dir.string() +
                                  " (a semap output holds only its own files); write it elsewhere");
  }
}

}  // namespace

int RunRender(int argc, char** argv) {
  const Command command{"render", "semap render OUT_DIR --view top|front|perspective --out FILE.png [options]",
                        kExamples};
  std::string dir, out_path, view_text = "top", up_text = "auto";
  RenderConfig config;
  po::options_description options("Render options");
  options.add_options()
      ("dir", po::value(&dir)->required()->value_name("DIR"), "output directory of semap map (map.pcd or map.ply)")
      ("view", po::value(&view_text)->default_value(view_text)->value_name("VIEW"),
       "top (looking down), front (looking along the forward axis) or perspective")
      ("out,o", po::value(&out_path)->required()->value_name("FILE"), "the picture to write (.png)")
      ("width", Bound(&config.width_px)->value_name("PX"), "picture width [px], height 3/4 of it")
      ("point-radius", Bound(&config.point_radius_px)->value_name("PX"),
       "a point covers a (2r+1) x (2r+1) square [px]")
      ("up", po::value(&up_text)->default_value(up_text)->value_name("AXIS"),
       "the world's up axis: z, -y (a map in its first camera's frame), or auto (from summary.json)");
  po::positional_options_description positional;
  positional.add("dir", 1);
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  config.view = ParseRenderView(view_text);
  if (up_text != "auto") config.up = ParseWorldUp(up_text);
  Validate(config);

  // Inputs: the merged map and, when present, its class names.
  if (!fs::is_directory(dir)) throw InputError(dir, "not a directory (expected the output of semap map)");
  fs::path map_path = fs::path(dir) / "map.pcd";
  if (!fs::exists(map_path)) map_path = fs::path(dir) / "map.ply";
  if (!fs::exists(map_path)) {
    throw InputError((fs::path(dir) / "map.pcd").string(), "no such file (nor map.ply): not a semap map output?");
  }
  const fs::path classes_path = fs::path(dir) / "classes.txt";
  CheckOutPath(out_path, dir, {map_path, classes_path, fs::path(dir) / "summary.json"});
  RequireReplaceableFile(out_path, "render", "--out");  // before the work: semap replaces only its own outputs
  if (up_text == "auto") config.up = UpOfOutput(dir);
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  LoadCloud(map_path.string(), map);
  std::vector<std::string> classes;
  if (fs::exists(classes_path)) classes = ReadClassList(classes_path.string());

  const auto start = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3f> points_W;
  std::vector<std::array<uint8_t, 3>> colors;
  std::vector<int> present;
  points_W.reserve(map.size());
  colors.reserve(map.size());
  for (const auto& p : map) {
    points_W.emplace_back(p.x, p.y, p.z);
    colors.push_back({p.r, p.g, p.b});
    const int l = static_cast<int>(p.label);
    if (std::find(present.begin(), present.end(), l) == present.end()) present.push_back(l);
  }
  std::sort(present.begin(), present.end());
  const cv::Mat view = RenderPoints(points_W, colors, config);
  // A title strip above the view, the legend in its top-left corner.
  cv::Mat image = WhiteCanvas({view.cols, view.rows + TitleHeight()});
  view.copyTo(image(cv::Rect(0, TitleHeight(), view.cols, view.rows)));
  DrawTitle(image, map_path.filename().string() + ": " + ToString(config.view) + " view, up " + ToString(config.up) +
                       ", " + std::to_string(map.size()) + " points",
            TitleHeight() - 6);
  std::vector<LegendEntry> legend;
  for (int l : present) {
    legend.push_back({l < static_cast<int>(classes.size()) ? classes[l] : std::to_string(l), LabelColorBgr(l)});
  }
  DrawLegend(image, legend, {8, TitleHeight() + 8});
  const std::vector<uint8_t> png = EncodePng(image, 1, PngFilter::kUp);
  WriteOwnedFile(out_path, "render", std::string(png.begin(), png.end()), "--out");
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!vm["quiet"].as<bool>()) {
    std::printf("rendered %zu points of %s (%s view, up %s) to %s: %d x %d px in %.0f ms\n", map.size(),
                map_path.string().c_str(), ToString(config.view), ToString(config.up), out_path.c_str(), image.cols,
                image.rows, ms);
  }
  return kOk;
}

}  // namespace semap::cli

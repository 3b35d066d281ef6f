// semap map: a recorded sequence + per-frame labels -> per-label clouds and a
// labeled map (the hysteresis method of Escalona et al.).
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "semap/error.hpp"
#include "semap/map_output.hpp"
#include "semap/pipeline.hpp"
#include "semap/posts_pipeline.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap map data/sample --out out/sample\n"
    "  semap map rgbd_dataset_freiburg1_desk --camera fr1 --poses groundtruth --out out/desk\n"
    "  semap map seq --out out/seq --top-n 10 --drop \"web site\" --th1 0.5 --th2 0.3 --crop obb\n"
    "  semap map seq --out out/seq2 --config out/seq/config.ini --crop-when always\n"
    "  semap map seq --method posts --out out/seq_posts --beams 3 --influence gaussian\n";

/// Camera: --camera preset, else camera.yaml; single flags override fields.
std::optional<Intrinsics> CameraFromFlags(const po::variables_map& vm, const std::string& sequence_dir) {
  const char* fields[] = {"fx", "fy", "cx", "cy", "width", "height", "depth-scale"};
  bool any = vm.count("camera") > 0;
  for (const char* f : fields) any |= vm.count(f) > 0;
  if (!any) return std::nullopt;
  Intrinsics k;
  if (vm.count("camera")) {
    k = IntrinsicsPreset(vm["camera"].as<std::string>());
  } else if (fs::exists(fs::path(sequence_dir) / "camera.yaml")) {
    k = LoadIntrinsics((fs::path(sequence_dir) / "camera.yaml").string());
  }
  if (vm.count("fx")) k.fx = vm["fx"].as<double>();
  if (vm.count("fy")) k.fy = vm["fy"].as<double>();
  if (vm.count("cx")) k.cx = vm["cx"].as<double>();
  if (vm.count("cy")) k.cy = vm["cy"].as<double>();
  if (vm.count("width")) k.width = vm["width"].as<int>();
  if (vm.count("height")) k.height = vm["height"].as<int>();
  if (vm.count("depth-scale")) k.depth_scale = vm["depth-scale"].as<double>();
  Validate(k);
  return k;
}

/// semap map --method posts: the posts pipeline and its outputs.
int RunMapPosts(const po::variables_map& vm, const std::string& sequence_dir, const std::string& out_dir,
                const std::string& poses, const std::string& detections_path, const MapConfig& config,
                const PostsConfig& posts_config) {
  Validate(posts_config);
  SequenceOptions sequence_options;
  sequence_options.max_dt_s = config.max_dt_s;
  sequence_options.intrinsics = CameraFromFlags(vm, sequence_dir);
  const Sequence sequence = OpenSequence(sequence_dir, sequence_options);
  if (!fs::exists(detections_path)) {
    throw InputError(detections_path, "missing (detections.csv, or give --detections FILE)");
  }
  OutputDir out(out_dir);
  Progress progress("frames", static_cast<int>(sequence.frames.size()), vm["quiet"].as<bool>());
  std::unique_ptr<PostsMapper> mapper;
  const PostsMapResult result = MapSequencePosts(sequence, detections_path, PoseOptions{poses}, config, posts_config,
                                                 mapper, [&](int done, int) { progress.Update(done); });
  progress.Finish();
  const std::string config_text = ConfigText(vm, {"config", "help", "quiet"});
  WritePostsMapOutputs(out, result, *mapper, config, posts_config, config_text);
  WriteTextAtomic(out.Path("config.ini"), config_text);
  out.Commit();

  const PostsReport& r = result.posts;
  std::cout << "semap map --method posts: " << result.frames_integrated << " frames ("
            << result.frames_without_pose << " without pose skipped), " << mapper->map().size() << " voxels\n"
            << "  boxes " << r.boxes << ", beams cast " << r.beams_cast << " (map hits " << r.map_hits
            << ", depth fallbacks " << r.depth_fallbacks << ", no post " << r.no_post << ")\n"
            << "  posts placed " << r.posts_placed << ", merged " << r.merged << ", removed " << r.removed
            << ", stored " << mapper->posts().size() << "\n"
            << "  points labeled " << result.labeling.labeled << ", unlabeled "
            << mapper->map().size() - result.labeling.labeled << "\n";
  std::cout << "outputs in " << out.final_dir() << "/ (map.pcd, map.ply, labels/, posts.pcd, posts.csv, summary.json)\n";
  return kOk;
}

}  // namespace

int RunMap(int argc, char** argv) {
  MapConfig config;
  std::string sequence_dir, out_dir, poses = "groundtruth", labels_path, crop = "aabb", crop_when = "exit";
  std::vector<std::string> keep, drop;

  po::options_description options("semap map options");
  options.add_options()
      ("sequence", po::value(&sequence_dir)->required()->value_name("DIR"),
       "recorded sequence (TUM rgb.txt/depth.txt, 7-Scenes or Redwood layout)")
      ("out,o", po::value(&out_dir)->required()->value_name("DIR"), "output directory (created or replaced)")
      ("poses", po::value(&poses)->default_value(poses)->value_name("SRC"),
       "camera poses: 'groundtruth' (groundtruth.txt of the sequence) or a TUM trajectory FILE")
      ("labels", po::value(&labels_path)->value_name("FILE"), "per-frame label probabilities [SEQ/labels.csv]")
      ("camera", po::value<std::string>()->value_name("NAME"),
       "intrinsics preset: default (525/525/319.5/239.5), fr1, fr2, fr3 [camera.yaml of the sequence]")
      ("fx", po::value<double>(), "focal length x [px] (overrides camera.yaml / preset)")
      ("fy", po::value<double>(), "focal length y [px]")
      ("cx", po::value<double>(), "principal point x [px]")
      ("cy", po::value<double>(), "principal point y [px]")
      ("width", po::value<int>(), "image width [px]")
      ("height", po::value<int>(), "image height [px]")
      ("depth-scale", po::value<double>(), "depth units per metre (TUM 5000, mm 1000)")
      ("top-n", po::value(&config.preselect.top_n)->default_value(config.preselect.top_n),
       "keep the N labels with the largest summed probability (Sec. III-B)")
      ("keep", po::value(&keep)->composing()->value_name("LABELS"), "labels always kept (repeat or comma-separate)")
      ("drop", po::value(&drop)->composing()->value_name("LABELS"), "labels removed by hand (repeat or comma-separate)")
      ("th1", po::value(&config.hysteresis.th1)->default_value(config.hysteresis.th1),
       "probability that opens a label's cycle (Algorithm 1)")
      ("th2", po::value(&config.hysteresis.th2)->default_value(config.hysteresis.th2),
       "probability the label must exceed to stay in its cycle; <= th1")
      ("crop", po::value(&crop)->default_value(crop), "crop box: aabb (world axes), obb (camera axes), none")
      ("crop-when", po::value(&crop_when)->default_value(crop_when),
       "exit: crop when a cycle ends (paper text); always: on every frame outside a cycle (Algorithm 1)")
      ("voxel", po::value(&config.voxel_m)->default_value(config.voxel_m), "voxel size of the clouds [m]")
      ("stride", po::value(&config.cloud.stride)->default_value(config.cloud.stride), "use every N-th pixel")
      ("min-depth", po::value(&config.cloud.min_depth_m)->default_value(config.cloud.min_depth_m), "[m]")
      ("max-depth", po::value(&config.cloud.max_depth_m)->default_value(config.cloud.max_depth_m), "[m]")
      ("max-dt", po::value(&config.max_dt_s)->default_value(config.max_dt_s),
       "time window matching depth, labels and poses to color frames [s]");
  // --method posts (issue 4): detections.csv boxes become posts.
  std::string method = "hysteresis", detections_path, influence = "linear";
  PostsConfig posts_config;
  po::options_description posts_options("posts method options (--method posts)");
  posts_options.add_options()
      ("method", po::value(&method)->default_value(method),
       "hysteresis (labels.csv, Escalona et al.) or posts (detections.csv boxes -> posts -> influence)")
      ("detections", po::value(&detections_path)->value_name("FILE"), "detector boxes [SEQ/detections.csv]")
      ("beams", po::value(&posts_config.beams)->default_value(posts_config.beams),
       "K: a K x K grid of beams per box (1 = the box centre)")
      ("box-shrink", po::value(&posts_config.box_shrink)->default_value(posts_config.box_shrink),
       "share of the box width/height trimmed on each side for K > 1")
      ("max-range", po::value(&posts_config.max_range_m)->default_value(posts_config.max_range_m),
       "beam walk length before falling back to the frame's depth [m]")
      ("post-merge", po::value(&posts_config.post_merge_m)->default_value(posts_config.post_merge_m),
       "merge same-label posts closer than this; 0 = one voxel [m]")
      ("post-decay", po::value(&posts_config.decay)->default_value(posts_config.decay),
       "strength a post loses per unsupported observation (0 = keep all posts)")
      ("radius", po::value(&posts_config.influence.radius_m)->default_value(posts_config.influence.radius_m),
       "influence radius D [m]")
      ("influence", po::value(&influence)->default_value(influence), "linear or gaussian (Sec. IV-C)")
      ("epsilon", po::value(&posts_config.influence.epsilon_per_m2)->default_value(posts_config.influence.epsilon_per_m2),
       "epsilon of the gaussian influence [1/m^2]")
      ("score-weight", po::bool_switch(&posts_config.influence.score_weight),
       "weight each post's influence by its mean score")
      ("min-influence", po::value(&posts_config.influence.min_influence)->default_value(posts_config.influence.min_influence),
       "points below this influence stay unlabeled");
  options.add(posts_options);
  po::positional_options_description positional;
  positional.add("sequence", 1);
  po::variables_map vm;
  const Command command{"map", "semap map SEQ_DIR --out DIR [options]", kExamples};
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;

  config.preselect.keep = SplitList(keep);
  config.preselect.drop = SplitList(drop);
  config.hysteresis.crop = ParseCropBox(crop);
  config.hysteresis.crop_when = ParseCropWhen(crop_when);
  Validate(config);
  if (method == "posts") {
    posts_config.influence.kind = ParseInfluenceKind(influence);
    if (detections_path.empty()) detections_path = (fs::path(sequence_dir) / "detections.csv").string();
    return RunMapPosts(vm, sequence_dir, out_dir, poses, detections_path, config, posts_config);
  }
  if (method != "hysteresis") throw UsageError("--method", "expected 'hysteresis' or 'posts'");
  if (labels_path.empty()) labels_path = (fs::path(sequence_dir) / "labels.csv").string();

  SequenceOptions sequence_options;
  sequence_options.max_dt_s = config.max_dt_s;
  sequence_options.intrinsics = CameraFromFlags(vm, sequence_dir);
  const Sequence sequence = OpenSequence(sequence_dir, sequence_options);
  if (!fs::exists(labels_path)) throw InputError(labels_path, "missing (labels.csv, or give --labels FILE)");

  OutputDir out(out_dir);
  const bool quiet = vm["quiet"].as<bool>();
  Progress progress("frames", static_cast<int>(sequence.frames.size()), quiet);
  std::unique_ptr<HysteresisMapper> mapper;
  const MapResult result = MapSequence(sequence, labels_path, PoseOptions{poses}, config, mapper,
                                       [&](int done, int) { progress.Update(done); });
  progress.Finish();

  const std::string config_text = ConfigText(vm, {"config", "help", "quiet"});
  WriteMapOutputs(out, result, *mapper, config, config_text);
  WriteTextAtomic(out.Path("config.ini"), config_text);
  out.Commit();

  std::cout << "semap map: " << result.frames_integrated << " frames (" << result.frames_without_pose
            << " without pose skipped), " << result.label_names.size() << " labels, "
            << mapper->map().size() << " voxels\n";
  for (size_t l = 0; l < result.label_names.size(); ++l) {
    std::cout << "  " << result.label_names[l] << ": " << mapper->label_clouds().PointCount(static_cast<int>(l))
              << " points\n";
  }
  std::cout << "outputs in " << out.final_dir() << "/ (map.pcd, map.ply, labels/, summary.json)\n";
  return kOk;
}

}  // namespace semap::cli

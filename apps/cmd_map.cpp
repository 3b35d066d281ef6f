// semap map: a recorded sequence + per-frame labels -> per-label clouds and a
// labeled map (the hysteresis method of Escalona et al.).
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "semap/base/error.hpp"
#include "semap/mapping/map_output.hpp"
#include "semap/mapping/pipeline.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap map SEQ --out out/seq                       # ICP poses (default), hysteresis\n"
    "  semap map data/sample --out out/gt --poses groundtruth\n"
    "  semap map data/sample --out out/posts --method posts --poses groundtruth --beams 3\n"
    "  semap map rgbd_dataset_freiburg1_desk --camera fr1 --poses groundtruth --out out/desk\n"
    "  semap map seq --out out/seq --top-n 10 --drop \"web site\" --th1 0.5 --th2 0.3 --crop obb\n"
    "  semap map seq --out out/seq2 --config out/seq/config.ini --crop-when always\n";

/// Camera: --camera preset, else camera.yaml; single flags override fields.
/// Sets the options' intrinsics and their source when any flag is given.
void CameraFromFlags(const po::variables_map& vm, const std::string& sequence_dir, SequenceOptions& options) {
  const char* fields[] = {"fx", "fy", "cx", "cy", "width", "height", "depth-scale"};
  std::string given;
  for (const char* f : fields) {
    if (vm.count(f)) given += std::string(given.empty() ? "" : ", ") + "--" + f;
  }
  if (!vm.count("camera") && given.empty()) return;
  Intrinsics k;
  std::string source;
  const std::string yaml = (fs::path(sequence_dir) / "camera.yaml").string();
  if (vm.count("camera")) {
    k = IntrinsicsPreset(vm["camera"].as<std::string>());
    source = "preset " + vm["camera"].as<std::string>();
  } else if (fs::exists(yaml)) {
    std::string filled;
    k = LoadIntrinsics(yaml, &filled);
    source = filled.empty() ? "camera.yaml" : "camera.yaml (" + filled + ")";
  } else {
    source = "the 'default' preset (no camera.yaml)";
  }
  if (vm.count("fx")) k.fx = vm["fx"].as<double>();
  if (vm.count("fy")) k.fy = vm["fy"].as<double>();
  if (vm.count("cx")) k.cx = vm["cx"].as<double>();
  if (vm.count("cy")) k.cy = vm["cy"].as<double>();
  if (vm.count("width")) k.width = vm["width"].as<int>();
  if (vm.count("height")) k.height = vm["height"].as<int>();
  if (vm.count("depth-scale")) k.depth_scale = vm["depth-scale"].as<double>();
  try {
    Validate(k);
  } catch (const UsageError& e) {
    const std::string flag = e.field() == "depth_scale" ? "--depth-scale" : "--" + e.field();
    throw UsageError(flag, std::string(e.what()).substr(e.field().size() + 2) + " (intrinsics from " + source + ")");
  }
  options.intrinsics = k;
  options.intrinsics_source = given.empty() ? source : source + " with " + given;
}

}  // namespace

int RunMap(int argc, char** argv) {
  MapConfig config;
  PoseConfig poses;
  MapInputs inputs;
  std::string sequence_dir, out_dir, method = "hysteresis", crop = "aabb", crop_when = "exit";
  std::string icp = ToString(poses.registration.method), on_failure = "skip", influence = "linear";
  std::vector<std::string> keep, drop;

  po::options_description options("semap map options");
  options.add_options()
      ("sequence", po::value(&sequence_dir)->required()->value_name("DIR"),
       "recorded sequence (TUM rgb.txt/depth.txt, 7-Scenes or Redwood layout)")
      ("out,o", po::value(&out_dir)->required()->value_name("DIR"), "output directory (created or replaced)")
      ("method", Bound(&method), "hysteresis (classifier labels.csv) or posts (detector detections.csv)")
      ("poses", Bound(&poses.source)->value_name("SRC"),
       "camera poses: icp (register the frames), groundtruth (groundtruth.txt of the sequence), "
       "or a TUM trajectory FILE")
      ("labels", po::value(&inputs.labels_path)->value_name("FILE"), "per-frame label probabilities [SEQ/labels.csv]")
      ("detections", po::value(&inputs.detections_path)->value_name("FILE"),
       "posts: detector boxes [SEQ/detections.csv]")
      ("camera", po::value<std::string>()->value_name("NAME"),
       "intrinsics preset: default (525/525/319.5/239.5), fr1, fr2, fr3 [camera.yaml of the sequence]")
      ("fx", po::value<double>(), "focal length x [px] (overrides camera.yaml / preset)")
      ("fy", po::value<double>(), "focal length y [px]")
      ("cx", po::value<double>(), "principal point x [px]")
      ("cy", po::value<double>(), "principal point y [px]")
      ("width", po::value<int>(), "image width [px]")
      ("height", po::value<int>(), "image height [px]")
      ("depth-scale", po::value<double>(), "depth units per metre (TUM 5000, mm 1000)")
      ("top-n", Bound(&config.preselect.top_n),
       "keep the N labels with the largest summed probability (Sec. III-B)")
      ("keep", po::value(&keep)->composing()->value_name("LABELS"), "labels always kept (repeat or comma-separate)")
      ("drop", po::value(&drop)->composing()->value_name("LABELS"), "labels removed by hand (repeat or comma-separate)")
      ("th1", Bound(&config.hysteresis.th1),
       "probability that opens a label's cycle (Algorithm 1)")
      ("th2", Bound(&config.hysteresis.th2),
       "probability the label must exceed to stay in its cycle; <= th1")
      ("crop", Bound(&crop), "crop box: aabb (world axes), obb (camera axes), none")
      ("crop-when", Bound(&crop_when),
       "exit: crop when a cycle ends (paper text); always: on every frame outside a cycle (Algorithm 1)")
      ("voxel", Bound(&config.voxel_m), "voxel size of the clouds [m]")
      ("stride", Bound(&config.cloud.stride), "use every N-th pixel")
      ("min-depth", Bound(&config.cloud.min_depth_m), "[m]")
      ("max-depth", Bound(&config.cloud.max_depth_m), "[m]")
      ("max-dt", Bound(&config.max_dt_s),
       "time window matching depth, labels and poses to color frames [s]");
  po::options_description icp_options("Registration (--poses icp)");
  RegistrationConfig& reg = poses.registration;
  icp_options.add_options()
      ("icp", Bound(&icp), "projective (semap's, default), point-to-point, point-to-plane, gicp (PCL)")
      ("init-poses", po::value(&poses.init_poses)->value_name("FILE"),
       "TUM trajectory used as the motion prior (external odometry) instead of constant velocity")
      ("on-icp-failure", Bound(&on_failure), "skip: failed frames are not integrated; integrate: they are")
      ("icp-voxel", Bound(&reg.voxel_m), "voxel of the local model and of the PCL methods' clouds [m]")
      ("icp-iterations", Bound(&reg.max_iterations), "Gauss-Newton steps at the finest level (projective)")
      ("icp-downsample", Bound(&reg.finest_halvings),
       "halvings of the depth image for the finest ICP level (-1: keep it >= 160 px wide)")
      ("max-correspondence", Bound(&reg.max_correspondence_m), "max distance of an associated pair [m]")
      ("icp-max-depth", Bound(&reg.max_depth_m), "depth used for registration up to [m]")
      ("min-inlier-ratio", Bound(&reg.min_inlier_ratio), "registration fails below this inlier share")
      ("max-rmse", Bound(&reg.max_rmse_m), "registration fails above this RMSE [m]")
      ("filter-depth", Bound(&reg.filter_depth), "edge-preserving depth filter before registration (true/false)")
      ("depth-filter-radius", Bound(&reg.depth_filter.radius_px), "its window half-size [px]")
      ("depth-filter-sigma-space", Bound(&reg.depth_filter.sigma_space_px), "its spatial sigma [px]")
      ("depth-filter-sigma-depth", Bound(&reg.depth_filter.sigma_depth_m), "its range sigma at 1 m, scaled by z^2 [m]")
      ("icp-min-depth", Bound(&reg.min_depth_m), "depth used for registration from [m]")
      ("pyramid-levels", Bound(&reg.pyramid_levels), "image pyramid levels (projective)")
      ("huber", Bound(&reg.huber_m), "Huber threshold of the point-to-plane residual at 1 m depth (projective) [m]")
      ("noise-exponent", Bound(&reg.noise_exponent),
       "projective: depth noise grows as z^this; residuals are weighted by its inverse square; 0 = unweighted")
      ("photometric-scale", Bound(&reg.photometric_scale_m),
       "projective: weight of the photometric term against the previous frame's image: an intensity step of 1 counts as this residual; 0 = depth only [m]")
      ("max-normal-angle", Bound(&reg.max_normal_angle_deg), "max angle between associated normals (projective) [deg]")
      ("pcl-iterations", Bound(&reg.pcl_max_iterations), "iterations of the PCL methods")
      ("model-window", Bound(&reg.model_window_frames), "frames a local-model voxel survives unseen")
      ("min-valid-pixels", Bound(&reg.min_valid_pixels), "registration fails with fewer valid depth pixels")
      ("min-conditioning", Bound(&reg.min_conditioning),
       "registration fails below this lambda_min/lambda_max of the normal equations (degenerate geometry)")
      ("max-prior-deviation", Bound(&reg.max_prior_deviation_m), "registration fails if it moves farther from the prior [m]")
      ("max-prior-deviation-deg", Bound(&reg.max_prior_deviation_deg), "... or turns farther from it [deg]")
      ("reseed-after-failures", Bound(&reg.reseed_after_failures),
       "restart the local model after this many failed frames in a row");
  po::options_description posts_options("Posts (--method posts)");
  PostsConfig& pc = config.posts;
  posts_options.add_options()
      ("beams", Bound(&pc.beams), "K: a K x K grid of beams per box (1 = the box centre)")
      ("box-shrink", Bound(&pc.box_shrink), "share of the box trimmed on each side for K > 1")
      ("max-range", Bound(&pc.max_range_m), "beam length before falling back to the frame's depth [m]")
      ("post-merge", Bound(&pc.post_merge_m), "same-label posts closer than this merge; 0 = one voxel [m]")
      ("post-decay", Bound(&pc.decay), "strength lost per unsupported view (0 = keep all posts)")
      ("post-remove-below", Bound(&pc.remove_below), "a post whose strength falls below this is removed")
      ("radius", Bound(&pc.influence.radius_m), "D: influence radius of a post [m]")
      ("influence", Bound(&influence), "linear (nth-root formula) or gaussian (RBF)")
      ("epsilon", Bound(&pc.influence.epsilon_per_m2), "eps of the gaussian formula [1/m^2]")
      ("score-weight", po::bool_switch(&pc.influence.score_weight), "weight each post's term by its detection score")
      ("min-influence", Bound(&pc.influence.min_influence), "points below this stay unlabeled");
  options.add(icp_options).add(posts_options);
  po::positional_options_description positional;
  positional.add("sequence", 1);
  po::variables_map vm;
  const Command command{"map", "semap map SEQ_DIR --out DIR [options]", kExamples};
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;

  config.method = ParseMapMethod(method);
  reg.method = ParseIcpMethod(icp);
  if (on_failure != "skip" && on_failure != "integrate") {
    throw UsageError("--on-icp-failure", "expected skip or integrate, got '" + on_failure + "'");
  }
  poses.integrate_failed = on_failure == "integrate";
  pc.influence.kind = ParseInfluenceKind(influence);
  config.preselect.keep = SplitList(keep);
  config.preselect.drop = SplitList(drop);
  config.hysteresis.crop = ParseCropBox(crop);
  config.hysteresis.crop_when = ParseCropWhen(crop_when);
  Validate(config);
  if (poses.source == "icp") Validate(reg);
  if (inputs.labels_path.empty()) inputs.labels_path = (fs::path(sequence_dir) / "labels.csv").string();
  if (inputs.detections_path.empty()) inputs.detections_path = (fs::path(sequence_dir) / "detections.csv").string();

  SequenceOptions sequence_options;
  sequence_options.max_dt_s = config.max_dt_s;
  CameraFromFlags(vm, sequence_dir, sequence_options);
  const Sequence sequence = OpenSequence(sequence_dir, sequence_options);
  if (sequence.intrinsics_defaulted && !vm["quiet"].as<bool>()) {
    PrintNote("intrinsics from " + sequence.intrinsics_source + ": " + Describe(sequence.intrinsics));
  }
  if (config.method == MapMethod::kHysteresis && !fs::exists(inputs.labels_path)) {
    throw InputError(inputs.labels_path, "missing (labels.csv, or give --labels FILE)");
  }
  if (config.method == MapMethod::kPosts && !fs::exists(inputs.detections_path)) {
    throw InputError(inputs.detections_path, "missing (detections.csv, or give --detections FILE)");
  }

  OutputRules rules{"map", "--out", {sequence_dir}, {inputs.labels_path, inputs.detections_path}};
  for (const std::string& file : {poses.source, poses.init_poses}) {
    if (fs::exists(file)) rules.read.push_back(file);
  }
  if (vm.count("config")) rules.read.push_back(vm["config"].as<std::string>());
  OutputDir out(out_dir, rules);
  const bool quiet = vm["quiet"].as<bool>();
  Progress progress("frames", static_cast<int>(sequence.frames.size()), quiet);
  std::unique_ptr<Mapper> mapper;
  const MapResult result =
      MapSequence(sequence, inputs, poses, config, mapper, [&](int done, int) { progress.Update(done); });
  progress.Finish();

  const std::string config_text = ConfigText(vm, {"config", "help", "quiet"});
  WriteMapOutputs(out, result, *mapper, config, poses, config_text);
  WriteTextAtomic(out.Path("config.ini"), config_text);
  ThrowIfInterrupted();
  out.Commit();

  const auto& names = mapper->label_names();
  std::cout << "semap map (" << ToString(config.method) << ", poses " << poses.source << "): "
            << result.frames_integrated << " frames integrated";
  if (result.frames_without_pose) std::cout << ", " << result.frames_without_pose << " without pose skipped";
  if (poses.source == "icp") {
    std::cout << ", " << result.frames_failed_registration << " failed registration ("
              << result.frames_skipped_failed << " skipped)";
  }
  std::cout << "; " << names.size() << " labels, " << mapper->map().size() << " voxels\n";
  if (const PostMap* posts = mapper->posts()) {
    std::cout << "  posts: " << result.posts.beams_cast << " beams, " << posts->size() << " posts ("
              << result.posts.merged << " merged, " << result.posts.removed << " removed), "
              << mapper->points_labeled() << " points labeled, " << mapper->points_unlabeled() << " unlabeled\n";
  }
  for (size_t l = 0; l < names.size(); ++l) {
    std::cout << "  " << names[l] << ": " << mapper->label_clouds().PointCount(static_cast<int>(l)) << " points\n";
  }
  std::cout << "outputs in " << out.final_dir() << "/ (map.pcd, map.ply, labels/, summary.json)\n";
  return kOk;
}

}  // namespace semap::cli

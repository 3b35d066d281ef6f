// semap map: a recorded sequence + per-frame labels -> per-label clouds and a
// labeled map (the hysteresis method of Escalona et al.).
#include <filesystem>
#include <future>
#include <iostream>
#include <optional>

#include <opencv2/core.hpp>

#include "cli.hpp"
#include "network_options.hpp"
#include "semap/base/error.hpp"
#include "semap/network/sequence_inference.hpp"
#include "semap/mapping/map_output.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/registration/registration_settings.hpp"
#include "semap/mapping/pipeline.hpp"
#include "semap/mapping/posts_method.hpp"
#include "semap/objects/objects_file.hpp"
#include "semap/objects/objects_settings.hpp"
#include "semap/plots/world_view.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap map SEQ --out out/seq                       # ICP poses (default), hysteresis\n"
    "  semap map data/sample --out out/gt --poses groundtruth\n"
    "  semap map data/sample --out out/posts --method posts --poses groundtruth --beams 3\n"
    "  semap map rgbd_dataset_freiburg1_desk --camera fr1 --poses groundtruth --out out/desk\n"
    "  semap map seq --out out/seq --top-n 10 --drop \"web site\" --th1 0.5 --th2 0.3 --crop obb\n"
    "  semap map seq --out out/seq2 --config out/seq/config.ini --crop-when always\n"
    "  semap map seq --out out/cls --classifier squeezenet.caffemodel --classifier-config deploy.prototxt \\\n"
    "      --classifier-preset squeezenet1.0 --drop-file irrelevant.txt\n"
    "  semap map seq --out out/det --detector yolo-fastest-1.1-xl.weights --detector-config yolo-fastest-1.1-xl.cfg \\\n"
    "      --detector-preset yolo-fastest-1.1-xl\n";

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

enum class NetworkChoice { kNone, kClassifier, kDetector };

/// Which network runs inline (--classifier or --detector) and the method it
/// feeds: --detector selects posts unless --method says otherwise. Throws
/// UsageError for both networks, a network with a file of its output
/// (--labels, --detections), or a method that reads the other network's output.
NetworkChoice ChooseNetwork(const po::variables_map& vm, const ClassifierConfig& classifier,
                            const DetectorConfig& detector, MapConfig& config) {
  const bool classify = !classifier.files.model.empty(), detect = !detector.files.model.empty();
  if (classify && detect) {
    throw UsageError("--detector", "give one network: --classifier (hysteresis) or --detector (posts)");
  }
  // A network's own flag without the network would be ignored: say so.
  for (const auto& [key, value] : vm) {
    for (const auto& [prefix, given] : {std::pair{std::string("classifier-"), classify},
                                        std::pair{std::string("detector-"), detect}}) {
      if (!given && key.rfind(prefix, 0) == 0 && !value.defaulted()) {
        throw UsageError("--" + key, "needs --" + prefix.substr(0, prefix.size() - 1) + " MODEL");
      }
    }
  }
  if (!classify && !detect) return NetworkChoice::kNone;
  const std::string flag = classify ? "--classifier" : "--detector";
  if (classify && vm.count("labels")) throw UsageError("--labels", "cannot be given with --classifier, which makes them");
  if (detect && vm.count("detections")) {
    throw UsageError("--detections", "cannot be given with --detector, which makes them");
  }
  if (detect && vm["method"].defaulted()) config.method = "posts";
  const LabelSource needs = FindLabelingMethod(config.method).source;
  if (classify && needs != LabelSource::kClassifier) {
    throw UsageError(flag, "feeds label probabilities, but --method " + config.method + " reads detector boxes");
  }
  if (detect && needs != LabelSource::kDetector) {
    throw UsageError(flag, "feeds detector boxes, but --method " + config.method + " reads label probabilities");
  }
  if (classify) {
    RequireClasses(classifier.classes, "classifier-");
    Validate(classifier, "classifier-");
  } else {
    RequireClasses(detector.classes, "detector-");
    Validate(detector, "detector-");
  }
  return classify ? NetworkChoice::kClassifier : NetworkChoice::kDetector;
}

/// summary.json's "network" block.
nlohmann::json NetworkJson(const std::string& kind, const NetworkFiles& files, const po::variable_value& preset,
                           const InferenceTimes& time) {
  return {{"kind", kind},
          {"model", files.model},
          {"config", files.config},
          {"preset", preset.empty() ? "" : preset.as<std::string>()},
          {"network_ms", time.network_ms},
          {"total_ms", time.total_ms}};
}

/// Runs the classifier over every frame and writes OUT/labels.csv; returns
/// summary.json's "network" block.
nlohmann::json ClassifyFirst(const Sequence& sequence, Classifier& classifier, const po::variables_map& vm,
                             const OutputDir& out, bool quiet) {
  Progress progress("classified", static_cast<int>(sequence.frames.size()), quiet);
  const ClassifiedSequence classified =
      ClassifySequence(sequence, classifier, [&](int done, int) { progress.Update(done); });
  progress.Finish();
  WriteFileAtomic(out.Path("labels.csv"), [&](std::ostream& o) { WriteLabelsCsv(o, classified.table); });
  nlohmann::json network = NetworkJson("classifier", classifier.config().files, vm["classifier-preset"], classified.time);
  network["softmax_applied"] = classified.softmax_applied;
  return network;
}

/// The lines semap map prints on stdout after a run.
void PrintSummary(const MapRun& run, const MapConfig& config, const PoseConfig& poses, const nlohmann::json& network,
                  const std::string& out_dir) {
  const MapResult& result = run.result;
  const LabelingMethod& labeling = run.mapper.method();
  const auto& names = labeling.label_names();
  std::cout << "semap map (" << config.method << ", poses " << poses.source << "): " << result.frames_integrated
            << " frames integrated";
  if (result.frames_without_pose) std::cout << ", " << result.frames_without_pose << " without pose skipped";
  if (poses.source == "icp") {
    std::cout << ", " << result.frames_failed_registration << " failed registration ("
              << result.frames_skipped_failed << " skipped)";
  }
  std::cout << "; " << names.size() << " labels, " << run.mapper.map().size() << " voxels\n";
  if (poses.source == "icp") {
    const LoopClosureReport& l = result.loop_closure;
    const bool checked = !result.photometric_reason.empty();
    std::printf("  registration: photometric term %s%s%s%s; %d loop edges", result.photometric.c_str(),
                checked ? " (" : "", result.photometric_reason.c_str(), checked ? ")" : "", l.loops);
    if (l.optimized) {
      std::printf(", poses optimized (largest move %.3f m), map rebuilt from them", l.max_correction_m);
    }
    std::printf("\n");
  }
  if (!network.is_null()) {
    const double network_ms = network["network_ms"].get<double>();
    std::printf("  %s %s: %.1f ms/frame in the network (%s)\n", network["kind"].get<std::string>().c_str(),
                config.method == "posts" ? "inline" : "first pass", network_ms / std::max(1, result.frames_total),
                network["kind"] == "classifier" ? "labels.csv written to the output" : "detections.csv written to the output");
  }
  if (const std::string figures = labeling.Describe(); !figures.empty()) std::cout << "  " << figures << "\n";
  for (size_t l = 0; l < names.size(); ++l) {
    std::cout << "  " << names[l] << ": " << labeling.label_clouds().PointCount(static_cast<int>(l)) << " points\n";
  }
  std::cout << "outputs in " << out_dir << "/ (map.pcd, map.ply, labels/, summary.json)\n";
}

// The objects step on a finished run (its labels are replaced by the refined ones).
ObjectsStepResult RunObjects(MapRun& run, const ObjectsStepConfig& config, const MapGeometry* geometry) {
  std::vector<Eigen::Isometry3d> poses_T_W_C;
  for (const StampedPose& p : run.result.poses) poses_T_W_C.push_back(p.T_W_C);
  return RunObjectsStep(run.mapper.map(), run.mapper.method(), poses_T_W_C, run.result.intrinsics, config, geometry);
}

nlohmann::json ObjectsJson(const ObjectsStepResult& r, const std::vector<std::string>& names,
                           const SettingTable& settings) {
  if (!r.ran) return {{"ran", false}};
  nlohmann::json j = ObjectsSummary(r, names);
  j["settings"] = SettingsJson(settings);
  return j;
}

void PrintObjects(const ObjectsStepResult& r, const std::vector<std::string>& names) {
  if (!r.ran) return;
  std::printf("  objects: %s (%.0f ms); objects.json, objects.csv, objects/\n", DescribeObjects(r, names).c_str(),
              r.planes_ms + r.segments_ms + r.refine_ms + r.objects_ms);
}

}  // namespace

int RunMap(int argc, char** argv) {
  MapConfig config;
  PoseConfig poses;
  MapInputs inputs;
  std::string sequence_dir, out_dir;

  po::options_description options("semap map options");
  options.add_options()
      ("sequence", po::value(&sequence_dir)->required()->value_name("DIR"),
       "recorded sequence (TUM rgb.txt/depth.txt, 7-Scenes or Redwood layout)")
      ("out,o", po::value(&out_dir)->required()->value_name("DIR"), "output directory (created or replaced)")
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
      ("depth-scale", po::value<double>(), "depth units per metre (TUM 5000, mm 1000)");
  // Every setting once, from the tables; --help groups registration and posts.
  const SettingTable settings = MapSettings(config, poses);
  const SettingTable registration = Settings(poses.registration), posts = Settings(config.posts);
  ObjectsStepConfig objects_config;
  const SettingTable objects_settings = Settings(objects_config);
  SettingTable grouped = registration;
  Append(grouped, posts);
  AddSettings(options, Except(settings, grouped));
  po::options_description objects_options("Objects (planes, label refinement, instances)");
  AddSettings(objects_options, objects_settings);
  po::options_description icp_options("Registration (--poses icp)");
  AddSettings(icp_options, registration);
  po::options_description posts_options("Posts (--method posts)");
  AddSettings(posts_options, posts);
  ClassifierConfig classifier;
  DetectorConfig detector;
  po::options_description classifier_options("Classifier run inline (hysteresis; instead of --labels)");
  const SettingTable classifier_settings = AddClassifierOptions(classifier_options, classifier, "classifier-", argc, argv);
  po::options_description detector_options("Detector run inline (posts; instead of --detections)");
  const SettingTable detector_settings = AddDetectorOptions(detector_options, detector, "detector-", argc, argv);
  options.add(icp_options).add(posts_options).add(objects_options).add(classifier_options).add(detector_options);
  po::positional_options_description positional;
  positional.add("sequence", 1);
  po::variables_map vm;
  const Command command{"map", "semap map SEQ_DIR --out DIR [options]", kExamples};
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;

  const NetworkChoice network = ChooseNetwork(vm, classifier, detector, config);
  Validate(config);
  Validate(poses);
  objects_config.objects.threads = config.threads;  // one --threads for the run
  Validate(objects_config);
  if (inputs.labels_path.empty()) inputs.labels_path = (fs::path(sequence_dir) / "labels.csv").string();
  if (inputs.detections_path.empty()) inputs.detections_path = (fs::path(sequence_dir) / "detections.csv").string();

  SequenceOptions sequence_options;
  sequence_options.max_dt_s = config.max_dt_s;
  CameraFromFlags(vm, sequence_dir, sequence_options);
  const Sequence sequence = OpenSequence(sequence_dir, sequence_options);
  // A map in its first camera's frame, or in a ground truth's whose +y is
  // down, has no floor at the lowest z and no walls along z.
  objects_config.planes.z_up =
      MapZIsUp(poses.source, poses.initial_pose, sequence.groundtruth ? *sequence.groundtruth : Trajectory{});
  if (sequence.intrinsics_defaulted && !vm["quiet"].as<bool>()) {
    PrintNote("intrinsics from " + sequence.intrinsics_source + ": " + Describe(sequence.intrinsics));
  }
  // An inline network is loaded before anything is written.
  cv::setNumThreads(config.threads);
  std::optional<Classifier> classifier_net;
  std::optional<Detector> detector_net;
  if (network == NetworkChoice::kClassifier) classifier_net.emplace(classifier);
  if (network == NetworkChoice::kDetector) {
    detector_net.emplace(detector);
    inputs.detect = [&](const cv::Mat& color) { return detector_net->Detect(color); };
  }
  if (network == NetworkChoice::kNone) RequireLabelInput(FindLabelingMethod(config.method).source, inputs);

  OutputRules rules{"map", "--out", {sequence_dir}, {inputs.labels_path, inputs.detections_path}};
  for (const std::string& file : {config.preselect.keep_file, config.preselect.drop_file, classifier.files.model,
                                  classifier.files.config, detector.files.model, detector.files.config}) {
    if (!file.empty()) rules.read.push_back(file);
  }
  for (const std::string& file : {poses.source, poses.init_poses}) {
    if (fs::exists(file)) rules.read.push_back(file);
  }
  if (vm.count("config")) rules.read.push_back(vm["config"].as<std::string>());
  OutputDir out(out_dir, rules);
  const bool quiet = vm["quiet"].as<bool>();
  // The classifier runs first: preselection (Sec. III-B) needs every frame's labels.
  nlohmann::json network_json;
  if (classifier_net) {
    network_json = ClassifyFirst(sequence, *classifier_net, vm, out, quiet);
    inputs.labels_path = out.Path("labels.csv");
  }
  Progress progress("frames", static_cast<int>(sequence.frames.size()), quiet);
  // The objects step's geometry (planes, segments) needs the map only: it is
  // found while the labeling method finishes.
  std::optional<MapGeometry> geometry;
  std::function<void(const VoxelMap&)> find_geometry;
  if (NeedsGeometry(objects_config, config.method)) {
    find_geometry = [&](const VoxelMap& map) { geometry = FindMapGeometry(map, objects_config); };
  }
  MapRun run = MapSequence(sequence, inputs, poses, config, [&](int done, int) { progress.Update(done); },
                           find_geometry);
  progress.Finish();
  // The files the objects step does not change are written while it runs
  // (it keeps one core busy); with --threads 1 after it.
  // An object's centroid leaves out the voxels of too few depth samples.
  objects_config.objects.centroid_min_samples = MinVoxelSamples(config.posts.min_voxel_samples, run.result.intrinsics);
  std::future<RunFileTimes> run_files;
  if (config.threads > 1) run_files = std::async(std::launch::async, [&] { return WriteRunFiles(out, run, config); });
  const ObjectsStepResult objects = RunObjects(run, objects_config, geometry ? &*geometry : nullptr);
  geometry.reset();  // 6 bytes a voxel, not needed by the outputs
  const RunFileTimes run_file_times = run_files.valid() ? run_files.get() : WriteRunFiles(out, run, config);
  if (detector_net) {
    network_json = NetworkJson("detector", detector.files, vm["detector-preset"],
                               {0, run.result.time.network_ms, run.result.total_ms});
    network_json["output"] = ToString(detector_net->output());
    network_json["boxes"] = run.result.detections.size();
  }

  SettingTable all_settings = settings;
  Append(all_settings, objects_settings);
  if (classifier_net) Append(all_settings, classifier_settings);
  if (detector_net) Append(all_settings, detector_settings);
  const std::string config_text = ConfigText(vm, all_settings);
  std::vector<ObjectBox2D> boxes;
  for (const MapObject& o : objects.objects) boxes.push_back({o.id, o.label, o.aabb_min_W, o.aabb_max_W});
  WriteMapOutputs(out, run, config, poses, config_text, network_json,
                  ObjectsJson(objects, run.mapper.method().label_names(), objects_settings), boxes, &run_file_times);
  if (objects.ran) WriteObjectFiles(out, run.mapper.map(), objects.objects, run.mapper.method().label_names());
  WriteTextAtomic(out.Path("config.ini"), config_text);
  ThrowIfInterrupted();
  out.Commit();

  PrintSummary(run, config, poses, network_json, out.final_dir());
  if (!quiet) PrintObjects(objects, run.mapper.method().label_names());
  return kOk;
}

}  // namespace semap::cli

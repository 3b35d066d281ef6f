#include "network_options.hpp"

#include <filesystem>
#include <opencv2/core.hpp>

#include "semap/io/atomic_file.hpp"

#include "semap/base/error.hpp"
#include "semap/network/bundled.hpp"
#include "semap/network/preset.hpp"

namespace semap::cli {

namespace {

std::string KnownPresets(const std::string& kind) {
  std::string names;
  for (const std::string& name : BundledNames(BundledKind::kPreset)) {
    if (LoadPreset(name).kind == kind) names += (names.empty() ? "" : ", ") + name;
  }
  return names;
}

/// --model/--config (prefix "") or --classifier/--classifier-config.
void AddFiles(po::options_description& options, NetworkFiles& files, const std::string& prefix,
              const std::string& kind) {
  const std::string model_flag = prefix.empty() ? "model" : prefix.substr(0, prefix.size() - 1);
  options.add_options()
      (model_flag.c_str(), po::value(&files.model)->value_name("FILE"),
       ("the " + kind + "'s weights (.caffemodel, .onnx, .pb, .weights, ...)").c_str())
      ((prefix + "config").c_str(), po::value(&files.config)->value_name("FILE"),
       "its text description (.prototxt, .pbtxt, .cfg; none for ONNX)")
      ((prefix + "preset").c_str(), po::value<std::string>()->value_name("NAME"),
       ("preprocessing of a known model (" + KnownPresets(kind) + ") or a preset file").c_str());
}

template <typename Config>
SettingTable AddOptions(po::options_description& options, Config& config, const std::string& prefix, int argc,
                        char** argv, const std::string& kind) {
  const std::string preset_flag = "--" + prefix + "preset";
  if (const std::string preset = PeekFlag(argc, argv, preset_flag); !preset.empty()) {
    ApplyPreset(LoadPreset(preset, preset_flag), Settings(config), kind, preset_flag);
  }
  AddFiles(options, config.files, prefix, kind);
  SettingTable table = Settings(config, prefix);
  AddSettings(options, table);
  return table;
}

}  // namespace

SettingTable AddClassifierOptions(po::options_description& options, ClassifierConfig& config,
                                  const std::string& prefix, int argc, char** argv) {
  return AddOptions(options, config, prefix, argc, argv, "classifier");
}

SettingTable AddDetectorOptions(po::options_description& options, DetectorConfig& config, const std::string& prefix,
                                int argc, char** argv) {
  return AddOptions(options, config, prefix, argc, argv, "detector");
}

void AddNetworkRunOptions(po::options_description& options, po::positional_options_description& positional,
                          NetworkRun& run, const std::string& default_file) {
  options.add_options()
      ("sequence", po::value(&run.sequence_dir)->required()->value_name("DIR"), "recorded sequence")
      ("out,o", po::value(&run.out_path)->value_name("FILE"), ("file to write [SEQ/" + default_file + "]").c_str())
      ("threads", po::value(&run.threads)->default_value(run.threads), "threads of the network (OpenCV)");
  positional.add("sequence", 1);
}

Sequence StartNetworkRun(NetworkRun& run, const std::string& command, const std::string& default_file,
                         const NetworkFiles& files, const std::string& classes) {
  if (files.model.empty()) throw UsageError("--model", "is required (the network's weights file)");
  RequireClasses(classes, "");
  if (run.threads < 1 || run.threads > 256) throw UsageError("--threads", "must be in [1, 256]");
  if (run.out_path.empty()) run.out_path = (std::filesystem::path(run.sequence_dir) / default_file).string();
  Sequence sequence = OpenSequence(run.sequence_dir, {});
  RequireReplaceableFile(run.out_path, command, "--out");
  cv::setNumThreads(run.threads);
  return sequence;
}

void RequireClasses(const std::string& classes, const std::string& prefix) {
  if (classes.empty()) {
    throw UsageError("--" + prefix + "classes", "is required: a classes file (one class per line), a bundled list "
                                                "(imagenet-1k, coco-80, voc-20), or a --" + prefix + "preset");
  }
}

}  // namespace semap::cli

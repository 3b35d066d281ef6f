// semap classify: an image classifier (OpenCV dnn) over a sequence's color
// frames -> labels.csv, the per-frame label probabilities semap map reads.
#include <opencv2/core.hpp>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "network_options.hpp"
#include "semap/base/error.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/mapping/frame_labels.hpp"
#include "semap/network/sequence_inference.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap classify SEQ --preset squeezenet1.0 --model squeezenet.caffemodel --config deploy.prototxt\n"
    "  semap classify SEQ --model googlenet.caffemodel --config deploy.prototxt --preset googlenet --out l.csv\n"
    "  semap classify SEQ --model net.onnx --classes classes.txt --size 224x224 --mean 123.7,116.3,103.5 \\\n"
    "      --scale 0.017 --swap-rb --softmax on\n";

/// The labels with the largest summed probability, for the summary line.
std::string TopLabels(const LabelTable& table, int count) {
  PreselectConfig preselect;
  preselect.top_n = count;
  const Preselection selection = Preselect(table, preselect);
  std::string text;
  const double frames = static_cast<double>(std::max<Eigen::Index>(1, table.probabilities.rows()));
  for (int i = 0; i < count && i < static_cast<int>(selection.ranking.size()); ++i) {
    char item[160];
    std::snprintf(item, sizeof item, "%s%s %.3f", i ? ", " : "", selection.ranking[i].name.c_str(),
                  selection.ranking[i].summed_probability / frames);
    text += item;
  }
  return text;
}

}  // namespace

int RunClassify(int argc, char** argv) {
  ClassifierConfig config;
  NetworkRun run;
  po::options_description options("semap classify options");
  po::positional_options_description positional;
  AddNetworkRunOptions(options, positional, run, "labels.csv");
  AddClassifierOptions(options, config, "", argc, argv);
  po::variables_map vm;
  Command command{"classify", "semap classify SEQ_DIR --model FILE [--config FILE] --classes FILE [options]",
                  kExamples};
  command.settings_flag = "settings";
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  Validate(config);
  const Sequence sequence = StartNetworkRun(run, "classify", "labels.csv", config.files, config.classes);
  Classifier classifier(config);
  const bool quiet = vm["quiet"].as<bool>();
  Progress progress("frames", static_cast<int>(sequence.frames.size()), quiet);
  const ClassifiedSequence result =
      ClassifySequence(sequence, classifier, [&](int done, int) { progress.Update(done); });
  progress.Finish();
  std::ostringstream csv;
  WriteLabelsCsv(csv, result.table);
  ThrowIfInterrupted();
  WriteOwnedFile(run.out_path, "classify", csv.str());

  const double frames = static_cast<double>(result.table.timestamps.size());
  std::printf("semap classify: %zu frames, %.1f frames/s (network %.1f ms/frame), %zu classes, softmax %s\n",
              result.table.timestamps.size(), 1000.0 * frames / result.time.total_ms,
              result.time.network_ms / frames, classifier.names().size(),
              result.softmax_applied ? "applied" : "not applied (the output is a distribution)");
  std::printf("  most probable over the sequence: %s\n", TopLabels(result.table, 5).c_str());
  std::printf("wrote %s\n", run.out_path.c_str());
  return kOk;
}

}  // namespace semap::cli

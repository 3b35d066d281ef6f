// semap: semantic 3D maps from RGB-D sequences and neural-network labels.
// This file only dispatches subcommands and maps errors to exit codes.
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "semap/base/error.hpp"

namespace {

constexpr const char* kUsage =
    "Usage: semap <command> [options]\n"
    "\n"
    "Commands:\n"
    "  classify SEQ_DIR          run an image classifier on every frame -> labels.csv\n"
    "  detect SEQ_DIR            run an object detector on every frame -> detections.csv\n"
    "  map SEQ_DIR --out DIR     build per-label clouds and a labeled map of a sequence\n"
    "  synth OUT_DIR             render a synthetic labeled sequence with ground truth\n"
    "  eval semantic|trajectory  score a map against ground truth, or a trajectory\n"
    "  eval objects              score a map's object instances against ground truth\n"
    "  grid MAP_DIR              project a map to a 2D occupancy grid (ROS map_server)\n"
    "  render MAP_DIR --out F    draw the labeled map from the top, front or in perspective (PNG)\n"
    "  objects MAP_DIR --out DIR run the objects step again on a map (other settings)\n"
    "  query OUT_DIR             find a map's objects by label, place and size (objects.json)\n"
    "  batch MANIFEST            many semap map runs in parallel, or for GNU parallel / Slurm; one summary table\n"
    "\n"
    "  semap <command> --help    options and examples of a command\n"
    "  semap --version\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace semap::cli;
  // semap computes on the CPU: OpenCV is not to look for an OpenCL runtime
  // (it loads libOpenCL and its drivers at its first image call otherwise).
  // A user's own setting wins.
  setenv("OPENCV_OPENCL_RUNTIME", "disabled", 0);
  if (argc < 2) {
    std::cerr << kUsage;
    return kUsageError;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return kOk;
  }
  if (command == "--version") {
    std::cout << "semap " << SEMAP_VERSION << "\n";
    return kOk;
  }
  InstallInterruptHandlers();
  try {
    if (command == "map") return RunMap(argc - 1, argv + 1);
    if (command == "classify") return RunClassify(argc - 1, argv + 1);
    if (command == "detect") return RunDetect(argc - 1, argv + 1);
    if (command == "synth") return RunSynth(argc - 1, argv + 1);
    if (command == "eval") return RunEval(argc - 1, argv + 1);
    if (command == "grid") return RunGrid(argc - 1, argv + 1);
    if (command == "query") return RunQuery(argc - 1, argv + 1);
    if (command == "objects") return RunObjects(argc - 1, argv + 1);
    if (command == "render") return RunRender(argc - 1, argv + 1);
    if (command == "batch") return RunBatch(argc - 1, argv + 1);
    PrintError("unknown command '" + command + "'");
    std::cerr << kUsage;
    return kUsageError;
  } catch (const Interrupted& e) {
    PrintError(std::string("interrupted by ") + (e.signal == SIGINT ? "SIGINT" : "SIGTERM") +
               "; nothing was written");
    return 128 + e.signal;
  } catch (const semap::UsageError& e) {
    PrintError(e.what());
    return kUsageError;
  } catch (const std::exception& e) {
    PrintError(e.what());
    return kRuntimeError;
  }
}

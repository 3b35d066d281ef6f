// semap eval: dispatches to the evaluation subcommands.
#include <iostream>
#include <string>

#include "cli.hpp"

namespace semap::cli {

int RunEvalSemantic(int argc, char** argv);
int RunEvalTrajectory(int argc, char** argv);
int RunEvalObjects(int argc, char** argv);

int RunEval(int argc, char** argv) {
  constexpr const char* kUsage =
      "Usage: semap eval semantic --pred OUT_DIR --gt SEQ_DIR [options]\n"
      "       semap eval trajectory --est poses.txt --gt groundtruth.txt [options]\n"
      "       semap eval objects --pred OUT_DIR --gt SEQ_DIR [options]\n";
  if (argc < 2) {
    std::cerr << kUsage;
    return kUsageError;
  }
  const std::string what = argv[1];
  if (what == "--help" || what == "-h") {
    std::cout << kUsage;
    return kOk;
  }
  if (what == "semantic") return RunEvalSemantic(argc - 1, argv + 1);
  if (what == "trajectory") return RunEvalTrajectory(argc - 1, argv + 1);
  if (what == "objects") return RunEvalObjects(argc - 1, argv + 1);
  PrintError("unknown evaluation '" + what + "'");
  std::cerr << kUsage;
  return kUsageError;
}

}  // namespace semap::cli

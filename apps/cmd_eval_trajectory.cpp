// TEMPORARY development placeholder, replaced by the real subcommand.
#include "cli.hpp"

namespace semap::cli {

int RunEvalTrajectory(int, char**) {
  PrintError("not built yet");
  return kRuntimeError;
}

}  // namespace semap::cli

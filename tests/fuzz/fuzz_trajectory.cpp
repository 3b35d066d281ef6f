// Fuzzes ReadTumTrajectory: groundtruth.txt and --poses / --init-poses files.
#include "fuzz_support.hpp"
#include "semap/io/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("groundtruth.txt", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadTumTrajectory(path); });
  return 0;
}

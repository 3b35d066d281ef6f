// Fuzzes LoadIntrinsics: camera.yaml.
#include "fuzz_support.hpp"
#include "semap/io/camera.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("camera.yaml", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::LoadIntrinsics(path); });
  return 0;
}

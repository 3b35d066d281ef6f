// Fuzzes ReadDetections: detections.csv of the posts method (640x480 image).
#include "fuzz_support.hpp"
#include "semap/io/detections.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("detections.csv", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadDetections(path, semap::Intrinsics{}); });
  return 0;
}

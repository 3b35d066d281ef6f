// Fuzzes the 7-Scenes layout: the input is frame-000000.pose.txt (a 4x4
// camera-to-world matrix) of a one-frame sequence opened with OpenSequence.
#include "fuzz_support.hpp"
#include "semap/io/sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    const std::string d = semap::fuzz::ProcessDir() + "/7scenes";
    semap::fuzz::WriteImagePair(d + "/frame-000000.color.png", d + "/frame-000000.depth.png");
    return d;
  }();
  semap::fuzz::WriteInput("7scenes/frame-000000.pose.txt", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::OpenSequence(dir); });
  return 0;
}

// Fuzzes the Redwood / Open3D layout: the input is trajectory.log of a
// two-frame sequence (color/, depth/) opened with OpenSequence.
#include "fuzz_support.hpp"
#include "semap/io/sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    const std::string d = semap::fuzz::ProcessDir() + "/redwood";
    for (const char* name : {"000000.png", "000001.png"}) {
      semap::fuzz::WriteImagePair(d + "/color/" + name, d + "/depth/" + name);
    }
    return d;
  }();
  semap::fuzz::WriteInput("redwood/trajectory.log", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::OpenSequence(dir); });
  return 0;
}

// Fuzzes ReadTimedPathList: a TUM rgb.txt / depth.txt list.
#include "fuzz_support.hpp"
#include "semap/io/sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("rgb.txt", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadTimedPathList(path); });
  return 0;
}

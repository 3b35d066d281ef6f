// Fuzzes ReadLabelsCsv: labels.csv of the hysteresis method.
#include "fuzz_support.hpp"
#include "semap/io/labels.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("labels.csv", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadLabelsCsv(path); });
  return 0;
}

// Fuzzes ReadBeamEndsCsv: beam_ends.csv of a map output, read by `semap objects`.
#include "fuzz_support.hpp"
#include "semap/mapping/posts_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("beam_ends.csv", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadBeamEndsCsv(path, {"chair", "door", "desk"}); });
  return 0;
}

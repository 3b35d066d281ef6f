// Fuzzes ReadPostsCsv: posts.csv of a map output, read by `semap grid`.
#include "fuzz_support.hpp"
#include "semap/mapping/posts_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("posts.csv", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadPostsCsv(path); });
  return 0;
}

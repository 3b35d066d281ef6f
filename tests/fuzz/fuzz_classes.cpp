// Fuzzes ReadClassList: classes.txt / gt_classes.txt, read by `semap eval`.
#include "fuzz_support.hpp"
#include "semap/eval/semantic_eval.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("classes.txt", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::ReadClassList(path); });
  return 0;
}

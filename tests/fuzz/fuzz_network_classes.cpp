// Fuzzes a network's classes file (--classes FILE): ReadNetworkClasses and
// the label names made from it, which must all differ.
#include <set>

#include "fuzz_support.hpp"
#include "semap/network/class_names.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("classes.txt", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] {
    const std::vector<std::string> names = semap::ClassNames(semap::ReadNetworkClasses(path));
    if (std::set<std::string>(names.begin(), names.end()).size() != names.size()) __builtin_trap();
  });
  return 0;
}

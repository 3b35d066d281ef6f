// Fuzzes the --config file of `semap map`: RunMap parses and validates it
// before it opens the (missing) sequence, so every input ends in an error.
#include "../../apps/cli.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string path = semap::fuzz::WriteInput("config.ini", data, size);
  std::string args[] = {"map", "/nonexistent-seq", "--out", "/nonexistent-dir/o", "--config", path, "-q"};
  char* argv[] = {args[0].data(), args[1].data(), args[2].data(), args[3].data(),
                  args[4].data(), args[5].data(), args[6].data()};
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::cli::RunMap(7, argv); });
  return 0;
}

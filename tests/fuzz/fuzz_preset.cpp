// Fuzzes the model presets: a preset file (--preset FILE) read by LoadPreset
// and applied to the classifier's and the detector's settings.
#include "fuzz_support.hpp"
#include "semap/network/classifier.hpp"
#include "semap/network/detector.hpp"
#include "semap/network/preset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("preset.ini", data, size);
  semap::fuzz::ExpectSemapErrorsOnly([&] {
    const semap::Preset preset = semap::LoadPreset(path);
    semap::ClassifierConfig classifier;
    semap::DetectorConfig detector;
    if (preset.kind == "classifier") {
      semap::ApplyPreset(preset, semap::Settings(classifier), "classifier");
      semap::Validate(classifier);
    } else {
      semap::ApplyPreset(preset, semap::Settings(detector), "detector");
      semap::Validate(detector);
    }
  });
  return 0;
}

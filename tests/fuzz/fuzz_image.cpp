// Fuzzes DecodeImage (PNG by libspng, JPEG by TurboJPEG, PGM/PPM by semap's
// own header parser) in each read mode: an image or InputError, nothing else.
#include "fuzz_support.hpp"
#include "semap/io/image_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  for (const semap::ImageRead mode : {semap::ImageRead::kUnchanged, semap::ImageRead::kColor, semap::ImageRead::kGray}) {
    semap::fuzz::ExpectSemapErrorsOnly([&] {
      const cv::Mat image = semap::DecodeImage(bytes, mode, "image");
      if (image.empty()) __builtin_trap();  // never an empty image without an error
    });
  }
  return 0;
}

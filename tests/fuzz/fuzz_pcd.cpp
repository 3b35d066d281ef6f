// Fuzzes LoadCloud on a .pcd file (semap's header check, then the reader),
// into the point type with every field LoadCloud fills (x y z rgb label).
#include "fuzz_support.hpp"
#include "semap/io/cloud_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = semap::fuzz::WriteInput("cloud.pcd", data, size);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  semap::fuzz::ExpectSemapErrorsOnly([&] { semap::LoadCloud(path, cloud); });
  return 0;
}

// Point-cloud file writing side by side: semap's SavePcd and SavePly against
// PCL's pcl::io::savePCDFileBinary and pcl::io::savePLYFileBinary on the same
// XYZRGB and XYZRGBL clouds (random points), written to DIR (the page cache:
// no fsync, as semap writes). Median of --reps runs each, interleaved.
//   bench_cloud_write [--points N] [--reps R] [--dir DIR]
// Prints one line per writer: median ms, GB/s of the file written, and the
// ratio to PCL's binary PCD writer on the same cloud.
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "semap/io/cloud_file.hpp"

namespace fs = std::filesystem;

namespace {

template <typename PointT>
pcl::PointCloud<PointT> RandomCloud(size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(-5.0f, 5.0f);
  std::uniform_int_distribution<int> byte(0, 255), label(0, 20);
  pcl::PointCloud<PointT> cloud;
  cloud.resize(n);
  for (auto& p : cloud.points) {
    p.x = pos(rng), p.y = pos(rng), p.z = pos(rng);
    p.r = static_cast<uint8_t>(byte(rng)), p.g = static_cast<uint8_t>(byte(rng)), p.b = static_cast<uint8_t>(byte(rng));
    p.a = 255;
    if constexpr (std::is_same_v<PointT, pcl::PointXYZRGBL>) p.label = static_cast<uint32_t>(label(rng));
  }
  return cloud;
}

struct Writer {
  std::string name;
  std::string file;
  std::function<void(const std::string&)> write;
  std::vector<double> ms;
  uintmax_t bytes = 0;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  size_t points = 5'000'000;
  int reps = 5;
  std::string dir = "/tmp/semap-bench-write";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--points") points = std::strtoull(argv[i + 1], nullptr, 10);
    else if (a == "--reps") reps = std::atoi(argv[i + 1]);
    else if (a == "--dir") dir = argv[i + 1];
    else {
      std::fprintf(stderr, "bench_cloud_write: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  fs::create_directories(dir);
  const auto rgb = RandomCloud<pcl::PointXYZRGB>(points);
  const auto rgbl = RandomCloud<pcl::PointXYZRGBL>(points);
  std::vector<Writer> writers = {
      {"semap SavePcd XYZRGB", dir + "/semap_rgb.pcd", [&](const std::string& f) { semap::SavePcd(f, rgb); }},
      {"pcl savePCDFileBinary XYZRGB", dir + "/pcl_rgb.pcd",
       [&](const std::string& f) { pcl::io::savePCDFileBinary(f, rgb); }},
      {"semap SavePly XYZRGB", dir + "/semap_rgb.ply", [&](const std::string& f) { semap::SavePly(f, rgb); }},
      {"pcl savePLYFileBinary XYZRGB", dir + "/pcl_rgb.ply",
       [&](const std::string& f) { pcl::io::savePLYFileBinary(f, rgb); }},
      {"semap SavePcd XYZRGBL", dir + "/semap_rgbl.pcd", [&](const std::string& f) { semap::SavePcd(f, rgbl); }},
      {"pcl savePCDFileBinary XYZRGBL", dir + "/pcl_rgbl.pcd",
       [&](const std::string& f) { pcl::io::savePCDFileBinary(f, rgbl); }},
      {"semap SavePly XYZRGBL", dir + "/semap_rgbl.ply", [&](const std::string& f) { semap::SavePly(f, rgbl); }},
  };
  for (int r = 0; r < reps; ++r) {
    for (Writer& w : writers) {
      fs::remove(w.file);  // a new file each time, as a fresh output directory gets
      const auto start = std::chrono::steady_clock::now();
      w.write(w.file);
      w.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      w.bytes = fs::file_size(w.file);
    }
  }
  std::printf("command: bench_cloud_write --points %zu --reps %d --dir %s\n", points, reps, dir.c_str());
  std::printf("%-32s %10s %10s %8s %14s\n", "writer", "median ms", "MB", "GB/s", "vs PCL PCD");
  const double pcl_rgb = Median(writers[1].ms), pcl_rgbl = Median(writers[5].ms);
  for (size_t i = 0; i < writers.size(); ++i) {
    const Writer& w = writers[i];
    const double ms = Median(w.ms);
    const double base = i < 4 ? pcl_rgb : pcl_rgbl;
    std::printf("%-32s %10.1f %10.1f %8.2f %13.2fx\n", w.name.c_str(), ms, w.bytes / 1e6, w.bytes / 1e6 / ms,
                base / ms);
  }
  for (const Writer& w : writers) fs::remove(w.file);
  return 0;
}

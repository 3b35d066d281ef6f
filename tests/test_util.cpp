#include "test_util.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace semap::test {

namespace fs = std::filesystem;

TempDir::TempDir(const std::string& name)
    : path_(fs::temp_directory_path() / ("semap_test_" + name + "_" + std::to_string(::getpid()))) {
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteTinySequence(const std::string& dir, int frames, int width, int height) {
  fs::create_directories(fs::path(dir) / "rgb");
  fs::create_directories(fs::path(dir) / "depth");
  std::ostringstream rgb, depth, gt, labels;
  rgb << "# color images\n";
  depth << "# depth images\n";
  gt << "# timestamp tx ty tz qx qy qz qw\n";
  labels << "timestamp,a,b,c\n";
  for (int i = 0; i < frames; ++i) {
    const double t = 100.0 + i / 30.0;
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    cv::Mat color(height, width, CV_8UC3, cv::Scalar(40 * i % 255, 100, 200));
    cv::Mat d(height, width, CV_16UC1, cv::Scalar(10000));  // 2 m at 5000 units/m
    cv::imwrite((fs::path(dir) / "rgb" / name).string(), color);
    cv::imwrite((fs::path(dir) / "depth" / name).string(), d);
    char line[128];
    std::snprintf(line, sizeof line, "%.6f rgb/%s\n", t, name);
    rgb << line;
    std::snprintf(line, sizeof line, "%.6f depth/%s\n", t + 0.001, name);
    depth << line;
    std::snprintf(line, sizeof line, "%.6f %.3f 0 0 0 0 0 1\n", t, 0.01 * i);
    gt << line;
    // "a" is strong in the first half, "b" in the second, "c" never.
    const double a = i < frames / 2 ? 0.7 : 0.1, b = i < frames / 2 ? 0.2 : 0.8;
    std::snprintf(line, sizeof line, "%.6f,%.3f,%.3f,%.3f\n", t, a, b, 1.0 - a - b);
    labels << line;
  }
  WriteText((fs::path(dir) / "rgb.txt").string(), rgb.str());
  WriteText((fs::path(dir) / "depth.txt").string(), depth.str());
  WriteText((fs::path(dir) / "groundtruth.txt").string(), gt.str());
  WriteText((fs::path(dir) / "labels.csv").string(), labels.str());
  std::ostringstream cam;
  cam << "fx: " << width * 0.8 << "\nfy: " << width * 0.8 << "\ncx: " << (width - 1) / 2.0
      << "\ncy: " << (height - 1) / 2.0 << "\nwidth: " << width << "\nheight: " << height
      << "\ndepth_scale: 5000\n";
  WriteText((fs::path(dir) / "camera.yaml").string(), cam.str());
}

int RunSemap(const std::string& args, std::string* out, std::string* err) {
  static int counter = 0;
  const std::string base = (fs::temp_directory_path() / ("semap_run_" + std::to_string(::getpid()) + "_" +
                                                         std::to_string(counter++)))
                               .string();
  // Killed after 5 minutes: a hang fails the test instead of the suite.
  const std::string cmd =
      "timeout -s KILL 300 " + std::string(SEMAP_BINARY) + " " + args + " > " + base + ".out 2> " + base + ".err";
  const int status = std::system(cmd.c_str());
  if (out) *out = ReadText(base + ".out");
  if (err) *err = ReadText(base + ".err");
  fs::remove(base + ".out");
  fs::remove(base + ".err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string SharedDir() {
  const fs::path dir = SEMAP_SHARED_DIR;
  return fs::is_directory(dir / "data") ? fs::canonical(dir).string() : std::string();
}

}  // namespace semap::test

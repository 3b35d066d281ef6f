#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace semap::fuzz {

namespace fs = std::filesystem;

namespace {

std::string MakeProcessDir() {
  std::string base = "/tmp";
  if (const char* tmp = std::getenv("TMPDIR"); tmp && *tmp) {
    base = tmp;
  } else if (fs::is_directory("/dev/shm")) {
    base = "/dev/shm";
  }
  std::string pattern = base + "/semap-fuzz-" + std::to_string(getpid()) + "-XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  if (!mkdtemp(name.data())) {
    std::perror("semap fuzz: mkdtemp");
    std::abort();
  }
  return name.data();
}

}  // namespace

const std::string& ProcessDir() {
  // Never destroyed: the atexit handler runs after static destructors.
  static const std::string* dir = [] {
    const auto* made = new std::string(MakeProcessDir());
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(ProcessDir(), ec);
    });
    return made;
  }();
  return *dir;
}

std::string WriteInput(const std::string& relative, const uint8_t* data, size_t size) {
  const fs::path path = fs::path(ProcessDir()) / relative;
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "semap fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path.string();
}

void WriteImagePair(const std::string& color_path, const std::string& depth_path) {
  fs::create_directories(fs::path(color_path).parent_path());
  fs::create_directories(fs::path(depth_path).parent_path());
  const cv::Mat color(3, 4, CV_8UC3, cv::Scalar(40, 80, 120));
  const cv::Mat depth(3, 4, CV_16UC1, cv::Scalar(1000));
  if (!cv::imwrite(color_path, color) || !cv::imwrite(depth_path, depth)) {
    std::fprintf(stderr, "semap fuzz: cannot write %s\n", color_path.c_str());
    std::abort();
  }
}

void AbortOnForeignException(const char* type, const char* what) {
  std::fprintf(stderr, "semap fuzz: FINDING: exception %s escaped the parser (not semap::Error): %s\n", type,
               what);
  std::abort();
}

}  // namespace semap::fuzz

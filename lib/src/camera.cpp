#include "semap/camera.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "semap/atomic_file.hpp"
#include "semap/error.hpp"

namespace semap {

std::vector<std::string> IntrinsicsPresetNames() { return {"default", "fr1", "fr2", "fr3"}; }

Intrinsics IntrinsicsPreset(const std::string& name) {
  // TUM RGB-D calibrations (vision.in.tum.de/data/datasets/rgbd-dataset/file_formats).
  if (name == "default") return Intrinsics{};
  if (name == "fr1") return Intrinsics{517.3, 516.5, 318.6, 255.3, 640, 480, 5000.0};
  if (name == "fr2") return Intrinsics{520.9, 521.0, 325.1, 249.7, 640, 480, 5000.0};
  if (name == "fr3") return Intrinsics{535.4, 539.2, 320.1, 247.6, 640, 480, 5000.0};
  throw UsageError("--camera", "unknown preset '" + name + "' (default, fr1, fr2, fr3)");
}

void Validate(const Intrinsics& k) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(k.fx)) throw UsageError("fx", "must be a positive focal length in pixels");
  if (!positive(k.fy)) throw UsageError("fy", "must be a positive focal length in pixels");
  if (k.width <= 0 || k.width > 100000) throw UsageError("width", "must be a positive size");
  if (k.height <= 0 || k.height > 100000) throw UsageError("height", "must be a positive size");
  if (!std::isfinite(k.cx) || k.cx < 0 || k.cx > k.width) {
    throw UsageError("cx", "principal point must lie inside the image [0, width]");
  }
  if (!std::isfinite(k.cy) || k.cy < 0 || k.cy > k.height) {
    throw UsageError("cy", "principal point must lie inside the image [0, height]");
  }
  if (!positive(k.depth_scale)) throw UsageError("depth_scale", "must be positive (units per m)");
}

Intrinsics LoadIntrinsics(const std::string& path, const Intrinsics& base) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open camera file");
  Intrinsics k = base;
  std::map<std::string, double*> reals = {{"fx", &k.fx}, {"fy", &k.fy}, {"cx", &k.cx},
                                          {"cy", &k.cy}, {"depth_scale", &k.depth_scale}};
  std::map<std::string, int*> ints = {{"width", &k.width}, {"height", &k.height}};
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind("%YAML", 0) == 0 || line.rfind("---", 0) == 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) throw InputError(path, line_no, "expected 'key: value'");
    std::string key = line.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    std::istringstream value(line.substr(colon + 1));
    double v = 0;
    std::string rest;
    if (!(value >> v) || (value >> rest)) {
      throw InputError(path, line_no, "value of '" + key + "' is not a number");
    }
    if (auto it = reals.find(key); it != reals.end()) {
      *it->second = v;
    } else if (auto jt = ints.find(key); jt != ints.end()) {
      if (v != std::floor(v)) throw InputError(path, line_no, key + " must be an integer");
      *jt->second = static_cast<int>(v);
    } else {
      throw InputError(path, line_no,
                       "unknown key '" + key + "' (fx fy cx cy width height depth_scale)");
    }
  }
  try {
    Validate(k);
  } catch (const UsageError& e) {
    throw InputError(path, std::string("invalid intrinsics: ") + e.what());
  }
  return k;
}

void SaveIntrinsics(const std::string& path, const Intrinsics& k) {
  std::ostringstream out;
  out.precision(10);
  out << "# pinhole intrinsics [px]; depth_scale = depth units per metre\n"
      << "fx: " << k.fx << "\nfy: " << k.fy << "\ncx: " << k.cx << "\ncy: " << k.cy
      << "\nwidth: " << k.width << "\nheight: " << k.height << "\ndepth_scale: " << k.depth_scale
      << "\n";
  WriteTextAtomic(path, out.str());
}

}  // namespace semap

#include "semap/io/camera.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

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
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(k.fx, 1.0, 1e6)) throw UsageError("fx", "must be a focal length of 1 to 1e6 pixels");
  if (!in(k.fy, 1.0, 1e6)) throw UsageError("fy", "must be a focal length of 1 to 1e6 pixels");
  if (k.width <= 0 || k.width > 100000) throw UsageError("width", "must be 1 to 100000 pixels");
  if (k.height <= 0 || k.height > 100000) throw UsageError("height", "must be 1 to 100000 pixels");
  if (!in(k.cx, 0.0, k.width)) throw UsageError("cx", "principal point must lie inside the image [0, width]");
  if (!in(k.cy, 0.0, k.height)) throw UsageError("cy", "principal point must lie inside the image [0, height]");
  if (!in(k.depth_scale, 1.0, 1e6)) {
    throw UsageError("depth_scale", "must be 1 to 1e6 depth units per metre (TUM 5000, mm 1000)");
  }
}

Intrinsics LoadIntrinsics(const std::string& path, std::string* filled) {
  std::ifstream in = OpenText(path, "camera file");
  Intrinsics k;
  std::map<std::string, double*> reals = {{"fx", &k.fx}, {"fy", &k.fy}, {"cx", &k.cx},
                                          {"cy", &k.cy}, {"depth_scale", &k.depth_scale}};
  std::map<std::string, int*> ints = {{"width", &k.width}, {"height", &k.height}};
  const char* const keys[] = {"fx", "fy", "cx", "cy", "width", "height", "depth_scale"};
  std::map<std::string, double> given;
  std::string preset;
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
    if (key == "preset") {
      std::string rest;
      if (!(value >> preset) || (value >> rest)) throw InputError(path, line_no, "expected 'preset: NAME'");
      try {
        IntrinsicsPreset(preset);
      } catch (const UsageError& e) {
        throw InputError(path, line_no, e.what());
      }
      continue;
    }
    if (!reals.count(key) && !ints.count(key)) {
      throw InputError(path, line_no,
                       "unknown key '" + Excerpt(key, 40) + "' (fx fy cx cy width height depth_scale preset)");
    }
    double v = 0;
    std::string rest;
    if (!(value >> v) || (value >> rest)) {
      throw InputError(path, line_no, "value of '" + key + "' is not a number");
    }
    if (ints.count(key) && v != std::floor(v)) throw InputError(path, line_no, key + " must be an integer");
    given[key] = v;
  }
  std::string missing;
  for (const char* key : keys) {
    if (!given.count(key)) missing += std::string(missing.empty() ? "" : ", ") + key;
  }
  if (!missing.empty() && preset.empty()) {
    throw InputError(path, "gives no " + missing +
                               " (give all of fx fy cx cy width height depth_scale, or 'preset: NAME' "
                               "to fill the rest from default, fr1, fr2 or fr3)");
  }
  if (!preset.empty()) k = IntrinsicsPreset(preset);
  for (const auto& [key, v] : given) {
    if (auto it = reals.find(key); it != reals.end()) {
      *it->second = v;
    } else if (std::abs(v) <= 1e9) {
      *ints.at(key) = static_cast<int>(v);
    } else {
      *ints.at(key) = -1;  // rejected by Validate
    }
  }
  if (filled) *filled = missing.empty() ? "" : missing + " from preset " + preset;
  try {
    Validate(k);
  } catch (const UsageError& e) {
    throw InputError(path, std::string("invalid intrinsics: ") + e.what());
  }
  return k;
}

std::string Describe(const Intrinsics& k) {
  std::ostringstream out;
  out.precision(10);
  out << "fx " << k.fx << " fy " << k.fy << " cx " << k.cx << " cy " << k.cy << " " << k.width << "x" << k.height
      << " depth_scale " << k.depth_scale;
  return out.str();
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

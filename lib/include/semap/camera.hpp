// Pinhole camera intrinsics of an RGB-D sensor, their presets and the
// camera.yaml file. Pixel (u, v) has its origin at the top-left pixel centre;
// the camera frame C looks down +z with +x right and +y down (OpenCV/TUM).
#pragma once

#include <string>
#include <vector>

namespace semap {

struct Intrinsics {
  double fx = 525.0;            ///< focal length x [px]
  double fy = 525.0;            ///< focal length y [px]
  double cx = 319.5;            ///< principal point x [px]
  double cy = 239.5;            ///< principal point y [px]
  int width = 640;              ///< image width [px]
  int height = 480;             ///< image height [px]
  double depth_scale = 5000.0;  ///< depth image units per metre (TUM: 5000, mm: 1000)
};

/// Names accepted by IntrinsicsPreset: "default" (525/525/319.5/239.5) and the
/// TUM RGB-D cameras "fr1", "fr2", "fr3" (depth_scale 5000).
std::vector<std::string> IntrinsicsPresetNames();

/// Throws UsageError("--camera", ...) for an unknown name.
Intrinsics IntrinsicsPreset(const std::string& name);

/// Throws UsageError naming the field when a value is not finite/positive or
/// the principal point lies outside the image.
void Validate(const Intrinsics& intrinsics);

/// Reads "key: value" lines (fx fy cx cy width height depth_scale; '#'
/// comments). Missing keys keep the defaults of `base`. Throws InputError with
/// file and line on an unknown key or a malformed value, and on invalid values.
Intrinsics LoadIntrinsics(const std::string& path, const Intrinsics& base = {});

/// Writes the camera.yaml format read by LoadIntrinsics (atomically).
void SaveIntrinsics(const std::string& path, const Intrinsics& intrinsics);

}  // namespace semap

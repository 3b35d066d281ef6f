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

/// Throws UsageError naming the field when a value is outside its plausible
/// range (focal lengths 1..1e6 px, sizes 1..100000 px, depth_scale 1..1e6
/// units per metre) or the principal point lies outside the image.
void Validate(const Intrinsics& intrinsics);

/// Reads "key: value" lines (fx fy cx cy width height depth_scale; '#'
/// comments). Every key must be given, unless a line "preset: NAME" names the
/// preset that fills the missing ones; `filled` (optional) then receives e.g.
/// "width, height from preset fr1". Throws InputError with file and line on
/// an unknown key or a malformed value, and on missing or invalid values.
Intrinsics LoadIntrinsics(const std::string& path, std::string* filled = nullptr);

/// "fx 525 fy 525 cx 319.5 cy 239.5 640x480 depth_scale 5000", for messages.
std::string Describe(const Intrinsics& intrinsics);

/// Writes the camera.yaml format read by LoadIntrinsics (atomically).
void SaveIntrinsics(const std::string& path, const Intrinsics& intrinsics);

}  // namespace semap

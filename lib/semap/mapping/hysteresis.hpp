// The hysteresis state machine of Escalona et al. (Algorithm 1): per label,
// a probability at or above Th1 opens a cycle; while the cycle is open and
// the probability stays above Th2 the frame's cloud is added to the label's
// cloud; otherwise the cycle closes and the label cloud is cropped with the
// frame's bounding box.
#pragma once

#include <string>

namespace semap {

/// When the label cloud is cropped. The paper's text crops when a cycle
/// ends; its Algorithm 1 crops on every frame outside a cycle.
enum class CropWhen { kExit, kAlways };

/// Which box crops a label cloud (Sec. III-C).
enum class CropBox {
  kAabb,  ///< world-axis box of the registered frame cloud
  kObb,   ///< the frame's box in its own camera frame: an oriented box in W
  kNone,  ///< never crop
};

struct HysteresisConfig {
  double th1 = 0.4;                     ///< opens a cycle (probability, 0..1)
  double th2 = 0.25;                    ///< closes it when not exceeded (0..1)
  CropWhen crop_when = CropWhen::kExit;
  CropBox crop = CropBox::kAabb;
};

/// Throws UsageError: th1/th2 outside [0, 1], or th2 > th1.
void Validate(const HysteresisConfig& config);

CropWhen ParseCropWhen(const std::string& text);  ///< "exit" | "always"
CropBox ParseCropBox(const std::string& text);    ///< "aabb" | "obb" | "none"
const char* ToString(CropWhen value);
const char* ToString(CropBox value);

enum class LabelAction { kNone, kAdd, kCrop };

/// One step of Algorithm 1 for one label: updates `cycle_open` with the
/// frame's normalized probability `p` and says what to do with the cloud.
/// kCrop is returned only when config.crop is not kNone.
LabelAction StepHysteresis(bool& cycle_open, double p, const HysteresisConfig& config);

}  // namespace semap

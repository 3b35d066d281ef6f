#include "semap/mapping/hysteresis.hpp"

#include <cmath>

#include "semap/base/error.hpp"
#include "semap/mapping/mapping_settings.hpp"

namespace semap {

void Validate(const HysteresisConfig& c) {
  HysteresisConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));
  if (c.th2 > c.th1) throw UsageError("--th2", "must not exceed --th1 (Th1 opens a cycle, Th2 closes it)");
}

CropWhen ParseCropWhen(const std::string& text) {
  if (text == "exit") return CropWhen::kExit;
  if (text == "always") return CropWhen::kAlways;
  throw UsageError("--crop-when", "expected exit or always, got '" + text + "'");
}

CropBox ParseCropBox(const std::string& text) {
  if (text == "aabb") return CropBox::kAabb;
  if (text == "obb") return CropBox::kObb;
  if (text == "none") return CropBox::kNone;
  throw UsageError("--crop", "expected aabb, obb or none, got '" + text + "'");
}

const char* ToString(CropWhen value) { return value == CropWhen::kExit ? "exit" : "always"; }

const char* ToString(CropBox value) {
  switch (value) {
    case CropBox::kAabb: return "aabb";
    case CropBox::kObb: return "obb";
    case CropBox::kNone: return "none";
  }
  return "?";
}

LabelAction StepHysteresis(bool& cycle_open, double p, const HysteresisConfig& config) {
  // Algorithm 1: Th1 opens a cycle; inside it, p > Th2 adds the frame.
  if (!cycle_open && p >= config.th1) cycle_open = true;
  if (cycle_open && p > config.th2) return LabelAction::kAdd;
  // Outside a cycle: the text crops once when the cycle ends, Algorithm 1 on
  // every such frame.
  const bool was_open = cycle_open;
  cycle_open = false;
  if (config.crop == CropBox::kNone) return LabelAction::kNone;
  if (was_open || config.crop_when == CropWhen::kAlways) return LabelAction::kCrop;
  return LabelAction::kNone;
}

}  // namespace semap

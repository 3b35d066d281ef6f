#include <gtest/gtest.h>

#include "semap/base/error.hpp"
#include "semap/mapping/hysteresis.hpp"

namespace semap {
namespace {

using A = LabelAction;

std::vector<A> RunScript(const std::vector<double>& ps, const HysteresisConfig& config, std::vector<bool>* open = nullptr) {
  bool cycle = false;
  std::vector<A> actions;
  for (double p : ps) {
    actions.push_back(StepHysteresis(cycle, p, config));
    if (open) open->push_back(cycle);
  }
  return actions;
}

// Th1 = 0.4 opens, Th2 = 0.25 closes.
const std::vector<double> kScript = {0.1, 0.3, 0.45, 0.3, 0.26, 0.2, 0.3, 0.1, 0.5, 0.25};

TEST(Hysteresis, CropOnExit) {
  std::vector<bool> open;
  const auto actions = RunScript(kScript, HysteresisConfig{}, &open);
  // 0.1: below Th1, nothing; 0.3: below Th1 (not yet open); 0.45 opens, add;
  // 0.3, 0.26 stay above Th2, add; 0.2 closes -> crop; 0.3 does not reopen;
  // 0.1 nothing; 0.5 opens, add; 0.25 is not above Th2 -> crop.
  const std::vector<A> expected = {A::kNone, A::kNone, A::kAdd, A::kAdd, A::kAdd,
                                   A::kCrop, A::kNone, A::kNone, A::kAdd, A::kCrop};
  EXPECT_EQ(actions, expected);
  const std::vector<bool> expected_open = {false, false, true, true, true, false, false, false, true, false};
  EXPECT_EQ(open, expected_open);
}

TEST(Hysteresis, CropAlwaysOutsideCycle) {
  HysteresisConfig config;
  config.crop_when = CropWhen::kAlways;
  const std::vector<A> expected = {A::kCrop, A::kCrop, A::kAdd, A::kAdd, A::kAdd,
                                   A::kCrop, A::kCrop, A::kCrop, A::kAdd, A::kCrop};
  EXPECT_EQ(RunScript(kScript, config), expected);
}

TEST(Hysteresis, NoCropBox) {
  HysteresisConfig config;
  config.crop = CropBox::kNone;
  config.crop_when = CropWhen::kAlways;
  for (A a : RunScript(kScript, config)) EXPECT_NE(a, A::kCrop);
}

TEST(Hysteresis, Validation) {
  HysteresisConfig config;
  config.th2 = 0.5;  // > th1
  EXPECT_THROW(Validate(config), UsageError);
  config = {};
  config.th1 = 1.5;
  EXPECT_THROW(Validate(config), UsageError);
  EXPECT_NO_THROW(Validate(HysteresisConfig{}));
  EXPECT_THROW(ParseCropBox("sphere"), UsageError);
  EXPECT_EQ(ParseCropWhen("always"), CropWhen::kAlways);
}

}  // namespace
}  // namespace semap

// The table of labeling methods: a new method adds its file pair and one line here.
#include "semap/base/error.hpp"
#include "semap/mapping/hysteresis_method.hpp"
#include "semap/mapping/labeling_method.hpp"
#include "semap/mapping/posts_method.hpp"

namespace semap {

const std::vector<LabelingMethodInfo>& LabelingMethods() {
  static const std::vector<LabelingMethodInfo> kMethods = {
      {"hysteresis", LabelSource::kClassifier, MakeHysteresisMethod, false},
      {"posts", LabelSource::kDetector, MakePostsMethod, true},
  };
  return kMethods;
}

const LabelingMethodInfo& FindLabelingMethod(const std::string& name) {
  std::string choices;
  for (const LabelingMethodInfo& method : LabelingMethods()) {
    if (name == method.name) return method;
    choices += std::string(choices.empty() ? "" : " or ") + method.name;
  }
  throw UsageError("--method", "expected " + choices + ", got '" + name + "'");
}

}  // namespace semap

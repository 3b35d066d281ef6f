#include "semap/registration/registration_config.hpp"

#include <cmath>

#include "semap/base/error.hpp"
#include "semap/registration/registration_settings.hpp"

namespace semap {

namespace {

struct MethodName {
  IcpMethod method;
  const char* name;
};
constexpr MethodName kMethods[] = {{IcpMethod::kPointToPoint, "point-to-point"},
                                   {IcpMethod::kPointToPlane, "point-to-plane"},
                                   {IcpMethod::kGicp, "gicp"},
                                   {IcpMethod::kProjective, "projective"}};

}  // namespace

PhotometricMode ParsePhotometricMode(const std::string& name) {
  if (name == "auto") return PhotometricMode::kAuto;
  if (name == "on") return PhotometricMode::kOn;
  if (name == "off") return PhotometricMode::kOff;
  throw UsageError("--photometric", "unknown mode '" + name + "' (expected auto, on or off)");
}

const char* ToString(PhotometricMode mode) {
  return mode == PhotometricMode::kAuto ? "auto" : mode == PhotometricMode::kOn ? "on" : "off";
}

IcpMethod ParseIcpMethod(const std::string& name) {
  for (const auto& m : kMethods) {
    if (name == m.name) return m.method;
  }
  throw UsageError("--icp", "unknown method '" + name +
                                "' (expected point-to-point, point-to-plane, gicp or projective)");
}

const char* ToString(IcpMethod method) {
  for (const auto& m : kMethods) {
    if (m.method == method) return m.name;
  }
  return "unknown";
}

std::vector<std::string> IcpMethodNames() {
  std::vector<std::string> names;
  for (const auto& m : kMethods) names.push_back(m.name);
  return names;
}

void Validate(const RegistrationConfig& c) {
  RegistrationConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));  // every flag's bounds, the depth filter's included
  if (!(c.max_depth_m > c.min_depth_m)) {
    throw UsageError("--icp-max-depth", "must be finite and greater than --icp-min-depth");
  }
  Validate(c.feature);
  Validate(c.keyframes);
  Validate(c.loop);
}

}  // namespace semap

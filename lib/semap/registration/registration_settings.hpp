// The setting tables of registration (base/settings.hpp): every field of
// DepthFilterConfig and RegistrationConfig that is a flag of `semap map`,
// with its unit, help and bounds. Validate() of both checks these bounds.
#pragma once

#include "semap/base/settings.hpp"
#include "semap/registration/depth_filter.hpp"
#include "semap/registration/registration_config.hpp"

namespace semap {

SettingTable Settings(DepthFilterConfig& config);
/// Includes the depth filter's rows; initial_T_W_C is not a setting.
SettingTable Settings(RegistrationConfig& config);

}  // namespace semap

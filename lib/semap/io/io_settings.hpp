// The setting tables of the input side (base/settings.hpp): back-projection
// of depth (BackProjectConfig) and the label preselection (PreselectConfig),
// each field with its flag, unit, help and bounds.
#pragma once

#include "semap/base/settings.hpp"
#include "semap/io/labels.hpp"
#include "semap/io/rgbd.hpp"

namespace semap {

SettingTable Settings(BackProjectConfig& config);
SettingTable Settings(PreselectConfig& config);

}  // namespace semap

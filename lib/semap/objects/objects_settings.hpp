// The settings of the objects step as one table (base/settings.hpp): the
// flags of `semap map` and `semap objects`, their config-file keys and
// summary.json's record of them.
#pragma once

#include "semap/base/settings.hpp"
#include "semap/objects/objects_step.hpp"

namespace semap {

SettingTable Settings(ObjectsStepConfig& config);

}  // namespace semap

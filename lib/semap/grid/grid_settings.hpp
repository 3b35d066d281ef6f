// The setting table of the occupancy grid (base/settings.hpp): the fields of
// GridConfig that are flags of `semap grid`, with unit, help and bounds.
#pragma once

#include "semap/base/settings.hpp"
#include "semap/grid/grid.hpp"

namespace semap {

/// padding_cells is not a setting.
SettingTable Settings(GridConfig& config);

}  // namespace semap

#include "semap/grid/grid_settings.hpp"

namespace semap {

SettingTable Settings(GridConfig& c) {
  return {
      Real("resolution", &c.resolution_m, "m", "cell size", "> 0"),
      Real("z-min", &c.z_min_m, "m", "map points from this height up are obstacles; below it they are floor (free)"),
      Real("z-max", &c.z_max_m, "m", "map points above this height are ignored"),
  };
}

}  // namespace semap

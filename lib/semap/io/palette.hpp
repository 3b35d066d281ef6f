// The class colours of every labeled output (map.pcd, map.ply, the grid's
// PNG): Tableau 20, distinct and readable on white and black backgrounds.
#pragma once

#include <array>
#include <cstdint>

namespace semap {

/// Fixed palette colour (r, g, b) of class index `label` (cycles after 20 colours).
std::array<uint8_t, 3> PaletteColor(int label);

}  // namespace semap

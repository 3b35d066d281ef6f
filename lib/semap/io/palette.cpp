#include "semap/io/palette.hpp"

#include <cstddef>

namespace semap {

std::array<uint8_t, 3> PaletteColor(int label) {
  static constexpr std::array<std::array<uint8_t, 3>, 20> kPalette = {{
      {31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},   {148, 103, 189},
      {140, 86, 75},   {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
      {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
      {196, 156, 148}, {247, 182, 210}, {199, 199, 199}, {219, 219, 141}, {158, 218, 229},
  }};
  return kPalette[static_cast<size_t>(label) % kPalette.size()];
}

}  // namespace semap

// Four-lane vectors in the compiler's vector extensions (SSE2 on x86-64,
// NEON on ARM; no instruction-set flag needed): a point's coordinates, a
// voxel key or a colour in one register.
#pragma once

#include <cstdint>

namespace semap {

using Float4 = float __attribute__((vector_size(16)));
using Int4 = int32_t __attribute__((vector_size(16)));
using Uint4 = uint32_t __attribute__((vector_size(16)));
using Byte4 = uint8_t __attribute__((vector_size(4)));

/// Lane by lane.
inline Float4 Min(Float4 a, Float4 b) { return a < b ? a : b; }
inline Float4 Max(Float4 a, Float4 b) { return a > b ? a : b; }

}  // namespace semap

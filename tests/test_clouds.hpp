// Helpers of the tests that build clouds by hand, point by point.
#pragma once

#include "semap/io/rgbd.hpp"

namespace semap::test {

/// Appends a grey point at (x, y, z) [m].
inline void AddPoint(ColorCloud& cloud, double x, double y, double z) {
  pcl::PointXYZRGB p;
  p.x = static_cast<float>(x), p.y = static_cast<float>(y), p.z = static_cast<float>(z);
  p.r = p.g = p.b = 128;
  cloud.push_back(p);
}

}  // namespace semap::test

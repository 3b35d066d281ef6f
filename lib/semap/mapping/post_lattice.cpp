#include "semap/mapping/post_lattice.hpp"

#include <cmath>
#include <sstream>

#include "semap/base/error.hpp"

namespace semap {

uint64_t PackPostPosition(const Eigen::Vector3f& p_W) {
  int64_t c[3];
  for (int a = 0; a < 3; ++a) {
    const double v = std::round(p_W[a] / kPostLatticeM);
    if (!(v >= -kPostLatticeOffset && v < kPostLatticeOffset)) {
      std::ostringstream what;
      what << "posts: a post at (" << p_W.x() << ", " << p_W.y() << ", " << p_W.z() << ") m lies outside +-"
           << kPostRangeM << " m of the world origin, the range of stored posts (express the poses in a "
                                "local frame)";
      throw Error(what.str());
    }
    c[a] = static_cast<int64_t>(v);
  }
  return PackPostLattice(c[0], c[1], c[2]);
}

uint64_t MergedPosition(uint64_t mean_q, int count, uint64_t q) {
  // round((mean * n + new) / (n + 1)) per axis, halves away from 0.
  const double n = count;
  int64_t c[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = static_cast<int64_t>(std::round((PostLatticeAxis(mean_q, a) * n + PostLatticeAxis(q, a)) / (n + 1.0)));
  }
  return PackPostLattice(c[0], c[1], c[2]);
}

}  // namespace semap

#include "semap/objects/object_query.hpp"

#include <algorithm>
#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

void Validate(const ObjectQuery& q) {
  if (!(q.radius_m >= 0 && std::isfinite(q.radius_m))) throw UsageError("--radius", "must be a finite number >= 0 m");
}

double DistanceToBox(const ObjectRecord& r, const Eigen::Vector3d& p) {
  const Eigen::Vector3d outside =
      (r.aabb_min_W - p).cwiseMax(Eigen::Vector3d::Zero()).cwiseMax(p - r.aabb_max_W);
  return outside.norm();
}

std::vector<size_t> FindObjects(const std::vector<ObjectRecord>& records, const ObjectQuery& q) {
  Validate(q);
  std::vector<size_t> hits;
  for (size_t i = 0; i < records.size(); ++i) {
    const ObjectRecord& r = records[i];
    if (q.label && r.label != *q.label) continue;
    if (r.points < q.min_points) continue;
    if (q.near_W && DistanceToBox(r, *q.near_W) > q.radius_m) continue;
    hits.push_back(i);
  }
  if (q.near_W) {
    std::stable_sort(hits.begin(), hits.end(), [&](size_t a, size_t b) {
      return DistanceToBox(records[a], *q.near_W) < DistanceToBox(records[b], *q.near_W);
    });
  }
  return hits;
}

}  // namespace semap

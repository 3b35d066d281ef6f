// Queries of the object database (objects.json as io/object_records.hpp
// reads it): by label, by distance from a point, by size. The distance of an
// object from a point is that of its axis-aligned box (0 inside it), so "what
// is within 1 m of here" finds a long table whose centroid is farther away.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "semap/io/object_records.hpp"

namespace semap {

struct ObjectQuery {
  std::optional<std::string> label;           ///< only this label (exact name)
  std::optional<Eigen::Vector3d> near_W;      ///< only objects within radius_m of this point [m]
  double radius_m = 1.0;                      ///< [m]
  size_t min_points = 0;                      ///< only objects with at least this many points
};

/// Throws UsageError("--radius") unless radius_m >= 0 and finite.
void Validate(const ObjectQuery& query);

/// Distance from p to the record's axis-aligned box [m] (0 inside).
double DistanceToBox(const ObjectRecord& record, const Eigen::Vector3d& p_W);

/// Indices of the matching records: in file order, or nearest first when
/// near_W is given (ties in file order).
std::vector<size_t> FindObjects(const std::vector<ObjectRecord>& records, const ObjectQuery& query);

}  // namespace semap

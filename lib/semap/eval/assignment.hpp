// Minimum-cost assignment (the Hungarian method of Kuhn 1955 and Munkres
// 1957, in its shortest-augmenting-path form with row and column potentials,
// O(n^2 m) for n <= m): pairs rows with columns, each used at most once, so
// that as many as possible are paired and the sum of their costs is least.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace semap {

/// For each row of `cost` (rows x cols, finite entries), the column it is
/// assigned to, or -1. min(rows, cols) pairs are made and their total cost
/// is minimal. Empty when there are no rows; all -1 when there are no
/// columns. Throws Error on a non-finite cost.
std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost);

}  // namespace semap

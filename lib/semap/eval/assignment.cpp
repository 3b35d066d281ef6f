#include "semap/eval/assignment.hpp"

#include <limits>

#include "semap/base/error.hpp"

namespace semap {

namespace {

/// rows <= cols. Rows and columns are 1-based inside; column 0 is the
/// virtual start of each augmenting path.
std::vector<int> AssignRows(const Eigen::MatrixXd& cost) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);  // potentials: cost(i, j) - u[i] - v[j] >= 0
  std::vector<int> row_of(m + 1, 0), previous(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    // Grow a shortest path (in reduced costs) from row i to a free column.
    row_of[0] = i;
    int j0 = 0;
    std::vector<double> reach(m + 1, kInf);
    std::vector<bool> visited(m + 1, false);
    do {
      visited[j0] = true;
      const int i0 = row_of[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (visited[j]) continue;
        const double reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (reduced < reach[j]) reach[j] = reduced, previous[j] = j0;
        if (reach[j] < delta) delta = reach[j], j1 = j;
      }
      for (int j = 0; j <= m; ++j) {
        if (visited[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          reach[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[j0] != 0);
    // Flip the path: every column on it takes the row of its predecessor.
    do {
      const int j1 = previous[j0];
      row_of[j0] = row_of[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> column_of(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of[j] != 0) column_of[row_of[j] - 1] = j - 1;
  }
  return column_of;
}

}  // namespace

std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost) {
  if (!cost.allFinite()) throw Error("MinCostAssignment: non-finite cost");
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  if (rows == 0) return {};
  if (cols == 0) return std::vector<int>(rows, -1);
  if (rows <= cols) return AssignRows(cost);
  const std::vector<int> row_of_col = AssignRows(cost.transpose());
  std::vector<int> column_of(rows, -1);
  for (int c = 0; c < cols; ++c) column_of[row_of_col[c]] = c;
  return column_of;
}

}  // namespace semap

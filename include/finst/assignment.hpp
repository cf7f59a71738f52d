// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Optimal assignment (the Hungarian method with potentials, O(n²m)) on a
// small dense matrix. Used by the evaluator's correspondence and by the
// trackers.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <stdexcept>
#include <vector>

namespace finst {

/// Minimum-cost assignment of rows to columns of `cost` (rows × cols, any
/// shape): every row of the smaller side is assigned, each column at most
/// once. Returns, per row, its column or -1. Costs must be finite. Ties are
/// broken deterministically (by the order of rows and columns).
template <typename Derived>
std::vector<int> min_cost_assignment(const Eigen::MatrixBase<Derived>& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  if (!cost.allFinite()) throw std::invalid_argument("finst::min_cost_assignment: costs must be finite");
  const bool transposed = rows > cols;  // the algorithm needs n ≤ m
  const int n = transposed ? cols : rows;
  const int m = transposed ? rows : cols;
  auto a = [&](int i, int j) -> double {
    return static_cast<double>(transposed ? cost(j - 1, i - 1) : cost(i - 1, j - 1));
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0, j) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    const int i = p[j];
    if (i == 0) continue;
    if (transposed)
      result[j - 1] = i - 1;
    else
      result[i - 1] = j - 1;
  }
  return result;
}

}  // namespace finst

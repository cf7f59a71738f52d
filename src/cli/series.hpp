// finst — a series of measurements and its summary (the CLI's tables).
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace finst::cli {

/// Values of one measurement (a time per frame, a score per frame). Every
/// summary of an empty series is NaN; NaN values are the caller's to leave out.
struct Series {
  std::vector<double> values;

  void add(double v) { values.push_back(v); }
  std::size_t size() const { return values.size(); }

  double mean() const {
    if (values.empty()) return std::nan("");
    double s = 0;
    for (const double v : values) s += v;
    return s / static_cast<double>(values.size());
  }
  /// Population standard deviation (as Table I of the paper).
  double stddev() const {
    if (values.empty()) return std::nan("");
    const double m = mean();
    double s = 0;
    for (const double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size()));
  }
  /// Nearest-rank quantile: the smallest value with at least q of the values
  /// at or below it (q = 0.99: the p99).
  double quantile(double q) const {
    if (values.empty()) return std::nan("");
    std::vector<double> v = values;
    const double n = static_cast<double>(v.size());
    const auto k = static_cast<std::size_t>(std::clamp(std::ceil(q * n) - 1, 0.0, n - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  }
};

}  // namespace finst::cli

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Footprints on the table: 2-D convex hulls and the signed distance to them.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <vector>

namespace finst {

/// 2-D convex hull (Andrew's monotone chain), counter-clockwise.
inline std::vector<Eigen::Vector2f> convex_hull(std::vector<Eigen::Vector2f> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  const auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2f> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// Signed distance from q to the boundary of a counter-clockwise convex
/// polygon: positive inside. A hull of fewer than 3 points has no inside.
inline float inside_distance(const std::vector<Eigen::Vector2f>& hull, const Eigen::Vector2f& q) {
  if (hull.size() < 3) return -std::numeric_limits<float>::infinity();
  float d = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2f a = hull[i], b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2f e = (b - a).normalized();
    d = std::min(d, e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x()));
  }
  return d;
}

}  // namespace finst

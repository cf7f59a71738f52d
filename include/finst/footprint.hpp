// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Footprints on the table: 2-D convex hulls, the signed distance to them, and
// the footprint of an object fitted to its projected voxel centroids.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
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

/// A convex footprint as the intersection of half-planes n·x ≤ offset (n a
/// unit outward normal). Empty: no inside.
struct Footprint {
  std::vector<Eigen::Vector2f> normals;
  std::vector<float> offsets;

  /// Signed distance from q to the boundary: positive inside; −∞ when empty.
  float inside_distance(const Eigen::Vector2f& q) const {
    if (normals.empty()) return -std::numeric_limits<float>::infinity();
    float d = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < normals.size(); ++i) d = std::min(d, offsets[i] - normals[i].dot(q));
    return d;
  }
};

/// The footprint of the points (an object's voxel centroids projected on the
/// table) with the outward bias of their hull removed. A convex hull runs
/// through the outermost points, so along a face it lies as far outside the
/// face as its outermost centroid strays (about a millimetre). Here runs of
/// hull edges that turn by less than `merge_deg` become one side; each side
/// moves to the median offset of the points that lie within `band` inside it
/// and beside it (their projection on the side within its ends), when at least
/// three do. A side without that support (a corner cut by one edge) stays on
/// the hull. Fewer than three points, or all on a line: empty.
inline Footprint fit_footprint(const std::vector<Eigen::Vector2f>& points, float band, float merge_deg) {
  Footprint f;
  const std::vector<Eigen::Vector2f> hull = convex_hull(points);
  const std::size_t m = hull.size();
  if (m < 3) return f;
  const auto direction = [&](std::size_t i) -> Eigen::Vector2f { return (hull[(i + 1) % m] - hull[i]).normalized(); };
  const float straight = std::cos(merge_deg * 3.14159265f / 180.0f);
  // Start at a corner (an edge turning more than merge_deg from the one
  // before it); a hull turning less at every vertex has none: start anywhere.
  std::size_t start = 0;
  for (std::size_t i = 0; i < m; ++i)
    if (direction((i + m - 1) % m).dot(direction(i)) < straight) {
      start = i;
      break;
    }
  std::vector<float> offsets;
  std::size_t i = start;
  for (std::size_t done = 0; done < m;) {
    const Eigen::Vector2f a = hull[i];
    Eigen::Vector2f b = hull[(i + 1) % m];
    const Eigen::Vector2f first = direction(i);
    ++done, i = (i + 1) % m;
    while (done < m && first.dot(direction(i)) >= straight) b = hull[(i + 1) % m], ++done, i = (i + 1) % m;
    const Eigen::Vector2f e = (b - a).normalized(), n(e.y(), -e.x());  // outward: the hull is counter-clockwise
    const float length = (b - a).norm();
    float offset = n.dot(a);
    offsets.clear();
    for (const auto& p : points) {
      const float along = e.dot(p - a), off = n.dot(p) - offset;
      if (along >= 0 && along <= length && off >= -band) offsets.push_back(off);
    }
    if (offsets.size() >= 3) {
      std::nth_element(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2), offsets.end());
      offset += offsets[offsets.size() / 2];
    }
    f.normals.push_back(n);
    f.offsets.push_back(offset);
  }
  return f;
}

}  // namespace finst

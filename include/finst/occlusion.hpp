// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Line-of-sight occlusion between two sets of points: whether one object
// hides part of another, seen from the sensor — what tells a hand over the
// box it holds from a box beside another.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace finst {

/// Whether a point of `front` lies in front of a point of `back`, seen from
/// `eye`: within `tolerance` of the line of sight to the back point (the
/// distance scaled to the back point's depth, so a fixed angle) and nearer to
/// the eye by more than `tolerance`. Brute force, |front| · |back| steps: for
/// the small fragments it is asked about.
inline bool occludes(const std::vector<Eigen::Vector3f>& front, const std::vector<Eigen::Vector3f>& back, const Eigen::Vector3f& eye,
                     float tolerance) {
  for (const auto& b : back) {
    const Eigen::Vector3f x = b - eye;
    const float depth = x.norm();
    if (!(depth > tolerance)) continue;
    const Eigen::Vector3f u = x / depth;
    for (const auto& f : front) {
      const Eigen::Vector3f y = f - eye;
      const float t = y.dot(u);
      if (!(t > 0) || t > depth - tolerance) continue;
      if ((y - t * u).norm() * depth <= tolerance * t) return true;
    }
  }
  return false;
}

}  // namespace finst

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Line-of-sight occlusion between two sets of points: whether one object
// hides part of another, seen from the sensor — what tells a hand over the
// box it holds from a box beside another.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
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

/// What the sensor sees along the line of sight to a point.
enum class Sight {
  unknown,   ///< nothing seen in that direction
  beyond,    ///< something farther than the point: the point is free space
  in_front,  ///< something nearer: the point may be hidden behind it
  at,        ///< something at the point's distance
};

/// The nearest distance seen from `eye` per direction, over points of a
/// frame: directions binned on the plane one unit along the axis from `eye`
/// through `towards`, `bin` metres wide where the axis meets `towards` (at
/// 10 mm, about one voxel of the workspace). Whether a remembered point is
/// free space now — the camera sees past it — or hidden.
class SightDepths {
 public:
  SightDepths(const std::vector<Eigen::Vector3f>& seen, const Eigen::Vector3f& eye, const Eigen::Vector3f& towards, float bin) : eye_(eye) {
    const Eigen::Vector3f axis = towards - eye;
    const float range = axis.norm();
    if (!(range > 0) || !(bin > 0) || !std::isfinite(range)) return;
    axis_ = axis / range;
    e1_ = axis_.unitOrthogonal();
    e2_ = axis_.cross(e1_);
    scale_ = range / bin;
    // Bins over the points' extent, at most kMaxBins (coarser bins beyond).
    long lo_u, lo_v, hi_u, hi_v;
    do {
      lo_u = lo_v = std::numeric_limits<long>::max(), hi_u = hi_v = std::numeric_limits<long>::min();
      for (const auto& p : seen)
        if (long u, v; bin_of(p, u, v)) lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u), lo_v = std::min(lo_v, v), hi_v = std::max(hi_v, v);
      if (lo_u > hi_u) return;
    } while ((hi_u - lo_u + 1) * (hi_v - lo_v + 1) > kMaxBins && (scale_ *= 0.5f) > 0);
    lo_u_ = lo_u, lo_v_ = lo_v;
    nu_ = hi_u - lo_u + 1, nv_ = hi_v - lo_v + 1;
    nearest_.assign(static_cast<std::size_t>(nu_ * nv_), std::numeric_limits<float>::infinity());
    for (const auto& p : seen)
      if (long u, v; bin_of(p, u, v) && u >= lo_u_ && u < lo_u_ + nu_ && v >= lo_v_ && v < lo_v_ + nv_) {
        float& d = nearest_[static_cast<std::size_t>((v - lo_v_) * nu_ + (u - lo_u_))];
        d = std::min(d, (p - eye_).norm());
      }
  }

  /// What is seen along the line of sight to `x`, `margin` metres deciding
  /// nearer and farther.
  Sight sight(const Eigen::Vector3f& x, float margin) const {
    long u, v;
    if (nearest_.empty() || !bin_of(x, u, v) || u < lo_u_ || u >= lo_u_ + nu_ || v < lo_v_ || v >= lo_v_ + nv_) return Sight::unknown;
    const float d = nearest_[static_cast<std::size_t>((v - lo_v_) * nu_ + (u - lo_u_))];
    if (!std::isfinite(d)) return Sight::unknown;
    const float r = (x - eye_).norm();
    if (d > r + margin) return Sight::beyond;
    if (d < r - margin) return Sight::in_front;
    return Sight::at;
  }

 private:
  static constexpr long kMaxBins = 1L << 20;
  bool bin_of(const Eigen::Vector3f& p, long& u, long& v) const {
    const Eigen::Vector3f d = p - eye_;
    const float t = d.dot(axis_);
    if (!(t > 0)) return false;
    const float a = d.dot(e1_) / t * scale_, b = d.dot(e2_) / t * scale_;
    if (!(std::abs(a) < 1e9f && std::abs(b) < 1e9f)) return false;
    u = static_cast<long>(std::floor(a)), v = static_cast<long>(std::floor(b));
    return true;
  }
  Eigen::Vector3f eye_, axis_ = Eigen::Vector3f::UnitZ(), e1_ = Eigen::Vector3f::UnitX(), e2_ = Eigen::Vector3f::UnitY();
  float scale_ = 1;
  long lo_u_ = 0, lo_v_ = 0, nu_ = 0, nv_ = 0;
  std::vector<float> nearest_;  ///< per bin: the nearest distance seen, ∞ for none
};

}  // namespace finst

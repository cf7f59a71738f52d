// Point sets the GMM, registration and pose-filter tests share: boxes
// sampled on their faces (stratified, like the centroids of a voxel grid),
// rigid motions of them.
#pragma once

#include "finst/rigid_pose.hpp"
#include "finst/rng.hpp"
#include "finst/voxel_grid.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace finst_test {

using finst::Gmm;
using finst::RigidPose;
using V3 = Eigen::Vector3d;
using Points = std::vector<V3>;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Points on the surface of an axis-aligned box of `size` centred at
/// `centre`, on the faces listed in `faces` (0..5 = −x, +x, −y, +y, −z, +z):
/// one uniform point in every `spacing`² cell of each face (stratified, like
/// the centroids of a voxel grid).
inline Points box_surface(const V3& centre, const V3& size, double spacing, finst::Rng& rng, std::vector<int> faces = {0, 1, 2, 3, 4, 5}) {
  Points out;
  for (const int f : faces) {
    const int axis = f / 2;
    const double sign = f % 2 ? 1 : -1;
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(1, static_cast<int>(std::round(size(u) / spacing)));
    const int nv = std::max(1, static_cast<int>(std::round(size(v) / spacing)));
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        V3 p;
        p(axis) = sign * size(axis) / 2;
        p(u) = size(u) * ((i + rng.uniform()) / nu - 0.5);
        p(v) = size(v) * ((j + rng.uniform()) / nv - 0.5);
        out.push_back(centre + p);
      }
  }
  return out;
}

inline Points moved(const Points& pts, const RigidPose<double>& pose) {
  Points out;
  for (const auto& p : pts) out.push_back(pose * p);
  return out;
}

inline RigidPose<double> pose_of(double yaw_deg, const V3& axis, const V3& t) {
  RigidPose<double> p;
  p.rotation = Eigen::AngleAxisd(yaw_deg * kDeg, axis.normalized()).toRotationMatrix();
  p.translation = t;
  return p;
}

template <typename Pts>
auto at(const Pts& pts) {
  return [&pts](std::size_t i) -> const V3& { return pts[i]; };
}

/// The voxel variance of the 10 mm grid the models' points come from.
inline const double kEps = finst::voxel_variance(0.01f);

}  // namespace finst_test

// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// A rigid motion x ↦ R x + t, and its 6-vector form (translation, rotation
// vector) used by the pose filter. Independent of PCL.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace finst {

template <typename Scalar = double>
struct RigidPose {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;

  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();

  Vector3 operator*(const Vector3& x) const { return rotation * x + translation; }
  /// (this ∘ other)(x) = this(other(x)).
  RigidPose operator*(const RigidPose& other) const { return {rotation * other.rotation, rotation * other.translation + translation}; }
  RigidPose inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }

  /// (t, θ·axis): translation, then the rotation vector.
  Vector6 vector() const {
    const Eigen::AngleAxis<Scalar> aa(rotation);
    Vector6 v;
    v.template head<3>() = translation;
    v.template tail<3>() = aa.axis() * aa.angle();
    return v;
  }
  static RigidPose from_vector(const Vector6& v) {
    RigidPose p;
    p.translation = v.template head<3>();
    const Vector3 w = v.template tail<3>();
    const Scalar angle = w.norm();
    if (angle > Scalar(0)) p.rotation = Eigen::AngleAxis<Scalar>(angle, w / angle).toRotationMatrix();
    return p;
  }
  /// Angle of the rotation, in radians, in [0, π].
  Scalar angle() const {
    const Scalar c = (rotation.trace() - Scalar(1)) / Scalar(2);
    return std::acos(std::clamp(c, Scalar(-1), Scalar(1)));
  }
};

/// Rotation angle [rad] and translation distance between two poses.
template <typename Scalar>
Scalar rotation_error(const RigidPose<Scalar>& a, const RigidPose<Scalar>& b) {
  return RigidPose<Scalar>{a.rotation.transpose() * b.rotation, {}}.angle();
}

}  // namespace finst

// SPDX-License-Identifier: BSD-3-Clause
// The joint frame of a body screw: the frame whose z axis is the joint axis (MATH.md §2), shared
// by the serial chain and the tree so both run the same forward-kinematics kernel.
#pragma once

#include <cmath>

#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"

namespace screwjet {
namespace internal {

/// A rotation whose third column is the unit vector z (the first column is the helper axis x or
/// y made orthogonal to z, whichever is farther from z).
template <typename S>
Matrix3<S> frameWithZ(const Vector3<S>& z) {
  const Vector3<S> helper = std::abs(z(0)) < S(0.9) ? Vector3<S>::UnitX() : Vector3<S>::UnitY();
  const Vector3<S> x = (helper - helper.dot(z) * z).normalized();
  Matrix3<S> R;
  R << x, z.cross(x), z;
  return R;
}

/// \brief G: the frame of a joint with body screw X, in that body's frame, with z along the
/// axis and its origin at the foot point of the axis (the origin for a prismatic joint), so that
/// X = Ad(G) (e_z, h e_z) for a revolute or helical joint and Ad(G) (0, e_z) for a prismatic one.
template <typename S>
SE3Tpl<S> jointFrameOf(const Vector6<S>& X, bool prismatic) {
  const Vector3<S> w = X.template head<3>(), v = X.template tail<3>();
  if (prismatic) return SE3Tpl<S>(frameWithZ<S>(v), Vector3<S>::Zero());
  return SE3Tpl<S>(frameWithZ<S>(w), w.cross(v));
}

}  // namespace internal
}  // namespace screwjet

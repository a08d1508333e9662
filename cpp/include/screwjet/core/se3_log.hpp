// SPDX-License-Identifier: BSD-3-Clause
// logPose: the twist xi = (w, v) with exp(hat(xi)) = T, the inverse of the exponential
// (MATH.md §1.2), for closure residuals.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "screwjet/core/se3.hpp"

namespace screwjet {

/// \brief The twist (w, v), |w| <= pi, whose exponential is T: w = theta * axis from the
/// rotation, v = V(w)^-1 p with V the left Jacobian of SO(3). Near theta = 0 the series
/// of the coefficient keeps full precision; at theta = pi the axis is Eigen's.
template <typename S>
Vector6<S> logPose(const SE3Tpl<S>& T) {
  const Eigen::AngleAxis<S> aa(T.R);
  const S theta = aa.angle();
  const Vector3<S> w = aa.axis() * theta;
  const Matrix3<S> W = skew(w);
  // V^-1 = I - W / 2 + c W^2, c = (1 - theta sin(theta) / (2 (1 - cos(theta)))) / theta^2.
  const S c = theta < S(1e-4) ? S(1) / S(12) + theta * theta / S(720)
                              : (S(1) - theta * std::sin(theta) / (S(2) * (S(1) - std::cos(theta))))
                                    / (theta * theta);
  Vector6<S> xi;
  xi.template head<3>() = w;
  xi.template tail<3>() = T.p - S(0.5) * (W * T.p) + c * (W * (W * T.p));
  return xi;
}

}  // namespace screwjet

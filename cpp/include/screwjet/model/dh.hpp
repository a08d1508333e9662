// SPDX-License-Identifier: BSD-3-Clause
// Chains from Denavit-Hartenberg tables (standard and modified/Craig conventions).
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/model/chain.hpp"

namespace screwjet {

enum class DHConvention { Standard, Modified };

namespace internal {

template <typename S>
SE3Tpl<S> rotX(S a) {
  SE3Tpl<S> T;
  T.R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return T;
}
template <typename S>
SE3Tpl<S> rotZ(S a) {
  SE3Tpl<S> T;
  T.R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return T;
}
template <typename S>
SE3Tpl<S> translation(S x, S y, S z) {
  SE3Tpl<S> T;
  T.p << x, y, z;
  return T;
}

}  // namespace internal

/// \brief Chain from a DH table with rows (theta_offset, d, a, alpha), one per joint.
///
/// Standard:  T_r = RotZ(theta + q) TransZ(d) TransX(a) RotX(alpha) (revolute) or
///            RotZ(theta) TransZ(d + q) TransX(a) RotX(alpha) (prismatic).
/// Modified:  T_r = RotX(alpha) TransX(a) RotZ(theta + q) TransZ(d) (Craig; the row holds
///            a_{r-1}, alpha_{r-1}), or TransZ(d + q) for a prismatic joint.
/// Writing T_r = P exp(Z q) Q gives the body-fixed form with B_r = P Q and
/// X_r = Ad(Q^-1) Z, so body r's frame is DH frame r.
/// \param[in] table      n x 4 rows (theta_offset, d, a, alpha), lengths in metres, radians.
/// \param[in] prismatic  optional per-row flags (default: all revolute).
/// \param[in] tip        tip frame relative to the last DH frame (identity by default).
template <typename S>
ChainTpl<S> chainFromDH(const Eigen::Matrix<S, Eigen::Dynamic, 4>& table,
                        DHConvention convention,
                        const std::vector<bool>& prismatic = {},
                        const std::optional<Matrix4<S>>& tip = std::nullopt) {
  using internal::rotX;
  using internal::rotZ;
  using internal::translation;
  const int n = int(table.rows());
  if (n < 1) internal::fail("DH table: expected at least one row, got 0");
  if (!table.allFinite()) internal::fail("DH table: contains NaN or inf");
  if (!prismatic.empty() && int(prismatic.size()) != n) {
    internal::fail("DH joint types: expected ", n, " entries, got ", prismatic.size());
  }
  Matrix6X<S> X(6, n);
  std::vector<Matrix4<S>> offsets(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    const S theta = table(r, 0), d = table(r, 1), a = table(r, 2), alpha = table(r, 3);
    const bool slide = !prismatic.empty() && prismatic[std::size_t(r)];
    SE3Tpl<S> P, Q;
    if (convention == DHConvention::Modified) {
      P = rotX(alpha) * translation(a, S(0), S(0)) * rotZ(theta) * translation(S(0), S(0), d);
    } else if (slide) {
      P = rotZ(theta) * translation(S(0), S(0), d);
      Q = translation(a, S(0), S(0)) * rotX(alpha);
    } else {
      Q = rotZ(theta) * translation(S(0), S(0), d) * translation(a, S(0), S(0)) * rotX(alpha);
    }
    Vector6<S> Z;
    if (slide) {
      Z << 0, 0, 0, 0, 0, 1;
    } else {
      Z << 0, 0, 1, 0, 0, 0;
    }
    X.col(r) = Q.actInvScrew(Z);
    offsets[std::size_t(r)] = (P * Q).homogeneous();
  }
  return ChainTpl<S>::fromBody(X, offsets, tip);
}

}  // namespace screwjet

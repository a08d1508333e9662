// SPDX-License-Identifier: BSD-3-Clause
// DynamicModelTpl: a chain, the inertia of each of its bodies and gravity (MATH.md §7.5).
#pragma once

#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/inertia.hpp"

namespace screwjet {

/// \brief An immutable chain with one InertiaTpl per body (body r in body r's frame, the frame
/// of ChainTpl: C_r = C_{r-1} B_r exp(X_r q_r)) and the gravity vector in the base (spatial)
/// frame, (0, 0, -9.81) by default as in URDF and Pinocchio. The ground carries no inertia.
/// Immutable after construction: one model may be shared by any number of threads.
template <typename Scalar_>
class DynamicModelTpl {
 public:
  using Scalar = Scalar_;

  /// \throws std::invalid_argument unless there is exactly one inertia per joint and gravity
  /// is finite.
  DynamicModelTpl(ChainTpl<Scalar> chain, std::vector<InertiaTpl<Scalar>> inertias,
                  const Vector3<Scalar>& gravity = Vector3<Scalar>(Scalar(0), Scalar(0), Scalar(-9.81)))
      : chain_(std::move(chain)), inertias_(std::move(inertias)), gravity_(gravity) {
    if (int(inertias_.size()) != chain_.dof()) {
      internal::fail("inertias: expected ", chain_.dof(), " (one per body), got ", inertias_.size());
    }
    if (!gravity.allFinite()) internal::fail("gravity: contains NaN or inf");
  }

  int dof() const { return chain_.dof(); }
  const ChainTpl<Scalar>& chain() const { return chain_; }
  const InertiaTpl<Scalar>& inertia(int r) const { return inertias_.at(std::size_t(r)); }
  const std::vector<InertiaTpl<Scalar>>& inertias() const { return inertias_; }
  /// Gravity g in the base frame (m/s^2).
  const Vector3<Scalar>& gravity() const { return gravity_; }
  /// The base acceleration (0, -g) in (w, v) ordering: running the Newton-Euler recursion from
  /// it adds the weight of every body (a uniform field is an acceleration of the base).
  Vector6<Scalar> baseAcceleration() const {
    Vector6<Scalar> a;
    a << Vector3<Scalar>::Zero(), -gravity_;
    return a;
  }

 private:
  ChainTpl<Scalar> chain_;
  std::vector<InertiaTpl<Scalar>> inertias_;
  Vector3<Scalar> gravity_;
};

using DynamicModel = DynamicModelTpl<double>;

}  // namespace screwjet

// SPDX-License-Identifier: BSD-3-Clause
// DynamicModelTpl: a kinematic tree, its bodies' inertias and gravity (MATH.md §7.5, §8).
#pragma once

#include <utility>
#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/inertia.hpp"
#include "screwjet/model/tree.hpp"

namespace screwjet {

/// \brief An immutable kinematic tree with one InertiaTpl per body (body r in body r's frame,
/// the frame of TreeTpl: C_r = C_parent(r) B_r exp(X_r q_r)) and the gravity vector in the
/// base (spatial) frame, (0, 0, -9.81) by default as in URDF and Pinocchio. The ground carries
/// no inertia. A serial chain is the tree whose parents are r - 1 (TreeTpl::fromChain): every
/// dynamics algorithm runs over the tree's parents, the chain being no special case.
/// Immutable after construction: one model may be shared by any number of threads.
template <typename Scalar_>
class DynamicModelTpl {
 public:
  using Scalar = Scalar_;

  /// \throws std::invalid_argument unless there is exactly one inertia per joint (body) and
  /// gravity is finite.
  DynamicModelTpl(TreeTpl<Scalar> tree,
                  std::vector<InertiaTpl<Scalar>> inertias,
                  const Vector3<Scalar>& gravity = Vector3<Scalar>(Scalar(0),
                                                                   Scalar(0),
                                                                   Scalar(-9.81)))
      : tree_(std::move(tree)), inertias_(std::move(inertias)), gravity_(gravity) {
    if (int(inertias_.size()) != tree_.dof()) {
      internal::fail("inertias: expected ", tree_.dof(), " (one per body), got ", inertias_.size());
    }
    if (!gravity.allFinite()) internal::fail("gravity: contains NaN or inf");
    for (int r = 0; r < tree_.dof(); ++r) serial_ = serial_ && tree_.parent(r) == r - 1;
  }

  /// The serial chain as the tree with parents r - 1 (the same bodies and frames).
  DynamicModelTpl(const ChainTpl<Scalar>& chain,
                  std::vector<InertiaTpl<Scalar>> inertias,
                  const Vector3<Scalar>& gravity = Vector3<Scalar>(Scalar(0),
                                                                   Scalar(0),
                                                                   Scalar(-9.81)))
      : DynamicModelTpl(TreeTpl<Scalar>::fromChain(chain), std::move(inertias), gravity) {}

  int dof() const { return tree_.dof(); }
  const TreeTpl<Scalar>& tree() const { return tree_; }
  /// True when every parent is the previous joint (a serial chain): every pair of joints is
  /// then on one path, so no entry of M, C or the derivatives is structurally zero.
  bool isSerial() const { return serial_; }
  /// True when joint k moves body i (k in support(i)): the support of i passes through k at
  /// k's depth.
  bool carries(int k, int i) const {
    const std::vector<int>& path = tree_.support(i);
    const std::size_t depth = tree_.support(k).size() - 1;
    return depth < path.size() && path[depth] == k;
  }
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
  TreeTpl<Scalar> tree_;
  std::vector<InertiaTpl<Scalar>> inertias_;
  Vector3<Scalar> gravity_;
  bool serial_ = true;
};

using DynamicModel = DynamicModelTpl<double>;

}  // namespace screwjet

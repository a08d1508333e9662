// SPDX-License-Identifier: BSD-3-Clause
// Targets on a tree (a named frame, or a body with a tip placement) and the preallocated
// workspace of their Jacobians.
#pragma once

#include <cstddef>
#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/model/tree.hpp"
#include "screwjet/model/tree_data.hpp"

namespace screwjet {

/// \brief A frame whose motion a tree computation follows: the frame at `placement` in body
/// `body`'s frame (body -1: a frame fixed on the ground, which no joint moves).
template <typename Scalar>
struct TreeTargetTpl {
  int body = -1;
  SE3Tpl<Scalar> placement;

  /// The named frame f of the tree. \throws std::invalid_argument for f out of range.
  static TreeTargetTpl frame(const TreeTpl<Scalar>& tree, int f) {
    const int count = int(tree.frames().size());
    if (f < 0 || f >= count) {
      internal::fail("frame: expected a frame index in 0..", count - 1, ", got ", f);
    }
    const auto& named = tree.frames()[std::size_t(f)];
    return TreeTargetTpl{named.body, named.placement};
  }

  /// Body `body`'s frame, or a tip at `tip` in it. \throws std::invalid_argument for a body
  /// out of 0..n-1.
  static TreeTargetTpl onBody(const TreeTpl<Scalar>& tree,
                              int body,
                              const SE3Tpl<Scalar>& tip = SE3Tpl<Scalar>()) {
    if (body < 0 || body >= tree.dof()) {
      internal::fail("body: expected a body index in 0..", tree.dof() - 1, ", got ", body);
    }
    return TreeTargetTpl{body, tip};
  }
};

/// \brief Workspace of computeTreeJacobians for a tree and a number of targets: the
/// whole-tree forward kinematics, each target's pose and its (6, n) Jacobian.
/// One workspace must not be used by two threads at once; build one per thread.
template <typename Scalar_>
struct TreeJacobiansDataTpl {
  using Scalar = Scalar_;
  using SE3 = SE3Tpl<Scalar>;

  TreeDataTpl<Scalar> kinematics;
  std::vector<SE3> target_poses;            ///< the pose of each target
  std::vector<Matrix6X<Scalar>> jacobians;  ///< (6, n) per target, zero off its path
  /// The body whose path jacobians[t] was last filled for (-1: all zero), so that a call for
  /// the same targets writes the path columns only.
  std::vector<int> filled_bodies;

  int dof() const { return kinematics.dof(); }
  int targets() const { return int(jacobians.size()); }

  /// \note allocates; the only place the tree Jacobians do.
  TreeJacobiansDataTpl(const TreeTpl<Scalar>& tree, int targets)
      : kinematics(tree),
        target_poses(std::size_t(targets < 0 ? 0 : targets)),
        jacobians(std::size_t(targets < 0 ? 0 : targets), Matrix6X<Scalar>::Zero(6, tree.dof())),
        filled_bodies(std::size_t(targets < 0 ? 0 : targets), -1) {
    if (targets < 0) internal::fail("targets: expected a count >= 0, got ", targets);
  }
};

using TreeTarget = TreeTargetTpl<double>;
using TreeJacobiansData = TreeJacobiansDataTpl<double>;

}  // namespace screwjet

// SPDX-License-Identifier: BSD-3-Clause
// TreeDataTpl: the preallocated workspace of the whole-tree forward kinematics.
#pragma once

#include <cstddef>
#include <vector>

#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/model/tree.hpp"

namespace screwjet {

/// \brief Workspace of one tree for computeTreeForwardKinematics: every buffer is sized here.
/// One TreeData must not be used by two threads at once; build one per thread.
template <typename Scalar_>
struct TreeDataTpl {
  using Scalar = Scalar_;
  using SE3 = SE3Tpl<Scalar>;

  int dof() const { return int(poses.size()); }
  std::vector<SE3> joint_poses;     ///< C_r(q) G_r, the pose of joint frame r
  std::vector<SE3> poses;           ///< C_r(q), the pose of body r
  Matrix6X<Scalar> spatial_screws;  ///< S_r(q) = Ad(C_r) X_r, 6 x n (MATH.md §3)

  /// \note allocates; the only place the tree kinematics does.
  explicit TreeDataTpl(const TreeTpl<Scalar>& tree)
      : joint_poses(std::size_t(tree.dof())),
        poses(std::size_t(tree.dof())),
        spatial_screws(Matrix6X<Scalar>::Zero(6, tree.dof())) {}
};

using TreeData = TreeDataTpl<double>;

}  // namespace screwjet

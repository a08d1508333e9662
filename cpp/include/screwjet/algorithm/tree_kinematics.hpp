// SPDX-License-Identifier: BSD-3-Clause
// Forward kinematics of a whole tree in one pass from the root (MATH.md §2-3, §8).
#pragma once

#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/tree.hpp"
#include "screwjet/model/tree_data.hpp"

namespace screwjet {

namespace internal {

template <typename S>
void checkTreeData(const TreeTpl<S>& tree, const TreeDataTpl<S>& data) {
  if (data.dof() != tree.dof()) {
    fail("TreeData was built for a tree with ", data.dof(), " joints; this tree has ", tree.dof());
  }
}

template <typename S, typename Derived>
void checkTreeConfiguration(const TreeTpl<S>& tree, const Eigen::MatrixBase<Derived>& q) {
  if (q.size() != tree.dof()) fail("q: expected ", tree.dof(), " joint values, got ", q.size());
  if (!q.allFinite()) fail("q: contains NaN or inf");
}

}  // namespace internal

/// \brief Fills data.joint_poses, data.poses (C_r(q) of every body) and data.spatial_screws
/// (S_r(q)) by the chain's kernel run over the tree's parents: each body once, shared prefixes
/// once. \throws std::invalid_argument for a q of the wrong size or not finite.
/// \note no heap allocation.
template <typename S, typename Derived>
void computeTreeForwardKinematics(const TreeTpl<S>& tree,
                                  TreeDataTpl<S>& data,
                                  const Eigen::MatrixBase<Derived>& q) {
  internal::checkTreeData(tree, data);
  internal::checkTreeConfiguration(tree, q);
  internal::jointPosesLoop<TreeTpl<S>, S>(tree, data.joint_poses, data.spatial_screws, q);
  for (int r = 0; r < tree.dof(); ++r) {
    data.poses[std::size_t(r)] = data.joint_poses[std::size_t(r)] * tree.jointFrame(r).inverse();
  }
}

/// \brief The pose of named frame f at the poses of the last computeTreeForwardKinematics.
template <typename S>
SE3Tpl<S> framePose(const TreeTpl<S>& tree, const TreeDataTpl<S>& data, int f) {
  if (f < 0 || f >= int(tree.frames().size())) {
    internal::fail("frame: expected an index in 0..", tree.frames().size() - 1, ", got ", f);
  }
  const auto& frame = tree.frames()[std::size_t(f)];
  return frame.body < 0 ? frame.placement : data.poses[std::size_t(frame.body)] * frame.placement;
}

}  // namespace screwjet

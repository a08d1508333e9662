// SPDX-License-Identifier: BSD-3-Clause
// The Jacobians of several targets of a tree from one whole-tree forward kinematics pass
// (MATH.md §3, §9).
#pragma once

#include <vector>

#include "screwjet/algorithm/tree_kinematics.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/tree_targets.hpp"

namespace screwjet {

namespace internal {

// Column r of a target's Jacobian is joint r's spatial screw S_r(q) in the target's frame
// for r on the target's path (its support), zero elsewhere: the same transforms as the
// chain's jointScrewsKernel. J is cleared only when it last held another body's path (its
// columns off the path are still zero otherwise: only the path's columns are ever written).
template <typename S>
void targetJacobian(const TreeTpl<S>& tree,
                    const Matrix6X<S>& spatial_screws,
                    int body,
                    const SE3Tpl<S>& target,
                    Frame frame,
                    Matrix6X<S>& J,
                    int& filled_body) {
  if (filled_body != body) {
    J.setZero();
    filled_body = body;
  }
  if (body < 0) return;  // a frame on the ground: no joint moves it
  for (const int r : tree.support(body)) {
    const auto Sr = spatial_screws.col(r);
    switch (frame) {
      case Frame::Spatial:
        J.col(r) = Sr;
        break;
      case Frame::Body:
        J.col(r) = target.actInvScrew(Sr);
        break;
      case Frame::Hybrid:
        J.col(r) << Sr.template head<3>(),
            Sr.template tail<3>() + Sr.template head<3>().cross(target.p);
        break;
    }
  }
}

}  // namespace internal

/// \brief The (6, n) Jacobian of each target (data.jacobians[t], columns in tree joint numbers,
/// zero off the target's path) in `frame`, and its pose (data.target_poses[t]), from one pass of
/// the tree's joint-frame kinematics (data.kinematics.joint_poses and spatial_screws; its body
/// poses are not needed and not filled): shared prefixes are computed once for all targets.
/// Spatial: S_r; body: Ad(F^-1) S_r; hybrid: (w_r, v_r + w_r x p), F = (R, p) the target's pose.
/// \throws std::invalid_argument for a q of the wrong size or not finite, a workspace built for
/// another tree or another number of targets, or a target body out of range.
/// \note no heap allocation.
template <typename S, typename Derived>
void computeTreeJacobians(const TreeTpl<S>& tree,
                          TreeJacobiansDataTpl<S>& data,
                          const Eigen::MatrixBase<Derived>& q,
                          const std::vector<TreeTargetTpl<S>>& targets,
                          Frame frame) {
  if (int(targets.size()) != data.targets()) {
    internal::fail("targets: this workspace was built for ", data.targets(), " targets, got ",
                   targets.size());
  }
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (targets[t].body < -1 || targets[t].body >= tree.dof()) {
      internal::fail("targets[", t, "]: body must be -1 (the ground) or in 0..", tree.dof() - 1,
                     ", got ", targets[t].body);
    }
  }
  internal::checkTreeData(tree, data.kinematics);
  internal::checkTreeConfiguration(tree, q);
  internal::jointPosesLoop<TreeTpl<S>, S>(tree, data.kinematics.joint_poses,
                                          data.kinematics.spatial_screws, q);
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const TreeTargetTpl<S>& target = targets[t];
    SE3Tpl<S>& F = data.target_poses[t];
    if (target.body < 0) {
      F = target.placement;
    } else {  // C_b P = K_b (G_b^-1 P), K_b the joint frame's pose
      const std::size_t b = std::size_t(target.body);
      F = data.kinematics.joint_poses[b]
          * (tree.jointFrame(target.body).inverse() * target.placement);
    }
    internal::targetJacobian(tree, data.kinematics.spatial_screws, target.body, F, frame,
                             data.jacobians[t], data.filled_bodies[t]);
  }
}

}  // namespace screwjet

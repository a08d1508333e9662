// SPDX-License-Identifier: BSD-3-Clause
// Forward kinematics and the instantaneous joint screws in the three frames (MATH.md §2-3).
#pragma once

#include "screwjet/core/se3.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/data.hpp"

namespace screwjet {

namespace internal {

// Body-fixed recursion C_r = C_{r-1} B_r exp(X_r q_r): one closed-form exponential per joint.
template <typename S>
void forwardKinematicsKernel(const ChainTpl<S>& chain,
                             DataTpl<S>& data,
                             const Eigen::Ref<const VectorX<S>>& q) {
  const int n = chain.dof();
  for (int r = 0; r < n; ++r) {
    const SE3Tpl<S> joint = expScrew(chain.bodyScrews().col(r), q(r), chain.isPrismatic(r));
    const SE3Tpl<S> parent =
        r == 0 ? chain.relativePlacement(0) : data.poses[std::size_t(r) - 1] * chain.relativePlacement(r);
    data.poses[std::size_t(r)] = parent * joint;
  }
  data.target = data.body < 0 ? data.poses.back() * chain.tip() : data.poses[std::size_t(data.body)];
}

// S_i = Ad(C_i) X_i, then the target frame: body Ad(F^-1) S_i, hybrid (w_i, v_i + w_i x p).
template <typename S>
void jointScrewsKernel(const ChainTpl<S>& chain,
                       DataTpl<S>& data,
                       const Eigen::Ref<const VectorX<S>>& q) {
  forwardKinematicsKernel(chain, data, q);
  const int n = chain.dof();
  for (int i = 0; i < n; ++i) {
    data.spatial_screws.col(i) = data.poses[std::size_t(i)].actScrew(chain.bodyScrews().col(i));
  }
  const int na = data.active_joints;
  switch (data.frame) {
    case Frame::Spatial:
      data.screws.leftCols(na) = data.spatial_screws.leftCols(na);
      break;
    case Frame::Body:
      for (int i = 0; i < na; ++i) data.screws.col(i) = data.target.actInvScrew(data.spatial_screws.col(i));
      break;
    case Frame::Hybrid:
      for (int i = 0; i < na; ++i) {
        const auto Si = data.spatial_screws.col(i);
        data.screws.col(i) << Si.template head<3>(),
            Si.template tail<3>() + Si.template head<3>().cross(data.target.p);
      }
      break;
  }
}

}  // namespace internal

/// \brief Fills data.poses (C_r(q) of every body) and data.target (tip or body pose).
/// \param[in] q  joint values, n entries.
/// \throws std::invalid_argument if q has the wrong size or is not finite.
/// \note no heap allocation.
template <typename S, typename Derived>
void forwardKinematics(const ChainTpl<S>& chain,
                       DataTpl<S>& data,
                       const Eigen::MatrixBase<Derived>& q) {
  internal::checkData(chain, data);
  internal::checkConfiguration(chain, q);
  internal::forwardKinematicsKernel<S>(chain, data, q);
}

/// \brief Fills data.spatial_screws with S_i(q) = Ad(C_i) X_i and data.screws with the joint
/// screws in data.frame: spatial S_i, body J_i = Ad(F^-1) S_i, or hybrid
/// H_i = [[I, 0], [-skew(p), I]] S_i, F = (R, p) the target pose (MATH.md §3).
/// Columns i >= data.active_joints of data.screws stay zero.
/// \note no heap allocation.
template <typename S, typename Derived>
void computeJointScrews(const ChainTpl<S>& chain,
                        DataTpl<S>& data,
                        const Eigen::MatrixBase<Derived>& q) {
  internal::checkData(chain, data);
  internal::checkConfiguration(chain, q);
  internal::jointScrewsKernel<S>(chain, data, q);
}

/// \brief Tip pose f(q) (4 x 4). \note allocates a temporary Data.
template <typename S, typename Derived>
Matrix4<S> forwardKinematics(const ChainTpl<S>& chain, const Eigen::MatrixBase<Derived>& q) {
  DataTpl<S> data(chain, 0);
  forwardKinematics(chain, data, q);
  return data.target.homogeneous();
}

/// \brief The joint screws (6 x n Jacobian) in a frame. \note allocates.
template <typename S, typename Derived>
Matrix6X<S> jointScrews(const ChainTpl<S>& chain,
                        const Eigen::MatrixBase<Derived>& q,
                        Frame frame = Frame::Spatial,
                        int body = -1) {
  DataTpl<S> data(chain, 0, frame, body);
  computeJointScrews(chain, data, q);
  return data.screws;
}

}  // namespace screwjet

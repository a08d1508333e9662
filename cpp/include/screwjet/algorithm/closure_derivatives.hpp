// SPDX-License-Identifier: BSD-3-Clause
// Closure derivatives of a mechanism: all joints' time derivatives of every order from those
// of its input joints, by the closure conditions J q^(k) + F_k = 0 of every order (MATH.md §9).
#pragma once

#include <vector>

#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/algorithm/mechanism_mobility.hpp"
#include "screwjet/algorithm/mechanism_tools.hpp"
#include "screwjet/algorithm/time_derivatives.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/mechanism.hpp"
#include "screwjet/model/time_data.hpp"

namespace screwjet {

/// \brief All joints' derivatives q', ..., q^(K) along the input motion (MATH.md §9).
/// \param[in] q        n joint values closing every loop (within closure_tol).
/// \param[in] inputs   the input joints (distinct, 0..n-1).
/// \param[in] input_derivatives  K x inputs.size(): row m - 1 holds the inputs' q^(m).
/// \param[in] tol      relative rank tolerance of the passive block J_P (singular values above
///                     tol * s_max) and of the consistency of the input motion.
/// \returns K x n, row m - 1 the q^(m) of every joint (the inputs' rows as given).
/// \throws std::invalid_argument for wrong sizes or values, q not closing a loop, a forward
///         (type II) singularity (rank J_P < number of passive joints: the inputs do not
///         determine the motion), and input derivatives that no motion of the mechanism has
///         (the stacked conditions are not solvable: the inputs are not independent here).
/// \note allocates (one time workspace per loop); O(K^2 n) per loop plus one SVD of J_P.
template <typename S, typename D1, typename D2>
RowMatrixX<S> computeClosureDerivatives(const MechanismTpl<S>& mech,
                                        const Eigen::MatrixBase<D1>& q_in,
                                        const std::vector<int>& inputs,
                                        const Eigen::MatrixBase<D2>& input_derivatives,
                                        S tol = S(1e-8),
                                        S closure_tol = S(1e-9)) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int n = mech.dof();
  if (q_in.size() != n) internal::fail("q: expected ", n, " joint values, got ", q_in.size());
  if (!q_in.allFinite()) internal::fail("q: contains NaN or inf");
  internal::checkTolerance(tol);
  internal::checkTolerance(closure_tol, "closure_tol");
  std::vector<int> role(std::size_t(n), -1);  // input number, or -1 for a passive joint
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const int j = inputs[k];
    if (j < 0 || j >= n)
      internal::fail("inputs[", k, "]: expected a joint in 0..", n - 1, ", got ", j);
    if (role[std::size_t(j)] >= 0) internal::fail("inputs[", k, "]: joint ", j, " is named twice");
    role[std::size_t(j)] = int(k);
  }
  const Eigen::Index K = input_derivatives.rows();
  if (input_derivatives.cols() != Eigen::Index(inputs.size())) {
    internal::fail("input_derivatives: expected ", inputs.size(), " columns (one per input), got ",
                   input_derivatives.cols());
  }
  if (K < 1 || K > kMaxOrder + 1) {
    internal::fail("input_derivatives: expected 1..", kMaxOrder + 1, " rows (q', q'', ...), got ",
                   K);
  }
  if (!input_derivatives.allFinite()) internal::fail("input_derivatives: contains NaN or inf");
  const Vec q = q_in;
  std::vector<int> passive;
  for (int j = 0; j < n; ++j) {
    if (role[std::size_t(j)] < 0) passive.push_back(j);
  }
  // Each loop's chain at q: joint values in traversal order, screws, time workspace.
  const int L = mech.loopCount();
  std::vector<Vec> loop_q;
  std::vector<TimeDataTpl<S>> times;
  internal::DenseMatrix<S> J = internal::DenseMatrix<S>::Zero(6 * L, n);
  for (int l = 0; l < L; ++l) {
    const auto& loop = mech.loops()[std::size_t(l)];
    Vec ql(Eigen::Index(loop.joints.size()));
    for (std::size_t k = 0; k < loop.joints.size(); ++k) ql(Eigen::Index(k)) = q(loop.joints[k]);
    internal::checkMechanismLoopClosed(loop, l, ql, closure_tol);
    const Matrix6X<S> screws = jointScrews(loop.loop.chain(), ql, Frame::Spatial);
    for (std::size_t k = 0; k < loop.joints.size(); ++k) {
      J.template block<6, 1>(6 * l, loop.joints[k]) += screws.col(Eigen::Index(k));
    }
    loop_q.push_back(std::move(ql));
    times.emplace_back(loop.loop.chain(), int(std::max<Eigen::Index>(K - 1, 0)));
  }
  internal::DenseMatrix<S> JP(6 * L, Eigen::Index(passive.size()));
  for (std::size_t k = 0; k < passive.size(); ++k) JP.col(Eigen::Index(k)) = J.col(passive[k]);
  const internal::SvdSplit<S> split = internal::svdSplit<S>(JP, tol);
  if (split.rank < int(passive.size())) {
    internal::fail(
        "forward (type II) singularity: the inputs do not determine the motion here "
        "(rank of the passive joints' constraint columns ",
        split.rank, " < ", passive.size(), " passive joints)");
  }
  const internal::DenseMatrix<S> JP_pinv = internal::pseudoInverse<S>(JP, tol);
  RowMatrixX<S> out = RowMatrixX<S>::Zero(K, n);
  S scale = S(1);
  for (Eigen::Index j = 0; j < J.cols(); ++j) scale = std::max(scale, J.col(j).norm());
  RowMatrixX<S> qs;
  for (Eigen::Index m = 1; m <= K; ++m) {
    // F_m from q', ..., q^(m-1) (q^(m) = 0) of each loop's chain; then the input part of J.
    Vec rhs = Vec::Zero(6 * L);
    for (int l = 0; l < L; ++l) {
      const auto& loop = mech.loops()[std::size_t(l)];
      const Eigen::Index len = Eigen::Index(loop.joints.size());
      qs.setZero(m + 1, len);
      qs.row(0) = loop_q[std::size_t(l)].transpose();
      for (Eigen::Index r = 1; r < m; ++r) {
        for (Eigen::Index k = 0; k < len; ++k) qs(r, k) = out(r - 1, loop.joints[std::size_t(k)]);
      }
      computeTwistDerivatives(loop.loop.chain(), times[std::size_t(l)], qs);
      rhs.template segment<6>(6 * l) = -times[std::size_t(l)].twists.col(m - 1);
    }
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      out(m - 1, inputs[k]) = input_derivatives(m - 1, Eigen::Index(k));
      rhs -= J.col(inputs[k]) * input_derivatives(m - 1, Eigen::Index(k));
    }
    const Vec x = JP_pinv * rhs;
    const S miss = (JP * x - rhs).norm();
    if (!(miss <= tol * std::max(rhs.norm(), std::pow(scale, S(m))))) {
      internal::fail(
          "input_derivatives: no motion of the mechanism has these input derivatives "
          "(order ",
          m, " closure residual ", internal::shortNumber(miss),
          "): the inputs are not independent at q");
    }
    for (std::size_t k = 0; k < passive.size(); ++k) out(m - 1, passive[k]) = x(Eigen::Index(k));
  }
  return out;
}

}  // namespace screwjet

// SPDX-License-Identifier: BSD-3-Clause
// Closure derivatives of a mechanism: all joints' time derivatives of every order from those
// of its input joints, by the closure conditions J q^(k) + F_k = 0 of every order (MATH.md §9).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/algorithm/mechanism_closure.hpp"
#include "screwjet/algorithm/mechanism_mobility.hpp"
#include "screwjet/algorithm/mechanism_tools.hpp"
#include "screwjet/algorithm/time_derivatives.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/closure_derivatives_data.hpp"
#include "screwjet/model/mechanism.hpp"
#include "screwjet/model/time_data.hpp"

namespace screwjet {

namespace internal {

/// The loops' chains at q, their time workspaces and the stacked J (6 L x n, by
/// computeConstraintJacobian), plus the output body's path chain (ground to body over the
/// spanning tree) and its twist map Jo when body >= 0. Throws unless q closes every loop.
template <typename S>
struct ClosureSystem {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  std::vector<Vec> loop_q;
  std::vector<TimeDataTpl<S>> times;
  DenseMatrix<S> J;
  std::vector<int> path;  // the output path's joints
  std::optional<ChainTpl<S>> path_chain;
  Vec path_q;
  std::optional<TimeDataTpl<S>> path_time;
  DenseMatrix<S> Jo;  // 6 x n, the output's spatial twist map
  S scale = S(1);     // max(1, the largest constraint column norm)

  ClosureSystem(const MechanismTpl<S>& mech, const Vec& q, int max_order, int body, S closure_tol) {
    const int n = mech.dof();
    {
      MechanismDataTpl<S> data(mech);
      computeConstraintJacobian(mech, data, q);
      checkMechanismClosed(mech, data, closure_tol);
      J = std::move(data.jacobian);
      loop_q = std::move(data.loop_q);
    }
    for (const auto& loop : mech.loops()) times.emplace_back(loop.loop.chain(), max_order);
    for (Eigen::Index j = 0; j < J.cols(); ++j) scale = std::max(scale, J.col(j).norm());
    Jo = DenseMatrix<S>::Zero(6, n);
    if (body < 0) return;
    const auto [joints, signs] = mech.pathTo(body);
    path = joints;
    if (path.empty()) return;  // the ground: at rest
    Matrix6X<S> signed_screws(6, Eigen::Index(path.size()));
    path_q.resize(Eigen::Index(path.size()));
    for (std::size_t k = 0; k < path.size(); ++k) {
      signed_screws.col(Eigen::Index(k)) = S(signs[k]) * mech.screws().col(path[k]);
      path_q(Eigen::Index(k)) = q(path[k]);
    }
    path_chain.emplace(ChainTpl<S>::fromSpatial(signed_screws, Matrix4<S>::Identity()));
    path_time.emplace(*path_chain, max_order);
    const Matrix6X<S> screws = jointScrews(*path_chain, path_q, Frame::Spatial);
    for (std::size_t k = 0; k < path.size(); ++k) Jo.col(path[k]) = screws.col(Eigen::Index(k));
  }

  // The twist derivative d^(m-1) V / dt^(m-1) of a chain whose joints are `joints`, from the
  // rows 0..m-1 of `derivs` (q', q'', ...; row r is q^(r+1)) and q^(m) taken as `last` (a
  // zero row gives F_m).
  static Vector6<S> twistDerivative(const ChainTpl<S>& chain,
                                    TimeDataTpl<S>& time,
                                    const Vec& q0,
                                    const std::vector<int>& joints,
                                    const DenseMatrix<S>& derivs,
                                    Eigen::Index m,
                                    bool include_last,
                                    RowMatrixX<S>& qs) {
    const Eigen::Index len = Eigen::Index(joints.size());
    qs.setZero(m + 1, len);
    qs.row(0) = q0.transpose();
    const Eigen::Index rows = include_last ? m : m - 1;
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (Eigen::Index k = 0; k < len; ++k) qs(r + 1, k) = derivs(r, joints[std::size_t(k)]);
    }
    computeTwistDerivatives(chain, time, qs);
    return time.twists.col(m - 1);
  }

  // -F_m of every loop, stacked (6 L), from out's rows 0..m-2.
  Vec minusF(const MechanismTpl<S>& mech,
             const DenseMatrix<S>& out,
             Eigen::Index m,
             RowMatrixX<S>& qs) {
    Vec rhs(J.rows());
    for (int l = 0; l < mech.loopCount(); ++l) {
      const auto& loop = mech.loops()[std::size_t(l)];
      rhs.template segment<6>(6 * l) =
          -twistDerivative(loop.loop.chain(), times[std::size_t(l)], loop_q[std::size_t(l)],
                           loop.joints, out, m, false, qs);
    }
    return rhs;
  }
};

template <typename S>
void checkClosureArguments(
    const MechanismTpl<S>& mech, Eigen::Index q_size, bool q_finite, S tol, S closure_tol) {
  if (q_size != mech.dof()) fail("q: expected ", mech.dof(), " joint values, got ", q_size);
  if (!q_finite) fail("q: contains NaN or inf");
  checkTolerance(tol);
  checkTolerance(closure_tol, "closure_tol");
}

template <typename S, typename Derived>
void checkDerivativeRows(const Eigen::MatrixBase<Derived>& d,
                         Eigen::Index cols,
                         const char* name,
                         const char* what) {
  if (d.cols() != cols) fail(name, ": expected ", cols, " columns (", what, "), got ", d.cols());
  if (d.rows() < 1 || d.rows() > kMaxOrder + 1) {
    fail(name, ": expected 1..", kMaxOrder + 1, " rows (first, second, ... derivative), got ",
         d.rows());
  }
  if (!d.allFinite()) fail(name, ": contains NaN or inf");
}

}  // namespace internal

/// What the closure derivatives found: every joint's derivatives and the output's twists.
template <typename S>
struct ClosureDerivativesTpl {
  internal::DenseMatrix<S> joints;  ///< K x n: row m - 1 is q^(m) of every joint
  /// K x 6: row m - 1 is d^(m-1) V / dt^(m-1), the output body's spatial twist (w, v) and
  /// its time derivatives (twist, acceleration, jerk, ...); zero without an output body.
  internal::DenseMatrix<S> output_twists;
};

using ClosureDerivatives = ClosureDerivativesTpl<double>;

namespace internal {

// The twist derivative d^(m-1) V / dt^(m-1) of a chain whose joints are `joints`, with qs's
// row 0 (q) already set: rows 1..m of qs get q', ..., q^(m) from the rows of `derivs`
// (row r is q^(r+1)), q^(m) taken as zero unless include_last (zero gives F_m).
// No heap allocation: qs has at least m + 1 rows and the time workspace order >= m - 1.
template <typename S>
Vector6<S> twistDerivativeInPlace(const ChainTpl<S>& chain,
                                  TimeDataTpl<S>& time,
                                  RowMatrixX<S>& qs,
                                  const std::vector<int>& joints,
                                  const DenseMatrix<S>& derivs,
                                  Eigen::Index m,
                                  bool include_last) {
  const Eigen::Index rows = include_last ? m : m - 1;
  for (Eigen::Index r = 0; r < m; ++r) {
    for (Eigen::Index k = 0; k < qs.cols(); ++k)
      qs(r + 1, k) = r < rows ? derivs(r, joints[std::size_t(k)]) : S(0);
  }
  computeTwistDerivatives(chain, time, qs.topRows(m + 1));
  return time.twists.col(m - 1);
}

}  // namespace internal

/// \brief All joints' derivatives q', ..., q^(K) along the input motion (MATH.md §9), and
/// the output body's twist derivatives, on a preallocated workspace: data.joints (K x n) and
/// data.output_twists (K x 6), for the inputs, output and K that data was built with.
/// One pivoted QR of the passive block J_P, J_P P = Q R, solves every order:
/// q_P^(m) = P R^-1 Q^T (-F_m - J_in q_in^(m)); its rank (singular values above tol * s_max)
/// is certified by the eigenvalues of J_P^T J_P, or taken from its singular values near a
/// singularity.
/// \param[in] q        n joint values closing every loop (within closure_tol).
/// \param[in] input_derivatives  K x data.inputs.size(): row m - 1 holds the inputs' q^(m).
/// \param[in] tol      relative rank tolerance of J_P (singular values above tol * s_max) and
///                     of the consistency of the input motion.
/// \throws std::invalid_argument for wrong sizes or values, q not closing a loop, a forward
///         (type II) singularity (rank J_P < number of passive joints: the inputs do not
///         determine the motion), and input derivatives that no motion of the mechanism has
///         (the stacked conditions are not solvable: the inputs are not independent here).
/// \note no heap allocation (except the message of an exception); O(K^2 n) per loop plus one
///       QR and one symmetric eigenvalue problem of J_P's size (an SVD near a singularity).
template <typename S, typename D1, typename D2>
void computeClosureDerivatives(const MechanismTpl<S>& mech,
                               ClosureDerivativesDataTpl<S>& data,
                               const Eigen::MatrixBase<D1>& q,
                               const Eigen::MatrixBase<D2>& input_derivatives,
                               S tol = S(1e-8),
                               S closure_tol = S(1e-9)) {
  internal::checkClosureArguments(mech, q.size(), q.allFinite(), tol, closure_tol);
  if (data.joints.cols() != mech.dof() || data.mechanism.loopCount() != mech.loopCount()) {
    internal::fail("data: expected a ClosureDerivativesData built for this mechanism (", mech.dof(),
                   " joints, ", mech.loopCount(), " loops), got one for ", data.joints.cols(),
                   " joints, ", data.mechanism.loopCount(), " loops");
  }
  internal::checkDerivativeRows<S>(input_derivatives, Eigen::Index(data.inputs.size()),
                                   "input_derivatives", "one per input");
  const Eigen::Index K = input_derivatives.rows();
  if (K != data.order) {
    internal::fail("input_derivatives: expected ", data.order,
                   " rows (the order the ClosureDerivativesData was built for), got ", K);
  }
  computeConstraintJacobian(mech, data.mechanism, q);
  internal::checkMechanismClosed(mech, data.mechanism, closure_tol);
  const auto& J = data.mechanism.jacobian;
  S scale = S(1);  // max(1, the largest constraint column norm)
  for (Eigen::Index j = 0; j < J.cols(); ++j) scale = std::max(scale, J.col(j).norm());
  const std::vector<int>& passive = data.passive;
  auto& JP = data.passive_jacobian;
  for (std::size_t k = 0; k < passive.size(); ++k) JP.col(Eigen::Index(k)) = J.col(passive[k]);
  // rank J_P by the SVD's rule (singular values above tol * s_max). The eigenvalues s_i^2 of
  // J_P^T J_P certify full column rank when the smallest is clear of the threshold by their
  // rounding bound; otherwise (near or at a singularity) the singular values decide.
  const Eigen::Index np = Eigen::Index(passive.size());
  int rank = 0;
  if (JP.size() > 0) {
    if (!JP.allFinite())
      internal::fail(
          "svd: expected a finite matrix, got inf/NaN entries (an intermediate value "
          "overflowed)");
    data.gram.noalias() = JP.transpose() * JP;
    data.gram_eigen.compute(data.gram, Eigen::EigenvaluesOnly);
    bool certified = false;
    if (data.gram_eigen.info() == Eigen::Success) {
      const auto& lambda = data.gram_eigen.eigenvalues();  // ascending
      const S largest = std::max(lambda(np - 1), S(0));
      const S rounding = S(JP.rows() + 10) * S(np) * std::numeric_limits<S>::epsilon() * largest;
      certified = lambda(0) - rounding > tol * tol * (largest + rounding);
    }
    if (certified) {
      rank = int(np);
    } else {
      data.svd.compute(JP);
      if (data.svd.info() != Eigen::Success)
        internal::fail("svd: did not converge (expected a finite, well-scaled matrix)");
      const auto& s = data.svd.singularValues();
      if (s(0) > S(0)) {
        while (rank < s.size() && s(rank) > tol * s(0)) ++rank;
      }
    }
  }
  if (rank < int(passive.size())) {
    internal::fail(
        "forward (type II) singularity: the inputs do not determine the motion here "
        "(rank of the passive joints' constraint columns ",
        rank, " < ", passive.size(), " passive joints)");
  }
  if (np > 0) data.qr.compute(JP);
  data.joints.setZero();
  for (int l = 0; l < mech.loopCount(); ++l)
    data.loop_qs[std::size_t(l)].row(0) = data.mechanism.loop_q[std::size_t(l)].transpose();
  for (Eigen::Index m = 1; m <= K; ++m) {
    for (int l = 0; l < mech.loopCount(); ++l) {
      const auto& loop = mech.loops()[std::size_t(l)];
      data.rhs.template segment<6>(6 * l) = -internal::twistDerivativeInPlace(
          loop.loop.chain(), data.loop_times[std::size_t(l)], data.loop_qs[std::size_t(l)],
          loop.joints, data.joints, m, false);
    }
    for (std::size_t k = 0; k < data.inputs.size(); ++k) {
      const S value = input_derivatives(m - 1, Eigen::Index(k));
      data.joints(m - 1, data.inputs[k]) = value;
      data.rhs -= J.col(data.inputs[k]) * value;
    }
    S miss = data.rhs.norm();
    if (np > 0) {
      // J_P of full column rank: x = P R^-1 Q^T rhs, its unique least-squares solution.
      // Q^T rhs reflector by reflector (HouseholderSequence's apply allocates per reflector).
      data.projected = data.rhs;
      const Eigen::Index rows = data.projected.size();
      for (Eigen::Index k = 0; k < np; ++k) {
        data.projected.tail(rows - k).applyHouseholderOnTheLeft(
            data.qr.matrixQR().col(k).tail(rows - k - 1), data.qr.hCoeffs()(k),
            data.householder_work.data());
      }
      auto head = data.projected.head(np);
      data.qr.matrixQR().topLeftCorner(np, np).template triangularView<Eigen::Upper>().solveInPlace(
          head);
      for (Eigen::Index k = 0; k < np; ++k)
        data.solution(data.qr.colsPermutation().indices()(k)) = head(k);
      data.miss.noalias() = JP * data.solution;
      data.miss -= data.rhs;
      miss = data.miss.norm();
    }
    if (!(miss <= tol * std::max(data.rhs.norm(), std::pow(scale, S(m))))) {
      internal::fail(
          "input_derivatives: no motion of the mechanism has these input derivatives "
          "(order ",
          m, " closure residual ", internal::shortNumber(miss),
          "): the inputs are not independent at q");
    }
    for (std::size_t k = 0; k < passive.size(); ++k)
      data.joints(m - 1, passive[k]) = data.solution(Eigen::Index(k));
  }
  data.output_twists.setZero();
  if (data.path_chain) {
    for (std::size_t k = 0; k < data.path.size(); ++k)
      data.path_qs(0, Eigen::Index(k)) = q(data.path[k]);
    for (Eigen::Index m = 1; m <= K; ++m) {
      data.output_twists.row(m - 1) =
          internal::twistDerivativeInPlace(*data.path_chain, *data.path_time, data.path_qs,
                                           data.path, data.joints, m, true)
              .transpose();
    }
  }
}

/// \brief All joints' derivatives q', ..., q^(K) along the input motion (MATH.md §9), and
/// the output body's twist derivatives: computeClosureDerivatives on a workspace built here.
/// \param[in] q        n joint values closing every loop (within closure_tol).
/// \param[in] inputs   the input joints (distinct, 0..n-1).
/// \param[in] input_derivatives  K x inputs.size(): row m - 1 holds the inputs' q^(m).
/// \param[in] output   the output body (-1: none).
/// \throws std::invalid_argument as the workspace form, and for bad inputs or output.
/// \note allocates (the workspace); see the workspace form for the cost.
template <typename S, typename D1, typename D2>
ClosureDerivativesTpl<S> computeClosureDerivatives(const MechanismTpl<S>& mech,
                                                   const Eigen::MatrixBase<D1>& q_in,
                                                   const std::vector<int>& inputs,
                                                   const Eigen::MatrixBase<D2>& input_derivatives,
                                                   int output = -1,
                                                   S tol = S(1e-8),
                                                   S closure_tol = S(1e-9)) {
  internal::checkClosureArguments(mech, q_in.size(), q_in.allFinite(), tol, closure_tol);
  internal::checkDerivativeRows<S>(input_derivatives, Eigen::Index(inputs.size()),
                                   "input_derivatives", "one per input");
  ClosureDerivativesDataTpl<S> data(mech, inputs, int(input_derivatives.rows()), output);
  computeClosureDerivatives(mech, data, q_in, input_derivatives, tol, closure_tol);
  ClosureDerivativesTpl<S> out;
  out.joints = std::move(data.joints);
  out.output_twists = std::move(data.output_twists);
  return out;
}

/// \brief The inverse problem: every joint's derivatives q', ..., q^(K) from a motion of the
/// output body, given as its spatial twist and its derivatives (K x 6: row m - 1 is
/// d^(m-1) V / dt^(m-1)), by the closure conditions and the output's twist recursion stacked:
/// [J; J_o] q^(m) = [-F_m; V^(m-1) - F_o,m] (MATH.md §9).
/// \throws std::invalid_argument for an inverse (type I) or configuration-space singularity
///         (the stacked matrix has rank < n: the output motion does not determine the joints),
///         and for an output motion the mechanism cannot have (the system is not solvable).
template <typename S, typename D1, typename D2>
ClosureDerivativesTpl<S> computeClosureDerivativesFromOutput(
    const MechanismTpl<S>& mech,
    const Eigen::MatrixBase<D1>& q_in,
    int output,
    const Eigen::MatrixBase<D2>& output_twists,
    S tol = S(1e-8),
    S closure_tol = S(1e-9)) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int n = mech.dof();
  internal::checkClosureArguments(mech, q_in.size(), q_in.allFinite(), tol, closure_tol);
  if (output < 0 || output >= mech.bodyCount() || output == mech.ground()) {
    internal::fail("output: expected a moving body in 0..", mech.bodyCount() - 1,
                   " other than the ground ", mech.ground(), ", got ", output);
  }
  internal::checkDerivativeRows<S>(output_twists, 6, "output_twists", "a twist (w, v)");
  const Eigen::Index K = output_twists.rows();
  internal::ClosureSystem<S> sys(mech, Vec(q_in), int(K - 1), output, closure_tol);
  const Eigen::Index rows = sys.J.rows() + 6;
  internal::DenseMatrix<S> A(rows, n);
  A.topRows(sys.J.rows()) = sys.J;
  A.bottomRows(6) = sys.Jo;
  const internal::SvdSplit<S> split = internal::svdSplit<S>(A, tol);
  if (split.rank < n) {
    internal::fail(
        "inverse (type I) or configuration-space singularity: the output motion does "
        "not determine the joints here (rank ",
        split.rank, " < ", n, " joints)");
  }
  const internal::DenseMatrix<S> A_pinv = internal::pseudoInverseOf<S>(split);  // one SVD
  ClosureDerivativesTpl<S> out;
  out.joints = internal::DenseMatrix<S>::Zero(K, n);
  RowMatrixX<S> qs;
  for (Eigen::Index m = 1; m <= K; ++m) {
    Vec rhs(rows);
    rhs.head(sys.J.rows()) = sys.minusF(mech, out.joints, m, qs);
    const Vector6<S> Fo = internal::ClosureSystem<S>::twistDerivative(
        *sys.path_chain, *sys.path_time, sys.path_q, sys.path, out.joints, m, false, qs);
    rhs.tail(6) = output_twists.row(m - 1).transpose() - Fo;
    const Vec x = A_pinv * rhs;
    const S miss = (A * x - rhs).norm();
    if (!(miss <= tol * std::max(rhs.norm(), std::pow(sys.scale, S(m))))) {
      internal::fail("output_twists: the mechanism cannot move its output this way (order ", m,
                     " residual ", internal::shortNumber(miss), ")");
    }
    out.joints.row(m - 1) = x.transpose();
  }
  out.output_twists = output_twists;
  return out;
}

}  // namespace screwjet

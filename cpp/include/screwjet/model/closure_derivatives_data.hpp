// SPDX-License-Identifier: BSD-3-Clause
// ClosureDerivativesDataTpl: the preallocated workspace of computeClosureDerivatives for one
// mechanism, one set of input joints, one output body and one number of derivative orders.
#pragma once

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cstddef>
#include <optional>
#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/mechanism.hpp"
#include "screwjet/model/mechanism_data.hpp"
#include "screwjet/model/time_data.hpp"

namespace screwjet {

/// \brief Workspace of computeClosureDerivatives (algorithm/closure_derivatives.hpp): the
/// stacked constraint Jacobian, one time-derivative workspace per loop chain and for the output
/// body's path, the passive block J_P with its factorisations (each built with its sizes, so
/// computing them does not allocate) and the results. One per thread.
template <typename Scalar_>
struct ClosureDerivativesDataTpl {
  using Scalar = Scalar_;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  int order = 0;             ///< K: the derivative orders computed (rows of the inputs')
  int output = -1;           ///< the output body (-1: none)
  std::vector<int> inputs;   ///< the input joints, in the order of the derivatives' columns
  std::vector<int> passive;  ///< the other joints, ascending
  MechanismDataTpl<Scalar> mechanism;           ///< J (6 L x n) and the loops' joint values at q
  std::vector<TimeDataTpl<Scalar>> loop_times;  ///< order K - 1, one per loop chain
  std::vector<RowMatrixX<Scalar>> loop_qs;      ///< (K + 1) x loop joints: q, q', ... per loop
  std::vector<int> path;                        ///< the output path's joints (ground first)
  std::optional<ChainTpl<Scalar>> path_chain;   ///< the path's signed screws as a chain
  std::optional<TimeDataTpl<Scalar>> path_time;
  RowMatrixX<Scalar> path_qs;  ///< (K + 1) x path joints
  Matrix passive_jacobian;     ///< J_P: the passive joints' columns of J
  /// J_P P = Q R: the rank-revealing factorisation whose factors solve every order.
  Eigen::ColPivHouseholderQR<Matrix> qr;
  Matrix gram;                                       ///< J_P^T J_P: its eigenvalues are s_i^2
  Eigen::SelfAdjointEigenSolver<Matrix> gram_eigen;  ///< certifies rank J_P = passive count
  /// The singular values of J_P, computed only when the Gram eigenvalues cannot tell.
  Eigen::JacobiSVD<Matrix> svd;
  VectorX<Scalar> householder_work;  ///< 1: the workspace of applying Q^T to a vector
  VectorX<Scalar> rhs;               ///< 6 L: -F_m - J_in q_in^(m)
  VectorX<Scalar> projected;         ///< passive count: U^T rhs / s
  VectorX<Scalar> solution;          ///< passive count: q_P^(m)
  VectorX<Scalar> miss;              ///< 6 L: J_P q_P^(m) - rhs
  Matrix joints;                     ///< K x n: row m - 1 is q^(m) of every joint (the result)
  Matrix output_twists;  ///< K x 6: row m - 1 is d^(m-1) V / dt^(m-1) of the output (the result)

  /// \throws std::invalid_argument for an input joint out of range or named twice, an order
  ///         outside 1..kMaxOrder + 1, or an output that is not a body (-1 for none).
  /// \note allocates; the only place computeClosureDerivatives on this workspace does.
  ClosureDerivativesDataTpl(const MechanismTpl<Scalar>& mech,
                            const std::vector<int>& inputs_,
                            int order_,
                            int output_ = -1)
      : order(order_), output(output_), inputs(inputs_), mechanism(mech) {
    const int n = mech.dof();
    if (order < 1 || order > kMaxOrder + 1) {
      internal::fail("order: expected 1..", kMaxOrder + 1, " derivative orders, got ", order);
    }
    std::vector<bool> is_input(std::size_t(n), false);
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      const int j = inputs[k];
      if (j < 0 || j >= n)
        internal::fail("inputs[", k, "]: expected a joint in 0..", n - 1, ", got ", j);
      if (is_input[std::size_t(j)]) internal::fail("inputs[", k, "]: joint ", j, " is named twice");
      is_input[std::size_t(j)] = true;
    }
    for (int j = 0; j < n; ++j) {
      if (!is_input[std::size_t(j)]) passive.push_back(j);
    }
    for (const auto& loop : mech.loops()) {
      loop_times.emplace_back(loop.loop.chain(), order - 1);
      loop_qs.emplace_back(RowMatrixX<Scalar>::Zero(order + 1, Eigen::Index(loop.joints.size())));
    }
    const Eigen::Index rows = 6 * Eigen::Index(mech.loopCount());
    const Eigen::Index np = Eigen::Index(passive.size());
    passive_jacobian = Matrix::Zero(rows, np);
    if (rows > 0 && np > 0) {
      qr = Eigen::ColPivHouseholderQR<Matrix>(rows, np);
      gram = Matrix::Zero(np, np);
      gram_eigen = Eigen::SelfAdjointEigenSolver<Matrix>(np);
      svd = Eigen::JacobiSVD<Matrix>(rows, np, 0);
    }
    householder_work = VectorX<Scalar>::Zero(1);

    rhs = VectorX<Scalar>::Zero(rows);
    miss = VectorX<Scalar>::Zero(rows);
    projected = VectorX<Scalar>::Zero(rows);
    solution = VectorX<Scalar>::Zero(np);
    joints = Matrix::Zero(order, n);
    output_twists = Matrix::Zero(order, 6);
    if (output < 0) return;
    const auto [path_joints, signs] = mech.pathTo(output);
    path = path_joints;
    if (path.empty()) return;  // the ground: at rest
    Matrix6X<Scalar> signed_screws(6, Eigen::Index(path.size()));
    for (std::size_t k = 0; k < path.size(); ++k)
      signed_screws.col(Eigen::Index(k)) = Scalar(signs[k]) * mech.screws().col(path[k]);
    path_chain.emplace(ChainTpl<Scalar>::fromSpatial(signed_screws, Matrix4<Scalar>::Identity()));
    path_time.emplace(*path_chain, order - 1);
    path_qs = RowMatrixX<Scalar>::Zero(order + 1, Eigen::Index(path.size()));
  }
};

using ClosureDerivativesData = ClosureDerivativesDataTpl<double>;

}  // namespace screwjet

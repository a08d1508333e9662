// SPDX-License-Identifier: BSD-3-Clause
// InverseDynamicsSecondDerivativesDataTpl: the preallocated workspace and results of
// computeInverseDynamicsSecondDerivatives (algorithm/dynamics_second_derivatives.hpp).
#pragma once

#include "screwjet/core/types.hpp"
#include "screwjet/model/data.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/tree.hpp"

namespace screwjet {

/// \brief The four (n, n, n) results of the second-order inverse-dynamics derivatives and the
/// per-body and per-pair vectors they are built from. Every buffer is sized here; the compute
/// function never allocates. One workspace must not be used by two threads at once.
///
/// Each tensor T is stored as an (n n) x n row-major matrix: T(i n + j, k) = T[i, j, k].
template <typename Scalar_>
struct InverseDynamicsSecondDerivativesDataTpl {
  using Scalar = Scalar_;
  using RowMatrix = RowMatrixX<Scalar>;

  /// Number of joints n of the tree this workspace was built for.
  int dof() const { return dof_; }
  int dof_ = 0;  ///< set by the constructor; read it with dof()

  RowMatrix d2tau_dq2;     ///< d^2 tau_i / dq_j dq_k (symmetric in j, k)
  RowMatrix d2tau_dqd2;    ///< d^2 tau_i / dq'_j dq'_k (symmetric in j, k; a function of q only)
  RowMatrix d2tau_dq_dqd;  ///< d^2 tau_i / dq_j dq'_k
  RowMatrix dM_dq;         ///< d M_ij / dq_k (symmetric in i, j)

  // Per body r (6 x n each; the names of the algorithm's comment).
  Matrix6X<Scalar> u;              ///< u_r = -[S_r, A_r] - [S'_r, V_r]
  Matrix6X<Scalar> psi;            ///< Psi_r = d Fc_r / dq_r
  Matrix6X<Scalar> gamma;          ///< Gamma_r = d Fc_r / dq'_r
  Matrix6X<Scalar> a;              ///< a_r = Ic_r S_r
  Matrix6X<Scalar> b;              ///< b_r = Bc_r^T S_r
  Matrix6X<Scalar> c;              ///< c_r = ad(S_r)^T Hc_r
  Matrix6X<Scalar> momentum_rate;  ///< S_r x* Hc_r + Ic_r S'_r (= d Hc_r / dq_r)
  Matrix6X<Scalar> inertia_rate;   ///< Ic_r S'_r
  // Per pair l in support(i), column i n + l (6 x n n each).
  Matrix6X<Scalar> e_rate;   ///< Ic_i [S_i, S'_l]
  Matrix6X<Scalar> e_screw;  ///< Ic_i [S_i, S_l]

  /// \note allocates; the only place the second-order derivatives do. Polls the thread's
  /// CancelScope while it clears the n^3 tensors (megabytes to gigabytes).
  explicit InverseDynamicsSecondDerivativesDataTpl(const TreeTpl<Scalar>& tree) : dof_(tree.dof()) {
    const int n = dof_;
    for (RowMatrix* t : {&d2tau_dq2, &d2tau_dqd2, &d2tau_dq_dqd, &dM_dq})
      internal::setZeroPolled(*t, n * n, n);
    for (Matrix6X<Scalar>* m : {&u, &psi, &gamma, &a, &b, &c, &momentum_rate, &inertia_rate})
      m->setZero(6, n);
    e_rate.setZero(6, n * n);
    e_screw.setZero(6, n * n);
  }

  /// The workspace of a model's tree.
  explicit InverseDynamicsSecondDerivativesDataTpl(const DynamicModelTpl<Scalar>& model)
      : InverseDynamicsSecondDerivativesDataTpl(model.tree()) {}
};

using InverseDynamicsSecondDerivativesData = InverseDynamicsSecondDerivativesDataTpl<double>;

}  // namespace screwjet

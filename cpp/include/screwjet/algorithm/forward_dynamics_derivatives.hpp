// SPDX-License-Identifier: BSD-3-Clause
// Partial derivatives of the forward dynamics q'' = FD(q, q', tau) (MATH.md §7.5): from the
// identity ID(q, q', FD(q, q', tau)) = tau, differentiated in q, q' and tau,
//   dq''/dq = -M^-1 dtau/dq,  dq''/dq' = -M^-1 dtau/dq',  dq''/dtau = M^-1,
// with the inverse-dynamics derivatives taken at q'' = FD(q, q', tau). One Newton-Euler pass
// serves both: its bias gives q'', the pass is then moved to that q'' in place.
#pragma once

#include <vector>

#include "screwjet/algorithm/dynamics_derivatives.hpp"
#include "screwjet/algorithm/forward_dynamics.hpp"
#include "screwjet/algorithm/mass_matrix.hpp"
#include "screwjet/algorithm/newton_euler.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/dynamics_data.hpp"

namespace screwjet {

namespace internal {

// Moves a Newton-Euler pass run with q'' = 0 to the joint accelerations qdd: the accelerations
// grow by a_r = a_p + S_r q''_r (linear in q''), the body wrenches by M^s_r a_r and the subtree
// wrenches by their sums; twists, momenta and the inertia sums do not depend on q''.
template <typename S>
void addJointAccelerations(const DynamicModelTpl<S>& model,
                           DynamicsDataTpl<S>& d,
                           const VectorX<S>& qdd) {
  const int n = model.dof();
  const std::vector<int>& parents = model.tree().parents();
  const Matrix6X<S>& Sx = d.kinematics.spatial_screws;
  Matrix6X<S>& a = d.scratch;    // a_r, the acceleration q'' adds to body r
  Matrix6X<S>& dF = d.scratch2;  // M^s_r a_r, then its subtree sums
  for (int r = 0; r < n; ++r) {
    const int p = parents[std::size_t(r)];
    if (p < 0) {
      a.col(r) = Sx.col(r) * qdd(r);
    } else {
      a.col(r) = a.col(p) + Sx.col(r) * qdd(r);
    }
    dF.col(r) = d.spatial_inertias[std::size_t(r)] * a.col(r);
  }
  d.accelerations += a;
  d.wrenches += dF;
  for (int r = n - 1; r > 0; --r) {
    const int p = parents[std::size_t(r)];
    if (p >= 0) dF.col(p) += dF.col(r);
  }
  d.composite_wrenches += dF;
}

// [-M^-1 dtau/dq | -M^-1 dtau/dq' | M^-1] into d.forward_derivatives from the factor
// M = L L^T in d.llt: M^-1 = W^T W with W = L^-1, then two matrix products. W is built column
// by column by forward substitution over e_j from row j on (n^3/6 multiply-adds, where a
// triangular solve over the identity does n^3), in the first block, which the first product
// overwrites after; M^-1's lower triangle is W^T W from the rows k >= i (n^3/6), mirrored.
// A product runs at the full speed of the block kernel, a solve over the 2n columns of
// dtau/dq and dtau/dq' at about half of it.
template <typename S>
void forwardDerivativesFromInverse(int n, DynamicsDataTpl<S>& d) {
  auto& out = d.forward_derivatives;
  const auto& L = d.llt.matrixLLT();  // L in the lower triangle
  auto W = out.leftCols(n);
  auto Minv = out.rightCols(n);
  for (int j = 0; j < n; ++j) {
    auto x = W.col(j);
    x.tail(n - j).setZero();
    x(j) = S(1);
    for (int k = j; k < n; ++k) {
      x(k) /= L(k, k);
      x.tail(n - k - 1) -= x(k) * L.col(k).tail(n - k - 1);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      const S m = W.col(i).tail(n - i).dot(W.col(j).tail(n - i));
      Minv(i, j) = m;
      Minv(j, i) = m;
    }
  }
  out.leftCols(n).noalias() = -Minv * d.dtau_dq;
  out.middleCols(n, n).noalias() = -Minv * d.dtau_dv;
}

}  // namespace internal

/// \brief Partial derivatives of the forward dynamics q'' = M^-1 (tau - C q' - g) into
/// d.forward_derivatives (n x 3n, blocks of n columns: dq''/dq, dq''/dq', dq''/dtau = M^-1;
/// [i, k] = d q''_i / d x_k), and q'' into d.qdd, d.mass holding M(q) and d.llt its factor.
///
/// One Newton-Euler pass with q'' = 0 (and the gyroscopic sums) gives the bias C q' + g and,
/// by composite bodies, M; its Cholesky factor gives q''; the pass is moved to that q''
/// (internal::addJointAccelerations) and the analytic inverse-dynamics derivatives of
/// computeInverseDynamicsDerivatives run on it; one solve with the factor over the 3n columns
/// [-dtau/dq, -dtau/dq', I] gives the three blocks. O(n^3) for the solve, O(n^2) otherwise.
/// Works on any tree (entries of joints on different branches are not zero here: M^-1 couples
/// them).
/// \throws std::invalid_argument for vectors of the wrong size or not finite, or an M(q)
/// singular to working precision (as computeForwardDynamics).
/// \note no heap allocation.
template <typename S, typename D1, typename D2, typename D3>
void computeForwardDynamicsDerivatives(const DynamicModelTpl<S>& model,
                                       DynamicsDataTpl<S>& d,
                                       const Eigen::MatrixBase<D1>& q,
                                       const Eigen::MatrixBase<D2>& qd,
                                       const Eigen::MatrixBase<D3>& tau) {
  internal::prepareDynamics(model, d, q, internal::named(qd, "qd"), internal::named(tau, "tau"));
  const int n = model.dof();
  internal::newtonEulerKernel<S>(model, d, qd, d.zeros, true, true);
  internal::torquesFromWrenches(n, d, d.bias);
  internal::massFromComposite(model, d);
  internal::factorMassMatrix(model, d);
  d.qdd = tau - d.bias;
  d.llt.solveInPlace(d.qdd);
  internal::addJointAccelerations(model, d, d.qdd);
  internal::inverseDynamicsDerivativesFromPass(model, d);
  internal::forwardDerivativesFromInverse(n, d);
}

/// The three blocks of the forward-dynamics derivatives, each n x n.
template <typename S>
struct ForwardDynamicsDerivativesTpl {
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> dqdd_dq, dqdd_dqd, dqdd_dtau;
};

/// \brief (dq''/dq, dq''/dq', dq''/dtau = M^-1) at (q, q', tau).
/// \note allocates a workspace.
template <typename S, typename D1, typename D2, typename D3>
ForwardDynamicsDerivativesTpl<S> forwardDynamicsDerivatives(const DynamicModelTpl<S>& model,
                                                            const Eigen::MatrixBase<D1>& q,
                                                            const Eigen::MatrixBase<D2>& qd,
                                                            const Eigen::MatrixBase<D3>& tau) {
  DynamicsDataTpl<S> d(model.tree());
  computeForwardDynamicsDerivatives(model, d, q, qd, tau);
  const int n = model.dof();
  const auto& out = d.forward_derivatives;
  return {out.leftCols(n), out.middleCols(n, n), out.rightCols(n)};
}

}  // namespace screwjet

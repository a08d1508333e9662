// SPDX-License-Identifier: BSD-3-Clause
// Forward dynamics q'' = M^-1 (tau - C q' - g) by Newton-Euler, composite bodies and Cholesky.
#pragma once

#include <Eigen/Cholesky>

#include "screwjet/algorithm/mass_matrix.hpp"
#include "screwjet/algorithm/newton_euler.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/dynamics_data.hpp"

namespace screwjet {

/// \brief Forward dynamics q'' = M^-1 (tau - C q' - g) into d.qdd (d.mass holds M, d.bias
/// C q' + g; tau may be any vector, d.tau included), by one Newton-Euler pass with q'' = 0, the
/// composite-body M and a Cholesky factorisation. \throws std::invalid_argument if M is not
/// positive definite. \note no heap allocation.
template <typename S, typename D1, typename D2, typename D3>
void computeForwardDynamics(const DynamicModelTpl<S>& model,
                            DynamicsDataTpl<S>& d,
                            const Eigen::MatrixBase<D1>& q,
                            const Eigen::MatrixBase<D2>& qd,
                            const Eigen::MatrixBase<D3>& tau) {
  internal::prepareDynamics(model, d, q, internal::named(qd, "qd"), internal::named(tau, "tau"));
  const int n = model.dof();
  internal::newtonEulerKernel<S>(model, d, qd, d.zeros, true, false);
  internal::torquesFromWrenches(n, d, d.bias);
  internal::massFromComposite(n, d);
  d.llt.compute(d.mass);
  if (d.llt.info() != Eigen::Success)
    internal::fail("forward dynamics: M(q) is not positive definite");
  d.qdd = tau - d.bias;
  d.llt.solveInPlace(d.qdd);
}

}  // namespace screwjet

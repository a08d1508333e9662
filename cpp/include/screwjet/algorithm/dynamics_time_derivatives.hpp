// SPDX-License-Identifier: BSD-3-Clause
// Time derivatives tau^(0..k) of the inverse dynamics along a joint motion, and the motor
// trajectory of series elastic actuators built on them.
#pragma once

#include <vector>

#include "screwjet/algorithm/newton_euler.hpp"
#include "screwjet/algorithm/time_derivatives.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/dynamics_data.hpp"

namespace screwjet {

namespace internal {

// tau^(0..k) along the motion qs (rows q .. q^(k+2)), K = k + 1 orders of twists:
//   M^(j+1) = -sum_l C(j, l) (ad(V^(l))^T M^(j-l) + M^(j-l) ad(V^(l)))  (d/dt M^s = -(ad^T M + M
//   ad)), h^(p) = sum_j C(p, j) M^(j) V^(p-j),   F^(l) = h^(l+1) + M^(l) (0, -g)   (F = h' + M^s
//   (0, -g)), tau_i^(l) = sum_j C(l, j) S_i^(j) . Fc_i^(l-j), Fc_i summed over i's subtree.
template <int K, typename S>
void inverseDynamicsSeries(
    const DynamicModelTpl<S>& model,
    DynamicsDataTpl<S>& d,
    const Eigen::Ref<const RowMatrixX<typename DynamicModelTpl<S>::Scalar>>& qs) {
  constexpr Pascal<K> C;
  constexpr int k = K - 1;
  const int n = model.dof();
  const std::vector<int>& parents = model.tree().parents();
  twistSeriesLoop<K, S>([&](int i) { return parents[std::size_t(i)]; }, d.kinematics.spatial_screws,
                        d.screw_series, d.twist_series, qs, n);
  const Vector6<S> ag = model.baseAcceleration();
  for (int r = 0; r < n; ++r) {
    auto& M = d.inertia_rates;
    M[0] = d.spatial_inertias[std::size_t(r)];
    for (int l = 0; l < K; ++l)
      d.ad_rates[std::size_t(l)] = adMatrix(d.twist_series[std::size_t(l)].col(r));
    for (int j = 0; j < K; ++j) {
      Matrix6<S> next = Matrix6<S>::Zero();
      for (int l = 0; l <= j; ++l) {
        const Matrix6<S>& ad = d.ad_rates[std::size_t(l)];
        const Matrix6<S>& Mj = M[std::size_t(j - l)];
        next.noalias() -= S(C(j, l)) * (ad.transpose() * Mj);
        next.noalias() -= S(C(j, l)) * (Mj * ad);
      }
      M[std::size_t(j) + 1] = next;
    }
    for (int p = 0; p <= K; ++p) {
      Vector6<S> h = Vector6<S>::Zero();
      for (int j = 0; j <= p; ++j)
        h.noalias() += S(C(p, j)) * (M[std::size_t(j)] * d.twist_series[std::size_t(p - j)].col(r));
      d.momentum_rates.col(p) = h;
    }
    for (int l = 0; l <= k; ++l) {
      d.wrench_rates[std::size_t(l)].col(r) = d.momentum_rates.col(l + 1) + M[std::size_t(l)] * ag;
    }
  }
  for (int l = 0; l <= k; ++l) {
    Matrix6X<S>& F = d.wrench_rates[std::size_t(l)];
    for (int r = n - 1; r > 0; --r) {  // subtree sums, children into parents
      const int p = parents[std::size_t(r)];
      if (p >= 0) F.col(p) += F.col(r);
    }
  }
  for (int l = 0; l <= k; ++l) {
    for (int i = 0; i < n; ++i) {
      S t = S(0);
      for (int j = 0; j <= l; ++j) {
        t += S(C(l, j))
             * d.screw_series[std::size_t(j)].col(i).dot(d.wrench_rates[std::size_t(l - j)].col(i));
      }
      d.tau_rates(l, i) = t;
    }
  }
}

}  // namespace internal

/// \brief Time derivatives tau, tau', ..., tau^(k) of the inverse dynamics along a joint motion
/// into the rows of d.tau_rates, by differentiating the Newton-Euler recursion in time with
/// the Leibniz rule on the twist-derivative recursion of MATH.md §6 (O(n k^2) brackets and
/// 6x6 products).
/// \param[in] qs  (k + 3) x n rows q, q', ..., q^(k+2); k <= d.max_order.
/// \note no heap allocation.
template <typename S>
void computeInverseDynamicsTimeDerivatives(
    const DynamicModelTpl<S>& model,
    DynamicsDataTpl<S>& d,
    const Eigen::Ref<const RowMatrixX<typename DynamicModelTpl<S>::Scalar>>& qs) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  const int k = int(qs.rows()) - 3;
  if (qs.cols() != n || k < 0) {
    internal::fail("qs: expected shape (k + 3, ", n, ") = rows q, q', ..., q^(k+2), got (",
                   qs.rows(), ", ", qs.cols(), ")");
  }
  if (k > d.max_order) {
    internal::fail("qs: ", qs.rows(), " rows ask for order ", k, ", above the order ", d.max_order,
                   " this DynamicsData was built for");
  }
  if (!qs.allFinite()) internal::fail("qs: contains NaN or inf");
  internal::posesAndInertias<S>(model, d, qs.row(0).transpose());
  internal::withOrder<1, kMaxOrder + 1>(
      k + 1, [&](auto K) { internal::inverseDynamicsSeries<decltype(K)::value>(model, d, qs); });
}

/// \brief Series elastic actuators (rigid links, joint springs of stiffness K_i, motor
/// inertias B_i): M q'' + C q' + g = K (theta - q), B theta'' + K (theta - q) = tau_m. The
/// link trajectory is a flat output: theta^(l) = q^(l) + K^-1 tau^(l) and
/// tau_m^(l) = B theta^(l+2) + tau^(l). Fills d.motor_positions rows l = 0..k + 2 and
/// d.motor_torques rows l = 0..k.
/// \param[in] qs  (k + 5) x n rows q, ..., q^(k+4); k + 2 <= d.max_order.
/// \note no heap allocation.
template <typename S, typename D1, typename D2>
void computeSeaMotorTrajectory(
    const DynamicModelTpl<S>& model,
    DynamicsDataTpl<S>& d,
    const Eigen::Ref<const RowMatrixX<typename DynamicModelTpl<S>::Scalar>>& qs,
    const Eigen::MatrixBase<D1>& stiffness,
    const Eigen::MatrixBase<D2>& motor_inertia) {
  const int n = model.dof();
  internal::checkJointVector<S>(n, stiffness, "stiffness");
  internal::checkJointVector<S>(n, motor_inertia, "motor_inertia");
  if (!(stiffness.minCoeff() > S(0)))
    internal::fail("stiffness: expected positive spring constants");
  if (!(motor_inertia.minCoeff() >= S(0)))
    internal::fail("motor_inertia: expected non-negative inertias");
  if (qs.rows() < 5 || qs.cols() != n) {
    internal::fail("qs: expected shape (k + 5, ", n, ") = rows q, q', ..., q^(k+4), got (",
                   qs.rows(), ", ", qs.cols(), ")");
  }
  const int k = int(qs.rows()) - 5;
  computeInverseDynamicsTimeDerivatives(model, d, qs.topRows(k + 5));
  for (int l = 0; l <= k + 2; ++l) {
    d.motor_positions.row(l) = qs.row(l) + d.tau_rates.row(l).cwiseQuotient(stiffness.transpose());
  }
  for (int l = 0; l <= k; ++l) {
    d.motor_torques.row(l) =
        motor_inertia.transpose().cwiseProduct(d.motor_positions.row(l + 2)) + d.tau_rates.row(l);
  }
}

}  // namespace screwjet

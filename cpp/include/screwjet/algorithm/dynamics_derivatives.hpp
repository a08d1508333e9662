// SPDX-License-Identifier: BSD-3-Clause
// Partial derivatives of the dynamics: d tau / dq, d tau / dq' (analytic, O(n^2)) and the
// derivatives of M(q) of any order from the body-frame screw derivatives.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "screwjet/algorithm/mass_matrix.hpp"
#include "screwjet/algorithm/newton_euler.hpp"
#include "screwjet/algorithm/screw_derivatives.hpp"
#include "screwjet/core/dispatch.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/dynamics_data.hpp"

namespace screwjet {

namespace internal {

// The derivative sums of computeInverseDynamicsDerivatives, from a Newton-Euler pass already in
// d (newtonEulerKernel with the gyroscopic sums, at the q'' the derivatives are taken at); the
// forward-dynamics derivatives run them after their own pass.
template <typename S>
void inverseDynamicsDerivativesFromPass(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d) {
  const int n = model.dof();
  const Matrix6X<S>& Sx = d.kinematics.spatial_screws;
  const std::vector<int>& parents = model.tree().parents();
  const bool serial = model.isSerial();
  if (!serial) {
    d.dtau_dq.setZero();
    d.dtau_dv.setZero();
  }
  // Per joint i (for the entries with m = i > k): a_i = Ic_i S_i and e_i = Bc_i^T S_i +
  // S_i x* Hc_i, since [X, S_i] . Hc_i = X . (S_i x* Hc_i); each pair then costs four dot
  // products and no bracket.
  for (int i = 0; i < n; ++i) {
    const std::size_t ii = std::size_t(i);
    d.scratch.col(i) = d.composite[ii] * Sx.col(i);
    d.scratch2.col(i) = d.gyroscopic[ii].transpose() * Sx.col(i)
                        + internal::forceBracket<S>(Sx.col(i), d.composite_momenta.col(i));
  }
  for (int k = 0; k < n; ++k) {
    const std::size_t kk = std::size_t(k);
    const auto Sk = Sx.col(k);
    const auto Sdk = d.screw_rates.col(k);
    const Vector6<S> u = -lieBracket(Sk, d.accelerations.col(k)) - lieBracket(Sdk, d.twists.col(k));
    // i in support(k): m = k, one wrench rate for the whole column
    const Vector6<S> dF =
        internal::forceBracket<S>(Sk, d.composite_wrenches.col(k)) + d.composite[kk] * u
        + internal::forceBracket<S>(Sdk, d.composite_momenta.col(k)) - d.gyroscopic[kk] * Sdk;
    const Vector6<S> dFv = S(2) * (d.composite[kk] * Sdk) - d.gyroscopic[kk] * Sk
                           + internal::forceBracket<S>(Sk, d.composite_momenta.col(k));
    for (int i = k; i >= 0; i = parents[std::size_t(i)]) {
      d.dtau_dq(i, k) = Sx.col(i).dot(dF);
      d.dtau_dv(i, k) = Sx.col(i).dot(dFv);
    }
    // i carried by k: m = i; S_i . (S_k x* Fc_i) = -[S_k, S_i] . Fc_i cancels the dS_i/dq_k term
    //   d tau_i/dq_k = a_i . u_k - e_i . S'_k,  d tau_i/dq'_k = 2 a_i . S'_k - e_i . S_k
    const Vector6<S> Sdk2 = S(2) * Sdk;
    for (int i = k + 1; i < n; ++i) {
      if (!serial && !model.carries(k, i)) continue;
      const auto a = d.scratch.col(i);
      const auto e = d.scratch2.col(i);
      d.dtau_dq(i, k) = a.dot(u) - e.dot(Sdk);
      d.dtau_dv(i, k) = a.dot(Sdk2) - e.dot(Sk);
    }
  }
}

}  // namespace internal

/// \brief Partial derivatives of the inverse dynamics, d tau / dq into d.dtau_dq and
/// d tau / dq' into d.dtau_dv (and tau into d.tau), analytically in O(n^2).
///
/// Joint k turns everything it carries (its subtree sub(k)) by S_k: dS_i/dq_k = [S_k, S_i]
/// (k in support(i), k < i, MATH.md §4), dV_r/dq_k = [S_k, V_r - V_k],
/// dA_r/dq_k = [S_k, A_r - A_k] + [S'_k, V_r - V_k], dM^s_r/dq_k = -(ad(S_k)^T M^s_r +
/// M^s_r ad(S_k)) for r in sub(k). Only joints on one path interact (the entry is zero for
/// joints on different branches); with m the farther of i and k from the root, summing the
/// wrench rates over sub(m):
///   d tau_i/dq_k  = [S_k, S_i] . Fc_i (k < i) + S_i . (S_k x* Fc_m + Ic_m u_k + S'_k x* Hc_m -
///   Bc_m S'_k),
///                   u_k = -[S_k, A_k] - [S'_k, V_k];
///   d tau_i/dq'_k = S_i . (2 Ic_m S'_k - Bc_m S_k + S_k x* Hc_m)  (= 2 C_ij, Christoffel form).
/// \note no heap allocation.
template <typename S, typename D1, typename D2, typename D3>
void computeInverseDynamicsDerivatives(const DynamicModelTpl<S>& model,
                                       DynamicsDataTpl<S>& d,
                                       const Eigen::MatrixBase<D1>& q,
                                       const Eigen::MatrixBase<D2>& qd,
                                       const Eigen::MatrixBase<D3>& qdd) {
  internal::prepareDynamics(model, d, q, internal::named(qd, "qd"), internal::named(qdd, "qdd"));
  const int n = model.dof();
  internal::newtonEulerKernel<S>(model, d, qd, qdd, true, true);
  internal::torquesFromWrenches(n, d, d.tau);
  internal::inverseDynamicsDerivativesFromPass(model, d);
}

/// \brief Partial derivatives of order v of the mass matrix into d.mass_derivatives[v]
/// ((n n) x C(n + v - 1, v): row i n + j, column c the c-th sorted multiset a of joint indices
/// in colex order), from the body-frame screw derivatives of every body (MATH.md §4, §7.5):
///   d_a M_ij = sum_r sum_{g subset of a} mult(g) (d_g J_{r,i})^T M_r (d_{a-g} J_{r,j}),
/// the Leibniz rule over M = sum_r J_r^T M_r J_r, where d_g J_{r,i} = [[[J_{r,i}, J_{r,g_1}], ...]
/// is nonzero only for i < g_1 <= ... <= r along the support of r and mult(g) is the product of
/// the binomials of the multiplicities chosen. Each body's terms are its path chain's
/// (TreeTpl::path), placed in the tree's joint numbering. d_a M_ij = 0 unless min(a) >
/// min(i, j) and i, j and a all lie on one path.
/// \tparam Order  1..d.derivative_order. \note no heap allocation.
template <int Order, typename S, typename D1>
void computeMassMatrixDerivatives(const DynamicModelTpl<S>& model,
                                  DynamicsDataTpl<S>& d,
                                  const Eigen::MatrixBase<D1>& q) {
  static_assert(Order >= 1 && Order <= kMaxOrder, "Order outside 1..SCREWJET_MAX_ORDER");
  constexpr int v = Order;
  internal::checkDynamicsArguments(model, d, q);
  const int n = model.dof();
  if (v > d.derivative_order) {
    internal::fail("order ", v, " exceeds the derivative order ", d.derivative_order,
                   " this DynamicsData was built for");
  }
  auto& out = d.mass_derivatives[std::size_t(v)];
  out.setZero();
  std::array<int, kMaxOrder> a{}, u{}, count{}, chosen{}, g{}, rest{}, tree_a{};
  for (int r = 0; r < n; ++r) {
    DataTpl<S>& body = d.bodies[std::size_t(r)];
    const std::vector<int>& support = model.tree().support(r);  // path joint t is support[t]
    const int m = int(support.size());
    for (int t = 0; t < m; ++t) d.path_q(t) = q(support[std::size_t(t)]);
    computeScrewDerivatives<v>(d.paths[std::size_t(r)], body, d.path_q.head(m));
    const Matrix6<S> Mr = model.inertia(r).matrix();
    for (int w = 0; w <= v; ++w) {
      const Block6<S>& D = body.derivatives[std::size_t(w)];
      for (Eigen::Index c = 0; c < D.cols(); ++c) d.weighted[std::size_t(w)].col(c) = Mr * D.col(c);
    }
    const auto& off = d.offsets[std::size_t(r)];
    const internal::BinomialTable& C = body.binomials;
    auto column = [&](int w, int i, const int* b) {
      return off[std::size_t(w)][std::size_t(i)]
             + (w == 0 ? 0 : internal::colexRank(b, w, i + 1, C));
    };
    a.fill(0);  // a multiset of path joints; its column is the colex rank of its tree joints
    do {
      for (int t = 0; t < v; ++t) tree_a[std::size_t(t)] = support[std::size_t(a[std::size_t(t)])];
      const std::int64_t cg = internal::colexRank(tree_a.data(), v, 0, d.binomials);
      int K = 0;
      for (int t = 0; t < v; ++t) {
        if (K > 0 && u[std::size_t(K) - 1] == a[std::size_t(t)]) {
          ++count[std::size_t(K) - 1];
        } else {
          u[std::size_t(K)] = a[std::size_t(t)];
          count[std::size_t(K)] = 1;
          ++K;
        }
      }
      const int lowest = a[0];
      for (int i = 0; i < lowest; ++i) {  // every index of a must exceed i
        for (int j = i; j < m; ++j) {
          // values <= j go to g (d_{a-g} J_j needs indices > j); values > j split freely
          for (int t = 0; t < K; ++t)
            chosen[std::size_t(t)] = u[std::size_t(t)] <= j ? count[std::size_t(t)] : 0;
          S sum = S(0);
          while (true) {
            int ng = 0, nr = 0;
            S coef = S(1);
            for (int t = 0; t < K; ++t) {
              const std::size_t tt = std::size_t(t);
              for (int e = 0; e < chosen[tt]; ++e) g[std::size_t(ng++)] = u[tt];
              for (int e = chosen[tt]; e < count[tt]; ++e) rest[std::size_t(nr++)] = u[tt];
              coef *= S(C(count[tt], chosen[tt]));
            }
            const auto Dg = body.derivatives[std::size_t(ng)].col(column(ng, i, g.data()));
            const auto Wr = d.weighted[std::size_t(nr)].col(column(nr, j, rest.data()));
            sum += coef * Dg.dot(Wr);
            int t = 0;
            for (; t < K; ++t) {
              const std::size_t tt = std::size_t(t);
              if (u[tt] <= j) continue;
              if (chosen[tt] < count[tt]) {
                ++chosen[tt];
                break;
              }
              chosen[tt] = 0;
            }
            if (t == K) break;
          }
          out(support[std::size_t(i)] * n + support[std::size_t(j)], cg) += sum;
        }
      }
    } while (internal::nextColex(a.data(), v, 0, m - 1));
  }
  for (Eigen::Index c = 0; c < out.cols(); ++c) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j) out(i * n + j, c) = out(j * n + i, c);
  }
}

/// \brief Runtime-order form of computeMassMatrixDerivatives<Order>.
template <typename S, typename D1>
void computeMassMatrixDerivatives(const DynamicModelTpl<S>& model,
                                  DynamicsDataTpl<S>& d,
                                  const Eigen::MatrixBase<D1>& q,
                                  int order) {
  internal::withOrder(
      order, [&](auto k) { computeMassMatrixDerivatives<decltype(k)::value>(model, d, q); });
}

}  // namespace screwjet

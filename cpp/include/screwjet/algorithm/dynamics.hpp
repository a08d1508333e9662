// SPDX-License-Identifier: BSD-3-Clause
// Motion equations of a serial chain (MATH.md §7.5): mass matrix, Coriolis matrix (Lie-group
// and Christoffel forms), gravity, recursive Newton-Euler inverse dynamics, forward dynamics,
// the partial derivatives of M of any order (from the screw derivatives, MATH.md §4), the
// derivatives of the inverse dynamics in q and q', its time derivatives of any order along a
// joint motion (Leibniz over the Newton-Euler recursion, MATH.md §6) and the motor
// trajectory of series elastic actuators.
//
// Everything runs in the spatial (base) frame, where the backward pass needs no transforms:
//   S_r joint screws, V_r = V_{r-1} + S_r q'_r spatial twist of body r,
//   S'_r = [V_r, S_r], A_r = A_{r-1} + S_r q''_r + S'_r q'_r with A_{-1} = (0, -g),
//   M^s_r = Ad(C_r)^-T M_r Ad(C_r)^-1 (InertiaTpl::spatialMatrix), h_r = M^s_r V_r,
//   F_r = M^s_r A_r + V_r x* h_r (x*: the force bracket, -ad(V)^T), tau_i = S_i . sum_{r>=i} F_r.
// The body-frame formulas of MATH.md §7.5 become these under J_r = Ad(C_r^-1) S (columns
// i <= r), J_r' = Ad(C_r^-1) (S' - ad(V_r) S) and ad(V^b_r) = Ad(C_r)^-1 ad(V_r) Ad(C_r).
#pragma once

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/algorithm/screw_derivatives.hpp"
#include "screwjet/algorithm/time_derivatives.hpp"
#include "screwjet/core/dispatch.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/model/data.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/time_data.hpp"

namespace screwjet {

/// The two Coriolis matrices offered by computeCoriolisMatrix; both give the same C q'.
///  - Lie: C = sum_r J_r^T (M_r J_r' - ad(V^b_r)^T M_r J_r), the Lie-group form of MATH.md §7.5
///    (body Jacobians J_r of body r, body twists V^b_r);
///  - Christoffel: C_ij = sum_k Gamma_ijk q'_k with the Christoffel symbols of the first kind
///    Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2; M' - 2C is skew-symmetric, and
///    d(C q')/dq' = 2 C. Computed in O(n^2) as C = sum_r J_r^T (M_r J_r' + B_r J_r) with
///    B_r = (-ad(V)^T M_r - M_r ad(V) + (M_r V) x̄*) / 2, (f x̄*) X = X x* f (Echeandia and
///    Wensing 2021), which equals the Lie form plus a term that vanishes on q'.
enum class CoriolisForm { Lie, Christoffel };

/// \brief Workspace of the dynamics algorithms for one chain. Every buffer is sized here;
/// the compute* functions never allocate. One workspace must not be used by two threads at
/// once.
template <typename Scalar_>
struct DynamicsDataTpl {
  using Scalar = Scalar_;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using RowMatrix = RowMatrixX<Scalar>;

  int num_joints = 0;
  int max_order = 0;         ///< highest time derivative tau^(k) (inverse dynamics along a motion)
  int derivative_order = 0;  ///< highest order of the mass-matrix partial derivatives

  /// Kinematics (spatial screws, joint and body poses) and the series of the twist recursion
  /// (screw_rates[m] = S^(m), body_twists[l] = V^(l), l, m = 0..max_order + 1).
  TimeDataTpl<Scalar> time;

  std::vector<Matrix6<Scalar>> spatial_inertias;  ///< M^s_r (6x6 each)
  std::vector<Matrix6<Scalar>> composite;         ///< Ic_r = sum_{s >= r} M^s_s
  /// Bc_r = sum_{s >= r} (M^s_s ad(V_s) + ad(V_s)^T M^s_s) (= -sum d/dt M^s_s).
  std::vector<Matrix6<Scalar>> gyroscopic;
  Matrix6X<Scalar> twists;              ///< V_r
  Matrix6X<Scalar> accelerations;       ///< A_r (including the base acceleration (0, -g))
  Matrix6X<Scalar> screw_rates;         ///< S'_r = [V_r, S_r]
  Matrix6X<Scalar> momenta;             ///< h_r = M^s_r V_r
  Matrix6X<Scalar> wrenches;            ///< F_r
  Matrix6X<Scalar> composite_wrenches;  ///< Fc_r = sum_{s >= r} F_s
  Matrix6X<Scalar> composite_momenta;   ///< Hc_r = sum_{s >= r} h_s
  Matrix6X<Scalar> scratch;             ///< 6 x n
  Matrix6X<Scalar> scratch2;            ///< 6 x n

  MatrixX mass;      ///< M(q), n x n
  MatrixX coriolis;  ///< C(q, q'), n x n
  MatrixX dtau_dq;   ///< d tau / dq, n x n
  MatrixX dtau_dv;   ///< d tau / dq', n x n
  VectorX<Scalar> tau;              ///< inverse dynamics (or bias) torques
  VectorX<Scalar> gravity_torques;  ///< g(q)
  VectorX<Scalar> qdd;              ///< forward dynamics
  VectorX<Scalar> bias;             ///< C(q, q') q' + g(q) (forward dynamics)
  VectorX<Scalar> zeros;            ///< n zeros (q' = 0 or q'' = 0)
  Eigen::LLT<MatrixX> llt;

  /// Time derivatives: tau_rates row l = tau^(l), l = 0..max_order ((max_order + 1) x n).
  RowMatrix tau_rates;
  std::vector<Matrix6<Scalar>> inertia_rates;  ///< (M^s_r)^(j) of one body, j = 0..max_order + 1
  std::vector<Matrix6<Scalar>> ad_rates;       ///< ad(V_r^(l)) of one body
  Matrix6X<Scalar> momentum_rates;             ///< h_r^(p) of one body, 6 x (max_order + 2)
  std::vector<Matrix6X<Scalar>> wrench_rates;  ///< [l] 6 x n: F_r^(l), then Fc_r^(l)
  RowMatrix motor_positions;  ///< SEA: theta^(l), (max_order + 1) x n
  RowMatrix motor_torques;    ///< SEA: tau_m^(l), (max_order - 1) x n

  /// Mass-matrix derivatives: one body-frame Data per body (Frame::Body, body r), the column
  /// offsets of their blocks, M_r times their blocks, and the result:
  /// mass_derivatives[v] is (n n) x C(n + v - 1, v), row i n + j, column c the c-th sorted
  /// multiset a (colex order, as derivativeIndex / fk_derivatives) of d^v M_ij / dq_a.
  std::vector<DataTpl<Scalar>> bodies;
  std::vector<std::vector<std::vector<std::int64_t>>> offsets;  ///< [r][u][i]
  std::vector<Matrix6X<Scalar>> weighted;                       ///< [u] 6 x entries
  std::vector<MatrixX> mass_derivatives;

  /// \param[in] max_order_         highest time derivative of tau, 0..kMaxOrder
  /// \param[in] derivative_order_  highest order of d^v M / dq^v, 0..kMaxOrder (0: none)
  /// \param[in] memory_limit       refuse (std::invalid_argument) a per-body derivative
  ///                               workspace larger than this
  /// \note allocates; the only place the dynamics does.
  explicit DynamicsDataTpl(const ChainTpl<Scalar>& chain, int max_order_ = 0,
                           int derivative_order_ = 0,
                           std::size_t memory_limit = kDefaultMemoryLimit)
      : num_joints(chain.dof()),
        max_order(max_order_),
        derivative_order(derivative_order_),
        time(chain, 0, Frame::Spatial) {
    if (max_order < 0 || max_order > kMaxOrder) {
      internal::fail("order of the time derivatives must be in 0..", kMaxOrder, "; got ", max_order);
    }
    if (derivative_order < 0 || derivative_order > kMaxOrder) {
      internal::fail("order must be an integer in 1..", kMaxOrder, " (SCREWJET_MAX_ORDER); got ",
                     derivative_order);
    }
    const int n = num_joints;
    const int K = max_order + 1;  // twist series V^(0..K)
    time.max_order = K;
    time.screw_rates.assign(std::size_t(K) + 1, Matrix6X<Scalar>::Zero(6, n));
    time.body_twists.assign(std::size_t(K) + 1, Matrix6X<Scalar>::Zero(6, n));
    spatial_inertias.assign(std::size_t(n), Matrix6<Scalar>::Zero());
    composite.assign(std::size_t(n), Matrix6<Scalar>::Zero());
    gyroscopic.assign(std::size_t(n), Matrix6<Scalar>::Zero());
    for (Matrix6X<Scalar>* m : {&twists, &accelerations, &screw_rates, &momenta, &wrenches,
                                &composite_wrenches, &composite_momenta, &scratch, &scratch2}) {
      m->setZero(6, n);
    }
    for (MatrixX* m : {&mass, &coriolis, &dtau_dq, &dtau_dv}) m->setZero(n, n);
    for (VectorX<Scalar>* v : {&tau, &gravity_torques, &qdd, &bias, &zeros}) v->setZero(n);
    llt.compute(MatrixX::Identity(n, n));  // sizes its storage and sets info() (a moved-from
                                           // LLT(n) would copy an uninitialised status)
    tau_rates.setZero(max_order + 1, n);
    inertia_rates.assign(std::size_t(K) + 1, Matrix6<Scalar>::Zero());
    ad_rates.assign(std::size_t(K) + 1, Matrix6<Scalar>::Zero());
    momentum_rates.setZero(6, K + 1);
    wrench_rates.assign(std::size_t(max_order) + 1, Matrix6X<Scalar>::Zero(6, n));
    motor_positions.setZero(max_order + 1, n);
    motor_torques.setZero(std::max(0, max_order - 1), n);
    if (derivative_order > 0) {
      const int v = derivative_order;
      bodies.reserve(std::size_t(n));
      offsets.resize(std::size_t(n));
      for (int r = 0; r < n; ++r) {
        bodies.emplace_back(chain, v, Frame::Body, r, memory_limit);
        offsets[std::size_t(r)].resize(std::size_t(v) + 1);
        for (int u = 0; u <= v; ++u) {
          offsets[std::size_t(r)][std::size_t(u)] = internal::columnOffsets(Frame::Body, r + 1, u);
        }
      }
      weighted.resize(std::size_t(v) + 1);
      for (int u = 0; u <= v; ++u) {
        weighted[std::size_t(u)].setZero(6, u == 0 ? n : internal::entryCount(n, u, Frame::Body));
      }
      mass_derivatives.resize(std::size_t(v) + 1);
      for (int u = 1; u <= v; ++u) {
        mass_derivatives[std::size_t(u)].setZero(n * n, internal::multisetCount(n, u));
      }
    }
  }
};

using DynamicsData = DynamicsDataTpl<double>;

namespace internal {

/// X x* f = -ad(X)^T f = (w x n + v x f, w x f) for X = (w, v), f = (n, f): the rate of a
/// wrench carried along by the motion X (the dual of the Lie bracket).
template <typename S, typename D1, typename D2>
Vector6<S> forceBracket(const Eigen::MatrixBase<D1>& X, const Eigen::MatrixBase<D2>& f) {
  Vector6<S> out;
  const Vector3<S> w = X.template head<3>(), v = X.template tail<3>();
  const Vector3<S> n = f.template head<3>(), l = f.template tail<3>();
  out.template head<3>() = w.cross(n) + v.cross(l);
  out.template tail<3>() = w.cross(l);
  return out;
}

template <typename S>
void checkDynamicsData(const DynamicModelTpl<S>& model, const DynamicsDataTpl<S>& d) {
  if (d.num_joints != model.dof()) {
    fail("DynamicsData was built for a chain with ", d.num_joints, " joints; this model has ",
         model.dof());
  }
}

template <typename S, typename Derived>
void checkJointVector(int n, const Eigen::MatrixBase<Derived>& x, const char* name) {
  if (x.size() != n) fail(name, ": expected ", n, " joint values, got ", x.size());
  if (!x.allFinite()) fail(name, ": contains NaN or inf");
}

// Poses and spatial screws at q, then the spatial inertias M^s_r.
template <typename S>
void posesAndInertias(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                      const Eigen::Ref<const VectorX<S>>& q) {
  DataTpl<S>& kin = d.time.kinematics;
  jointPosesKernel(model.chain(), kin, q);
  bodyPosesKernel(model.chain(), kin);
  for (int r = 0; r < model.dof(); ++r) {
    d.spatial_inertias[std::size_t(r)] = model.inertia(r).spatialMatrix(kin.poses[std::size_t(r)]);
  }
}

// The forward pass of the Newton-Euler recursion (see the file comment) at the poses of
// posesAndInertias, and the backward sums Fc, Hc, Ic (and Bc when `gyroscopic`).
template <typename S>
void newtonEulerKernel(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                       const Eigen::Ref<const VectorX<S>>& qd,
                       const Eigen::Ref<const VectorX<S>>& qdd, bool gravity, bool gyroscopic) {
  const int n = model.dof();
  const Matrix6X<S>& Sx = d.time.kinematics.spatial_screws;
  Vector6<S> V = Vector6<S>::Zero();
  Vector6<S> A = gravity ? model.baseAcceleration() : Vector6<S>::Zero();
  for (int r = 0; r < n; ++r) {
    const auto Sr = Sx.col(r);
    V += Sr * qd(r);
    const Vector6<S> Sdot = lieBracket(V, Sr);
    A += Sr * qdd(r) + Sdot * qd(r);
    d.twists.col(r) = V;
    d.screw_rates.col(r) = Sdot;
    d.accelerations.col(r) = A;
    const Matrix6<S>& Ms = d.spatial_inertias[std::size_t(r)];
    const Vector6<S> h = Ms * V;
    d.momenta.col(r) = h;
    d.wrenches.col(r) = Ms * A + forceBracket<S>(V, h);
  }
  for (int r = n - 1; r >= 0; --r) {
    const std::size_t k = std::size_t(r);
    const bool last = r == n - 1;
    d.composite_wrenches.col(r) = d.wrenches.col(r);
    d.composite_momenta.col(r) = d.momenta.col(r);
    d.composite[k] = d.spatial_inertias[k];
    if (!last) {
      d.composite_wrenches.col(r) += d.composite_wrenches.col(r + 1);
      d.composite_momenta.col(r) += d.composite_momenta.col(r + 1);
      d.composite[k] += d.composite[k + 1];
    }
    if (gyroscopic) {
      const Matrix6<S> P = d.spatial_inertias[k] * adMatrix(d.twists.col(r));
      d.gyroscopic[k] = P + P.transpose();
      if (!last) d.gyroscopic[k] += d.gyroscopic[k + 1];
    }
  }
}

// Composite inertias only (the mass matrix needs no velocities).
template <typename S>
void compositeInertias(int n, DynamicsDataTpl<S>& d) {
  for (int r = n - 1; r >= 0; --r) {
    const std::size_t k = std::size_t(r);
    d.composite[k] = d.spatial_inertias[k];
    if (r + 1 < n) d.composite[k] += d.composite[k + 1];
  }
}

// M_ij = S_i . Ic_j S_j for i <= j (composite rigid bodies), mirrored.
template <typename S>
void massFromComposite(int n, DynamicsDataTpl<S>& d) {
  const Matrix6X<S>& Sx = d.time.kinematics.spatial_screws;
  for (int j = 0; j < n; ++j) {
    const Vector6<S> F = d.composite[std::size_t(j)] * Sx.col(j);
    for (int i = 0; i <= j; ++i) {
      const S m = Sx.col(i).dot(F);
      d.mass(i, j) = m;
      d.mass(j, i) = m;
    }
  }
}

template <typename S>
void torquesFromWrenches(int n, DynamicsDataTpl<S>& d, VectorX<S>& out) {
  const Matrix6X<S>& Sx = d.time.kinematics.spatial_screws;
  for (int i = 0; i < n; ++i) out(i) = Sx.col(i).dot(d.composite_wrenches.col(i));
}

}  // namespace internal

/// \brief Inverse dynamics tau = M(q) q'' + C(q, q') q' + g(q) into d.tau, by the recursive
/// O(n) Newton-Euler pass of the file comment (spatial frame; gravity as the base
/// acceleration (0, -g)).
/// \throws std::invalid_argument for vectors of the wrong size or not finite.
/// \note no heap allocation.
template <typename S, typename D1, typename D2, typename D3>
void computeInverseDynamics(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                            const Eigen::MatrixBase<D1>& q, const Eigen::MatrixBase<D2>& qd,
                            const Eigen::MatrixBase<D3>& qdd) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  internal::checkJointVector<S>(n, qd, "qd");
  internal::checkJointVector<S>(n, qdd, "qdd");
  internal::posesAndInertias<S>(model, d, q);
  internal::newtonEulerKernel<S>(model, d, qd, qdd, true, false);
  internal::torquesFromWrenches(n, d, d.tau);
}

/// \brief Gravity torques g(q) = dU/dq into d.gravity_torques (Newton-Euler with q' = q'' = 0).
/// \note no heap allocation.
template <typename S, typename D1>
void computeGravityTorques(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                           const Eigen::MatrixBase<D1>& q) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  internal::posesAndInertias<S>(model, d, q);
  internal::newtonEulerKernel<S>(model, d, d.zeros, d.zeros, true, false);
  internal::torquesFromWrenches(n, d, d.gravity_torques);
}

/// \brief Joint-space mass matrix M(q) = sum_r J_r^T M_r J_r (MATH.md §7.5) into d.mass, by
/// composite rigid bodies: M_ij = S_i^T Ic_j S_j for i <= j, Ic_j = sum_{r >= j} M^s_r
/// (the body-frame sum, with J_{r,i} = Ad(C_r^-1) S_i). Symmetric positive definite.
/// \note no heap allocation; O(n^2).
template <typename S, typename D1>
void computeMassMatrix(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                       const Eigen::MatrixBase<D1>& q) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  internal::posesAndInertias<S>(model, d, q);
  internal::compositeInertias(n, d);
  internal::massFromComposite(n, d);
}

/// \brief Coriolis/centrifugal matrix C(q, q') into d.coriolis, in either form (CoriolisForm);
/// C q' is the same for both. With m = max(i, j):
///   Lie:         C_ij = S_i^T (Ic_m S'_j - Bc_m S_j)
///   Christoffel: C_ij = S_i^T (Ic_m S'_j - Bc_m S_j / 2 + S_j x* Hc_m / 2)
/// where Bc, Hc are the suffix sums of M^s ad(V) + ad(V)^T M^s and of h = M^s V: the spatial
/// form of MATH.md §7.5's C = sum_r J_r^T (M_r J_r' - ad(V^b_r)^T M_r J_r).
/// \note no heap allocation; O(n^2).
template <typename S, typename D1, typename D2>
void computeCoriolisMatrix(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                           const Eigen::MatrixBase<D1>& q, const Eigen::MatrixBase<D2>& qd,
                           CoriolisForm form = CoriolisForm::Lie) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  internal::checkJointVector<S>(n, qd, "qd");
  internal::posesAndInertias<S>(model, d, q);
  internal::newtonEulerKernel<S>(model, d, qd, d.zeros, false, true);
  const Matrix6X<S>& Sx = d.time.kinematics.spatial_screws;
  const bool chr = form == CoriolisForm::Christoffel;
  const S beta = chr ? S(0.5) : S(1);
  for (int j = 0; j < n; ++j) {
    const std::size_t k = std::size_t(j);
    Vector6<S> u = d.composite[k] * d.screw_rates.col(j) - beta * (d.gyroscopic[k] * Sx.col(j));
    if (chr) u += S(0.5) * internal::forceBracket<S>(Sx.col(j), d.composite_momenta.col(j));
    for (int i = 0; i <= j; ++i) d.coriolis(i, j) = Sx.col(i).dot(u);
  }
  for (int i = 1; i < n; ++i) {
    const std::size_t k = std::size_t(i);
    const Vector6<S> a = d.composite[k] * Sx.col(i);
    const Vector6<S> b = d.gyroscopic[k].transpose() * Sx.col(i);
    for (int j = 0; j < i; ++j) {
      S c = a.dot(d.screw_rates.col(j)) - beta * b.dot(Sx.col(j));
      if (chr) c += S(0.5) * lieBracket(Sx.col(i), Sx.col(j)).dot(d.composite_momenta.col(i));
      d.coriolis(i, j) = c;
    }
  }
}

/// \brief Forward dynamics q'' = M^-1 (tau - C q' - g) into d.qdd (d.mass holds M, d.bias
/// C q' + g; tau may be any vector, d.tau included), by one Newton-Euler pass with q'' = 0, the composite-body M and a Cholesky
/// factorisation. \throws std::invalid_argument if M is not positive definite.
/// \note no heap allocation.
template <typename S, typename D1, typename D2, typename D3>
void computeForwardDynamics(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                            const Eigen::MatrixBase<D1>& q, const Eigen::MatrixBase<D2>& qd,
                            const Eigen::MatrixBase<D3>& tau) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  internal::checkJointVector<S>(n, qd, "qd");
  internal::checkJointVector<S>(n, tau, "tau");
  internal::posesAndInertias<S>(model, d, q);
  internal::newtonEulerKernel<S>(model, d, qd, d.zeros, true, false);
  internal::torquesFromWrenches(n, d, d.bias);
  internal::massFromComposite(n, d);
  d.llt.compute(d.mass);
  if (d.llt.info() != Eigen::Success) internal::fail("forward dynamics: M(q) is not positive definite");
  d.qdd = tau - d.bias;
  d.llt.solveInPlace(d.qdd);
}

/// \brief Partial derivatives of the inverse dynamics, d tau / dq into d.dtau_dq and
/// d tau / dq' into d.dtau_dv (and tau into d.tau), analytically in O(n^2).
///
/// Joint k turns everything beyond it by S_k: dS_i/dq_k = [S_k, S_i] (k < i, MATH.md §4),
/// dV_r/dq_k = [S_k, V_r - V_k], dA_r/dq_k = [S_k, A_r - A_k] + [S'_k, V_r - V_k],
/// dM^s_r/dq_k = -(ad(S_k)^T M^s_r + M^s_r ad(S_k)) for r >= k. Summing the wrench rates over
/// r >= m = max(i, k):
///   d tau_i/dq_k  = [S_k, S_i] . Fc_i (k < i) + S_i . (S_k x* Fc_m + Ic_m u_k + S'_k x* Hc_m - Bc_m S'_k),
///                   u_k = -[S_k, A_k] - [S'_k, V_k];
///   d tau_i/dq'_k = S_i . (2 Ic_m S'_k - Bc_m S_k + S_k x* Hc_m)  (= 2 C_ij, Christoffel form).
/// \note no heap allocation.
template <typename S, typename D1, typename D2, typename D3>
void computeInverseDynamicsDerivatives(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                                       const Eigen::MatrixBase<D1>& q,
                                       const Eigen::MatrixBase<D2>& qd,
                                       const Eigen::MatrixBase<D3>& qdd) {
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  internal::checkJointVector<S>(n, qd, "qd");
  internal::checkJointVector<S>(n, qdd, "qdd");
  internal::posesAndInertias<S>(model, d, q);
  internal::newtonEulerKernel<S>(model, d, qd, qdd, true, true);
  internal::torquesFromWrenches(n, d, d.tau);
  const Matrix6X<S>& Sx = d.time.kinematics.spatial_screws;
  for (int i = 0; i < n; ++i) {  // a_i = Ic_i S_i, b_i = Bc_i^T S_i (for m = i > k)
    d.scratch.col(i) = d.composite[std::size_t(i)] * Sx.col(i);
    d.scratch2.col(i) = d.gyroscopic[std::size_t(i)].transpose() * Sx.col(i);
  }
  for (int k = 0; k < n; ++k) {
    const std::size_t kk = std::size_t(k);
    const auto Sk = Sx.col(k);
    const auto Sdk = d.screw_rates.col(k);
    const Vector6<S> u = -lieBracket(Sk, d.accelerations.col(k)) - lieBracket(Sdk, d.twists.col(k));
    // i <= k: m = k, one wrench rate for the whole column
    const Vector6<S> dF = internal::forceBracket<S>(Sk, d.composite_wrenches.col(k)) +
                          d.composite[kk] * u +
                          internal::forceBracket<S>(Sdk, d.composite_momenta.col(k)) -
                          d.gyroscopic[kk] * Sdk;
    const Vector6<S> dFv = S(2) * (d.composite[kk] * Sdk) - d.gyroscopic[kk] * Sk +
                           internal::forceBracket<S>(Sk, d.composite_momenta.col(k));
    for (int i = 0; i <= k; ++i) {
      d.dtau_dq(i, k) = Sx.col(i).dot(dF);
      d.dtau_dv(i, k) = Sx.col(i).dot(dFv);
    }
    // i > k: m = i; S_i . (S_k x* Fc_i) = -[S_k, S_i] . Fc_i cancels the dS_i/dq_k term
    for (int i = k + 1; i < n; ++i) {
      const auto Hc = d.composite_momenta.col(i);
      d.dtau_dq(i, k) = d.scratch.col(i).dot(u) - lieBracket(Sdk, Sx.col(i)).dot(Hc) -
                        d.scratch2.col(i).dot(Sdk);
      d.dtau_dv(i, k) = S(2) * d.scratch.col(i).dot(Sdk) - d.scratch2.col(i).dot(Sk) -
                        lieBracket(Sk, Sx.col(i)).dot(Hc);
    }
  }
}

/// \brief Partial derivatives of order v of the mass matrix into d.mass_derivatives[v]
/// ((n n) x C(n + v - 1, v): row i n + j, column c the c-th sorted multiset a of joint indices
/// in colex order), from the body-frame screw derivatives of every body (MATH.md §4, §7.5):
///   d_a M_ij = sum_r sum_{g subset of a} mult(g) (d_g J_{r,i})^T M_r (d_{a-g} J_{r,j}),
/// the Leibniz rule over M = sum_r J_r^T M_r J_r, where d_g J_{r,i} = [[[J_{r,i}, J_{r,g_1}], ...]
/// is nonzero only for i < g_1 <= ... <= r and mult(g) is the product of the binomials of the
/// multiplicities chosen. d_a M_ij = 0 unless min(a) > min(i, j).
/// \tparam Order  1..d.derivative_order. \note no heap allocation.
template <int Order, typename S, typename D1>
void computeMassMatrixDerivatives(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                                  const Eigen::MatrixBase<D1>& q) {
  static_assert(Order >= 1 && Order <= kMaxOrder, "Order outside 1..SCREWJET_MAX_ORDER");
  constexpr int v = Order;
  internal::checkDynamicsData(model, d);
  const int n = model.dof();
  internal::checkJointVector<S>(n, q, "q");
  if (v > d.derivative_order) {
    internal::fail("order ", v, " exceeds the derivative order ", d.derivative_order,
                   " this DynamicsData was built for");
  }
  auto& out = d.mass_derivatives[std::size_t(v)];
  out.setZero();
  std::array<int, kMaxOrder> a{}, u{}, count{}, chosen{}, g{}, rest{};
  for (int r = 0; r < n; ++r) {
    DataTpl<S>& body = d.bodies[std::size_t(r)];
    computeScrewDerivatives<v>(model.chain(), body, q);
    const Matrix6<S> Mr = model.inertia(r).matrix();
    for (int w = 0; w <= v; ++w) {
      const Block6<S>& D = body.derivatives[std::size_t(w)];
      for (Eigen::Index c = 0; c < D.cols(); ++c) d.weighted[std::size_t(w)].col(c) = Mr * D.col(c);
    }
    const auto& off = d.offsets[std::size_t(r)];
    const internal::BinomialTable& C = body.binomials;
    auto column = [&](int w, int i, const int* b) {
      return off[std::size_t(w)][std::size_t(i)] + (w == 0 ? 0 : internal::colexRank(b, w, i + 1, C));
    };
    a.fill(0);
    std::int64_t cg = 0;  // colex over [0, r] is a prefix of colex over [0, n - 1]
    do {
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
        for (int j = i; j <= r; ++j) {
          // values <= j go to g (d_{a-g} J_j needs indices > j); values > j split freely
          for (int t = 0; t < K; ++t) chosen[std::size_t(t)] = u[std::size_t(t)] <= j ? count[std::size_t(t)] : 0;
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
          out(i * n + j, cg) += sum;
        }
      }
      ++cg;
    } while (internal::nextColex(a.data(), v, 0, r));
  }
  for (Eigen::Index c = 0; c < out.cols(); ++c) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j) out(i * n + j, c) = out(j * n + i, c);
  }
}

/// \brief Runtime-order form of computeMassMatrixDerivatives<Order>.
template <typename S, typename D1>
void computeMassMatrixDerivatives(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                                  const Eigen::MatrixBase<D1>& q, int order) {
  internal::withOrder(order, [&](auto k) {
    computeMassMatrixDerivatives<decltype(k)::value>(model, d, q);
  });
}

namespace internal {

// tau^(0..k) along the motion qs (rows q .. q^(k+2)), K = k + 1 orders of twists:
//   M^(j+1) = -sum_l C(j, l) (ad(V^(l))^T M^(j-l) + M^(j-l) ad(V^(l)))  (d/dt M^s = -(ad^T M + M ad)),
//   h^(p) = sum_j C(p, j) M^(j) V^(p-j),   F^(l) = h^(l+1) + M^(l) (0, -g)   (F = h' + M^s (0, -g)),
//   tau_i^(l) = sum_j C(l, j) S_i^(j) . Fc_i^(l-j).
template <int K, typename S>
void inverseDynamicsSeries(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                           const Eigen::Ref<const RowMatrixX<typename DynamicModelTpl<S>::Scalar>>& qs) {
  constexpr Pascal<K> C;
  constexpr int k = K - 1;
  const int n = model.dof();
  timeRecursion<K>(d.time, qs, n);
  const Vector6<S> ag = model.baseAcceleration();
  for (int r = 0; r < n; ++r) {
    auto& M = d.inertia_rates;
    M[0] = d.spatial_inertias[std::size_t(r)];
    for (int l = 0; l < K; ++l) d.ad_rates[std::size_t(l)] = adMatrix(d.time.body_twists[std::size_t(l)].col(r));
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
      for (int j = 0; j <= p; ++j) h.noalias() += S(C(p, j)) * (M[std::size_t(j)] * d.time.body_twists[std::size_t(p - j)].col(r));
      d.momentum_rates.col(p) = h;
    }
    for (int l = 0; l <= k; ++l) {
      d.wrench_rates[std::size_t(l)].col(r) = d.momentum_rates.col(l + 1) + M[std::size_t(l)] * ag;
    }
  }
  for (int l = 0; l <= k; ++l) {
    Matrix6X<S>& F = d.wrench_rates[std::size_t(l)];
    for (int r = n - 2; r >= 0; --r) F.col(r) += F.col(r + 1);
  }
  for (int l = 0; l <= k; ++l) {
    for (int i = 0; i < n; ++i) {
      S t = S(0);
      for (int j = 0; j <= l; ++j) {
        t += S(C(l, j)) * d.time.screw_rates[std::size_t(j)].col(i).dot(d.wrench_rates[std::size_t(l - j)].col(i));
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
void computeInverseDynamicsTimeDerivatives(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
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
  internal::withOrder<1, kMaxOrder + 1>(k + 1, [&](auto K) {
    internal::inverseDynamicsSeries<decltype(K)::value>(model, d, qs);
  });
}

/// \brief Series elastic actuators (rigid links, joint springs of stiffness K_i, motor
/// inertias B_i): M q'' + C q' + g = K (theta - q), B theta'' + K (theta - q) = tau_m. The
/// link trajectory is a flat output: theta^(l) = q^(l) + K^-1 tau^(l) and
/// tau_m^(l) = B theta^(l+2) + tau^(l). Fills d.motor_positions rows l = 0..k + 2 and
/// d.motor_torques rows l = 0..k.
/// \param[in] qs  (k + 5) x n rows q, ..., q^(k+4); k + 2 <= d.max_order.
/// \note no heap allocation.
template <typename S, typename D1, typename D2>
void computeSeaMotorTrajectory(const DynamicModelTpl<S>& model, DynamicsDataTpl<S>& d,
                               const Eigen::Ref<const RowMatrixX<typename DynamicModelTpl<S>::Scalar>>& qs,
                               const Eigen::MatrixBase<D1>& stiffness,
                               const Eigen::MatrixBase<D2>& motor_inertia) {
  const int n = model.dof();
  internal::checkJointVector<S>(n, stiffness, "stiffness");
  internal::checkJointVector<S>(n, motor_inertia, "motor_inertia");
  if (!(stiffness.minCoeff() > S(0))) internal::fail("stiffness: expected positive spring constants");
  if (!(motor_inertia.minCoeff() >= S(0))) internal::fail("motor_inertia: expected non-negative inertias");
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
    d.motor_torques.row(l) = motor_inertia.transpose().cwiseProduct(d.motor_positions.row(l + 2)) +
                             d.tau_rates.row(l);
  }
}

// ----------------------------------------------------------------- allocating conveniences

/// \brief M(q). \note allocates a workspace.
template <typename S, typename D1>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> massMatrix(const DynamicModelTpl<S>& model,
                                                            const Eigen::MatrixBase<D1>& q) {
  DynamicsDataTpl<S> d(model.chain());
  computeMassMatrix(model, d, q);
  return d.mass;
}

/// \brief C(q, q') in a form. \note allocates a workspace.
template <typename S, typename D1, typename D2>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolisMatrix(
    const DynamicModelTpl<S>& model, const Eigen::MatrixBase<D1>& q,
    const Eigen::MatrixBase<D2>& qd, CoriolisForm form = CoriolisForm::Lie) {
  DynamicsDataTpl<S> d(model.chain());
  computeCoriolisMatrix(model, d, q, qd, form);
  return d.coriolis;
}

/// \brief g(q). \note allocates a workspace.
template <typename S, typename D1>
VectorX<S> gravityTorques(const DynamicModelTpl<S>& model, const Eigen::MatrixBase<D1>& q) {
  DynamicsDataTpl<S> d(model.chain());
  computeGravityTorques(model, d, q);
  return d.gravity_torques;
}

/// \brief tau = M q'' + C q' + g. \note allocates a workspace.
template <typename S, typename D1, typename D2, typename D3>
VectorX<S> inverseDynamics(const DynamicModelTpl<S>& model, const Eigen::MatrixBase<D1>& q,
                           const Eigen::MatrixBase<D2>& qd, const Eigen::MatrixBase<D3>& qdd) {
  DynamicsDataTpl<S> d(model.chain());
  computeInverseDynamics(model, d, q, qd, qdd);
  return d.tau;
}

/// \brief q'' = M^-1 (tau - C q' - g). \note allocates a workspace.
template <typename S, typename D1, typename D2, typename D3>
VectorX<S> forwardDynamics(const DynamicModelTpl<S>& model, const Eigen::MatrixBase<D1>& q,
                           const Eigen::MatrixBase<D2>& qd, const Eigen::MatrixBase<D3>& tau) {
  DynamicsDataTpl<S> d(model.chain());
  computeForwardDynamics(model, d, q, qd, tau);
  return d.qdd;
}

/// \brief d^v M / dq^v, compact ((n n) x C(n + v - 1, v), see computeMassMatrixDerivatives).
/// \note allocates a workspace.
template <typename S, typename D1>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> massMatrixDerivatives(
    const DynamicModelTpl<S>& model, const Eigen::MatrixBase<D1>& q, int order) {
  if (order < 1 || order > kMaxOrder) {
    internal::fail("order must be an integer in 1..", kMaxOrder, "; got ", order);
  }
  DynamicsDataTpl<S> d(model.chain(), 0, order);
  computeMassMatrixDerivatives(model, d, q, order);
  return d.mass_derivatives[std::size_t(order)];
}

/// \brief tau^(0..k) along the motion qs ((k + 3) x n), rows of a (k + 1) x n matrix.
/// \note allocates a workspace.
template <typename S>
RowMatrixX<S> inverseDynamicsTimeDerivatives(const DynamicModelTpl<S>& model,
                                             const Eigen::Ref<const RowMatrixX<typename DynamicModelTpl<S>::Scalar>>& qs) {
  DynamicsDataTpl<S> d(model.chain(), std::max<int>(0, int(qs.rows()) - 3));
  computeInverseDynamicsTimeDerivatives(model, d, qs);
  return d.tau_rates.topRows(qs.rows() - 2);
}

}  // namespace screwjet

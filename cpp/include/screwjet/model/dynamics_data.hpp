// SPDX-License-Identifier: BSD-3-Clause
// DynamicsDataTpl: the preallocated workspace of the dynamics algorithms (algorithm/dynamics.hpp).
#pragma once

#include <Eigen/Cholesky>
#include <cstdint>
#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/core/order.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/model/data.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/tree.hpp"
#include "screwjet/model/tree_data.hpp"

namespace screwjet {

/// \brief Workspace of the dynamics algorithms for one tree (a chain is the tree with parents
/// r - 1). Every buffer is sized here;
/// the compute* functions never allocate. One workspace must not be used by two threads at
/// once.
template <typename Scalar_>
struct DynamicsDataTpl {
  using Scalar = Scalar_;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using RowMatrix = RowMatrixX<Scalar>;

  /// Number of joints n of the tree this workspace was built for.
  int dof() const { return dof_; }
  int dof_ = 0;              ///< set by the constructor; read it with dof()
  int max_order = 0;         ///< highest time derivative tau^(k) (inverse dynamics along a motion)
  int derivative_order = 0;  ///< highest order of the mass-matrix partial derivatives

  /// Kinematics at q: joint and body poses, spatial screws S_r (tree_kinematics.hpp).
  TreeDataTpl<Scalar> kinematics;
  /// The series of the twist recursion along a motion: screw_series[m] = S^(m) and
  /// twist_series[l] = V^(l) (6 x n each), l, m = 0..max_order + 1.
  std::vector<Matrix6X<Scalar>> screw_series, twist_series;

  // Sums "over s in sub(r)" run over body r and every body it carries (its subtree).
  std::vector<Matrix6<Scalar>> spatial_inertias;  ///< M^s_r (6x6 each)
  std::vector<Matrix6<Scalar>> composite;         ///< Ic_r = sum_{s in sub(r)} M^s_s
  /// Bc_r = sum_{s in sub(r)} (M^s_s ad(V_s) + ad(V_s)^T M^s_s) (= -sum d/dt M^s_s).
  std::vector<Matrix6<Scalar>> gyroscopic;
  Matrix6X<Scalar> twists;              ///< V_r
  Matrix6X<Scalar> accelerations;       ///< A_r (including the base acceleration (0, -g))
  Matrix6X<Scalar> screw_rates;         ///< S'_r = [V_r, S_r]
  Matrix6X<Scalar> momenta;             ///< h_r = M^s_r V_r
  Matrix6X<Scalar> wrenches;            ///< F_r
  Matrix6X<Scalar> composite_wrenches;  ///< Fc_r = sum_{s in sub(r)} F_s
  Matrix6X<Scalar> composite_momenta;   ///< Hc_r = sum_{s in sub(r)} h_s
  Matrix6X<Scalar> scratch;             ///< 6 x n
  /// Ic_r by its 10 parameters (the mass matrix): rows 0-5 the rotational inertia about the
  /// spatial origin (xx, yy, zz, xy, xz, yz), 6-8 the first moment sum m c, 9 the mass.
  Eigen::Matrix<Scalar, 10, Eigen::Dynamic> composite_parameters;
  Matrix6X<Scalar> scratch2;  ///< 6 x n

  MatrixX mass;      ///< M(q), n x n
  MatrixX coriolis;  ///< C(q, q'), n x n
  MatrixX dtau_dq;   ///< d tau / dq, n x n
  MatrixX dtau_dv;   ///< d tau / dq', n x n
  /// Forward-dynamics derivatives, n x 3n: [dq''/dq | dq''/dq' | dq''/dtau = M^-1]
  /// (computeForwardDynamicsDerivatives).
  MatrixX forward_derivatives;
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
  RowMatrix motor_positions;                   ///< SEA: theta^(l), (max_order + 1) x n
  RowMatrix motor_torques;                     ///< SEA: tau_m^(l), (max_order - 1) x n

  /// Mass-matrix derivatives: the chain of each body's path (TreeTpl::path), one body-frame
  /// Data per body on it (Frame::Body, its last body), the column offsets of their blocks,
  /// M_r times their blocks, the path's joint values, and the result:
  /// mass_derivatives[v] is (n n) x C(n + v - 1, v), row i n + j, column c the c-th sorted
  /// multiset a (colex order, as derivativeIndex / fk_derivatives) of d^v M_ij / dq_a.
  std::vector<ChainTpl<Scalar>> paths;
  std::vector<DataTpl<Scalar>> bodies;
  std::vector<std::vector<std::vector<std::int64_t>>> offsets;  ///< [r][u][i]
  std::vector<Matrix6X<Scalar>> weighted;                       ///< [u] 6 x entries
  std::vector<MatrixX> mass_derivatives;
  VectorX<Scalar> path_q;             ///< q on one path, n entries (the first ones used)
  internal::BinomialTable binomials;  ///< colex ranks in the tree's joint numbering

  /// \param[in] max_order_         highest time derivative of tau, 0..kMaxOrder
  /// \param[in] derivative_order_  highest order of d^v M / dq^v, 0..kMaxOrder (0: none)
  /// \param[in] memory_limit       refuse (std::invalid_argument) a per-body derivative
  ///                               workspace larger than this
  /// \note allocates; the only place the dynamics does. Polls the thread's CancelScope while
  /// it clears the mass-derivative blocks.
  explicit DynamicsDataTpl(const TreeTpl<Scalar>& tree,
                           int max_order_ = 0,
                           int derivative_order_ = 0,
                           std::size_t memory_limit = kDefaultMemoryLimit)
      : dof_(tree.dof()),
        max_order(max_order_),
        derivative_order(derivative_order_),
        kinematics(tree) {
    checkOrder(max_order, 0);
    checkOrder(derivative_order, 0);  // 0: no mass-matrix derivatives
    const int n = dof_;
    const int K = max_order + 1;  // twist series V^(0..K)
    screw_series.assign(std::size_t(K) + 1, Matrix6X<Scalar>::Zero(6, n));
    twist_series.assign(std::size_t(K) + 1, Matrix6X<Scalar>::Zero(6, n));
    spatial_inertias.assign(std::size_t(n), Matrix6<Scalar>::Zero());
    composite.assign(std::size_t(n), Matrix6<Scalar>::Zero());
    gyroscopic.assign(std::size_t(n), Matrix6<Scalar>::Zero());
    for (Matrix6X<Scalar>* m : {&twists, &accelerations, &screw_rates, &momenta, &wrenches,
                                &composite_wrenches, &composite_momenta, &scratch, &scratch2}) {
      m->setZero(6, n);
    }
    composite_parameters.setZero(10, n);
    for (MatrixX* m : {&mass, &coriolis, &dtau_dq, &dtau_dv}) m->setZero(n, n);
    forward_derivatives.setZero(n, 3 * n);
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
      paths.reserve(std::size_t(n));
      bodies.reserve(std::size_t(n));
      offsets.resize(std::size_t(n));
      for (int r = 0; r < n; ++r) {
        paths.push_back(tree.path(r));
        const int m = paths.back().dof();
        bodies.emplace_back(paths.back(), v, Frame::Body, m - 1, memory_limit);
        offsets[std::size_t(r)].resize(std::size_t(v) + 1);
        for (int u = 0; u <= v; ++u) {
          offsets[std::size_t(r)][std::size_t(u)] = internal::columnOffsets(Frame::Body, m, u);
        }
      }
      weighted.resize(std::size_t(v) + 1);
      for (int u = 0; u <= v; ++u) {
        internal::setZeroPolled(weighted[std::size_t(u)], 6,
                                u == 0 ? n : internal::entryCount(n, u, Frame::Body));
      }
      mass_derivatives.resize(std::size_t(v) + 1);
      for (int u = 1; u <= v; ++u) {
        internal::setZeroPolled(mass_derivatives[std::size_t(u)], n * n,
                                internal::multisetCount(n, u));
      }
      path_q.setZero(n);
      binomials = internal::BinomialTable(n + v, v);
    }
  }

  /// The workspace of a model's tree.
  explicit DynamicsDataTpl(const DynamicModelTpl<Scalar>& model,
                           int max_order_ = 0,
                           int derivative_order_ = 0,
                           std::size_t memory_limit = kDefaultMemoryLimit)
      : DynamicsDataTpl(model.tree(), max_order_, derivative_order_, memory_limit) {}

  /// The workspace of a serial chain (the tree TreeTpl::fromChain(chain)).
  explicit DynamicsDataTpl(const ChainTpl<Scalar>& chain,
                           int max_order_ = 0,
                           int derivative_order_ = 0,
                           std::size_t memory_limit = kDefaultMemoryLimit)
      : DynamicsDataTpl(
          TreeTpl<Scalar>::fromChain(chain), max_order_, derivative_order_, memory_limit) {}
};

using DynamicsData = DynamicsDataTpl<double>;

}  // namespace screwjet

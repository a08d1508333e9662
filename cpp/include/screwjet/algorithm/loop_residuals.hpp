// SPDX-License-Identifier: BSD-3-Clause
// The loop constraints of every order along a direction (LoopContext, MATH.md §6, §7.2): the
// residuals after solving for the free parameters, and the check of a whole subspace.
#pragma once

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/algorithm/mechanism_tools.hpp"
#include "screwjet/algorithm/time_derivatives.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/time_data.hpp"

namespace screwjet::internal {

/// One loop of a constraint system: the loop's chain (its screws s_j Y_j in traversal order,
/// MATH.md §9), the chain's joint values, and the variable each chain joint is (-1: a joint
/// held still, whose derivatives are zero).
template <typename S>
struct ConstraintLoop {
  const ChainTpl<S>* chain = nullptr;
  Eigen::Matrix<S, Eigen::Dynamic, 1> q;
  std::vector<int> vars;
};

/// The linearization at q of the stacked loop constraints of one or more loops, and the F_k
/// evaluations built on it (MATH.md §6, §7.2, §9). A single loop is the system of one loop
/// whose chain joint k is variable k.
template <typename S>
class LoopContext {
 public:
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Matrix = DenseMatrix<S>;

  /// \param[in] loops   the loops (each chain outlives the context)
  /// \param[in] n_vars  the number of variables (free joints)
  LoopContext(std::vector<ConstraintLoop<S>> loops, int n_vars, int order, S tol)
      : loops_(std::move(loops)), n_(n_vars), tol_(tol) {
    const Eigen::Index rows = 6 * Eigen::Index(loops_.size());
    J_.setZero(rows, n_);
    for (std::size_t l = 0; l < loops_.size(); ++l) {
      const ConstraintLoop<S>& loop = loops_[l];
      times_.emplace_back(*loop.chain, std::max(order - 1, 0));
      screws_.push_back(jointScrews(*loop.chain, loop.q, Frame::Spatial));
      placeLoopColumns<S>(J_, Eigen::Index(l), screws_.back(), loop.vars);
    }
    if (!J_.allFinite())
      fail("the loop's spatial Jacobian at q overflowed to inf/NaN (expected finite joint screws)");
    const SvdSplit<S> parts = svdSplit<S>(J_, tol);
    rank_ = parts.rank;
    U_ = parts.complement;
    K_ = parts.kernel;
    Jpinv_ = pseudoInverseOf<S>(parts);  // the same SVD: one factorisation of J
    c_ = S(1);
    for (const Matrix6X<S>& screws : screws_) {
      for (Eigen::Index i = 0; i < screws.cols(); ++i) c_ = std::max(c_, screws.col(i).norm());
    }
  }

  int n() const { return n_; }
  S tol() const { return tol_; }
  /// The stacked constraint Jacobian (6 L x n): loop l's rows 6l..6l+5.
  const Matrix& J() const { return J_; }
  const Matrix& U() const { return U_; }
  const Matrix& K() const { return K_; }
  Eigen::Index d1() const { return K_.cols(); }

  /// The order-2 forms u_l^T F_2(x) = x^T A_l x of the stacked system (n x n each).
  std::vector<Matrix> secondOrderForms() const {
    std::vector<Matrix> forms(std::size_t(U_.cols()), Matrix::Zero(n_, n_));
    for (std::size_t l = 0; l < loops_.size(); ++l) {
      const Matrix U_rows = U_.middleRows(6 * Eigen::Index(l), 6);
      addSecondOrderForms<S>(screws_[l], loops_[l].vars, U_rows, forms);
    }
    return forms;
  }

  /// max_ij |S_i| |S_j| over every loop's screws: the size of the brackets.
  S bracketScale() const {
    S m = S(0);
    for (const Matrix6X<S>& screws : screws_) m = std::max(m, internal::bracketScale<S>(screws));
    return m;
  }

  /// F_k(q', ..., q^(k-1)) = d^(k-1) V / dt^(k-1) with q^(k) = 0 of every loop, stacked,
  /// k = derivs.size() + 1; NaN for non-finite input (a search that ran away).
  Vec F(const std::vector<Vec>& derivs) {
    Vec out(6 * Eigen::Index(loops_.size()));
    for (const Vec& d : derivs) {
      if (!d.allFinite()) return Vec::Constant(out.size(), std::numeric_limits<S>::quiet_NaN());
    }
    const Eigen::Index rows = Eigen::Index(derivs.size()) + 2;
    for (std::size_t l = 0; l < loops_.size(); ++l) {
      const ConstraintLoop<S>& loop = loops_[l];
      const Eigen::Index m = Eigen::Index(loop.vars.size());
      qs_.setZero(rows, m);
      qs_.row(0) = loop.q.transpose();
      for (std::size_t r = 0; r < derivs.size(); ++r) {
        for (Eigen::Index k = 0; k < m; ++k) {
          const int v = loop.vars[std::size_t(k)];
          if (v >= 0) qs_(Eigen::Index(r) + 1, k) = derivs[r](v);
        }
      }
      computeTwistDerivatives(*loop.chain, times_[l], qs_);
      out.template segment<6>(6 * Eigen::Index(l)) =
          times_[l].twists.col(Eigen::Index(derivs.size()));
    }
    return out;
  }

  /// Cokernel coordinates U^T F_k relative to max(|F_k|, c^k).
  Vec residual(const Vec& F, int k) const {
    return (U_.transpose() * F) / std::max(F.norm(), std::pow(c_, S(k)));
  }

  /// With q' = e and q^(m) = -J^+ F_m + K z_m (m = 2..zs.size() + 1): the relative cokernel
  /// residuals of orders 2..zs.size() + 2.
  std::vector<Vec> residuals(const Vec& e, const std::vector<Vec>& zs) {
    std::vector<Vec> derivs{e};
    std::vector<Vec> out;
    for (int m = 2; m <= int(zs.size()) + 2; ++m) {
      const Vec Fm = F(derivs);
      out.push_back(residual(Fm, m));
      if (m - 2 < int(zs.size())) derivs.push_back(-Jpinv_ * Fm + K_ * zs[std::size_t(m - 2)]);
    }
    return out;
  }

 private:
  std::vector<ConstraintLoop<S>> loops_;
  int n_;
  S tol_;
  std::vector<TimeDataTpl<S>> times_;
  std::vector<Matrix6X<S>> screws_;
  RowMatrixX<S> qs_;
  Matrix J_;
  int rank_ = 0;
  Matrix U_, K_, Jpinv_;
  S c_ = S(1);
};

template <typename S>
Eigen::Matrix<S, Eigen::Dynamic, 1> concatenate(
    const std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>>& parts, std::size_t first = 0) {
  Eigen::Index size = 0;
  for (std::size_t k = first; k < parts.size(); ++k) size += parts[k].size();
  Eigen::Matrix<S, Eigen::Dynamic, 1> out(size);
  Eigen::Index at = 0;
  for (std::size_t k = first; k < parts.size(); ++k) {
    out.segment(at, parts[k].size()) = parts[k];
    at += parts[k].size();
  }
  return out;
}

template <typename S>
std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>> splitParameters(
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& x, Eigen::Index d) {
  std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>> out;
  for (Eigen::Index at = 0; at + d <= x.size() && d > 0; at += d) out.push_back(x.segment(at, d));
  return out;
}

// The newest parameter z of the order-k residual r(z) (affine in z): the minimum-norm
// least-squares solution, its linear part read off at the unit vectors.
template <typename S, typename Rnew>
Eigen::Matrix<S, Eigen::Dynamic, 1> affineSolve(Rnew&& r_new, Eigen::Index d1) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Vec r0 = r_new(Vec::Zero(d1));
  DenseMatrix<S> L(r0.size(), d1);
  for (Eigen::Index j = 0; j < d1; ++j) L.col(j) = r_new(Vec::Unit(d1, j)) - r0;
  if (!L.allFinite() || !r0.allFinite()) return Vec::Zero(d1);
  return leastSquares<S>(L, Vec(-r0));
}

/// The residual of the next order as a function of its free parameters z, those of the
/// earlier orders held at zs (the function refers to ctx, e and zs: use it at once).
template <typename S>
auto newestResidual(LoopContext<S>& ctx,
                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& e,
                    const std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>>& zs) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  return [&ctx, &e, &zs](const Vec& z) {
    std::vector<Vec> all = zs;
    all.push_back(z);
    return Vec(ctx.residuals(e, all).back());
  };
}

/// Relative residual of every order 2..order along q' = e (|e| = 1) after solving for the
/// free parameters z_m; stops at the first order that fails (the map then ends there).
template <typename S>
std::map<int, S> extendLine(LoopContext<S>& ctx,
                            const Eigen::Matrix<S, Eigen::Dynamic, 1>& e,
                            int order) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Eigen::Index d1 = ctx.d1();
  std::map<int, S> out;
  out[2] = ctx.residuals(e, {})[0].norm();
  if (!(out[2] <= ctx.tol())) return out;
  std::vector<Vec> zs;
  for (int k = 3; k <= order; ++k) {
    const auto r_new = newestResidual(ctx, e, zs);
    const Vec z = affineSolve<S>(r_new, d1);
    const S rk = r_new(z).norm();
    if (rk <= ctx.tol()) {
      zs.push_back(z);
      out[k] = rk;
      continue;
    }
    // The earlier (minimum-norm) choices may be the obstruction: solve orders 3..k jointly
    // (polynomial in all z's) by damped Gauss-Newton from the sequential solution.
    std::vector<Vec> start = zs;
    start.push_back(z);
    auto joint = [&](const Vec& x) {
      return concatenate<S>(ctx.residuals(e, splitParameters<S>(x, d1)), 1);
    };
    const Vec x = levenbergMarquardt<S>(joint, concatenate<S>(start), 400);
    const std::vector<Vec> zz = splitParameters<S>(x, d1);
    const std::vector<Vec> res = ctx.residuals(e, zz);
    S worst = S(0);
    for (std::size_t m = 1; m < res.size(); ++m) {
      const S r = res[m].norm();
      worst = (r == r) ? std::max(worst, r) : std::numeric_limits<S>::infinity();
    }
    out[k] = worst;
    if (!(worst <= ctx.tol())) return out;
    zs = zz;
  }
  return out;
}

/// All relative residuals of orders 2..order along q' = e with the minimum-norm choice of
/// every free parameter (a smooth function of e, for searching).
template <typename S>
Eigen::Matrix<S, Eigen::Dynamic, 1> sequentialResiduals(
    LoopContext<S>& ctx, const Eigen::Matrix<S, Eigen::Dynamic, 1>& e, int order) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  std::vector<Vec> zs;
  for (int k = 3; k <= order; ++k) {
    const auto r_new = newestResidual(ctx, e, zs);
    zs.push_back(affineSolve<S>(r_new, ctx.d1()));
  }
  return concatenate<S>(ctx.residuals(e, zs));
}

/// Whether every direction of span(E) extends to `order` (checked on the axes, their sum and
/// 2 m seeded random directions of the subspace), with the worst residual per order.
template <typename S>
std::pair<bool, std::map<int, S>> checkSubspace(LoopContext<S>& ctx,
                                                const DenseMatrix<S>& E,
                                                int order) {
  std::map<int, S> worst;
  const Eigen::Index m = E.cols();
  const DenseMatrix<S> samples = unitStarts<S>(m, 2 * m, 20140301, true);
  for (Eigen::Index s = 0; s < samples.rows(); ++s) {
    const std::map<int, S> res = extendLine<S>(
        ctx, Eigen::Matrix<S, Eigen::Dynamic, 1>(E * samples.row(s).transpose()), order);
    S largest = S(0);
    for (const auto& [k, r] : res) {
      worst[k] = std::max(worst.count(k) ? worst[k] : S(0), r);
      largest = std::max(largest, r);
    }
    if (res.rbegin()->first < order || !(largest <= ctx.tol())) return {false, worst};
  }
  return {true, worst};
}

}  // namespace screwjet::internal

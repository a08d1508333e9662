// SPDX-License-Identifier: BSD-3-Clause
// Higher-order local mobility of a mechanism with several loops: the analysis of a single loop
// (local_mobility.hpp) on the stacked constraints of every loop, with joints optionally locked
// (MATH.md §7.2, §9).
#pragma once

#include <vector>

#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/algorithm/local_mobility.hpp"
#include "screwjet/algorithm/mechanism_closure.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/mechanism.hpp"

namespace screwjet {

namespace internal {

// The n-row form of a basis over the free joints (locked rows zero).
template <typename S>
DenseMatrix<S> expandRows(const DenseMatrix<S>& M, const std::vector<int>& free, int n) {
  DenseMatrix<S> out = DenseMatrix<S>::Zero(n, M.cols());
  // A basis of no columns (a rigid mechanism) has no storage: a row of it would offset a null
  // pointer, which UBSan (clang) rightly reports.
  if (M.cols() == 0) return out;
  for (std::size_t k = 0; k < free.size(); ++k) out.row(free[k]) = M.row(Eigen::Index(k));
  return out;
}

}  // namespace internal

/// \brief Higher-order local mobility of a mechanism at a configuration q that closes every
/// loop (MATH.md §9): the single-loop analysis of localMobility(LoopTpl) on the stacked
/// constraints J q^(k) + F_k = 0 of all loops (J of size 6 L x n), with the joints flagged in
/// `locked` held still (their columns removed: with a parallel robot's inputs locked, is the
/// platform rigid, shaky or mobile?). Every basis of the result has n rows (locked rows zero);
/// the cokernel has 6 L rows, loop l's in 6l..6l+5.
/// \throws std::invalid_argument for a wrong q or locked, q not closing a loop (naming it),
///         order or tolerances out of range, and the limits of localMobility(LoopTpl).
/// \note allocates; deterministic.
template <typename S, typename Derived>
LocalMobilityTpl<S> localMobility(const MechanismTpl<S>& mech,
                                  const Eigen::MatrixBase<Derived>& q_in,
                                  int order = 3,
                                  S tol = S(1e-8),
                                  S closure_tol = S(1e-9),
                                  const std::vector<bool>& locked = {},
                                  std::size_t memory_limit = kDefaultMemoryLimit) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int n = mech.dof();
  if (q_in.size() != n) internal::fail("q: expected ", n, " joint values, got ", q_in.size());
  if (!q_in.allFinite()) internal::fail("q: contains NaN or inf");
  if (order < 1 || order > kMaxMobilityOrder) {
    internal::fail("order: expected an int in 1..", kMaxMobilityOrder, ", got ", order);
  }
  internal::checkTolerance(tol);
  internal::checkTolerance(closure_tol, "closure_tol");
  if (!locked.empty() && int(locked.size()) != n) {
    internal::fail("locked: expected ", n, " flags (one per joint), got ", locked.size());
  }
  const Vec q = q_in;
  std::vector<int> var(std::size_t(n), -1), free;
  for (int j = 0; j < n; ++j) {
    if (locked.empty() || !locked[std::size_t(j)]) {
      var[std::size_t(j)] = int(free.size());
      free.push_back(j);
    }
  }
  const int nf = int(free.size());
  internal::checkMobilityFormMemory<S>(nf, memory_limit, std::max(mech.loopCount(), 1));
  {
    MechanismDataTpl<S> data(mech);
    computeClosureResidual(mech, data, q);
    internal::checkMechanismClosed(mech, data, closure_tol);
  }
  std::vector<internal::ConstraintLoop<S>> loops;
  for (int l = 0; l < mech.loopCount(); ++l) {
    const auto& loop = mech.loops()[std::size_t(l)];
    internal::ConstraintLoop<S> c{&loop.loop.chain(), Vec(Eigen::Index(loop.joints.size())), {}};
    for (std::size_t k = 0; k < loop.joints.size(); ++k) {
      c.q(Eigen::Index(k)) = q(loop.joints[k]);
      c.vars.push_back(var[std::size_t(loop.joints[k])]);
    }
    loops.push_back(std::move(c));
  }
  LocalMobilityTpl<S> out;
  if (loops.empty() || nf == 0) {  // an open tree moves freely; nothing free is rigid
    out.first_order_dof = out.dof = nf;
    out.kernel = internal::expandRows<S>(internal::DenseMatrix<S>::Identity(nf, nf), free, n);
    out.cokernel.resize(6 * mech.loopCount(), 0);
    if (nf > 0) out.branches.push_back(out.kernel);
    out.rulings.resize(n, 0);
    out.order = order;
    out.tol = tol;
    out.notes.push_back(loops.empty() ? "no closed loop: every joint moves freely"
                                      : "every joint is locked: rigid");
    return out;
  }
  internal::LoopContext<S> ctx(std::move(loops), nf, order, tol);
  out = internal::mobilityOf<S>(ctx, order, tol);
  if (nf < n) {
    out.kernel = internal::expandRows<S>(out.kernel, free, n);
    out.rulings = internal::expandRows<S>(out.rulings, free, n);
    for (auto& b : out.branches) b = internal::expandRows<S>(b, free, n);
    for (auto& c : out.conditions) c.directions = internal::expandRows<S>(c.directions, free, n);
  }
  return out;
}

}  // namespace screwjet

// SPDX-License-Identifier: BSD-3-Clause
// Higher-order local mobility of a single closed loop (MATH.md §7.2): the tangent directions
// that satisfy the loop constraints of every order up to k, as a union of subspaces (the
// motion branches through q). The driver localMobility and its named steps; the residuals
// live in loop_residuals.hpp, the order-2 zero sets in quadric_cone.hpp.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "screwjet/algorithm/loop_closure.hpp"
#include "screwjet/algorithm/loop_residuals.hpp"
#include "screwjet/algorithm/mechanism_tools.hpp"
#include "screwjet/algorithm/quadric_cone.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/loop.hpp"

namespace screwjet {

/// Highest constraint order localMobility can check: F_k needs twist derivatives of order
/// k - 1 <= kMaxOrder.
inline constexpr int kMaxMobilityOrder = kMaxOrder + 1;

/// Largest dimension localMobility searches by least squares on a unit sphere (the order-2
/// zero set of two or more independent forms on ker J, a candidate failing at order >= 3):
/// the search costs about m^5 (seconds at m = 11). Larger searches are refused.
inline constexpr int kMaxMobilitySearchDim = 8;

/// What the motion through a closed configuration looks like.
enum class MobilityKind {
  Regular,      ///< one branch, all of ker J (or a rigid structure with ker J = 0)
  Bifurcation,  ///< two or more branches
  Shaky,        ///< dof < dim ker J with at most one branch (infinitesimally mobile)
  Cone          ///< the tangent set is a curved cone (an irreducible quadric cone of rank >= 3):
                ///< a singular point that is not a union of smooth branches; dof = its dimension
};

inline const char* mobilityKindName(MobilityKind k) {
  switch (k) {
    case MobilityKind::Regular:
      return "regular";
    case MobilityKind::Bifurcation:
      return "bifurcation";
    case MobilityKind::Shaky:
      return "shaky";
    case MobilityKind::Cone:
      return "cone";
  }
  return "?";
}

/// One compatibility condition of the loop constraints (MATH.md §7.2).
template <typename Scalar_>
struct CompatibilityConditionTpl {
  using Scalar = Scalar_;
  using Matrix = internal::DenseMatrix<Scalar>;
  /// k: the order-k constraint J q^(k) + F_k(q', ..., q^(k-1)) = 0.
  int order = 0;
  /// n x m: the tangent directions it was evaluated on (ker J for the order-2 forms, a
  /// candidate branch otherwise; a subspace is checked on sample directions).
  Matrix directions;
  /// The largest relative cokernel residual |P F_k| / max(|F_k|, c^k) found after solving for
  /// the free parameters (c the largest joint screw norm, at least 1); at order 2 on ker J the
  /// largest entry of the forms relative to the bracket size.
  Scalar residual = Scalar(0);
  bool satisfied = false;  ///< residual <= tol
  /// Order 2 on ker J only: A_l (d1 x d1) with a -> u_l^T F_2(K a) = a^T A_l a.
  std::optional<std::vector<Matrix>> forms;
};

/// Local (finite) mobility of a closed loop at a configuration.
template <typename Scalar_>
struct LocalMobilityTpl {
  using Scalar = Scalar_;
  using Matrix = internal::DenseMatrix<Scalar>;
  int first_order_dof = 0;  ///< dim ker J
  int dof = 0;              ///< the largest dimension of a branch (0 if rigid)
  MobilityKind kind = MobilityKind::Regular;
  /// Orthonormal n x d bases of the tangent spaces of the branches through q (empty for Cone).
  std::vector<Matrix> branches;
  /// Cone only: n x r unit tangent lines sampled on the curved cone that pass every order
  /// checked (its rulings); n x 0 otherwise.
  Matrix rulings;
  Matrix kernel;    ///< n x first_order_dof, orthonormal basis K of ker J
  Matrix cokernel;  ///< 6 L x (6 L - rank J), orthonormal basis of the complement of image J
  std::vector<CompatibilityConditionTpl<Scalar>> conditions;  ///< every condition evaluated
  int order = 0;
  Scalar tol = Scalar(0);
  std::vector<std::string> notes;  ///< what was approximated
};

using CompatibilityCondition = CompatibilityConditionTpl<double>;
using LocalMobility = LocalMobilityTpl<double>;

namespace internal {

/// Throws unless the order-2 forms of nj joints (3 * 6 * nj^2 scalars) fit in memory_limit.
template <typename S>
void checkMobilityFormMemory(int nj, std::size_t memory_limit, int loops = 1) {
  const long double form_bytes =
      3.0L * 6.0L * (long double)loops * (long double)nj * (long double)nj * (long double)sizeof(S);
  if (form_bytes > (long double)memory_limit) {
    fail("local mobility: the order-2 forms of n = ", nj, " joints need about ",
         shortNumber(double(form_bytes), 4), " bytes, over the memory limit of ", memory_limit,
         " bytes");
  }
}

/// What order 2 leaves of ker J: candidate subspaces, or sampled rulings of a curved cone of
/// dimension cone_dim > 0 (both as n-row bases).
template <typename S>
struct OrderTwoCandidates {
  std::vector<DenseMatrix<S>> candidates, ruling_candidates;
  int cone_dim = 0;
};

/// One independent nonzero form B on ker J (basis K, d1 >= 3): its zero set from its
/// eigenvalues, exactly.
template <typename S>
void singleFormCandidates(const DenseMatrix<S>& K,
                          const DenseMatrix<S>& B,
                          S tol,
                          OrderTwoCandidates<S>& c,
                          std::vector<std::string>& notes) {
  using Matrix = DenseMatrix<S>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Eigen::Index d1 = K.cols();
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(B);
  if (eig.info() != Eigen::Success) {
    fail("local mobility: the eigenvalues of the order-2 form did not converge");
  }
  const auto& lam = eig.eigenvalues();
  const Matrix& V = eig.eigenvectors();
  const S thr = S(10) * tol;
  std::vector<Eigen::Index> pos, neg, zero;
  for (Eigen::Index k = 0; k < lam.size(); ++k) {
    (lam(k) > thr ? pos : lam(k) < -thr ? neg : zero).push_back(k);
  }
  Matrix Z(d1, Eigen::Index(zero.size()));
  for (std::size_t k = 0; k < zero.size(); ++k) Z.col(Eigen::Index(k)) = V.col(zero[k]);
  if (pos.empty() || neg.empty()) {
    if (zero.empty()) {
      notes.push_back("a single definite order-2 form on ker J: rigid at order 2");
    } else {
      c.candidates.push_back(K * Z);
      notes.push_back(concat(
          "a single semidefinite order-2 form on ker J: the zero set is its kernel (dimension ",
          zero.size(), ")"));
    }
  } else if (pos.size() + neg.size() == 2) {
    const S l1 = lam(pos[0]), l2 = lam(neg[0]);
    for (const S sg : {S(1), S(-1)}) {
      Matrix P(d1, Z.cols() + 1);
      P << Z, Vec(std::sqrt(-l2) * V.col(pos[0]) + sg * std::sqrt(l1) * V.col(neg[0]));
      c.candidates.push_back(K * P);
    }
    notes.push_back("a single indefinite order-2 form of rank 2 on ker J: two hyperplanes");
  } else {
    // Rank >= 3 and indefinite: an irreducible quadric cone of dimension d1 - 1. Rulings
    // a = p / sqrt(p^T B p) + n / sqrt(-n^T B n) + z (p, n, z in the positive, negative
    // and zero eigenspaces) are sampled from seeded normals.
    c.cone_dim = int(d1) - 1;
    Random rng(20140301);
    for (Eigen::Index sample = 0; sample < 2 * d1 + 2; ++sample) {
      Vec p = Vec::Zero(d1), ng = Vec::Zero(d1), z = Vec::Zero(d1);
      for (const Eigen::Index k : pos) p += S(rng.normal()) * V.col(k);
      for (const Eigen::Index k : neg) ng += S(rng.normal()) * V.col(k);
      for (const Eigen::Index k : zero) z += S(rng.normal()) * V.col(k);
      const Vec a = p / std::sqrt(p.dot(B * p)) + ng / std::sqrt(-ng.dot(B * ng)) + z;
      if (a.allFinite() && a.norm() > S(0)) c.ruling_candidates.push_back(K * (a / a.norm()));
    }
    notes.push_back(concat("a single indefinite order-2 form of rank ", pos.size() + neg.size(),
                           " on ker J: a curved cone of dimension ", c.cone_dim,
                           " (not a union of subspaces); ", c.ruling_candidates.size(),
                           " rulings sampled"));
  }
}

/// Step 1: the order-2 forms on ker J (their condition goes to out) and the candidates of
/// their common zero set.
template <typename S>
OrderTwoCandidates<S> orderTwoCandidates(LoopContext<S>& ctx,
                                         int order,
                                         S tol,
                                         LocalMobilityTpl<S>& out) {
  using Matrix = DenseMatrix<S>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Matrix& K = ctx.K();
  const Eigen::Index d1 = K.cols();
  OrderTwoCandidates<S> c;
  if (d1 == 0) {
    out.notes.push_back("ker J = 0: the loop is rigid at first order (a structure)");
    return c;
  }
  if (order == 1) {
    c.candidates.push_back(K);
    out.notes.push_back("order 1: the branches are ker J, no higher order checked");
    return c;
  }
  const S bscale = ctx.bracketScale();
  const std::vector<Matrix> full = ctx.secondOrderForms();
  std::vector<Matrix> A, rel;
  S worst = S(0);
  for (const Matrix& F : full) {
    A.push_back(congruencePolled<S>(F, K));
    rel.push_back(A.back() / bscale);
    worst = std::max(worst, rel.back().cwiseAbs().maxCoeff());
  }
  const bool vanish = worst <= tol;
  CompatibilityConditionTpl<S> cond;
  cond.order = 2;
  cond.directions = K;
  cond.residual = worst;
  cond.satisfied = vanish;
  cond.forms = A;
  out.conditions.push_back(std::move(cond));
  if (vanish) {
    c.candidates.push_back(K);
  } else if (d1 == 1) {
    out.notes.push_back("d1 = 1 and a nonzero order-2 form: rigid at order 2");
  } else if (d1 >= 3 && singleForm<S>(rel, tol)) {
    singleFormCandidates<S>(K, *singleForm<S>(rel, tol), tol, c, out.notes);
  } else if (d1 == 2) {
    const auto roots = binaryRoots<S>(rel, tol);
    if (roots) {
      for (const Vec& a : *roots) c.candidates.push_back(Matrix(K * a));
    }
    if (c.candidates.empty()) {
      out.notes.push_back("the order-2 binary forms have no common real root: rigid");
    }
  } else {
    if (d1 > kMaxMobilitySearchDim) {
      fail(
          "local mobility: two or more independent order-2 forms on ker J need a search that "
          "grows like (dim ker J)^5; expected dim ker J <= ",
          kMaxMobilitySearchDim, ", got ", d1,
          " (a single nonzero form is handled exactly at any size)");
    }
    QuadricCone<S> cone = quadricCone<S>(rel, tol);
    c.cone_dim = cone.cone_dim;
    for (const Matrix& E : cone.spaces) {
      (c.cone_dim > 0 ? c.ruling_candidates : c.candidates).push_back(K * E);
    }
    out.notes.push_back(cone.note);
  }
  return c;
}

/// Appends to out the conditions of orders >= 3 on span(E), with their worst residuals.
template <typename S>
void recordConditions(LocalMobilityTpl<S>& out,
                      const DenseMatrix<S>& E,
                      const std::map<int, S>& worst,
                      S tol) {
  for (const auto& [k, r] : worst) {
    if (k < 3) continue;
    CompatibilityConditionTpl<S> cond;
    cond.order = k;
    cond.directions = E;
    cond.residual = r;
    cond.satisfied = r <= tol;
    out.conditions.push_back(std::move(cond));
  }
}

/// Step 2: the candidates that pass orders 3..order (orthonormal bases); a failing one is
/// searched for sub-branches that pass.
template <typename S>
std::vector<DenseMatrix<S>> higherOrderBranches(LoopContext<S>& ctx,
                                                const std::vector<DenseMatrix<S>>& candidates,
                                                int order,
                                                S tol,
                                                LocalMobilityTpl<S>& out) {
  using Matrix = DenseMatrix<S>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  std::vector<Matrix> branches;
  if (order < 3) {
    for (const Matrix& E : candidates) branches.push_back(orthonormalize<S>(E));
    return branches;
  }
  for (const Matrix& candidate : candidates) {
    const Matrix E = orthonormalize<S>(candidate);
    const auto [ok, worst] = checkSubspace<S>(ctx, E, order);
    recordConditions(out, E, worst, tol);
    if (ok) {
      branches.push_back(E);
      continue;
    }
    if (E.cols() == 1) continue;
    // Search the candidate for directions that pass.
    const Eigen::Index m = E.cols();
    if (m > kMaxMobilitySearchDim) {
      fail("local mobility: a ", m, "-dimensional candidate fails at order <= ", order,
           " and its search grows like m^5; expected m <= ", kMaxMobilitySearchDim, ", got ", m,
           " (lower order to stop before it)");
    }
    auto finalResidual = [&](const Vec& a) {
      return sequentialResiduals<S>(ctx, Vec(E * a), order);
    };
    const std::vector<Vec> lines = sphereZeros<S>(finalResidual, m, 4 * m + 4, tol, 7);
    std::vector<Vec> directions;
    for (const Vec& a : lines) directions.push_back(E * a);
    const std::vector<Matrix> sub = mergeLines<S>(
        directions, [&](const Matrix& F) { return checkSubspace<S>(ctx, F, order).first; });
    out.notes.push_back(concat("a ", m, "-dimensional candidate fails at order <= ", order, "; ",
                               sub.size(), " sub-branches found by search"));
    for (const Matrix& F : sub) {
      const auto [ok2, worst2] = checkSubspace<S>(ctx, F, order);
      recordConditions(out, F, worst2, tol);
      if (ok2) branches.push_back(F);
    }
  }
  return branches;
}

/// Step 3: the sampled cone rulings that pass orders 3..order, into out.rulings (n rows).
/// Returns how many passed.
template <typename S>
Eigen::Index checkRulings(LoopContext<S>& ctx,
                          const OrderTwoCandidates<S>& c,
                          Eigen::Index n,
                          int order,
                          S tol,
                          LocalMobilityTpl<S>& out) {
  using Matrix = DenseMatrix<S>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  std::vector<Vec> rulings;
  for (const Matrix& L : c.ruling_candidates) {
    const Matrix E = orthonormalize<S>(L);
    if (order >= 3) {
      const auto [ok, worst] = checkSubspace<S>(ctx, E, order);
      recordConditions(out, E, worst, tol);
      if (!ok) continue;
    }
    rulings.push_back(canonicalSignLargest<S>(Vec(E.col(0))));
  }
  out.rulings.resize(n, Eigen::Index(rulings.size()));
  for (std::size_t k = 0; k < rulings.size(); ++k) out.rulings.col(Eigen::Index(k)) = rulings[k];
  if (c.cone_dim > 0 && !c.ruling_candidates.empty() && rulings.empty()) {
    out.notes.push_back(
        concat("every sampled ruling of the order-2 cone fails at order <= ", order));
  }
  return Eigen::Index(rulings.size());
}

/// Step 4: out.branches (those contained in others dropped, canonical bases), out.dof and
/// out.kind; with passing rulings the motion is a curved cone of dimension cone_dim.
template <typename S>
void classifyMobility(std::vector<DenseMatrix<S>> branches,
                      bool has_rulings,
                      int cone_dim,
                      Eigen::Index d1,
                      LocalMobilityTpl<S>& out) {
  using Matrix = DenseMatrix<S>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  std::stable_sort(branches.begin(), branches.end(),
                   [](const Matrix& a, const Matrix& b) { return a.cols() > b.cols(); });
  std::vector<Matrix> kept;
  for (const Matrix& E : branches) {
    bool inside = false;
    for (const Matrix& F : kept) {
      bool all = true;
      for (Eigen::Index j = 0; j < E.cols(); ++j) all = all && spanContains<S>(F, Vec(E.col(j)));
      inside = inside || all;
    }
    if (!inside) kept.push_back(E);
  }
  for (const Matrix& E : kept) out.branches.push_back(canonicalBasis<S>(E));
  for (const Matrix& E : out.branches) out.dof = std::max(out.dof, int(E.cols()));
  if (has_rulings) {
    // A curved cone: one irreducible singular set, not branches (the subspaces the search may
    // have found on it too are rulings of it).
    for (const Matrix& E : out.branches) {
      if (E.cols() == 1) {
        out.rulings.conservativeResize(Eigen::NoChange, out.rulings.cols() + 1);
        out.rulings.rightCols(1) = E;
      }
    }
    out.branches.clear();
    out.dof = cone_dim;
    out.kind = MobilityKind::Cone;
  } else if (out.branches.size() >= 2) {
    out.kind = MobilityKind::Bifurcation;
  } else if (out.dof < d1) {
    out.kind = MobilityKind::Shaky;
  } else {
    out.kind = MobilityKind::Regular;
  }
}

/// Steps 1-3 and the kind on a built context (localMobility of a loop or a mechanism).
template <typename S>
LocalMobilityTpl<S> mobilityOf(LoopContext<S>& ctx, int order, S tol) {
  LocalMobilityTpl<S> out;
  out.first_order_dof = int(ctx.K().cols());
  out.kernel = ctx.K();
  out.cokernel = ctx.U();
  out.order = order;
  out.tol = tol;
  const OrderTwoCandidates<S> c = orderTwoCandidates<S>(ctx, order, tol, out);
  std::vector<DenseMatrix<S>> branches = higherOrderBranches<S>(ctx, c.candidates, order, tol, out);
  const Eigen::Index passing_rulings = checkRulings<S>(ctx, c, ctx.n(), order, tol, out);
  classifyMobility<S>(std::move(branches), passing_rulings > 0, c.cone_dim, ctx.K().cols(), out);
  return out;
}

}  // namespace internal

/// \brief Higher-order local mobility of a single closed loop at q (MATH.md §7.2).
///
/// Along any motion in the loop's configuration space the terminal twist and its time
/// derivatives vanish: J q' = 0, J q'' + F_2(q') = 0, ..., J q^(k) + F_k(q', ..., q^(k-1)) = 0,
/// with F_k the (k-1)-th time derivative of the spatial twist with q^(k) = 0 (the O(n k^2)
/// recursion of MATH.md §6, computeTwistDerivatives). Order k is solvable for q^(k) iff the
/// cokernel part P F_k vanishes. With K (n x d1) a basis of ker J and u_l a basis of the
/// complement of image J:
///  1. Order 2: the quadratic forms a -> u_l^T F_2(K a), F_2(x) = sum_{j<i} [S_j, S_i] x_j x_i.
///     All zero: ker J passes; d1 = 1 and a nonzero form: rigid; d1 = 2: the exact common real
///     root lines of the binary forms; d1 >= 3: the common zero set as a union of subspaces,
///     by Levenberg-Marquardt on the unit sphere from seeded starts, merged where the forms
///     vanish on the span.
///  2. Orders 3..order per candidate (a subspace is checked on sample directions):
///     q^(m) = -J^+ F_m + K z_m, the order-(m+1) condition is affine in z_m and solved by
///     least squares; when the minimum-norm earlier choices leave a residual, all z's are
///     solved jointly (damped Gauss-Newton) before a failure is declared. A failing subspace
///     is searched for directions that pass.
///     A single independent nonzero form B (d1 >= 3) is solved exactly by its eigenvalues:
///     definite -> rigid at order 2; semidefinite -> its kernel; indefinite of rank 2 -> two
///     hyperplanes; indefinite of rank >= 3 -> an irreducible curved cone of dimension
///     d1 - 1, whose sampled rulings are checked at the higher orders. Two or more
///     independent forms need the sphere search: refused for d1 > kMaxMobilitySearchDim.
///  3. Kind: Regular (one branch, all of ker J), Bifurcation (two or more), Shaky (dof < d1,
///     at most one branch), Cone (a curved cone, not a union of smooth branches: branches
///     empty, dof its dimension, the passing sampled lines in rulings).
/// Limits: passing every order up to `order` is a necessary condition (raise order to look
/// further); for d1 >= 3 and for failing subspaces the zero set comes from sampling and local
/// search, and a curved cone is reported as sampled lines with a note.
/// \param[in] q            n joint values, a closed configuration (f(q) = I within closure_tol).
/// \param[in] order        1..kMaxMobilityOrder.
/// \param[in] tol          relative tolerance of every decision: rank of J (singular values
///                         above tol * s_max), the order-2 forms (relative to max_ij |S_i||S_j|)
///                         and the residuals |P F_k| / max(|F_k|, c^k) (c = max(1, max |S_i|)).
/// \param[in] closure_tol  see checkLoopClosed.
/// \param[in] memory_limit refuse (std::invalid_argument) forms over this many bytes.
/// \throws std::invalid_argument for a wrong q, q not closing the loop, order or tol out of
///         range, a Jacobian that overflows, forms over memory_limit, or a search over
///         kMaxMobilitySearchDim dimensions.
/// \note allocates; deterministic (seeded starts).
template <typename S, typename Derived>
LocalMobilityTpl<S> localMobility(const LoopTpl<S>& loop,
                                  const Eigen::MatrixBase<Derived>& q_in,
                                  int order = 3,
                                  S tol = S(1e-8),
                                  S closure_tol = S(1e-9),
                                  std::size_t memory_limit = kDefaultMemoryLimit) {
  const ChainTpl<S>& chain = loop.chain();
  internal::checkConfiguration(chain, q_in);
  checkOrder(order, 1, kMaxMobilityOrder);
  internal::checkTolerance(tol);
  internal::checkTolerance(closure_tol, "closure_tol");
  const Eigen::Matrix<S, Eigen::Dynamic, 1> q = q_in;
  checkLoopClosed(loop, q, closure_tol);
  internal::checkMobilityFormMemory<S>(chain.dof(), memory_limit);

  std::vector<int> vars(std::size_t(chain.dof()));
  for (int k = 0; k < chain.dof(); ++k) vars[std::size_t(k)] = k;
  internal::LoopContext<S> ctx({internal::ConstraintLoop<S>{&chain, q, std::move(vars)}},
                               chain.dof(), order, tol);
  return internal::mobilityOf<S>(ctx, order, tol);
}

}  // namespace screwjet

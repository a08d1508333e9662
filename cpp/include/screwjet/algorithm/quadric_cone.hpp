// SPDX-License-Identifier: BSD-3-Clause
// The common zero set of quadratic forms on R^m (the order-2 loop constraints on ker J): exact
// for binary forms and a single form, by least squares on the unit sphere otherwise.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "screwjet/algorithm/mechanism_tools.hpp"
#include "screwjet/core/errors.hpp"

namespace screwjet::internal {

/// Union of subspaces from zero directions: spans are joined while isBranch(span) holds.
template <typename S, typename IsBranch>
std::vector<DenseMatrix<S>> mergeLines(
    const std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>>& lines, IsBranch&& isBranch) {
  std::vector<DenseMatrix<S>> spaces;
  for (const auto& x : lines) {
    bool contained = false;
    for (const auto& E : spaces) contained = contained || spanContains<S>(E, x);
    if (contained) continue;
    bool joined = false;
    for (auto& E : spaces) {
      DenseMatrix<S> both(E.rows(), E.cols() + 1);
      both << E, x;
      const DenseMatrix<S> cand = orthonormalize<S>(both);
      if (isBranch(cand)) {
        E = cand;
        joined = true;
        break;
      }
    }
    if (!joined) spaces.push_back(DenseMatrix<S>(x / x.norm()));
  }
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t i = 0; i < spaces.size() && !changed; ++i) {
      for (std::size_t j = i + 1; j < spaces.size(); ++j) {
        DenseMatrix<S> both(spaces[i].rows(), spaces[i].cols() + spaces[j].cols());
        both << spaces[i], spaces[j];
        const Eigen::JacobiSVD<DenseMatrix<S>> svd(orthonormalize<S>(both), Eigen::ComputeThinU);
        Eigen::Index r = 0;
        while (r < svd.singularValues().size() && svd.singularValues()(r) > S(1e-6)) ++r;
        const DenseMatrix<S> cand = svd.matrixU().leftCols(r);
        if (cand.cols() == both.cols() && isBranch(cand)) {
          spaces[i] = cand;
          spaces.erase(spaces.begin() + std::ptrdiff_t(j));
          changed = true;
          break;
        }
      }
    }
  }
  return spaces;
}

/// Unit vectors a in R^m with |fun(a)| <= threshold (fun is homogeneous: it is evaluated on
/// a / |a|), by Levenberg-Marquardt on (fun(a / |a|), |a|^2 - 1) from the m axes and n_starts
/// seeded random directions; distinct lines only, each with a canonical sign.
template <typename S, typename Fun>
std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>> sphereZeros(
    Fun&& fun, Eigen::Index m, Eigen::Index n_starts, S threshold, std::uint64_t seed) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  std::vector<Vec> found;
  const DenseMatrix<S> starts = unitStarts<S>(m, n_starts, seed);
  if (starts.rows() == 0) return found;
  const Eigen::Index p = Vec(fun(Vec(starts.row(0).transpose()))).size();
  auto f = [&](const Vec& a) {
    const S nrm = a.norm();
    Vec out = Vec::Constant(p + 1, std::numeric_limits<S>::quiet_NaN());
    if (nrm > S(0)) out << Vec(fun(Vec(a / nrm))), nrm * nrm - S(1);
    return out;
  };
  for (Eigen::Index s = 0; s < starts.rows(); ++s) {
    const Vec x = levenbergMarquardt<S>(f, Vec(starts.row(s).transpose()), int(100 * (m + 1)));
    if (!(x.norm() > S(0)) || !x.allFinite()) continue;
    const Vec a = x / x.norm();
    const S value = Vec(fun(a)).norm();
    if (!(value <= threshold)) continue;
    bool duplicate = false;
    for (const Vec& b : found) duplicate = duplicate || std::abs(a.dot(b)) > S(1) - S(1e-9);
    if (!duplicate) found.push_back(canonicalSignLargest<S>(a));
  }
  return found;
}

/// Common real root lines of binary quadratic forms a^T A_l a (each 2 x 2), as unit
/// 2-vectors; nullopt if all forms vanish identically.
template <typename S>
std::optional<std::vector<Eigen::Matrix<S, Eigen::Dynamic, 1>>> binaryRoots(
    const std::vector<DenseMatrix<S>>& A, S tol) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Eigen::Index L = Eigen::Index(A.size());
  if (L == 0) return std::nullopt;
  DenseMatrix<S> C(L, 3);  // on (a1^2, a1 a2, a2^2)
  for (Eigen::Index l = 0; l < L; ++l) {
    const DenseMatrix<S>& Al = A[std::size_t(l)];
    C(l, 0) = Al(0, 0);
    C(l, 1) = S(2) * Al(0, 1);
    C(l, 2) = Al(1, 1);
  }
  const Eigen::JacobiSVD<DenseMatrix<S>> svd(C, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  const S scale = s.size() ? s(0) : S(0);
  int r = 0;
  if (scale > tol) {
    while (r < s.size() && s(r) > tol) ++r;
  }
  if (r == 0) return std::nullopt;
  std::vector<Vec> candidates;
  if (r == 1) {
    const Eigen::Matrix<S, 3, 1> c = svd.matrixV().col(0) * s(0);
    Eigen::Matrix<S, 2, 2> M;
    M << c(0), c(1) / S(2), c(1) / S(2), c(2);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<S, 2, 2>> eig(M);
    const auto& lam = eig.eigenvalues();  // ascending
    const auto& V = eig.eigenvectors();
    const S big = std::max(std::abs(lam(0)), std::abs(lam(1)));
    if (std::abs(lam(0)) <= tol * big || std::abs(lam(1)) <= tol * big) {
      const int k = std::abs(lam(0)) < std::abs(lam(1)) ? 0 : 1;
      candidates.push_back(V.col(k));  // a double root line
    } else if (lam(0) < S(0) && S(0) < lam(1)) {
      for (const S sg : {S(1), S(-1)}) {
        candidates.push_back(V.col(0) * std::sqrt(lam(1)) + sg * V.col(1) * std::sqrt(-lam(0)));
      }
    }
  } else if (r == 2) {
    // (a1^2, a1 a2, a2^2) must be proportional to the null vector of C.
    const Eigen::Matrix<S, 3, 1> nv = svd.matrixV().col(2);
    Vec a(2);
    if (std::abs(nv(0)) >= std::abs(nv(2))) {
      a << nv(0), nv(1);
    } else {
      a << nv(1), nv(2);
    }
    candidates.push_back(a);
  }
  std::vector<Vec> out;
  for (const Vec& cand : candidates) {
    if (!(cand.norm() > S(0))) continue;
    const Vec a = canonicalSignLargest<S>(Vec(cand / cand.norm()));
    S worst = S(0);
    for (const auto& Al : A) worst = std::max(worst, std::abs(a.dot(Al * a)));
    if (worst <= tol * std::max(S(1), scale) * S(10)) out.push_back(a);
  }
  return out;
}

/// The one independent form of a set of symmetric m x m forms (their span has dimension 1,
/// singular values of the stacked forms above tol), or nullopt.
template <typename S>
std::optional<DenseMatrix<S>> singleForm(const std::vector<DenseMatrix<S>>& rel, S tol) {
  if (rel.empty()) return std::nullopt;
  const Eigen::Index m = rel[0].rows();
  DenseMatrix<S> M(m * m, Eigen::Index(rel.size()));
  for (std::size_t l = 0; l < rel.size(); ++l) {
    M.col(Eigen::Index(l)) =
        Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(rel[l].data(), m * m);
  }
  if (!M.allFinite())
    fail("forms: expected finite order-2 forms, got inf/NaN (an intermediate value overflowed)");
  const Eigen::JacobiSVD<DenseMatrix<S>> svd(M, Eigen::ComputeThinU);
  if (svd.info() != Eigen::Success) fail("forms: the SVD of the order-2 forms did not converge");
  const auto& s = svd.singularValues();
  if (!(s(0) > tol) || (s.size() > 1 && s(1) > tol)) return std::nullopt;
  DenseMatrix<S> B = Eigen::Map<const DenseMatrix<S>>(svd.matrixU().col(0).data(), m, m) * s(0);
  return DenseMatrix<S>((B + B.transpose()) / S(2));
}

/// The common zero set of quadratic forms on R^m as a union of subspaces.
template <typename S>
struct QuadricCone {
  std::vector<DenseMatrix<S>> spaces;  ///< m x d orthonormal bases
  int cone_dim = 0;                    ///< > 0: a curved cone of that dimension
  std::string note;
};

/// \brief The common zero set of the forms a^T A_l a on R^m (rel: relative entries): least
/// squares on the unit sphere from seeded starts, merged where every form vanishes on the span
/// (polarization). A second batch of starts that finds new lines reveals a curved cone, whose
/// dimension is m minus the rank of the gradients (A_l a)_l at its sample points.
template <typename S>
QuadricCone<S> quadricCone(const std::vector<DenseMatrix<S>>& rel, S tol) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  checkTolerance(tol);
  QuadricCone<S> out;
  if (rel.empty()) fail("forms: expected at least one quadratic form, got none");
  const Eigen::Index m = rel[0].rows();
  for (const auto& A : rel) {
    if (A.rows() != m || A.cols() != m) fail("forms: expected square matrices of one size");
    if (!A.allFinite()) fail("forms: contains NaN or inf");
  }
  if (m == 0) fail("forms: expected matrices of size at least 1, got 0 x 0");
  auto formsAt = [&](const Vec& a) {
    Vec v(Eigen::Index(rel.size()));
    for (std::size_t l = 0; l < rel.size(); ++l) v(Eigen::Index(l)) = a.dot(rel[l] * a);
    return v;
  };
  auto vanishesOn = [&](const DenseMatrix<S>& E) {
    S worst = S(0);
    for (const auto& A : rel)
      worst = std::max(worst, (E.transpose() * A * E).cwiseAbs().maxCoeff());
    return worst <= S(10) * tol;
  };
  std::vector<Vec> lines = sphereZeros<S>(formsAt, m, 8 * m + 8, S(10) * tol, 7);
  out.spaces = mergeLines<S>(lines, vanishesOn);
  const std::vector<Vec> more = sphereZeros<S>(formsAt, m, 8 * m + 8, S(10) * tol, 8);
  bool curved = false;
  for (const Vec& x : more) {
    bool contained = false;
    for (const auto& E : out.spaces) contained = contained || spanContains<S>(E, x);
    curved = curved || !contained;
  }
  if (curved) {
    for (const Vec& x : more) {
      bool duplicate = false;
      for (const Vec& y : lines) duplicate = duplicate || std::abs(x.dot(y)) > S(1) - S(1e-9);
      if (!duplicate) lines.push_back(x);
    }
    for (const Vec& a : lines) {
      DenseMatrix<S> G(Eigen::Index(rel.size()), m);
      for (std::size_t l = 0; l < rel.size(); ++l)
        G.row(Eigen::Index(l)) = (rel[l] * a).transpose();
      const Eigen::JacobiSVD<DenseMatrix<S>> svd(G);
      int rank = 0;
      for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
        rank += svd.singularValues()(k) > S(1e-6);
      out.cone_dim = std::max(out.cone_dim, int(m) - rank);
    }
    out.spaces = mergeLines<S>(lines, vanishesOn);
    out.note = concat(
        "d1 = ", m,
        ": the order-2 cone in ker J is not a finite union of subspaces (a curved cone of "
        "dimension ",
        out.cone_dim, "); the branches are ", out.spaces.size(),
        " sampled lines of it (least squares on the sphere) and dof is the cone's dimension");
    return out;
  }
  out.note =
      concat("d1 = ", m, ": order-2 zero set found by least squares on the sphere (", lines.size(),
             " zero directions, merged into ", out.spaces.size(), " subspaces)");
  return out;
}

}  // namespace screwjet::internal

namespace screwjet {

/// The common zero set of quadratic forms on R^m: subspaces, and the dimension of a curved cone.
template <typename S>
using QuadricConeTpl = internal::QuadricCone<S>;

/// \brief The common zero set of the forms a^T A_l a on R^m as a union of subspaces (the
/// order-2 step of localMobility, internal::quadricCone).
/// \param[in] forms  L >= 1 symmetric m x m matrices (relative entries), m >= 1, finite.
/// \param[in] tol    relative tolerance in (0, 1).
/// \throws std::invalid_argument for no forms, forms of different or zero size, NaN/inf, or tol
///         outside (0, 1). \note allocates; polls for cancellation.
template <typename S>
QuadricConeTpl<S> computeQuadricCone(
    const std::vector<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& forms, S tol) {
  return internal::quadricCone<S>(forms, tol);
}

}  // namespace screwjet

// SPDX-License-Identifier: BSD-3-Clause
// Small dense tools shared by the mechanism analyses (MATH.md §7.2-7.4): rank splits by SVD,
// the order-2 forms of the loop and singularity constraints, canonical bases, a deterministic
// random source and a damped Gauss-Newton (Levenberg-Marquardt) least-squares solver.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "screwjet/core/cancel.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"

namespace screwjet::internal {

/// Dynamic dense matrix of the small problems (a few rows and columns).
template <typename S>
using DenseMatrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

/// \brief Writes loop l's joint screws into its rows 6l..6l+5 of a stacked constraint
/// Jacobian: screws.col(k) goes to column cols[k] (skipped when cols[k] < 0, a locked joint).
/// The one place the block layout of the stacked constraints is written (MATH.md §9).
/// \note no heap allocation.
template <typename S>
void placeLoopColumns(Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& J,
                      Eigen::Index l,
                      const Matrix6X<S>& screws,
                      const std::vector<int>& cols) {
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (cols[k] >= 0) J.template block<6, 1>(6 * l, cols[k]) = screws.col(Eigen::Index(k));
  }
}

/// The SVD split of M (rows x cols): rank (singular values above tol * s_max), orthonormal
/// bases of the image (rows x r), of its orthogonal complement (rows x rows - r) and of the
/// kernel (cols x cols - r).
template <typename S>
struct SvdSplit {
  int rank = 0;
  DenseMatrix<S> image, complement, kernel;
  Eigen::Matrix<S, Eigen::Dynamic, 1> singular_values;
  DenseMatrix<S> u, v;  // the full factors
};

template <typename S>
SvdSplit<S> svdSplit(const DenseMatrix<S>& M, S tol) {
  SvdSplit<S> out;
  const Eigen::Index rows = M.rows(), cols = M.cols();
  if (rows == 0 || cols == 0) {
    out.image.resize(rows, 0);
    out.complement = DenseMatrix<S>::Identity(rows, rows);
    out.kernel = DenseMatrix<S>::Identity(cols, cols);
    out.u = out.complement;
    out.v = out.kernel;
    out.singular_values.resize(0);
    return out;
  }
  if (!M.allFinite())
    fail("svd: expected a finite matrix, got inf/NaN entries (an intermediate value overflowed)");
  const Eigen::JacobiSVD<DenseMatrix<S>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.info() != Eigen::Success)
    fail("svd: did not converge (expected a finite, well-scaled matrix)");
  const auto& s = svd.singularValues();
  int r = 0;
  if (s(0) > S(0)) {
    while (r < s.size() && s(r) > tol * s(0)) ++r;
  }
  out.rank = r;
  out.u = svd.matrixU();
  out.v = svd.matrixV();
  out.singular_values = s;
  out.image = out.u.leftCols(r);
  out.complement = out.u.rightCols(rows - r);
  out.kernel = out.v.rightCols(cols - r);
  return out;
}

/// Minimum-norm least-squares solution of A x = b (singular values below
/// eps * max(rows, cols) * s_max count as zero, as numpy's lstsq).
template <typename S>
Eigen::Matrix<S, Eigen::Dynamic, 1> leastSquares(const DenseMatrix<S>& A,
                                                 const Eigen::Matrix<S, Eigen::Dynamic, 1>& b) {
  if (A.rows() == 0 || A.cols() == 0) return Eigen::Matrix<S, Eigen::Dynamic, 1>::Zero(A.cols());
  if (!A.allFinite() || !b.allFinite()) {
    fail(
        "least squares: expected finite A and b, got inf/NaN entries (an intermediate value "
        "overflowed)");
  }
  Eigen::JacobiSVD<DenseMatrix<S>> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  if (svd.info() != Eigen::Success) fail("least squares: the SVD did not converge");
  svd.setThreshold(std::numeric_limits<S>::epsilon() * S(std::max(A.rows(), A.cols())));
  return svd.solve(b);
}

/// Moore-Penrose pseudo-inverse keeping singular values above tol * s_max.
template <typename S>
DenseMatrix<S> pseudoInverse(const DenseMatrix<S>& M, S tol) {
  DenseMatrix<S> out = DenseMatrix<S>::Zero(M.cols(), M.rows());
  if (M.size() == 0) return out;
  if (!M.allFinite())
    fail(
        "pseudo-inverse: expected a finite matrix, got inf/NaN entries (an intermediate value "
        "overflowed)");
  const Eigen::JacobiSVD<DenseMatrix<S>> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  if (svd.info() != Eigen::Success) fail("pseudo-inverse: the SVD did not converge");
  const auto& s = svd.singularValues();
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    if (s(k) > tol * s(0) && s(k) > S(0)) {
      out.noalias() += svd.matrixV().col(k) * (svd.matrixU().col(k).transpose() / s(k));
    }
  }
  return out;
}

/// The pseudo-inverse V_r S_r^-1 U_r^T from a split's factors (its rank r counts the singular
/// values above tol * s_max): pseudoInverse(M, tol) without a second SVD of M.
template <typename S>
DenseMatrix<S> pseudoInverseOf(const SvdSplit<S>& split) {
  const Eigen::Index r = split.rank;
  DenseMatrix<S> out = DenseMatrix<S>::Zero(split.v.rows(), split.u.rows());
  if (r == 0) return out;
  out.noalias() = split.v.leftCols(r)
                  * (split.singular_values.head(r).cwiseInverse().asDiagonal()
                     * split.u.leftCols(r).transpose());
  return out;
}

/// Orthonormal basis of the column span of E (n x m, full column rank): the thin Q of a QR.
template <typename S>
DenseMatrix<S> orthonormalize(const DenseMatrix<S>& E) {
  if (E.cols() == 0) return DenseMatrix<S>(E.rows(), 0);
  const Eigen::HouseholderQR<DenseMatrix<S>> qr(E);
  return qr.householderQ() * DenseMatrix<S>::Identity(E.rows(), E.cols());
}

/// x with its largest-magnitude component made positive. Components within a relative 1e-9
/// of the largest count as tied and the first of them decides, so that rounding noise cannot
/// flip the sign of, e.g., (1, -1, 0) / sqrt(2).
template <typename S, typename Derived>
Eigen::Matrix<S, Derived::RowsAtCompileTime, 1> canonicalSignLargest(
    const Eigen::MatrixBase<Derived>& x) {
  Eigen::Matrix<S, Derived::RowsAtCompileTime, 1> out = x;
  if (out.size() == 0) return out;
  const S largest = out.cwiseAbs().maxCoeff();
  Eigen::Index k = 0;
  while (k + 1 < out.size() && std::abs(out(k)) < largest * (S(1) - S(1e-9))) ++k;
  if (out(k) < S(0)) out = -out;
  return out;
}

/// A deterministic orthonormal basis of span(E): a line gets a canonical sign; a larger
/// subspace is rebuilt from the columns of its projector, largest first, by Gram-Schmidt, so
/// the result does not depend on the basis E it came in.
template <typename S>
DenseMatrix<S> canonicalBasis(const DenseMatrix<S>& E) {
  const Eigen::Index n = E.rows(), m = E.cols();
  if (m == 0) return DenseMatrix<S>(n, 0);
  const DenseMatrix<S> Q = orthonormalize<S>(E);
  if (m == 1) return canonicalSignLargest<S>(Q.col(0));
  const DenseMatrix<S> P = Q * Q.transpose();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return P.col(a).norm() > P.col(b).norm();
  });
  DenseMatrix<S> B(n, m);
  Eigen::Index filled = 0;
  for (const Eigen::Index j : order) {
    Eigen::Matrix<S, Eigen::Dynamic, 1> c = P.col(j);
    if (filled > 0) c -= B.leftCols(filled) * (B.leftCols(filled).transpose() * c);
    const S nc = c.norm();
    if (nc > S(1e-8)) B.col(filled++) = canonicalSignLargest<S>(c / nc);
    if (filled == m) break;
  }
  // A projector of rank m always yields m directions; keep Q if rounding ever says otherwise.
  return filled == m ? B : Q;
}

/// Whether x lies in span(E) (E orthonormal): |x - E E^T x| <= tol |x|.
template <typename S>
bool spanContains(const DenseMatrix<S>& E,
                  const Eigen::Matrix<S, Eigen::Dynamic, 1>& x,
                  S tol = S(1e-6)) {
  return (x - E * (E.transpose() * x)).norm() <= tol * x.norm();
}

/// \brief Adds one loop's part of the order-2 forms: with the loop's spatial screws S_k in
/// traversal order (6 x m), vars[k] the variable of traversal joint k (-1: a joint held
/// still) and U_rows the loop's rows of the directions u_l (6 x c), forms[l](a, b) and
/// forms[l](b, a) gain u_l^T [S_j, S_i] / 2 for j < i, a = vars[j], b = vars[i]
/// (MATH.md §7.2, §9: F_2 sums the brackets of each loop in its traversal order).
template <typename S>
void addSecondOrderForms(const Matrix6X<S>& screws,
                         const std::vector<int>& vars,
                         const DenseMatrix<S>& U_rows,
                         std::vector<DenseMatrix<S>>& forms) {
  const Eigen::Index m = screws.cols(), c = U_rows.cols();
  for (Eigen::Index i = 0; i < m; ++i) {
    const int b = vars[std::size_t(i)];
    if (b < 0) continue;
    for (Eigen::Index j = 0; j < i; ++j) {
      const int a = vars[std::size_t(j)];
      if (a < 0) continue;
      const Vector6<S> br = lieBracket(screws.col(j), screws.col(i));
      for (Eigen::Index l = 0; l < c; ++l) {
        const S half = S(0.5) * U_rows.col(l).dot(br);
        forms[std::size_t(l)](a, b) += half;
        forms[std::size_t(l)](b, a) += half;
      }
    }
  }
}

/// \brief The symmetric n x n matrices A_l with x^T A_l x = u_l^T F_2(x),
/// F_2(x) = sum_{j<i} [S_j, S_i] x_j x_i (MATH.md §6, §7.2): A_l(j, i) = A_l(i, j) =
/// u_l^T [S_j, S_i] / 2 for j < i, zero diagonal. U (6 x c) holds the directions u_l.
template <typename S>
std::vector<DenseMatrix<S>> secondOrderForms(const Matrix6X<S>& screws, const DenseMatrix<S>& U) {
  const Eigen::Index n = screws.cols(), c = U.cols();
  std::vector<DenseMatrix<S>> forms(std::size_t(c), DenseMatrix<S>::Zero(n, n));
  std::vector<int> vars(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) vars[std::size_t(i)] = int(i);
  addSecondOrderForms<S>(screws, vars, U, forms);
  return forms;
}

/// max_ij |S_i| |S_j|: the size of the brackets [S_i, S_j], the scale of the order-2 forms.
template <typename S>
S bracketScale(const Matrix6X<S>& screws) {
  S m = S(0);
  for (Eigen::Index i = 0; i < screws.cols(); ++i) m = std::max(m, screws.col(i).norm());
  return m * m;
}

/// A deterministic, platform-independent random source (SplitMix64, Box-Muller normals):
/// the starts of the searches must not depend on the standard library's distributions.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in (0, 1).
  double uniform() { return (double(next() >> 11) + 0.5) * 0x1.0p-53; }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double t = 2.0 * 3.14159265358979323846 * uniform();
    spare_ = r * std::sin(t);
    has_spare_ = true;
    return r * std::cos(t);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Rows: the m unit axes, then `extra` directions with standard normal entries (seeded),
/// each of unit length.
template <typename S>
DenseMatrix<S> unitStarts(Eigen::Index m,
                          Eigen::Index extra,
                          std::uint64_t seed,
                          bool with_sum = false) {
  const Eigen::Index sum_row = with_sum ? 1 : 0;
  DenseMatrix<S> A(m + sum_row + extra, m);
  A.topRows(m).setIdentity();
  if (with_sum) A.row(m).setOnes();
  Random rng(seed);
  for (Eigen::Index r = m + sum_row; r < A.rows(); ++r)
    for (Eigen::Index j = 0; j < m; ++j) A(r, j) = S(rng.normal());
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    const S nr = A.row(r).norm();
    if (nr > S(0)) A.row(r) /= nr;
  }
  return A;
}

/// K^T A K (A n x n, K n x d) by column blocks, polling for cancellation between them: on a
/// chain of thousands of joints it is seconds of matrix products that nothing could interrupt.
template <typename S>
DenseMatrix<S> congruencePolled(const DenseMatrix<S>& A, const DenseMatrix<S>& K) {
  const Eigen::Index n = A.rows(), d = K.cols();
  // Blocks of about 2^26 multiply-adds (~10 ms), at least 64 columns for the products' speed.
  constexpr Eigen::Index kBlockWork = Eigen::Index(1) << 26;
  if (n * (n + d) * d <= kBlockWork) return DenseMatrix<S>(K.transpose() * A * K);
  const Eigen::Index width =
      std::max<Eigen::Index>(64, kBlockWork / std::max<Eigen::Index>(1, n * (n + d)));
  DenseMatrix<S> out(d, d);
  for (Eigen::Index at = 0; at < d; at += width) {
    pollCancel();
    const Eigen::Index w = std::min(width, d - at);
    const DenseMatrix<S> AK = A * K.middleCols(at, w);
    out.middleCols(at, w).noalias() = K.transpose() * AK;
  }
  return out;
}

/// \brief Levenberg-Marquardt on the sum of squares of residual(x) (a vector function),
/// from x0, with a central finite-difference Jacobian; returns the best x found. Stops when
/// the residual vanishes, the step or the gradient falls below the rounding level, the
/// damping explodes, or after max_iterations accepted-or-rejected steps. Non-finite
/// residuals count as a failed step.
template <typename S, typename Fun>
Eigen::Matrix<S, Eigen::Dynamic, 1> levenbergMarquardt(Fun&& residual,
                                                       Eigen::Matrix<S, Eigen::Dynamic, 1> x,
                                                       int max_iterations) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Eigen::Index m = x.size();
  if (m == 0) return x;
  const S eps = std::numeric_limits<S>::epsilon();
  const S h0 = std::cbrt(eps);
  Vec r = residual(x);
  if (!r.allFinite() || r.size() == 0) return x;
  auto jacobian = [&](const Vec& at) {
    DenseMatrix<S> Jm(r.size(), m);
    Vec xp = at;
    for (Eigen::Index j = 0; j < m; ++j) {
      const S h = h0 * std::max(S(1), std::abs(at(j)));
      xp(j) = at(j) + h;
      const Vec rp = residual(xp);
      xp(j) = at(j) - h;
      const Vec rm = residual(xp);
      xp(j) = at(j);
      Jm.col(j) = (rp - rm) / (S(2) * h);
    }
    return Jm;
  };
  DenseMatrix<S> Jm = jacobian(x);
  if (!Jm.allFinite()) return x;
  DenseMatrix<S> A = Jm.transpose() * Jm;
  Vec g = Jm.transpose() * r;
  S mu = S(1e-3) * std::max(A.diagonal().maxCoeff(), S(1e-300));
  S nu = S(2);
  S cost = r.squaredNorm();
  for (int it = 0; it < max_iterations; ++it) {
    pollCancel();  // a search runs many of these (core/cancel.hpp)
    if (cost == S(0) || g.template lpNorm<Eigen::Infinity>() <= eps * eps) break;
    DenseMatrix<S> Ad = A;
    Ad.diagonal().array() += mu;
    const Vec step = Ad.ldlt().solve(-g);
    if (!step.allFinite() || step.norm() <= eps * (x.norm() + eps)) break;
    const Vec xn = x + step;
    const Vec rn = residual(xn);
    const S cost_n = rn.allFinite() ? rn.squaredNorm() : std::numeric_limits<S>::infinity();
    const S predicted = step.dot(mu * step - g);
    const S rho = predicted > S(0) ? (cost - cost_n) / predicted : S(-1);
    if (rho > S(0) && cost_n < cost) {
      x = xn;
      r = rn;
      cost = cost_n;
      Jm = jacobian(x);
      if (!Jm.allFinite()) break;
      A.noalias() = Jm.transpose() * Jm;
      g.noalias() = Jm.transpose() * r;
      const S t = S(2) * rho - S(1);
      mu *= std::max(S(1) / S(3), S(1) - t * t * t);
      nu = S(2);
    } else {
      mu *= nu;
      nu *= S(2);
      if (!(mu < S(1e300))) break;
    }
  }
  return x;
}

}  // namespace screwjet::internal

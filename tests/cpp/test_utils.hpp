// SPDX-License-Identifier: BSD-3-Clause
// Shared test helpers: EXPECT_MATRIX_NEAR, seeded random chains, finite differences, and an
// independent reference for the joint screws and their derivatives of any order.
//
// The reference never calls screwjet's algorithms: it starts from the factory's own inputs
// (Y_r, A_r, home), uses Eigen's matrix exponential (unsupported/MatrixFunctions, not
// screwjet::expScrew), writes every joint screw as a product of 4x4 factors that each depend
// on one joint variable, and distributes the derivative indices over the factors by the
// Leibniz rule (d^k exp(hat(Y) q)/dq^k = hat(Y)^k exp(hat(Y) q)). No brackets and no recursion
// on the order, so agreement with the nested-bracket recursion is real evidence (STYLE-GUIDE
// §10, the same idea as tests/python/reference.py).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <random>
#include <screwjet/screwjet.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

namespace screwjet_test {

using screwjet::Frame;
using screwjet::JointType;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

inline constexpr Frame kFrames[] = {Frame::Spatial, Frame::Body, Frame::Hybrid};

// ---------------------------------------------------------------------------------------------
// Matrix comparison
// ---------------------------------------------------------------------------------------------

/// \brief gtest predicate-formatter: every entry of a and b differs by at most tol (absolute).
/// A NaN anywhere fails. The message names the worst entry and, for small matrices, prints
/// both operands and their difference.
template <typename DA, typename DB>
::testing::AssertionResult matrixNear(const char* a_expr,
                                      const char* b_expr,
                                      const char* tol_expr,
                                      const Eigen::MatrixBase<DA>& a_in,
                                      const Eigen::MatrixBase<DB>& b_in,
                                      double tol) {
  const Eigen::MatrixXd a = a_in.template cast<double>();
  const Eigen::MatrixXd b = b_in.template cast<double>();
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << a_expr << " is " << a.rows() << "x" << a.cols() << " but " << b_expr << " is "
           << b.rows() << "x" << b.cols();
  }
  double worst = -1;
  Eigen::Index wr = 0, wc = 0, bad = 0;
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      double d = std::abs(a(r, c) - b(r, c));
      if (std::isnan(d)) d = std::numeric_limits<double>::infinity();
      if (!(d <= tol)) ++bad;
      if (d > worst) {
        worst = d;
        wr = r;
        wc = c;
      }
    }
  }
  if (bad == 0) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << a_expr << " and " << b_expr << " differ by up to " << worst << " at (" << wr << ", " << wc
     << "): " << a(wr, wc) << " vs " << b(wr, wc) << "; " << bad << " of " << a.size()
     << " entries exceed " << tol_expr << " = " << std::setprecision(6) << tol;
  if (a.size() <= 48) {
    const Eigen::IOFormat fmt(6, 0, ", ", "\n", "  [", "]");
    os << "\n"
       << a_expr << " =\n"
       << a.format(fmt) << "\n"
       << b_expr << " =\n"
       << b.format(fmt) << "\ndifference =\n"
       << (a - b).format(fmt);
  }
  return ::testing::AssertionFailure() << os.str();
}

#define EXPECT_MATRIX_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::screwjet_test::matrixNear, a, b, tol)
#define ASSERT_MATRIX_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::screwjet_test::matrixNear, a, b, tol)

/// \brief Tolerance rtol relative to the size of the reference (at least rtol).
template <typename Derived>
double relTol(const Eigen::MatrixBase<Derived>& reference, double rtol) {
  const double scale = reference.size() == 0 ? 0.0 : double(reference.cwiseAbs().maxCoeff());
  return rtol * std::max(1.0, scale);
}

/// \brief A std::vector (dense tensor) as an Eigen column, for EXPECT_MATRIX_NEAR.
template <typename S>
Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>> asColumn(const std::vector<S>& v) {
  return Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(v.data(), Eigen::Index(v.size()));
}

/// \brief Runs f, expects std::invalid_argument whose message contains `needle`.
template <typename F>
::testing::AssertionResult throwsInvalidArgument(F&& f, const std::string& needle) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.find(needle) == std::string::npos) {
      return ::testing::AssertionFailure() << "std::invalid_argument thrown, but its message \""
                                           << what << "\" does not contain \"" << needle << "\"";
    }
    if (what.empty()) return ::testing::AssertionFailure() << "empty message";
    return ::testing::AssertionSuccess() << "threw \"" << what << "\"";
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw (expected \"" << needle << "\")";
}

#define EXPECT_INVALID_ARGUMENT(statement, needle) \
  EXPECT_TRUE(::screwjet_test::throwsInvalidArgument([&] { statement; }, needle))

// ---------------------------------------------------------------------------------------------
// Reference se(3) primitives, written out independently of screwjet/core/se3.hpp
// ---------------------------------------------------------------------------------------------

inline Mat3 skewRef(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

inline Mat4 hatRef(const Vec6& X) {
  Mat4 m = Mat4::Zero();
  m.topLeftCorner<3, 3>() = skewRef(X.head<3>());
  m.topRightCorner<3, 1>() = X.tail<3>();
  return m;
}

inline Vec6 veeRef(const Mat4& m) {
  Vec6 X;
  X << m(2, 1), m(0, 2), m(1, 0), m(0, 3), m(1, 3), m(2, 3);
  return X;
}

/// [X, Y] as the matrix commutator hat(X) hat(Y) - hat(Y) hat(X) (MATH.md §1).
inline Vec6 bracketRef(const Vec6& X, const Vec6& Y) {
  return veeRef(hatRef(X) * hatRef(Y) - hatRef(Y) * hatRef(X));
}

/// exp(hat(X) t) by Eigen's Pade matrix exponential.
inline Mat4 expRef(const Vec6& X, double t) {
  const Mat4 A = hatRef(X) * t;
  return A.exp();
}

/// Ad(C) from a 4x4 pose, [[R, 0], [skew(p) R, R]].
inline Mat6 adjointRef(const Mat4& C) {
  Mat6 m = Mat6::Zero();
  const Mat3 R = C.topLeftCorner<3, 3>();
  m.topLeftCorner<3, 3>() = R;
  m.bottomRightCorner<3, 3>() = R;
  m.bottomLeftCorner<3, 3>() = skewRef(C.topRightCorner<3, 1>()) * R;
  return m;
}

/// The rigid inverse of a 4x4 pose.
inline Mat4 rigidInverse(const Mat4& C) {
  Mat4 m = Mat4::Identity();
  const Mat3 Rt = C.topLeftCorner<3, 3>().transpose();
  m.topLeftCorner<3, 3>() = Rt;
  m.topRightCorner<3, 1>() = -Rt * C.topRightCorner<3, 1>();
  return m;
}

// ---------------------------------------------------------------------------------------------
// Seeded random chains
// ---------------------------------------------------------------------------------------------

enum class JointMix { Mixed, Revolute, Prismatic };

/// The spatial description a test chain is built from, kept so references can use the
/// inputs rather than the Chain's own conversions.
template <typename S = double>
struct ChainSpec {
  screwjet::Matrix6X<S> screws;                  ///< Y_r (6 x n)
  screwjet::Matrix4<S> home;                     ///< tip pose at q = 0
  std::vector<screwjet::Matrix4<S>> body_poses;  ///< A_r
  std::vector<JointType> kinds;
  std::vector<S> pitches;
  int dof() const { return int(screws.cols()); }
};

/// \brief A random rigid transformation (uniform rotation from a normalised Gaussian
/// quaternion, translation uniform in [-scale, scale]^3).
template <typename S = double>
screwjet::Matrix4<S> randomPose(std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-scale, scale);
  Eigen::Quaternion<S> quat(S(gauss(rng)), S(gauss(rng)), S(gauss(rng)), S(gauss(rng)));
  quat.normalize();
  screwjet::Matrix4<S> m = screwjet::Matrix4<S>::Identity();
  m.template topLeftCorner<3, 3>() = quat.toRotationMatrix();
  for (int k = 0; k < 3; ++k) m(k, 3) = S(uni(rng));
  return m;
}

/// \brief A random unit 3-vector.
template <typename S = double>
screwjet::Vector3<S> randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  screwjet::Vector3<S> w(S(gauss(rng)), S(gauss(rng)), S(gauss(rng)));
  return w / w.norm();
}

/// \brief Seeded random chain of n joints: revolute / prismatic / helical axes through random
/// points in [-1, 1]^3 (helical pitch +-[0.1, 0.5]), random rigid body poses A_r and home.
/// With JointMix::Mixed and n >= 3 all three kinds occur.
template <typename S = double>
ChainSpec<S> randomChainSpec(int n, unsigned seed, JointMix mix = JointMix::Mixed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> pitch(0.1, 0.5);
  ChainSpec<S> spec;
  spec.screws.resize(6, n);
  spec.kinds.resize(std::size_t(n));
  spec.pitches.assign(std::size_t(n), S(0));
  for (int r = 0; r < n; ++r) {
    switch (mix) {
      case JointMix::Mixed: {
        static constexpr JointType cycle[] = {JointType::Revolute, JointType::Helical,
                                              JointType::Prismatic, JointType::Revolute};
        spec.kinds[std::size_t(r)] = cycle[r % 4];
        break;
      }
      case JointMix::Revolute:
        spec.kinds[std::size_t(r)] = JointType::Revolute;
        break;
      case JointMix::Prismatic:
        spec.kinds[std::size_t(r)] = JointType::Prismatic;
        break;
    }
  }
  if (mix == JointMix::Mixed) std::shuffle(spec.kinds.begin(), spec.kinds.end(), rng);
  for (int r = 0; r < n; ++r) {
    const screwjet::Vector3<S> w = randomUnit<S>(rng);
    const screwjet::Vector3<S> point(S(uni(rng)), S(uni(rng)), S(uni(rng)));
    // (head/tail assignments rather than `col << w, v`: GCC 12 reports a false
    // -Warray-bounds on the comma initializer of float 3-vectors into a column)
    auto col = spec.screws.col(r);
    switch (spec.kinds[std::size_t(r)]) {
      case JointType::Revolute:
        col.template head<3>() = w;
        col.template tail<3>() = point.cross(w);
        break;
      case JointType::Prismatic:
        col.template head<3>().setZero();
        col.template tail<3>() = w;
        break;
      case JointType::Helical: {
        const S h = S((uni(rng) < 0 ? -1.0 : 1.0) * pitch(rng));
        col.template head<3>() = w;
        col.template tail<3>() = point.cross(w) + h * w;
        spec.pitches[std::size_t(r)] = h;
        break;
      }
    }
  }
  for (int r = 0; r < n; ++r) spec.body_poses.push_back(randomPose<S>(rng));
  spec.home = randomPose<S>(rng);
  return spec;
}

/// \brief The Chain of a spec (fromSpatial with the spec's body poses and kinds).
template <typename S>
screwjet::ChainTpl<S> makeChain(const ChainSpec<S>& spec) {
  return screwjet::ChainTpl<S>::fromSpatial(spec.screws, spec.home, spec.body_poses, spec.kinds);
}

/// \brief A spec cast to another scalar type (screws recomputed are not needed: the cast of a
/// unit axis is unit to the target precision).
template <typename S>
ChainSpec<S> castSpec(const ChainSpec<double>& d) {
  ChainSpec<S> s;
  s.screws = d.screws.template cast<S>();
  s.home = d.home.template cast<S>();
  for (const auto& A : d.body_poses) s.body_poses.push_back(A.template cast<S>());
  s.kinds = d.kinds;
  for (double h : d.pitches) s.pitches.push_back(S(h));
  return s;
}

/// \brief Seeded joint values, uniform in [-range, range].
inline Eigen::VectorXd randomConfiguration(int n, unsigned seed, double range = 1.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-range, range);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q(i) = uni(rng);
  return q;
}

// ---------------------------------------------------------------------------------------------
// Finite differences
// ---------------------------------------------------------------------------------------------

/// \brief Fourth-order central difference of f along q_j:
/// (-f(q + 2h e_j) + 8 f(q + h e_j) - 8 f(q - h e_j) + f(q - 2h e_j)) / (12 h).
/// Truncation error h^4/30 |f^(5)|, rounding about eps |f| / h.
template <typename F>
Eigen::MatrixXd centralDifference(F&& f, const Eigen::VectorXd& q, int j, double h = 1e-3) {
  auto at = [&](double t) {
    Eigen::VectorXd x = q;
    x(j) += t;
    return Eigen::MatrixXd(f(x));
  };
  return (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
}

/// \brief The joint screws of the target frame (6 x n) at q, from screwjet.
inline Eigen::MatrixXd libraryJointScrews(const screwjet::Chain& chain,
                                          const Eigen::VectorXd& q,
                                          Frame frame,
                                          int body = -1) {
  return screwjet::jointScrews(chain, q, frame, body);
}

/// \brief screwjet's dense order-v tensor (6, n, n..n) flattened in C order; v = 0 gives the
/// joint screws (6, n) in C order.
inline std::vector<double> libraryDense(
    const screwjet::Chain& chain, const Eigen::VectorXd& q, Frame frame, int v, int body = -1) {
  const int n = chain.dof();
  if (v == 0) {
    const Eigen::MatrixXd J = libraryJointScrews(chain, q, frame, body);
    std::vector<double> out(std::size_t(6 * n));
    for (int k = 0; k < 6; ++k)
      for (int i = 0; i < n; ++i) out[std::size_t(k * n + i)] = J(k, i);
    return out;
  }
  screwjet::Data data(chain, v, frame, body);
  screwjet::computeScrewDerivatives(chain, data, q, v);
  return screwjet::denseScrewDerivative(data, v);
}

/// \brief d/dq_j of the order-(v-1) dense tensor (fourth-order central difference), shape of
/// the order-(v-1) tensor.
inline std::vector<double> finiteDifferenceDense(const screwjet::Chain& chain,
                                                 const Eigen::VectorXd& q,
                                                 Frame frame,
                                                 int v,
                                                 int j,
                                                 int body = -1,
                                                 double h = 1e-3) {
  const Eigen::MatrixXd d = centralDifference(
      [&](const Eigen::VectorXd& x) {
        const std::vector<double> t = libraryDense(chain, x, frame, v - 1, body);
        return Eigen::MatrixXd(asColumn(t));
      },
      q, j, h);
  return std::vector<double>(d.data(), d.data() + d.size());
}

// ---------------------------------------------------------------------------------------------
// Multisets
// ---------------------------------------------------------------------------------------------

/// \brief All sorted multisets of size v with values in [lo, hi], in lexicographic order
/// (generated here, independently of screwjet's enumerations).
inline std::vector<std::vector<int>> allMultisets(int v, int lo, int hi) {
  std::vector<std::vector<int>> out;
  if (v == 0) {
    out.emplace_back();
    return out;
  }
  if (hi < lo) return out;
  std::vector<int> b(std::size_t(v), lo);
  std::function<void(int, int)> rec = [&](int k, int from) {
    if (k == v) {
      out.push_back(b);
      return;
    }
    for (int x = from; x <= hi; ++x) {
      b[std::size_t(k)] = x;
      rec(k + 1, x);
    }
  };
  rec(0, lo);
  return out;
}

/// \brief Colex comparison of two sorted multisets of equal size: the largest index first.
inline bool colexLess(const std::vector<int>& a, const std::vector<int>& b) {
  return std::lexicographical_compare(a.rbegin(), a.rend(), b.rbegin(), b.rend());
}

/// \brief The canonical order of the multisets b within one column i (core/multiset.hpp): the
/// order each recursion produces, lexicographic for the spatial frame (the smallest index is
/// prepended), colexicographic for the body and hybrid frames (the largest index is appended).
inline bool canonicalLess(Frame frame, const std::vector<int>& a, const std::vector<int>& b) {
  if (frame == Frame::Spatial)
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
  return colexLess(a, b);
}

/// \brief Whether the entry (i; b) is structurally present in a frame for `active` joints:
/// spatial b_v < i, body b_1 > i, hybrid always (all indices < active, i < active).
inline bool inPattern(Frame frame, int active, int i, const std::vector<int>& b) {
  if (i >= active) return false;
  for (int x : b)
    if (x >= active) return false;
  if (b.empty()) return true;
  switch (frame) {
    case Frame::Spatial:
      return b.back() < i;
    case Frame::Body:
      return b.front() > i;
    case Frame::Hybrid:
      return true;
  }
  return false;
}

/// \brief Column lookup (i, b) -> column of a derivativeIndex table.
class IndexLookup {
 public:
  explicit IndexLookup(const screwjet::DerivativeIndex& index) {
    for (Eigen::Index c = 0; c < index.rows(); ++c) {
      std::vector<int> key(std::size_t(index.cols()));
      for (Eigen::Index k = 0; k < index.cols(); ++k) key[std::size_t(k)] = int(index(c, k));
      map_[key] = c;
    }
  }
  /// The column of (i; b), or -1 when absent.
  Eigen::Index find(int i, const std::vector<int>& b) const {
    std::vector<int> key{i};
    key.insert(key.end(), b.begin(), b.end());
    const auto it = map_.find(key);
    return it == map_.end() ? -1 : it->second;
  }

 private:
  std::map<std::vector<int>, Eigen::Index> map_;
};

// ---------------------------------------------------------------------------------------------
// Independent reference (Leibniz rule over products of matrix exponentials)
// ---------------------------------------------------------------------------------------------

/// \brief Joint screws of a ChainSpec and their partial derivatives of any order at one q.
class Reference {
 public:
  /// \param body  target body: -1 for the tip, else 0..n-1.
  Reference(const ChainSpec<double>& spec, const Eigen::VectorXd& q, int body = -1)
      : n_(spec.dof()), r_(body < 0 ? spec.dof() - 1 : body) {
    M_ = body < 0 ? spec.home : spec.body_poses[std::size_t(body)];
    for (int j = 0; j < n_; ++j) {
      const Vec6 Y = spec.screws.col(j);
      Y_.push_back(Y);
      hatY_.push_back(hatRef(Y));
      Epos_.push_back(expRef(Y, q(j)));
      Eneg_.push_back(expRef(Y, -q(j)));
    }
  }

  int dof() const { return n_; }
  /// Number of joints that move the target (r + 1).
  int active() const { return r_ + 1; }

  /// Target pose F = E_0 ... E_r M.
  Mat4 targetPose() const {
    Mat4 F = Mat4::Identity();
    for (int j = 0; j <= r_; ++j) F = F * Epos_[std::size_t(j)];
    return F * M_;
  }

  /// \brief d^v X_i / dq_a1..dq_av in `frame` for any multiset a (order irrelevant); a empty
  /// gives the joint screw itself.
  Vec6 derivative(Frame frame, int i, const std::vector<int>& a) const {
    switch (frame) {
      case Frame::Spatial:
        // hat(S_i) = E_0..E_{i-1} hat(Y_i) E_{i-1}^-1..E_0^-1  (S_i is the same for every target)
        return veeRef(productDerivative(spatialFactors(i), a));
      case Frame::Body: {
        if (i > r_) return Vec6::Zero();
        // hat(J_i) = F^-1 hat(S_i) F = M^-1 E_r^-1..E_i^-1 hat(Y_i) E_i..E_r M
        std::vector<Factor> fs;
        fs.push_back(constFactor(rigidInverse(M_)));
        for (int j = r_; j >= i; --j) fs.push_back(expFactor(j, -1));
        fs.push_back(constFactor(hatY_[std::size_t(i)]));
        for (int j = i; j <= r_; ++j) fs.push_back(expFactor(j, +1));
        fs.push_back(constFactor(M_));
        return veeRef(productDerivative(fs, a));
      }
      case Frame::Hybrid: {
        if (i > r_) return Vec6::Zero();
        // H_i = (w_i, v_i + w_i x p) and hat(S_i) (p; 1) = (w_i x p + v_i; 0), with
        // hat(S_i) F = E_0..E_{i-1} hat(Y_i) E_i..E_r M.
        std::vector<Factor> fs;
        for (int j = 0; j < i; ++j) fs.push_back(expFactor(j, +1));
        fs.push_back(constFactor(hatY_[std::size_t(i)]));
        for (int j = i; j <= r_; ++j) fs.push_back(expFactor(j, +1));
        fs.push_back(constFactor(M_));
        Vec6 H;
        H.head<3>() = veeRef(productDerivative(spatialFactors(i), a)).head<3>();
        H.tail<3>() = productDerivative(fs, a).topRightCorner<3, 1>();
        return H;
      }
    }
    return Vec6::Zero();
  }

  /// Joint screws of the target frame (6 x n; zero columns beyond the target body except in
  /// the spatial frame, where S_i does not depend on the target).
  Mat6X screws(Frame frame) const {
    Mat6X out(6, n_);
    for (int i = 0; i < n_; ++i) out.col(i) = derivative(frame, i, {});
    return out;
  }

  /// \brief The dense order-v tensor (6, n, n..n) in C order, entries outside the target's
  /// active joints zero (the layout screwjet's Data uses for body = r).
  std::vector<double> dense(Frame frame, int v) const {
    std::size_t per_i = 1;
    for (int k = 0; k < v; ++k) per_i *= std::size_t(n_);
    const std::size_t per_comp = per_i * std::size_t(n_);
    std::vector<double> out(6 * per_comp, 0.0);
    for (int i = 0; i < active(); ++i) {
      std::map<std::vector<int>, Vec6> cache;
      for (const auto& b : allMultisets(v, 0, active() - 1)) cache[b] = derivative(frame, i, b);
      std::vector<int> tuple(std::size_t(v), 0);
      for (std::size_t t = 0; t < per_i; ++t) {
        std::size_t rest = t;
        bool inside = true;
        for (int k = v - 1; k >= 0; --k) {
          tuple[std::size_t(k)] = int(rest % std::size_t(n_));
          rest /= std::size_t(n_);
          if (tuple[std::size_t(k)] >= active()) inside = false;
        }
        if (!inside) continue;
        std::vector<int> sorted = tuple;
        std::sort(sorted.begin(), sorted.end());
        const Vec6& value = cache.at(sorted);
        for (int k = 0; k < 6; ++k)
          out[std::size_t(k) * per_comp + std::size_t(i) * per_i + t] = value(k);
      }
    }
    return out;
  }

 private:
  /// A factor of a product: a constant (joint < 0) or exp(sign hat(Y_joint) q_joint).
  struct Factor {
    int joint;
    int sign;
    Mat4 constant;
  };
  static Factor expFactor(int joint, int sign) { return Factor{joint, sign, Mat4::Zero()}; }
  static Factor constFactor(const Mat4& m) { return Factor{-1, 0, m}; }

  std::vector<Factor> spatialFactors(int i) const {
    std::vector<Factor> fs;
    for (int j = 0; j < i; ++j) fs.push_back(expFactor(j, +1));
    fs.push_back(constFactor(hatY_[std::size_t(i)]));
    for (int j = i - 1; j >= 0; --j) fs.push_back(expFactor(j, -1));
    return fs;
  }

  // The c-th q-derivative of one factor: (sign hat(Y))^c exp(sign hat(Y) q).
  Mat4 factorDerivative(const Factor& f, int c) const {
    if (f.joint < 0) return c == 0 ? f.constant : Mat4::Zero();
    Mat4 m = f.sign > 0 ? Epos_[std::size_t(f.joint)] : Eneg_[std::size_t(f.joint)];
    const Mat4 A = double(f.sign) * hatY_[std::size_t(f.joint)];
    for (int k = 0; k < c; ++k) m = A * m;
    return m;
  }

  // Leibniz rule: each derivative index goes to one of the factors depending on that joint,
  // summed over all assignments (2^v terms when each joint occurs in two factors).
  Mat4 productDerivative(const std::vector<Factor>& fs, const std::vector<int>& a) const {
    std::vector<int> count(fs.size(), 0);
    Mat4 sum = Mat4::Zero();
    std::function<void(std::size_t)> assign = [&](std::size_t k) {
      if (k == a.size()) {
        Mat4 term = Mat4::Identity();
        for (std::size_t f = 0; f < fs.size(); ++f) term = term * factorDerivative(fs[f], count[f]);
        sum += term;
        return;
      }
      for (std::size_t f = 0; f < fs.size(); ++f) {
        if (fs[f].joint != a[k]) continue;
        ++count[f];
        assign(k + 1);
        --count[f];
      }
    };
    assign(0);
    return sum;
  }

  int n_;
  int r_;
  Mat4 M_;
  std::vector<Vec6> Y_;
  std::vector<Mat4> hatY_, Epos_, Eneg_;
};

}  // namespace screwjet_test

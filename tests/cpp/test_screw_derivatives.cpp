// SPDX-License-Identifier: BSD-3-Clause
// Partial derivatives of the joint screws of any order (algorithm/screw_derivatives.hpp,
// algorithm/dense.hpp; MATH.md §4), typed over (order x frame).
#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
using screwjet::Chain;
using screwjet::Data;
using screwjet::kMaxOrder;

// ---------------------------------------------------------------------------------------------
// Closed forms of MATH.md §4, written with the matrix commutator (bracketRef)
// ---------------------------------------------------------------------------------------------

/// Spatial: [S_b1, [S_b2, ... [S_bv, S_i]]] if b_v < i, else 0 (smallest index outermost).
Vec6 spatialClosedForm(const Mat6X& S, int i, const std::vector<int>& b) {
  if (!b.empty() && b.back() >= i) return Vec6::Zero();
  Vec6 x = S.col(i);
  for (int k = int(b.size()) - 1; k >= 0; --k) x = bracketRef(S.col(b[std::size_t(k)]), x);
  return x;
}

/// Body: [[[J_i, J_b1], J_b2], ... J_bv] if b_1 > i, else 0 (smallest index innermost).
Vec6 bodyClosedForm(const Mat6X& J, int i, const std::vector<int>& b) {
  if (!b.empty() && b.front() <= i) return Vec6::Zero();
  Vec6 x = J.col(i);
  for (int k : b) x = bracketRef(x, J.col(k));
  return x;
}

/// d_c p = (hat(S_c1) ... hat(S_cm) (p; 1))[0:3] for sorted c (MATH.md §5).
Vec3 pointDerivative(const Mat6X& S, const Vec3& p, const std::vector<int>& c) {
  Eigen::Vector4d x;
  x << p, 1;
  for (int k = int(c.size()) - 1; k >= 0; --k) x = hatRef(S.col(c[std::size_t(k)])) * x;
  return x.head<3>();
}

/// Hybrid: d_a H_i = d_a S_i + sum over subsets g of the positions of a of N(d_g p) d_(a-g) S_i,
/// N(x) (w, v) = (0, -x cross w). Subsets of positions, 2^v of them, each counted once.
Vec6 hybridClosedForm(const Mat6X& S, const Vec3& p, int i, const std::vector<int>& a) {
  const int v = int(a.size());
  Vec6 out = spatialClosedForm(S, i, a);
  for (unsigned mask = 0; mask < (1u << v); ++mask) {
    std::vector<int> g, rest;
    for (int k = 0; k < v; ++k) ((mask >> k) & 1u ? g : rest).push_back(a[std::size_t(k)]);
    const Vec6 dS = spatialClosedForm(S, i, rest);
    const Vec3 dp = pointDerivative(S, p, g);
    out.tail<3>() += -dp.cross(Vec3(dS.head<3>()));
  }
  return out;
}

/// The closed form of entry (i; b) in data's frame (data after computeScrewDerivatives).
Vec6 closedForm(const Data& data, int i, const std::vector<int>& b) {
  switch (data.frame) {
    case Frame::Spatial:
      return spatialClosedForm(data.spatial_screws, i, b);
    case Frame::Body:
      return bodyClosedForm(data.screws, i, b);
    case Frame::Hybrid:
      return hybridClosedForm(data.spatial_screws, data.target.p, i, b);
  }
  return Vec6::Zero();
}

std::vector<int> rowMultiset(const screwjet::DerivativeIndex& index, Eigen::Index c) {
  std::vector<int> b;
  for (Eigen::Index k = 1; k < index.cols(); ++k) b.push_back(int(index(c, k)));
  return b;
}

/// A dense tensor's shape: per_i = n^v scalars per (k, i).
std::size_t power(int n, int v) {
  std::size_t p = 1;
  for (int k = 0; k < v; ++k) p *= std::size_t(n);
  return p;
}

// ---------------------------------------------------------------------------------------------
// Typed suites over (order, frame): a type list of std::integral_constant pairs
// ---------------------------------------------------------------------------------------------

template <int V, Frame F>
using Case = std::pair<std::integral_constant<int, V>, std::integral_constant<Frame, F>>;

template <typename Seq>
struct CasesFor;
template <int... I>
struct CasesFor<std::integer_sequence<int, I...>> {
  using type = ::testing::Types<Case<I + 1, Frame::Spatial>...,
                                Case<I + 1, Frame::Body>...,
                                Case<I + 1, Frame::Hybrid>...>;
};

/// Orders 1..kMaxOrder (every instantiation the dispatcher can reach).
using AllCases = CasesFor<std::make_integer_sequence<int, kMaxOrder>>::type;
/// Orders checked by finite differences of the order below.
constexpr int kFiniteDifferenceMaxOrder = kMaxOrder < 5 ? kMaxOrder : 5;
using FiniteDifferenceCases =
    CasesFor<std::make_integer_sequence<int, kFiniteDifferenceMaxOrder>>::type;

struct CaseName {
  template <typename T>
  static std::string GetName(int) {
    std::string frame = screwjet::frameName(T::second_type::value);
    frame[0] = char(frame[0] - 'a' + 'A');
    return frame + "Order" + std::to_string(T::first_type::value);
  }
};

template <typename T>
class ScrewDerivativesTyped : public ::testing::Test {
 protected:
  static constexpr int kOrder = T::first_type::value;
  static constexpr Frame kFrame = T::second_type::value;
  /// Fewer joints at high orders keeps the reference's 2^v Leibniz terms cheap.
  static constexpr int kDof = kOrder <= 4 ? 5 : 4;
  /// Dense tensors have 6 n^(v+1) scalars.
  static constexpr int kDenseDof = kOrder <= 5 ? 4 : 3;

  static Data compute(const Chain& chain, const Eigen::VectorXd& q, int body) {
    Data data(chain, kOrder, kFrame, body);
    screwjet::computeScrewDerivatives<kOrder>(chain, data, q);
    return data;
  }
};
TYPED_TEST_SUITE(ScrewDerivativesTyped, AllCases, CaseName);

// Every stored entry against the independent Leibniz-over-exponentials reference, and every
// entry outside the stored pattern is zero in the reference.
TYPED_TEST(ScrewDerivativesTyped, MatchesLeibnizReference) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = TestFixture::kDof;
  for (unsigned seed : {1u, 2u}) {
    const auto spec = randomChainSpec(n, seed);
    const Chain chain = makeChain(spec);
    const Eigen::VectorXd q = randomConfiguration(n, 50 + seed);
    for (int body : {-1, 2}) {
      const Data data = TestFixture::compute(chain, q, body);
      const Reference ref(spec, q, body);
      const int active = data.active_joints;
      const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, active, v);
      const auto& block = data.derivatives[std::size_t(v)];
      ASSERT_EQ(block.cols(), index.rows());
      Mat6X expected(6, block.cols());
      for (Eigen::Index c = 0; c < index.rows(); ++c) {
        expected.col(c) = ref.derivative(frame, int(index(c, 0)), rowMultiset(index, c));
      }
      EXPECT_MATRIX_NEAR(block, expected, relTol(expected, 1e-10))
          << "seed " << seed << ", body " << body;
      double outside = 0;
      for (int i = 0; i < active; ++i) {
        for (const auto& b : allMultisets(v, 0, active - 1)) {
          if (inPattern(frame, active, i, b)) continue;
          outside = std::max(outside, ref.derivative(frame, i, b).cwiseAbs().maxCoeff());
        }
      }
      EXPECT_LE(outside, relTol(expected, 1e-12)) << "reference nonzero outside the pattern";
    }
  }
}

// writeDense / denseScrewDerivative against the reference's own dense tensor (all
// permutations filled by sorting every index tuple, zeros everywhere else).
TYPED_TEST(ScrewDerivativesTyped, DenseTensorMatchesReference) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = TestFixture::kDenseDof;
  const auto spec = randomChainSpec(n, 7);
  const Chain chain = makeChain(spec);
  const Eigen::VectorXd q = randomConfiguration(n, 8);
  for (int body : {-1, 1}) {
    const Data data = TestFixture::compute(chain, q, body);
    const std::vector<double> dense = screwjet::denseScrewDerivative(data, v);
    ASSERT_EQ(dense.size(), 6 * power(n, v + 1));
    const std::vector<double> expected = Reference(spec, q, body).dense(frame, v);
    EXPECT_MATRIX_NEAR(asColumn(dense), asColumn(expected), relTol(asColumn(expected), 1e-10))
        << "body " << body;
    // writeDense into a caller's buffer gives the same numbers (it overwrites everything).
    std::vector<double> buffer(dense.size(), 12345.0);
    screwjet::writeDense(data.derivatives[std::size_t(v)], frame, data.active_joints, n, v,
                         buffer.data());
    EXPECT_EQ(buffer, dense);
    // The precomputed DenseLayout gather writes the same tensor (again over garbage); its
    // zeros are exactly the positions outside the pattern.
    const screwjet::DenseLayout layout(frame, data.active_joints, n, v);
    const auto zeros = std::count(layout.source.begin(), layout.source.end(), -1);
    EXPECT_EQ(zeros == 0, frame == Frame::Hybrid && body < 0);
    std::fill(buffer.begin(), buffer.end(), -777.0);
    layout.write(data.derivatives[std::size_t(v)], buffer.data());
    EXPECT_EQ(buffer, dense) << "DenseLayout, body " << body;
  }
}

// The dense tensor is symmetric in its n-axes, zero outside the frame's pattern, and its
// sorted entries are exactly the compact columns.
TYPED_TEST(ScrewDerivativesTyped, DenseZeroPatternAndSymmetry) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = TestFixture::kDenseDof;
  const Chain chain = makeChain(randomChainSpec(n, 9));
  const Eigen::VectorXd q = randomConfiguration(n, 10);
  for (int body : {-1, 0, 1}) {
    const Data data = TestFixture::compute(chain, q, body);
    const std::vector<double> dense = screwjet::denseScrewDerivative(data, v);
    const IndexLookup lookup(screwjet::derivativeIndex(frame, data.active_joints, v));
    const std::size_t per_i = power(n, v), per_comp = per_i * std::size_t(n);
    std::size_t asymmetric = 0, nonzero_outside = 0, compact_mismatch = 0;
    std::vector<int> tuple(static_cast<std::size_t>(v), 0);
    for (int i = 0; i < n; ++i) {
      for (std::size_t t = 0; t < per_i; ++t) {
        std::size_t rest = t;
        for (int k = v - 1; k >= 0; --k) {
          tuple[std::size_t(k)] = int(rest % std::size_t(n));
          rest /= std::size_t(n);
        }
        std::vector<int> sorted = tuple;
        std::sort(sorted.begin(), sorted.end());
        std::size_t t_sorted = 0;
        for (int x : sorted) t_sorted = t_sorted * std::size_t(n) + std::size_t(x);
        const bool inside = inPattern(frame, data.active_joints, i, sorted);
        const Eigen::Index column = lookup.find(i, sorted);
        EXPECT_EQ(column >= 0, inside);
        for (int k = 0; k < 6; ++k) {
          const double value = dense[std::size_t(k) * per_comp + std::size_t(i) * per_i + t];
          if (value != dense[std::size_t(k) * per_comp + std::size_t(i) * per_i + t_sorted])
            ++asymmetric;
          if (!inside && value != 0.0) ++nonzero_outside;
          if (inside && value != data.derivatives[std::size_t(v)](k, column)) ++compact_mismatch;
        }
      }
    }
    EXPECT_EQ(asymmetric, 0u) << "body " << body;
    EXPECT_EQ(nonzero_outside, 0u) << "body " << body;
    EXPECT_EQ(compact_mismatch, 0u) << "body " << body;
  }
}

// Every entry against the closed forms of MATH.md §4 (nested brackets; for the hybrid frame
// the Leibniz formula over H_i = S_i + N(p) S_i with d_g p from products of hats).
TYPED_TEST(ScrewDerivativesTyped, MatchesClosedForm) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = 6;
  const Chain chain = makeChain(randomChainSpec(n, 11));
  const Eigen::VectorXd q = randomConfiguration(n, 12);
  for (int body : {-1, 3}) {
    const Data data = TestFixture::compute(chain, q, body);
    const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, data.active_joints, v);
    const auto& block = data.derivatives[std::size_t(v)];
    Mat6X expected(6, block.cols());
    for (Eigen::Index c = 0; c < index.rows(); ++c) {
      expected.col(c) = closedForm(data, int(index(c, 0)), rowMultiset(index, c));
    }
    EXPECT_MATRIX_NEAR(block, expected, relTol(expected, 1e-12)) << "body " << body;
    // Lower orders are filled on the way (orders are cumulative).
    for (int u = 1; u < v; ++u) {
      const screwjet::DerivativeIndex lower =
          screwjet::derivativeIndex(frame, data.active_joints, u);
      for (Eigen::Index c = 0; c < lower.rows(); ++c) {
        const Vec6 want = closedForm(data, int(lower(c, 0)), rowMultiset(lower, c));
        EXPECT_MATRIX_NEAR(data.derivatives[std::size_t(u)].col(c), want, relTol(want, 1e-12));
      }
    }
  }
}

// Body r as the target: only joints 0..r appear, and the result is the tip result of the
// chain cut after joint r (home = A_r).
TYPED_TEST(ScrewDerivativesTyped, BodyTargetTruncation) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = TestFixture::kDenseDof + 1;
  const auto spec = randomChainSpec(n, 13);
  const Chain chain = makeChain(spec);
  const Eigen::VectorXd q = randomConfiguration(n, 14);
  const Data tip = TestFixture::compute(chain, q, -1);
  for (int r = 0; r < n - 1; ++r) {
    const Data data = TestFixture::compute(chain, q, r);
    EXPECT_EQ(data.active_joints, r + 1);
    EXPECT_EQ(data.derivatives[std::size_t(v)].cols(),
              screwjet::internal::entryCount(r + 1, v, frame));
    // Dense: columns i > r and every index > r are zero.
    const std::vector<double> dense = screwjet::denseScrewDerivative(data, v);
    const std::size_t per_i = power(n, v), per_comp = per_i * std::size_t(n);
    std::size_t nonzero = 0;
    for (int k = 0; k < 6; ++k) {
      for (int i = 0; i < n; ++i) {
        for (std::size_t t = 0; t < per_i; ++t) {
          std::size_t rest = t;
          bool beyond = i > r;
          for (int m = 0; m < v; ++m) {
            if (int(rest % std::size_t(n)) > r) beyond = true;
            rest /= std::size_t(n);
          }
          if (beyond && dense[std::size_t(k) * per_comp + std::size_t(i) * per_i + t] != 0.0)
            ++nonzero;
        }
      }
    }
    EXPECT_EQ(nonzero, 0u) << "body " << r;
    // The chain cut after joint r, its tip at body r.
    std::vector<Mat4> poses(spec.body_poses.begin(), spec.body_poses.begin() + r + 1);
    const Chain cut =
        Chain::fromSpatial(spec.screws.leftCols(r + 1), spec.body_poses[std::size_t(r)], poses);
    Data cut_data(cut, v, frame);
    screwjet::computeScrewDerivatives<v>(cut, cut_data, Eigen::VectorXd(q.head(r + 1)));
    const auto& want = cut_data.derivatives[std::size_t(v)];
    EXPECT_MATRIX_NEAR(data.derivatives[std::size_t(v)], want, relTol(want, 1e-12)) << "body " << r;
    // Spatial entries do not depend on the target: the columns i <= r are a prefix of the tip's
    // block (i ascending, the same b order within each i).
    if (frame == Frame::Spatial) {
      const Eigen::Index m = data.derivatives[std::size_t(v)].cols();
      EXPECT_MATRIX_NEAR(data.derivatives[std::size_t(v)],
                         tip.derivatives[std::size_t(v)].leftCols(m), 0.0);
    }
  }
}

// Runtime dispatch, the templated call and the value-returning screwDerivatives agree exactly.
TYPED_TEST(ScrewDerivativesTyped, ValueReturningMatchesComputePath) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = 4;
  const Chain chain = makeChain(randomChainSpec(n, 15));
  const Eigen::VectorXd q = randomConfiguration(n, 16);
  for (int body : {-1, 1}) {
    const Data templated = TestFixture::compute(chain, q, body);
    Data runtime(chain, v, frame, body);
    screwjet::computeScrewDerivatives(chain, runtime, q, v);
    const screwjet::ScrewDerivativesTpl<double> value =
        screwjet::screwDerivatives(chain, q, v, frame, body);
    for (int u = 1; u <= v; ++u) {
      EXPECT_MATRIX_NEAR(runtime.derivatives[std::size_t(u)], templated.derivatives[std::size_t(u)],
                         0.0);
    }
    EXPECT_MATRIX_NEAR(value.values, templated.derivatives[std::size_t(v)], 0.0);
    // derivatives[0] is the order-0 block: the joint screws of the frame.
    EXPECT_MATRIX_NEAR(templated.derivatives[0], templated.screws, 0.0);
    EXPECT_MATRIX_NEAR(value.index, screwjet::derivativeIndex(frame, templated.active_joints, v),
                       0.0);
    EXPECT_EQ(value.order, v);
    EXPECT_EQ(value.dof, n);
    EXPECT_EQ(value.frame, frame);
  }
}

template <typename T>
class ScrewDerivativesFiniteDifference : public ScrewDerivativesTyped<T> {};
TYPED_TEST_SUITE(ScrewDerivativesFiniteDifference, FiniteDifferenceCases, CaseName);

// Dense form: D_v[k, i, j, a_2..a_v] = d/dq_j D_{v-1}[k, i, a_2..a_v] for every j (fourth-order
// central differences of screwjet's own order v-1; order 0 is the joint screws).
TYPED_TEST(ScrewDerivativesFiniteDifference, DenseOrderIsDerivativeOfOrderBelow) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = 4;
  const Chain chain = makeChain(randomChainSpec(n, 17));
  const Eigen::VectorXd q = randomConfiguration(n, 18);
  for (int body : {-1, 2}) {
    const std::vector<double> dense = libraryDense(chain, q, frame, v, body);
    std::vector<double> fd(dense.size(), 0.0);
    const std::size_t below = power(n, v - 1);  // scalars per (k, i) at order v-1
    for (int j = 0; j < n; ++j) {
      const std::vector<double> d = finiteDifferenceDense(chain, q, frame, v, j, body);
      for (std::size_t k = 0; k < 6; ++k)
        for (std::size_t i = 0; i < std::size_t(n); ++i)
          for (std::size_t t = 0; t < below; ++t)
            fd[(k * std::size_t(n) + i) * std::size_t(n) * below + std::size_t(j) * below + t] =
                d[(k * std::size_t(n) + i) * below + t];
    }
    EXPECT_MATRIX_NEAR(asColumn(dense), asColumn(fd), relTol(asColumn(dense), 1e-8))
        << "body " << body;
  }
}

// Compact form: the entry (i; b) is d/dq_{b_1} (spatial, hybrid) or d/dq_{b_v} (body) of the
// order-(v-1) entry (i; b without that index), looked up in the order-(v-1) index.
TYPED_TEST(ScrewDerivativesFiniteDifference, CompactEntryIsDerivativeOfItsParent) {
  constexpr int v = TestFixture::kOrder;
  constexpr Frame frame = TestFixture::kFrame;
  const int n = 5;
  const Chain chain = makeChain(randomChainSpec(n, 19));
  const Eigen::VectorXd q = randomConfiguration(n, 20);
  const Data data = TestFixture::compute(chain, q, -1);
  auto lower = [&](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    if (v == 1) return libraryJointScrews(chain, x, frame);
    Data d(chain, v - 1, frame);
    screwjet::computeScrewDerivatives(chain, d, x, v - 1);
    return d.derivatives[std::size_t(v - 1)];
  };
  std::vector<Eigen::MatrixXd> fd;
  for (int j = 0; j < n; ++j) fd.push_back(centralDifference(lower, q, j));
  const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, n, v);
  const IndexLookup parents(v > 1 ? screwjet::derivativeIndex(frame, n, v - 1)
                                  : screwjet::DerivativeIndex());
  const auto& block = data.derivatives[std::size_t(v)];
  Mat6X expected(6, block.cols());
  for (Eigen::Index c = 0; c < index.rows(); ++c) {
    const int i = int(index(c, 0));
    std::vector<int> b = rowMultiset(index, c);
    const int j = frame == Frame::Body ? b.back() : b.front();
    b.erase(frame == Frame::Body ? b.end() - 1 : b.begin());
    const Eigen::Index parent = v == 1 ? i : parents.find(i, b);
    ASSERT_GE(parent, 0);
    expected.col(c) = fd[std::size_t(j)].col(parent);
  }
  EXPECT_MATRIX_NEAR(block, expected, relTol(block, 1e-8));
}

// ---------------------------------------------------------------------------------------------
// Explicit entries and special chains
// ---------------------------------------------------------------------------------------------

class ScrewDerivativesExplicit : public ::testing::Test {
 protected:
  void SetUp() override {
    spec = randomChainSpec(4, 21);
    q = randomConfiguration(4, 22);
  }
  Vec6 entry(const Data& data, int v, int i, const std::vector<int>& b) const {
    const IndexLookup lookup(screwjet::derivativeIndex(data.frame, data.active_joints, v));
    const Eigen::Index c = lookup.find(i, b);
    EXPECT_GE(c, 0);
    return c < 0 ? Vec6::Zero() : Vec6(data.derivatives[std::size_t(v)].col(c));
  }
  ChainSpec<double> spec;
  Eigen::VectorXd q;
};

TEST_F(ScrewDerivativesExplicit, SpatialNestedBrackets) {
  const Chain chain = makeChain(spec);
  Data data(chain, 3, Frame::Spatial);
  screwjet::computeScrewDerivatives(chain, data, q, 3);
  const Mat6X S = Reference(spec, q).screws(Frame::Spatial);
  const auto br = bracketRef;
  const double tol = 1e-12;
  EXPECT_MATRIX_NEAR(entry(data, 1, 1, {0}), br(S.col(0), S.col(1)), tol);
  EXPECT_MATRIX_NEAR(entry(data, 1, 3, {2}), br(S.col(2), S.col(3)), tol);
  EXPECT_MATRIX_NEAR(entry(data, 2, 2, {0, 1}), br(S.col(0), br(S.col(1), S.col(2))), tol);
  EXPECT_MATRIX_NEAR(entry(data, 2, 3, {1, 1}), br(S.col(1), br(S.col(1), S.col(3))), tol);
  EXPECT_MATRIX_NEAR(entry(data, 3, 3, {0, 1, 1}),
                     br(S.col(0), br(S.col(1), br(S.col(1), S.col(3)))), 10 * tol);
  EXPECT_MATRIX_NEAR(entry(data, 3, 3, {0, 1, 2}),
                     br(S.col(0), br(S.col(1), br(S.col(2), S.col(3)))), 10 * tol);
  // The nesting order matters: the other order differs by [[S_1, S_0], S_2] (Jacobi).
  const Vec6 swapped = br(S.col(1), br(S.col(0), S.col(2)));
  EXPECT_GT((entry(data, 2, 2, {0, 1}) - swapped).norm(), 1e-3);
  EXPECT_MATRIX_NEAR(Vec6(swapped - entry(data, 2, 2, {0, 1})),
                     br(br(S.col(1), S.col(0)), S.col(2)), tol);
}

TEST_F(ScrewDerivativesExplicit, BodyNestedBrackets) {
  const Chain chain = makeChain(spec);
  Data data(chain, 3, Frame::Body);
  screwjet::computeScrewDerivatives(chain, data, q, 3);
  const Mat6X J = Reference(spec, q).screws(Frame::Body);
  const auto br = bracketRef;
  const double tol = 1e-12;
  EXPECT_MATRIX_NEAR(entry(data, 1, 0, {1}), br(J.col(0), J.col(1)), tol);
  EXPECT_MATRIX_NEAR(entry(data, 1, 2, {3}), br(J.col(2), J.col(3)), tol);
  EXPECT_MATRIX_NEAR(entry(data, 2, 0, {2, 3}), br(br(J.col(0), J.col(2)), J.col(3)), tol);
  EXPECT_MATRIX_NEAR(entry(data, 2, 1, {3, 3}), br(br(J.col(1), J.col(3)), J.col(3)), tol);
  EXPECT_MATRIX_NEAR(entry(data, 3, 0, {1, 2, 3}),
                     br(br(br(J.col(0), J.col(1)), J.col(2)), J.col(3)), 10 * tol);
  EXPECT_MATRIX_NEAR(entry(data, 3, 1, {2, 3, 3}),
                     br(br(br(J.col(1), J.col(2)), J.col(3)), J.col(3)), 10 * tol);
  const Vec6 swapped = br(br(J.col(0), J.col(3)), J.col(2));
  EXPECT_GT((entry(data, 2, 0, {2, 3}) - swapped).norm(), 1e-3);
}

// Canonical order written out: i ascending, then b in lex order (spatial: the recursion
// prepends the smallest index) or colex order (body, hybrid: it appends the largest).
TEST(ScrewDerivatives, CanonicalOrderWrittenOut) {
  using Index = screwjet::DerivativeIndex;
  Index spatial(4, 3);
  spatial << 1, 0, 0,  //
      2, 0, 0,         //
      2, 0, 1,         //
      2, 1, 1;
  EXPECT_EQ(screwjet::derivativeIndex(Frame::Spatial, 3, 2), spatial);
  Index body(4, 3);
  body << 0, 1, 1,  //
      0, 1, 2,      //
      0, 2, 2,      //
      1, 2, 2;
  EXPECT_EQ(screwjet::derivativeIndex(Frame::Body, 3, 2), body);
  Index hybrid(6, 3);
  hybrid << 0, 0, 0,  //
      0, 0, 1,        //
      0, 1, 1,        //
      1, 0, 0,        //
      1, 0, 1,        //
      1, 1, 1;
  EXPECT_EQ(screwjet::derivativeIndex(Frame::Hybrid, 2, 2), hybrid);
  Index body3(4, 4);    // colex within i: (1,1,3) after (2,2,2)
  body3 << 0, 1, 1, 1,  //
      0, 1, 1, 2,       //
      0, 1, 2, 2,       //
      0, 2, 2, 2;
  EXPECT_EQ(Index(screwjet::derivativeIndex(Frame::Body, 4, 3).topRows(4)), body3);
  EXPECT_EQ(screwjet::derivativeIndex(Frame::Body, 4, 3).row(4),
            (Index(1, 4) << 0, 1, 1, 3).finished());
  Index spatial3(5, 4);    // lexicographic within i: (0,0,2) before (0,1,1) and (1,1,1)
  spatial3 << 3, 0, 0, 0,  //
      3, 0, 0, 1,          //
      3, 0, 0, 2,          //
      3, 0, 1, 1,          //
      3, 0, 1, 2;
  const Index all3 = screwjet::derivativeIndex(Frame::Spatial, 4, 3);
  ASSERT_EQ(all3.rows(), 1 + 4 + 10);
  EXPECT_EQ(Index(all3.middleRows(5, 5)), spatial3)
      << "rows of i = 3 follow the 1 + 4 rows of i = 1, 2";
}

// MATH.md §4 hybrid first order: dH_i/dq_j = (w_j x w_i, w_j x u_i) for j < i and
// (0, w_i x u_j) for j >= i, with H_i = (w_i, u_i).
TEST(ScrewDerivatives, HybridFirstOrderFormula) {
  const int n = 5;
  const Chain chain = makeChain(randomChainSpec(n, 23));
  const Eigen::VectorXd q = randomConfiguration(n, 24);
  for (int body : {-1, 0, 2}) {
    Data data(chain, 1, Frame::Hybrid, body);
    screwjet::computeScrewDerivatives(chain, data, q, 1);
    const std::vector<double> dense = screwjet::denseScrewDerivative(data, 1);
    const Mat6X& H = data.screws;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        Vec6 got;
        for (int k = 0; k < 6; ++k) got(k) = dense[std::size_t((k * n + i) * n + j)];
        const Vec3 wi = H.col(i).head<3>(), ui = H.col(i).tail<3>();
        const Vec3 wj = H.col(j).head<3>(), uj = H.col(j).tail<3>();
        Vec6 want;
        if (j < i) {
          want << wj.cross(wi), wj.cross(ui);
        } else {
          want << Vec3::Zero(), wi.cross(uj);
        }
        if (body >= 0 && (i > body || j > body)) want.setZero();
        EXPECT_MATRIX_NEAR(got, want, 1e-13) << "body " << body << ", i " << i << ", j " << j;
      }
    }
    // j = i is generally nonzero for a rotating joint: it moves the target point.
    for (int i = 0; i < data.active_joints; ++i) {
      if (chain.isPrismatic(i)) continue;
      const double diagonal = std::abs(dense[std::size_t((3 * n + i) * n + i)])
                              + std::abs(dense[std::size_t((4 * n + i) * n + i)])
                              + std::abs(dense[std::size_t((5 * n + i) * n + i)]);
      EXPECT_GT(diagonal, 1e-6) << "body " << body << ", i " << i;
    }
  }
}

// Prismatic joints commute: every bracket, every derivative vanishes (in every frame).
TEST(ScrewDerivatives, AllPrismaticChainHasVanishingDerivatives) {
  const Chain chain = makeChain(randomChainSpec(4, 25, JointMix::Prismatic));
  const Eigen::VectorXd q = randomConfiguration(4, 26);
  for (Frame frame : kFrames) {
    Data data(chain, 4, frame);
    screwjet::computeScrewDerivatives(chain, data, q, 4);
    for (int v = 1; v <= 4; ++v) {
      EXPECT_EQ(data.derivatives[std::size_t(v)].cols(), data.entries(v));
      EXPECT_MATRIX_NEAR(data.derivatives[std::size_t(v)],
                         Mat6X::Zero(6, data.derivatives[std::size_t(v)].cols()), 1e-15)
          << screwjet::frameName(frame) << " order " << v;
    }
  }
}

// Parallel revolute axes (a planar chain) stay in se(2): w along z, v in the plane.
TEST(ScrewDerivatives, PlanarChainStaysPlanar) {
  const int n = 4;
  Mat6X Y(6, n);
  for (int i = 0; i < n; ++i) {
    const Vec3 w(0, 0, 1), p(0.3 * i, 0.1 * i * i, 0);
    Y.col(i) << w, p.cross(w);
  }
  const Chain chain = Chain::fromSpatial(Y, Mat4::Identity());
  const Eigen::VectorXd q = randomConfiguration(n, 27);
  for (Frame frame : {Frame::Spatial, Frame::Body}) {
    Data data(chain, 3, frame);
    screwjet::computeScrewDerivatives(chain, data, q, 3);
    for (int v = 1; v <= 3; ++v) {
      const auto& D = data.derivatives[std::size_t(v)];
      EXPECT_MATRIX_NEAR(D.row(0), Eigen::RowVectorXd::Zero(D.cols()), 1e-15);
      EXPECT_MATRIX_NEAR(D.row(1), Eigen::RowVectorXd::Zero(D.cols()), 1e-15);
      EXPECT_MATRIX_NEAR(D.row(5), Eigen::RowVectorXd::Zero(D.cols()), 1e-15);
      // brackets of revolutes about parallel axes are translations: w = 0 too
      EXPECT_MATRIX_NEAR(D.row(2), Eigen::RowVectorXd::Zero(D.cols()), 1e-15);
      EXPECT_GT(D.norm(), 1e-3);
    }
  }
}

// n = 1: no spatial or body entries at any order; the hybrid column still moves with q_0.
TEST(ScrewDerivatives, SingleJointChain) {
  const auto spec = randomChainSpec(1, 28);
  const Chain chain = makeChain(spec);
  const Eigen::VectorXd q = randomConfiguration(1, 29);
  const Reference ref(spec, q);
  for (Frame frame : kFrames) {
    Data data(chain, kMaxOrder, frame);
    screwjet::computeScrewDerivatives(chain, data, q, kMaxOrder);
    for (int v = 1; v <= kMaxOrder; ++v) {
      const auto& D = data.derivatives[std::size_t(v)];
      if (frame != Frame::Hybrid) {
        EXPECT_EQ(D.cols(), 0);
        EXPECT_EQ(screwjet::denseScrewDerivative(data, v), std::vector<double>(6, 0.0));
        continue;
      }
      ASSERT_EQ(D.cols(), 1);
      const Vec6 want = ref.derivative(Frame::Hybrid, 0, std::vector<int>(std::size_t(v), 0));
      EXPECT_MATRIX_NEAR(D.col(0), want, relTol(want, 1e-11)) << "order " << v;
    }
  }
}

// A 30-joint chain at order 4: C(33, 5) = 237336 spatial/body columns; spot checks of the
// nested brackets. Hybrid: 30 C(33, 4) = 1227600 columns.
TEST(ScrewDerivatives, ThirtyJointsOrderFour) {
  const int n = 30;
  const Chain chain = makeChain(randomChainSpec(n, 30));
  const Eigen::VectorXd q = randomConfiguration(n, 31);
  std::mt19937 rng(32);
  for (Frame frame : kFrames) {
    Data data(chain, 4, frame);
    screwjet::computeScrewDerivatives(chain, data, q, 4);
    const auto& D = data.derivatives[4];
    EXPECT_EQ(D.cols(), frame == Frame::Hybrid ? 1227600 : 237336);
    EXPECT_TRUE(D.allFinite());
    const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, n, 4);
    ASSERT_EQ(index.rows(), D.cols());
    std::uniform_int_distribution<Eigen::Index> pick(0, D.cols() - 1);
    for (int t = 0; t < 60; ++t) {
      const Eigen::Index c = t == 0 ? 0 : t == 1 ? D.cols() - 1 : pick(rng);
      const Vec6 want = closedForm(data, int(index(c, 0)), rowMultiset(index, c));
      EXPECT_MATRIX_NEAR(D.col(c), want, relTol(want, 1e-11))
          << screwjet::frameName(frame) << " column " << c;
    }
  }
}

}  // namespace

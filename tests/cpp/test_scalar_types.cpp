// SPDX-License-Identifier: BSD-3-Clause
// ChainTpl / DataTpl / the algorithms instantiated for float and long double, against double.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;

template <typename S>
struct ScalarTolerance;
template <>
struct ScalarTolerance<float> {
  static constexpr double kRel = 2e-4;
  static constexpr const char* kName = "float";
};
template <>
struct ScalarTolerance<long double> {
  // double's own rounding dominates the difference
  static constexpr double kRel = 1e-12;
  static constexpr const char* kName = "long double";
};

template <typename S>
class ScalarTypes : public ::testing::Test {
 protected:
  static constexpr double kRel = ScalarTolerance<S>::kRel;
  using Chain = screwjet::ChainTpl<S>;
  using Data = screwjet::DataTpl<S>;
};

struct ScalarName {
  template <typename S>
  static std::string GetName(int) {
    return std::is_same_v<S, float> ? "Float" : "LongDouble";
  }
};
using Scalars = ::testing::Types<float, long double>;
TYPED_TEST_SUITE(ScalarTypes, Scalars, ScalarName);

TYPED_TEST(ScalarTypes, ChainConstructionMatchesDouble) {
  using S = TypeParam;
  const auto spec_d = randomChainSpec<double>(6, 1);
  const auto spec_s = randomChainSpec<S>(6, 1);  // the same draws, computed in S
  const screwjet::Chain cd = makeChain(spec_d);
  const typename TestFixture::Chain cs = makeChain(spec_s);
  static_assert(std::is_same_v<typename decltype(cs)::Scalar, S>);
  EXPECT_MATRIX_NEAR(cs.bodyScrews(), cd.bodyScrews(), relTol(cd.bodyScrews(), TestFixture::kRel));
  EXPECT_MATRIX_NEAR(cs.spatialScrewsAtZero(), cd.spatialScrewsAtZero(), TestFixture::kRel);
  for (int r = 0; r < 6; ++r) {
    EXPECT_EQ(cs.jointType(r), cd.jointType(r));
    EXPECT_NEAR(double(cs.pitch(r)), cd.pitch(r), TestFixture::kRel);
    EXPECT_MATRIX_NEAR(cs.relativePlacement(r).homogeneous(), cd.relativePlacement(r).homogeneous(),
                       relTol(cd.relativePlacement(r).homogeneous(), TestFixture::kRel));
  }
  // Round trip in S.
  std::vector<screwjet::Matrix4<S>> offsets;
  for (int r = 0; r < 6; ++r) offsets.push_back(cs.relativePlacement(r).homogeneous());
  const typename TestFixture::Chain back =
      TestFixture::Chain::fromBody(cs.bodyScrews(), offsets, cs.tip().homogeneous());
  EXPECT_MATRIX_NEAR(back.spatialScrewsAtZero(), cs.spatialScrewsAtZero(),
                     100 * double(std::numeric_limits<S>::epsilon()));
}

TYPED_TEST(ScalarTypes, KinematicsMatchesDouble) {
  using S = TypeParam;
  const screwjet::Chain cd = makeChain(randomChainSpec<double>(6, 2));
  const typename TestFixture::Chain cs = makeChain(randomChainSpec<S>(6, 2));
  const Eigen::VectorXd q = randomConfiguration(6, 3);
  const screwjet::VectorX<S> qs = q.cast<S>();
  const Mat4 fd = screwjet::forwardKinematics(cd, q);
  EXPECT_MATRIX_NEAR(screwjet::forwardKinematics(cs, qs), fd, relTol(fd, TestFixture::kRel));
  for (Frame frame : kFrames) {
    for (int body : {-1, 3}) {
      const Mat6X J = screwjet::jointScrews(cd, q, frame, body);
      EXPECT_MATRIX_NEAR(screwjet::jointScrews(cs, qs, frame, body), J,
                         relTol(J, TestFixture::kRel))
          << screwjet::frameName(frame) << ", body " << body;
    }
  }
}

TYPED_TEST(ScalarTypes, ScrewDerivativesMatchDouble) {
  using S = TypeParam;
  const int n = 5;
  const screwjet::Chain cd = makeChain(randomChainSpec<double>(n, 4));
  const typename TestFixture::Chain cs = makeChain(randomChainSpec<S>(n, 4));
  const Eigen::VectorXd q = randomConfiguration(n, 5);
  const screwjet::VectorX<S> qs = q.cast<S>();
  for (Frame frame : kFrames) {
    for (int body : {-1, 2}) {
      screwjet::Data dd(cd, 4, frame, body);
      typename TestFixture::Data ds(cs, 4, frame, body);
      screwjet::computeScrewDerivatives(cd, dd, q, 4);
      screwjet::computeScrewDerivatives(cs, ds, qs, 4);
      for (int v = 1; v <= 4; ++v) {
        const auto& want = dd.derivatives[std::size_t(v)];
        EXPECT_MATRIX_NEAR(ds.derivatives[std::size_t(v)], want, relTol(want, TestFixture::kRel))
            << screwjet::frameName(frame) << ", body " << body << ", order " << v;
      }
      // Templated form and dense export in S.
      screwjet::computeScrewDerivatives<3>(cs, ds, qs);
      const std::vector<S> dense = screwjet::denseScrewDerivative(ds, 3);
      const std::vector<double> dense_d = screwjet::denseScrewDerivative(dd, 3);
      EXPECT_MATRIX_NEAR(asColumn(dense), asColumn(dense_d),
                         relTol(asColumn(dense_d), TestFixture::kRel));
      const auto value = screwjet::screwDerivatives(cs, qs, 2, frame, body);
      EXPECT_MATRIX_NEAR(value.values, ds.derivatives[2], 0.0);
    }
  }
}

TYPED_TEST(ScalarTypes, Se3AndDH) {
  using S = TypeParam;
  std::mt19937 rng(6);
  const Vec6 X = screwjet::helicalScrew<double>(randomUnit(rng), Vec3(0.2, -0.4, 0.7), 0.3);
  const screwjet::Vector6<S> Xs = X.cast<S>();
  const Mat4 E = screwjet::expScrew(X, 1.3, false).homogeneous();
  EXPECT_MATRIX_NEAR(screwjet::expScrew(Xs, S(1.3), false).homogeneous(), E,
                     relTol(E, TestFixture::kRel));
  const Vec6 Y = screwjet::revoluteScrew<double>(randomUnit(rng), Vec3(1, 0, 0));
  EXPECT_MATRIX_NEAR(screwjet::lieBracket(Xs, screwjet::Vector6<S>(Y.cast<S>())),
                     screwjet::lieBracket(X, Y), TestFixture::kRel);
  const screwjet::SE3Tpl<S> C = screwjet::SE3Tpl<S>::fromHomogeneous(randomPose<S>(rng));
  EXPECT_MATRIX_NEAR((C * C.inverse()).homogeneous(), Mat4::Identity(),
                     10 * double(std::numeric_limits<S>::epsilon()));

  Eigen::Matrix<S, Eigen::Dynamic, 4> table(3, 4);
  table << S(0.1), S(0.2), S(0.3), S(0.4),  //
      S(-0.5), S(0.0), S(0.6), S(1.2),      //
      S(0.7), S(0.1), S(-0.2), S(-0.9);
  const Eigen::Matrix<double, Eigen::Dynamic, 4> table_d = table.template cast<double>();
  for (auto conv : {screwjet::DHConvention::Standard, screwjet::DHConvention::Modified}) {
    const auto chain_s = screwjet::chainFromDH(table, conv, {false, true, false});
    const auto chain_d = screwjet::chainFromDH(table_d, conv, {false, true, false});
    Eigen::VectorXd q(3);
    q << 0.4, 0.25, -1.0;
    const Mat4 f = screwjet::forwardKinematics(chain_d, q);
    EXPECT_MATRIX_NEAR(screwjet::forwardKinematics(chain_s, screwjet::VectorX<S>(q.cast<S>())), f,
                       relTol(f, TestFixture::kRel));
  }
}

// The double typedefs are the Tpl<double> instantiations.
TEST(ScalarTypesDouble, Typedefs) {
  static_assert(std::is_same_v<screwjet::Chain, screwjet::ChainTpl<double>>);
  static_assert(std::is_same_v<screwjet::Data, screwjet::DataTpl<double>>);
  static_assert(std::is_same_v<screwjet::SE3, screwjet::SE3Tpl<double>>);
  SUCCEED();
}

}  // namespace

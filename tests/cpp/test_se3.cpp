// SPDX-License-Identifier: BSD-3-Clause
// se(3)/SE(3) primitives (core/se3.hpp): hat/vee, Lie bracket identities, Ad, inverse, exp;
// the shaped rotation product (core/rotation_shape.hpp).
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
using screwjet::SE3;

Vec6 randomScrew(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Vec6 X;
  for (int k = 0; k < 6; ++k) X(k) = gauss(rng);
  return X;
}

SE3 randomSE3(std::mt19937& rng) { return SE3::fromHomogeneous(randomPose(rng, 2.0)); }

constexpr int kTrials = 50;

TEST(Se3, SkewIsTheCrossProduct) {
  std::mt19937 rng(1);
  for (int t = 0; t < kTrials; ++t) {
    const Vec3 w = randomScrew(rng).head<3>(), x = randomScrew(rng).head<3>();
    EXPECT_MATRIX_NEAR(screwjet::skew(w) * x, w.cross(x), 1e-14);
    EXPECT_MATRIX_NEAR(screwjet::skew(w).transpose(), -screwjet::skew(w), 0.0);
  }
}

TEST(Se3, HatVeeRoundTrip) {
  std::mt19937 rng(2);
  for (int t = 0; t < kTrials; ++t) {
    const Vec6 X = randomScrew(rng);
    const Mat4 H = screwjet::hat(X);
    EXPECT_MATRIX_NEAR(H, hatRef(X), 0.0);
    EXPECT_MATRIX_NEAR(screwjet::vee(H), X, 0.0);
    EXPECT_MATRIX_NEAR(screwjet::hat(screwjet::vee(H)), H, 0.0);
    EXPECT_MATRIX_NEAR(H.row(3), Eigen::RowVector4d::Zero(), 0.0);
  }
  // Expressions (blocks) are accepted as arguments.
  Mat6X m = Mat6X::Random(6, 3);
  EXPECT_MATRIX_NEAR(screwjet::vee(screwjet::hat(m.col(1))), m.col(1), 0.0);
}

TEST(Se3, LieBracketMatchesAdAndCommutator) {
  std::mt19937 rng(3);
  for (int t = 0; t < kTrials; ++t) {
    const Vec6 X1 = randomScrew(rng), X2 = randomScrew(rng);
    const Vec6 bracket = screwjet::lieBracket(X1, X2);
    EXPECT_MATRIX_NEAR(bracket, screwjet::adMatrix(X1) * X2, 1e-14);
    const Mat4 commutator =
        screwjet::hat(X1) * screwjet::hat(X2) - screwjet::hat(X2) * screwjet::hat(X1);
    EXPECT_MATRIX_NEAR(bracket, screwjet::vee(commutator), 1e-14);
    EXPECT_MATRIX_NEAR(screwjet::hat(bracket), commutator, 1e-14);
    // (w1 x w2, w1 x v2 + v1 x w2), MATH.md §1
    Vec6 expected;
    expected << X1.head<3>().cross(X2.head<3>()),
        X1.head<3>().cross(X2.tail<3>()) + X1.tail<3>().cross(X2.head<3>());
    EXPECT_MATRIX_NEAR(bracket, expected, 1e-14);
  }
}

TEST(Se3, AdMatrixBlocks) {
  std::mt19937 rng(4);
  const Vec6 X = randomScrew(rng);
  const Mat6 ad = screwjet::adMatrix(X);
  const Mat3 W = skewRef(X.head<3>()), V = skewRef(X.tail<3>());
  EXPECT_MATRIX_NEAR(ad.block(0, 0, 3, 3), W, 0.0);
  EXPECT_MATRIX_NEAR(ad.block(3, 3, 3, 3), W, 0.0);
  EXPECT_MATRIX_NEAR(ad.block(3, 0, 3, 3), V, 0.0);
  EXPECT_MATRIX_NEAR(ad.block(0, 3, 3, 3), Mat3::Zero(), 0.0);
}

TEST(Se3, LieBracketAntisymmetryAndBilinearity) {
  std::mt19937 rng(5);
  for (int t = 0; t < kTrials; ++t) {
    const Vec6 X = randomScrew(rng), Y = randomScrew(rng), Z = randomScrew(rng);
    EXPECT_MATRIX_NEAR(screwjet::lieBracket(X, Y), -screwjet::lieBracket(Y, X), 1e-14);
    EXPECT_MATRIX_NEAR(screwjet::lieBracket(X, X), Vec6::Zero(), 1e-14);
    const double a = 0.7, b = -1.3;
    EXPECT_MATRIX_NEAR(screwjet::lieBracket(X, Vec6(a * Y + b * Z)),
                       a * screwjet::lieBracket(X, Y) + b * screwjet::lieBracket(X, Z), 1e-13);
  }
}

TEST(Se3, JacobiIdentity) {
  std::mt19937 rng(6);
  for (int t = 0; t < kTrials; ++t) {
    const Vec6 X = randomScrew(rng), Y = randomScrew(rng), Z = randomScrew(rng);
    using screwjet::lieBracket;
    const Vec6 jacobi = lieBracket(X, lieBracket(Y, Z)) + lieBracket(Y, lieBracket(Z, X))
                        + lieBracket(Z, lieBracket(X, Y));
    EXPECT_MATRIX_NEAR(jacobi, Vec6::Zero(), 1e-13);
    // and the bracket is genuinely non-associative on these inputs
    EXPECT_GT((lieBracket(X, lieBracket(Y, Z)) - lieBracket(lieBracket(X, Y), Z)).norm(), 1e-6);
  }
}

TEST(Se3, AdjointConjugatesHat) {
  std::mt19937 rng(7);
  for (int t = 0; t < kTrials; ++t) {
    const SE3 C = randomSE3(rng);
    const Vec6 X = randomScrew(rng);
    const Mat4 Ch = C.homogeneous();
    // hat(Ad(C) X) = C hat(X) C^-1
    EXPECT_MATRIX_NEAR(screwjet::hat(Vec6(C.adjointMatrix() * X)), Ch * hatRef(X) * Ch.inverse(),
                       1e-13);
    EXPECT_MATRIX_NEAR(C.adjointMatrix(), adjointRef(Ch), 1e-15);
  }
}

TEST(Se3, ActScrewMatchesAdjointMatrix) {
  std::mt19937 rng(8);
  for (int t = 0; t < kTrials; ++t) {
    const SE3 C = randomSE3(rng);
    const Vec6 X = randomScrew(rng);
    EXPECT_MATRIX_NEAR(C.actScrew(X), C.adjointMatrix() * X, 1e-14);
    EXPECT_MATRIX_NEAR(C.actInvScrew(X), C.inverse().adjointMatrix() * X, 1e-14);
    EXPECT_MATRIX_NEAR(C.actInvScrew(X), C.adjointMatrix().inverse() * X, 1e-12);
    EXPECT_MATRIX_NEAR(C.actInvScrew(C.actScrew(X)), X, 1e-14);
  }
}

TEST(Se3, AdjointIsAHomomorphismAndPreservesBrackets) {
  std::mt19937 rng(9);
  for (int t = 0; t < kTrials; ++t) {
    const SE3 C1 = randomSE3(rng), C2 = randomSE3(rng);
    EXPECT_MATRIX_NEAR((C1 * C2).adjointMatrix(), C1.adjointMatrix() * C2.adjointMatrix(), 1e-13);
    const Vec6 X = randomScrew(rng), Y = randomScrew(rng);
    EXPECT_MATRIX_NEAR(C1.actScrew(screwjet::lieBracket(X, Y)),
                       screwjet::lieBracket(C1.actScrew(X), C1.actScrew(Y)), 1e-12);
  }
}

TEST(Se3, InverseAndComposition) {
  std::mt19937 rng(10);
  for (int t = 0; t < kTrials; ++t) {
    const SE3 C1 = randomSE3(rng), C2 = randomSE3(rng);
    EXPECT_MATRIX_NEAR((C1 * C2).homogeneous(), C1.homogeneous() * C2.homogeneous(), 1e-14);
    EXPECT_MATRIX_NEAR(C1.inverse().homogeneous(), C1.homogeneous().inverse(), 1e-13);
    EXPECT_MATRIX_NEAR((C1 * C1.inverse()).homogeneous(), Mat4::Identity(), 1e-14);
    EXPECT_MATRIX_NEAR((C1.inverse() * C1).homogeneous(), Mat4::Identity(), 1e-14);
    EXPECT_MATRIX_NEAR(SE3::fromHomogeneous(C1.homogeneous()).homogeneous(), C1.homogeneous(), 0.0);
  }
  EXPECT_MATRIX_NEAR(SE3::Identity().homogeneous(), Mat4::Identity(), 0.0);
}

// The closed-form joint exponentials against Eigen's Pade matrix exponential of hat(X) t.
TEST(Se3, ExpScrewMatchesMatrixExponential) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double ts[] = {0.0, 1e-9, -0.3, 0.8, 2.5, -3.1, 7.0};
  for (int t = 0; t < 20; ++t) {
    const Vec3 w = randomUnit(rng);
    const Vec3 p(uni(rng), uni(rng), uni(rng));
    const double h = 0.4 * uni(rng);
    const Vec6 revolute = screwjet::revoluteScrew<double>(w, p);
    const Vec6 helical = screwjet::helicalScrew<double>(w, p, h);
    const Vec6 prismatic = screwjet::prismaticScrew<double>(w);
    for (double s : ts) {
      EXPECT_MATRIX_NEAR(screwjet::expScrew(revolute, s, false).homogeneous(), expRef(revolute, s),
                         1e-13);
      EXPECT_MATRIX_NEAR(screwjet::expScrew(helical, s, false).homogeneous(), expRef(helical, s),
                         1e-13);
      EXPECT_MATRIX_NEAR(screwjet::expScrew(prismatic, s, true).homogeneous(), expRef(prismatic, s),
                         1e-13);
    }
  }
}

// Independent of MatrixFunctions: the truncated series sum_k (hat(X) t)^k / k! for small t.
TEST(Se3, ExpScrewMatchesTruncatedSeries) {
  std::mt19937 rng(12);
  for (int t = 0; t < 10; ++t) {
    const Vec6 X =
        screwjet::helicalScrew<double>(randomUnit(rng), randomScrew(rng).head<3>(), 0.25);
    const double s = 0.37;
    Mat4 term = Mat4::Identity(), sum = Mat4::Identity();
    for (int k = 1; k < 30; ++k) {
      term = term * hatRef(X) * s / double(k);
      sum += term;
    }
    EXPECT_MATRIX_NEAR(screwjet::expScrew(X, s, false).homogeneous(), sum, 1e-13);
  }
}

TEST(Se3, ExpScrewIsAOneParameterGroup) {
  std::mt19937 rng(13);
  const Vec6 X = screwjet::helicalScrew<double>(randomUnit(rng), randomScrew(rng).head<3>(), -0.2);
  const SE3 a = screwjet::expScrew(X, 0.4, false), b = screwjet::expScrew(X, 1.1, false);
  EXPECT_MATRIX_NEAR((a * b).homogeneous(), screwjet::expScrew(X, 1.5, false).homogeneous(), 1e-13);
  EXPECT_MATRIX_NEAR((a * screwjet::expScrew(X, -0.4, false)).homogeneous(), Mat4::Identity(),
                     1e-14);
  // d/dt exp(hat(X) t) = hat(X) exp(hat(X) t)
  const Eigen::VectorXd t0 = Eigen::VectorXd::Constant(1, 0.9);
  const Eigen::MatrixXd d = centralDifference(
      [&](const Eigen::VectorXd& t) {
        return Mat4(screwjet::expScrew(X, t(0), false).homogeneous());
      },
      t0, 0);
  EXPECT_MATRIX_NEAR(d, hatRef(X) * screwjet::expScrew(X, 0.9, false).homogeneous(), 1e-10);
}

TEST(Se3, JointScrewConstructors) {
  const Vec3 w(0, 0, 1), p(1, 2, 3), u(1, 0, 0);
  Vec6 r;
  r << w, p.cross(w);
  EXPECT_MATRIX_NEAR(screwjet::revoluteScrew<double>(w, p), r, 0.0);
  Vec6 pr;
  pr << 0, 0, 0, u;
  EXPECT_MATRIX_NEAR(screwjet::prismaticScrew<double>(u), pr, 0.0);
  Vec6 hx = r;
  hx.tail<3>() += 0.5 * w;
  EXPECT_MATRIX_NEAR(screwjet::helicalScrew<double>(w, p, 0.5), hx, 0.0);
  // The pitch of a helical screw is w . v
  EXPECT_DOUBLE_EQ(hx.head<3>().dot(hx.tail<3>()), 0.5);
}

// Forward kinematics multiplies by the joint offsets skipping their exact zeros
// (core/rotation_shape.hpp): the shape must be read right and the product must equal the
// full product exactly.
TEST(Se3, ShapedRotationProductIsTheFullProduct) {
  using screwjet::RotationShape;
  std::mt19937 rng(11);
  auto aboutX = [](double a) {
    Mat3 R;
    R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    return R;
  };
  Mat3 nearly_about_x = aboutX(0.3);
  nearly_about_x(0, 1) = 1e-300;  // not an exact zero: must not be skipped
  const std::vector<std::pair<Mat3, RotationShape>> cases = {
      {Mat3::Identity(), RotationShape::Identity},
      {aboutX(M_PI / 2), RotationShape::AboutX},  // cos(pi/2) = 6e-17, as DH tables give
      {aboutX(-1.1), RotationShape::AboutX},
      {nearly_about_x, RotationShape::General},
      {randomSE3(rng).R, RotationShape::General},
  };
  for (const auto& [B, shape] : cases) {
    EXPECT_EQ(screwjet::internal::rotationShape(B), shape) << B;
    for (int t = 0; t < kTrials; ++t) {
      const Mat3 A = randomSE3(rng).R;
      Mat3 out = Mat3::Constant(std::nan(""));
      screwjet::internal::multiplyByShaped(out, A, B, shape);
      const Mat3 full = A * B;
      EXPECT_TRUE((out.array() == full.array()).all()) << out - full;
    }
  }
}

}  // namespace

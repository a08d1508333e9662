// SPDX-License-Identifier: BSD-3-Clause
// ChainTpl (model/chain.hpp) and chainFromDH (model/dh.hpp): round trips, kinds, validation.
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
using screwjet::Chain;
using screwjet::DHConvention;

std::vector<Mat4> relativePlacements(const Chain& c) {
  std::vector<Mat4> out;
  for (int r = 0; r < c.dof(); ++r) out.push_back(c.relativePlacement(r).homogeneous());
  return out;
}

std::vector<Mat4> referencePlacements(const Chain& c) {
  std::vector<Mat4> out;
  for (int r = 0; r < c.dof(); ++r) out.push_back(c.referencePlacement(r).homogeneous());
  return out;
}

// ---------------------------------------------------------------------------------------------
// Both descriptions (MATH.md §2)
// ---------------------------------------------------------------------------------------------

TEST(Chain, FromSpatialKeepsTheInputsAndDerivesTheBodyDescription) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto spec = randomChainSpec(6, seed);
    const Chain c = makeChain(spec);
    ASSERT_EQ(c.dof(), 6);
    EXPECT_MATRIX_NEAR(c.spatialScrewsAtZero(), spec.screws, 1e-15);
    EXPECT_MATRIX_NEAR(c.home().homogeneous(), spec.home, 0.0);
    Mat4 A = Mat4::Identity();
    for (int r = 0; r < c.dof(); ++r) {
      EXPECT_MATRIX_NEAR(c.referencePlacement(r).homogeneous(), spec.body_poses[std::size_t(r)],
                         0.0);
      // A_r = B_0 ... B_r and Y_r = Ad(A_r) X_r
      A = A * c.relativePlacement(r).homogeneous();
      EXPECT_MATRIX_NEAR(A, spec.body_poses[std::size_t(r)], 1e-14);
      EXPECT_MATRIX_NEAR(Vec6(adjointRef(spec.body_poses[std::size_t(r)]) * c.bodyScrews().col(r)),
                         spec.screws.col(r), 1e-14);
    }
    // home = A_{n-1} tip
    EXPECT_MATRIX_NEAR(Mat4(spec.body_poses.back() * c.tip().homogeneous()), spec.home, 1e-14);
  }
}

TEST(Chain, SpatialToBodyToSpatialRoundTrip) {
  for (unsigned seed = 10; seed < 20; ++seed) {
    const auto spec = randomChainSpec(7, seed);
    const Chain s = makeChain(spec);
    const Chain b =
        Chain::fromBody(s.bodyScrews(), relativePlacements(s), s.tip().homogeneous(), spec.kinds);
    EXPECT_MATRIX_NEAR(b.spatialScrewsAtZero(), spec.screws, 1e-13);
    EXPECT_MATRIX_NEAR(b.bodyScrews(), s.bodyScrews(), 1e-13);
    EXPECT_MATRIX_NEAR(b.home().homogeneous(), spec.home, 1e-13);
    EXPECT_MATRIX_NEAR(b.tip().homogeneous(), s.tip().homogeneous(), 1e-13);
    for (int r = 0; r < 7; ++r) {
      EXPECT_MATRIX_NEAR(b.referencePlacement(r).homogeneous(), spec.body_poses[std::size_t(r)],
                         1e-13);
      EXPECT_MATRIX_NEAR(b.relativePlacement(r).homogeneous(), s.relativePlacement(r).homogeneous(),
                         1e-13);
      EXPECT_EQ(b.jointType(r), s.jointType(r));
      EXPECT_NEAR(b.pitch(r), s.pitch(r), 1e-13);
    }
  }
}

TEST(Chain, BodyToSpatialToBodyRoundTrip) {
  for (unsigned seed = 20; seed < 30; ++seed) {
    // A body-fixed description: screws in their own frames, relative offsets, a tip.
    const auto spec = randomChainSpec(5, seed);  // reuse its screws as X_r
    std::mt19937 rng(seed);
    std::vector<Mat4> offsets;
    for (int r = 0; r < 5; ++r) offsets.push_back(randomPose(rng, 0.5));
    const Mat4 tip = randomPose(rng);
    const Chain b = Chain::fromBody(spec.screws, offsets, tip);
    EXPECT_MATRIX_NEAR(b.bodyScrews(), spec.screws, 1e-15);
    EXPECT_MATRIX_NEAR(b.tip().homogeneous(), tip, 0.0);
    Mat4 A = Mat4::Identity();
    for (int r = 0; r < 5; ++r) {
      A = A * offsets[std::size_t(r)];
      EXPECT_MATRIX_NEAR(b.referencePlacement(r).homogeneous(), A, 1e-14);
      EXPECT_MATRIX_NEAR(b.spatialScrewsAtZero().col(r), Vec6(adjointRef(A) * spec.screws.col(r)),
                         1e-14);
    }
    EXPECT_MATRIX_NEAR(b.home().homogeneous(), Mat4(A * tip), 1e-14);

    const Chain s =
        Chain::fromSpatial(b.spatialScrewsAtZero(), b.home().homogeneous(), referencePlacements(b));
    EXPECT_MATRIX_NEAR(s.bodyScrews(), spec.screws, 1e-13);
    EXPECT_MATRIX_NEAR(s.tip().homogeneous(), tip, 1e-13);
    for (int r = 0; r < 5; ++r) {
      EXPECT_MATRIX_NEAR(s.relativePlacement(r).homogeneous(), offsets[std::size_t(r)], 1e-13);
      EXPECT_EQ(s.jointType(r), b.jointType(r));
    }
  }
}

TEST(Chain, DefaultBodyPosesAndTip) {
  const auto spec = randomChainSpec(4, 3);
  const Chain s = Chain::fromSpatial(spec.screws, spec.home);
  for (int r = 0; r < 4; ++r) {
    EXPECT_MATRIX_NEAR(s.referencePlacement(r).homogeneous(), spec.home, 0.0);
  }
  EXPECT_MATRIX_NEAR(s.tip().homogeneous(), Mat4::Identity(), 1e-15);
  const Chain b = Chain::fromBody(spec.screws, spec.body_poses);
  EXPECT_MATRIX_NEAR(b.tip().homogeneous(), Mat4::Identity(), 0.0);
  EXPECT_MATRIX_NEAR(b.home().homogeneous(), b.referencePlacement(3).homogeneous(), 0.0);
}

TEST(Chain, RelativePlacementIndexIsChecked) {
  const Chain c = makeChain(randomChainSpec(3, 1));
  EXPECT_THROW(c.relativePlacement(3), std::out_of_range);
  EXPECT_THROW(c.referencePlacement(-1), std::out_of_range);
  EXPECT_THROW(c.jointType(5), std::out_of_range);
}

// ---------------------------------------------------------------------------------------------
// Joint kinds
// ---------------------------------------------------------------------------------------------

Mat6X screwsOf(std::initializer_list<Vec6> list) {
  Mat6X m(6, Eigen::Index(list.size()));
  Eigen::Index c = 0;
  for (const Vec6& X : list) m.col(c++) = X;
  return m;
}

TEST(Chain, InfersJointKindsAndPitches) {
  const Vec3 w = Vec3(1, 2, 2) / 3.0, p(0.3, -0.2, 0.5);
  Vec6 R, P, H;
  R << w, p.cross(w);
  P << 0, 0, 0, Vec3(0, 0.6, 0.8);
  H << w, p.cross(w) - 0.35 * w;
  const Chain c = Chain::fromSpatial(screwsOf({R, P, H}), Mat4::Identity());
  EXPECT_EQ(c.jointType(0), JointType::Revolute);
  EXPECT_EQ(c.jointType(1), JointType::Prismatic);
  EXPECT_EQ(c.jointType(2), JointType::Helical);
  EXPECT_FALSE(c.isPrismatic(0));
  EXPECT_TRUE(c.isPrismatic(1));
  EXPECT_DOUBLE_EQ(c.pitch(0), 0.0);
  EXPECT_DOUBLE_EQ(c.pitch(1), 0.0);
  EXPECT_NEAR(c.pitch(2), -0.35, 1e-15);

  // The random factory's kinds are inferred back.
  const auto spec = randomChainSpec(9, 4);
  const Chain r = Chain::fromSpatial(spec.screws, spec.home, spec.body_poses);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(r.jointType(i), spec.kinds[std::size_t(i)]) << "joint " << i;
    EXPECT_NEAR(r.pitch(i), spec.pitches[std::size_t(i)], 1e-14) << "joint " << i;
  }
}

TEST(Chain, NormalisesAxesWithinTolerance) {
  const Vec3 w = Vec3(0, 0.6, 0.8), p(1, 0, 0);
  Vec6 H;
  H << w, p.cross(w) + 0.2 * w;
  Vec6 Pn;  // prismatic with a tiny rotational part (below the 1e-6 tolerance)
  Pn << 1e-9, 0, 0, Vec3(0, 0, 1) * (1 + 5e-7);
  const Chain c = Chain::fromSpatial(screwsOf({Vec6(H * (1 + 4e-7)), Pn}), Mat4::Identity());
  EXPECT_NEAR(c.spatialScrewsAtZero().col(0).head<3>().norm(), 1.0, 1e-15);
  EXPECT_MATRIX_NEAR(c.spatialScrewsAtZero().col(0), H, 1e-15);  // w and v scaled together
  EXPECT_NEAR(c.pitch(0), 0.2, 1e-15);
  EXPECT_EQ(c.jointType(1), JointType::Prismatic);
  Vec6 expected;
  expected << 0, 0, 0, 0, 0, 1;
  EXPECT_MATRIX_NEAR(c.spatialScrewsAtZero().col(1), expected, 1e-15);
  EXPECT_EQ(c.spatialScrewsAtZero()(0, 1), 0.0);  // exactly zero, not 1e-9
}

TEST(Chain, DeclaredKindsAreChecked) {
  const Vec3 w(0, 0, 1), p(1, 0, 0);
  Vec6 R, P, H;
  R << w, p.cross(w);
  P << 0, 0, 0, 1, 0, 0;
  H << w, p.cross(w) + 0.1 * w;
  const Mat6X Y = screwsOf({R, P, H});
  const Mat4 I = Mat4::Identity();
  const Chain ok =
      Chain::fromSpatial(Y, I, {}, {JointType::Revolute, JointType::Prismatic, JointType::Helical});
  EXPECT_EQ(ok.jointType(2), JointType::Helical);
  // A helical joint of pitch 0 is allowed when asked for.
  const Chain zero_pitch = Chain::fromSpatial(screwsOf({R}), I, {}, {JointType::Helical});
  EXPECT_EQ(zero_pitch.jointType(0), JointType::Helical);
  EXPECT_DOUBLE_EQ(zero_pitch.pitch(0), 0.0);
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({R}), I, {}, {JointType::Prismatic}),
                          "joint 0: declared prismatic but the screw is revolute");
  EXPECT_INVALID_ARGUMENT(
      Chain::fromSpatial(screwsOf({R, H}), I, {}, {JointType::Revolute, JointType::Revolute}),
      "joint 1: declared revolute but the screw is helical");
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({P}), I, {}, {JointType::Revolute}),
                          "declared revolute but the screw is prismatic");
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(screwsOf({P}), {I}, std::nullopt, {JointType::Helical}),
                          "declared helical");
}

// ---------------------------------------------------------------------------------------------
// Validation errors: std::invalid_argument with a message
// ---------------------------------------------------------------------------------------------

TEST(Chain, RejectsBadScrews) {
  const Mat4 I = Mat4::Identity();
  Vec6 ok;
  ok << 0, 0, 1, 0, 0, 0;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({ok, Vec6::Zero()}), I),
                          "joint 1: zero screw");
  Vec6 long_axis;
  long_axis << 0, 0, 2, 0, 1, 0;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({long_axis}), I),
                          "rotation axis has length 2");
  Vec6 short_axis;
  short_axis << 0, 0.5, 0, 0, 0, 0;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({short_axis}), I),
                          "rotation axis has length");
  Vec6 long_slide;
  long_slide << 0, 0, 0, 0, 3, 0;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({long_slide}), I),
                          "prismatic direction has length 3");
  Vec6 nan = ok;
  nan(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(screwsOf({ok, ok, nan}), I),
                          "joint 2: screw has non-finite entries");
  Vec6 inf = ok;
  inf(0) = std::numeric_limits<double>::infinity();
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(screwsOf({inf}), {I}), "non-finite");
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Mat6X(6, 0), I), "at least one joint");
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(Mat6X(6, 0), {}), "at least one joint");
}

TEST(Chain, RejectsBadPoses) {
  Vec6 X;
  X << 0, 0, 1, 0, 0, 0;
  const Mat6X Y = screwsOf({X, X});
  const Mat4 I = Mat4::Identity();

  Mat4 nan = I;
  nan(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, nan), "home: pose has non-finite entries");

  Mat4 scaled = I;
  scaled.topLeftCorner<3, 3>() *= 1.1;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, scaled), "home: rotation block is not orthonormal");

  Mat4 sheared = I;
  sheared(0, 1) = 0.2;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, I, {I, sheared}),
                          "body_poses[1]: rotation block is not orthonormal");

  Mat4 reflection = I;
  reflection(2, 2) = -1;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, reflection), "home: rotation block has det -1");
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(Y, {I, reflection}),
                          "offsets[1]: rotation block has det -1");

  Mat4 last_row = I;
  last_row(3, 0) = 0.5;
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, last_row), "last row");
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(Y, {I, I}, last_row), "tip: last row");
  Mat4 projective = I;
  projective(3, 3) = 2;
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(Y, {projective, I}), "offsets[0]: last row");
}

TEST(Chain, RejectsMismatchedSizes) {
  Vec6 X;
  X << 0, 0, 1, 0, 0, 0;
  const Mat6X Y = screwsOf({X, X, X});
  const Mat4 I = Mat4::Identity();
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, I, {I, I}), "body_poses: expected 3 poses");
  EXPECT_INVALID_ARGUMENT(Chain::fromSpatial(Y, I, {}, {JointType::Revolute}),
                          "kinds: expected 3 joint kinds, got 1");
  EXPECT_INVALID_ARGUMENT(Chain::fromBody(Y, {I}), "offsets: expected 3 poses");
  EXPECT_INVALID_ARGUMENT(
      Chain::fromBody(Y, {I, I, I}, std::nullopt, {JointType::Revolute, JointType::Revolute}),
      "kinds: expected 3");
}

TEST(Chain, AcceptsNearlyRigidPosesAndProjectsThem) {
  std::mt19937 rng(5);
  Mat4 home = randomPose(rng);
  home.topLeftCorner<3, 3>() *= (1 + 3e-7);  // within the 1e-6 tolerance
  Vec6 X;
  X << 0, 0, 1, 0, 0, 0;
  const Chain c = Chain::fromSpatial(screwsOf({X}), home);
  const Mat3 R = c.home().R;
  EXPECT_MATRIX_NEAR(Mat3(R.transpose() * R), Mat3::Identity(), 1e-15);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  EXPECT_MATRIX_NEAR(R, home.block(0, 0, 3, 3), 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Denavit-Hartenberg tables
// ---------------------------------------------------------------------------------------------

using DHTable = Eigen::Matrix<double, Eigen::Dynamic, 4>;

// RotZ(theta) TransZ(d) TransX(a) RotX(alpha), written out.
Mat4 standardDH(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha),
               sa = std::sin(alpha);
  Mat4 T;
  T << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return T;
}

// RotX(alpha) TransX(a) RotZ(theta) TransZ(d) (Craig), written out.
Mat4 modifiedDH(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha),
               sa = std::sin(alpha);
  Mat4 T;
  T << ct, -st, 0, a,                  //
      st * ca, ct * ca, -sa, -sa * d,  //
      st * sa, ct * sa, ca, ca * d,    //
      0, 0, 0, 1;
  return T;
}

DHTable randomDHTable(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> ang(-3.0, 3.0), len(-0.8, 0.8);
  DHTable t(n, 4);
  for (int r = 0; r < n; ++r) t.row(r) << ang(rng), len(rng), len(rng), ang(rng);
  return t;
}

class DHTest : public ::testing::TestWithParam<DHConvention> {};

TEST_P(DHTest, ForwardKinematicsIsTheProductOfDHMatrices) {
  const DHConvention conv = GetParam();
  std::mt19937 rng(conv == DHConvention::Standard ? 100 : 200);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 6;
    const DHTable table = randomDHTable(n, rng);
    std::vector<bool> prismatic(std::size_t(n), false);
    prismatic[1] = true;
    prismatic[std::size_t(trial % n)] = true;
    const std::optional<Mat4> tip =
        trial % 2 == 0 ? std::optional<Mat4>(randomPose(rng)) : std::optional<Mat4>();
    const Chain chain = screwjet::chainFromDH(table, conv, prismatic, tip);
    for (int r = 0; r < n; ++r) {
      EXPECT_EQ(chain.jointType(r),
                prismatic[std::size_t(r)] ? JointType::Prismatic : JointType::Revolute);
    }
    const Eigen::VectorXd q = randomConfiguration(n, 1000 + unsigned(trial));
    screwjet::Data data(chain, 0);
    screwjet::forwardKinematics(chain, data, q);
    Mat4 T = Mat4::Identity();
    for (int r = 0; r < n; ++r) {
      const bool slide = prismatic[std::size_t(r)];
      const double theta = table(r, 0) + (slide ? 0.0 : q(r));
      const double d = table(r, 1) + (slide ? q(r) : 0.0);
      T = T
          * (conv == DHConvention::Standard ? standardDH(theta, d, table(r, 2), table(r, 3))
                                            : modifiedDH(theta, d, table(r, 2), table(r, 3)));
      // body r's frame is DH frame r
      EXPECT_MATRIX_NEAR(data.poses[std::size_t(r)].homogeneous(), T, 1e-13) << "frame " << r;
    }
    const Mat4 expected = tip ? Mat4(T * *tip) : T;
    EXPECT_MATRIX_NEAR(screwjet::forwardKinematics(chain, q), expected, 1e-13);
  }
}

TEST_P(DHTest, AllRevoluteByDefault) {
  std::mt19937 rng(7);
  const DHTable table = randomDHTable(3, rng);
  const Chain chain = screwjet::chainFromDH(table, GetParam());
  for (int r = 0; r < 3; ++r) EXPECT_EQ(chain.jointType(r), JointType::Revolute);
  // At q = 0 the home pose is the product of the DH matrices of the offsets.
  Mat4 T = Mat4::Identity();
  for (int r = 0; r < 3; ++r) {
    T = T
        * (GetParam() == DHConvention::Standard
               ? standardDH(table(r, 0), table(r, 1), table(r, 2), table(r, 3))
               : modifiedDH(table(r, 0), table(r, 1), table(r, 2), table(r, 3)));
  }
  EXPECT_MATRIX_NEAR(chain.home().homogeneous(), T, 1e-14);
}

INSTANTIATE_TEST_SUITE_P(Conventions,
                         DHTest,
                         ::testing::Values(DHConvention::Standard, DHConvention::Modified),
                         [](const ::testing::TestParamInfo<DHConvention>& param_info) {
                           return param_info.param == DHConvention::Standard ? "Standard"
                                                                             : "Modified";
                         });

// Textbook planar 2R arm: tip at (a1 c1 + a2 c12, a1 s1 + a2 s12, 0).
TEST(DH, PlanarTwoLinkArm) {
  DHTable table(2, 4);
  table << 0, 0, 0.7, 0,  //
      0, 0, 0.4, 0;
  const Chain chain = screwjet::chainFromDH(table, DHConvention::Standard);
  Eigen::VectorXd q(2);
  q << 0.6, -1.1;
  const Mat4 f = screwjet::forwardKinematics(chain, q);
  EXPECT_NEAR(f(0, 3), 0.7 * std::cos(0.6) + 0.4 * std::cos(0.6 - 1.1), 1e-15);
  EXPECT_NEAR(f(1, 3), 0.7 * std::sin(0.6) + 0.4 * std::sin(0.6 - 1.1), 1e-15);
  EXPECT_NEAR(f(2, 3), 0.0, 1e-15);
  EXPECT_NEAR(std::atan2(f(1, 0), f(0, 0)), 0.6 - 1.1, 1e-15);
}

TEST(DH, RejectsBadTables) {
  EXPECT_INVALID_ARGUMENT(screwjet::chainFromDH(DHTable(0, 4), DHConvention::Standard),
                          "DH table: expected at least one row");
  DHTable nan = DHTable::Zero(2, 4);
  nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID_ARGUMENT(screwjet::chainFromDH(nan, DHConvention::Modified), "NaN");
  EXPECT_INVALID_ARGUMENT(
      screwjet::chainFromDH(DHTable(DHTable::Zero(2, 4)), DHConvention::Standard, {true}),
      "DH joint types: expected 2 entries, got 1");
}

}  // namespace

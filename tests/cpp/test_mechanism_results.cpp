// The result types of the mechanism analyses and the public entries the bindings call:
// LoopTpl::fromChain, computeMotionSpace, LieClosureTpl::tol and computeQuadricCone.
#include <gtest/gtest.h>

#include <screwjet/screwjet.hpp>
#include <stdexcept>
#include <vector>

namespace {

using screwjet::Chain;
using screwjet::Loop;
using screwjet::Matrix6X;
using V3 = Eigen::Vector3d;

// A flat parallelogram loop: revolutes about z through (0,0), (1,0), (3,0), (2,0).
Matrix6X<double> flatScrews() {
  Matrix6X<double> Y(6, 4);
  const double xs[] = {0, 1, 3, 2};
  for (int i = 0; i < 4; ++i)
    Y.col(i) = screwjet::revoluteScrew<double>(V3(0, 0, 1), V3(xs[i], 0, 0));
  return Y;
}

TEST(MechanismResults, LoopFromChainKeepsAMatchingChain) {
  const Matrix6X<double> Y = flatScrews();
  const Loop built = Loop::fromSpatial(Y);
  const Loop again = Loop::fromChain(built.chain(), Y);
  EXPECT_EQ(again.dof(), 4);
  EXPECT_EQ(again.screws(), Y);
  EXPECT_EQ(again.chain().spatialScrewsAtZero(), built.chain().spatialScrewsAtZero());
  // axes 1e-9 off unit length: the chain rescales them, and the loop accepts its own chain
  const Matrix6X<double> scaled = Y * (1 + 1e-9);
  EXPECT_EQ(Loop::fromChain(Loop::fromSpatial(scaled).chain(), scaled).dof(), 4);
}

TEST(MechanismResults, LoopFromChainRefusesOtherChains) {
  const Matrix6X<double> Y = flatScrews();
  const Chain fewer = Chain::fromSpatial(Y.leftCols(3), Eigen::Matrix4d::Identity());
  EXPECT_THROW(Loop::fromChain(fewer, Y), std::invalid_argument);
  Matrix6X<double> moved = Y;
  moved.col(2) = screwjet::revoluteScrew<double>(V3(0, 0, 1), V3(4, 0, 0));
  const Chain other = Chain::fromSpatial(moved, Eigen::Matrix4d::Identity());
  EXPECT_THROW(Loop::fromChain(other, Y), std::invalid_argument);
  Eigen::Matrix4d home = Eigen::Matrix4d::Identity();
  home(0, 3) = 1e-6;
  EXPECT_THROW(Loop::fromChain(Chain::fromSpatial(Y, home), Y), std::invalid_argument);
  Matrix6X<double> bad = Y;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(Loop::fromChain(other, bad), std::invalid_argument);
}

TEST(MechanismResults, MotionSpaceCarriesItsParameters) {
  // two skew revolutes: S_0, S_1, [S_0, S_1], [S_0, [S_0, S_1]] span 4 dimensions
  Matrix6X<double> Y(6, 2);
  Y.col(0) = screwjet::revoluteScrew<double>(V3(0, 0, 1), V3(0, 0, 0));
  Y.col(1) = screwjet::revoluteScrew<double>(V3(1, 0, 0.3).normalized(), V3(0, 1, 0));
  const Chain chain = Chain::fromSpatial(Y, Eigen::Matrix4d::Identity());
  const Eigen::Vector2d q(0.3, -0.7);
  const auto ms = screwjet::computeMotionSpace(chain, q, 3, 1e-10);
  EXPECT_EQ(ms.dim, 4);
  EXPECT_EQ(ms.order, 3);
  EXPECT_EQ(ms.tol, 1e-10);
  EXPECT_EQ(ms.basis, screwjet::motionSpace(chain, q, 3, 1e-10));
  EXPECT_EQ(screwjet::lieClosure<double>(Y, 1e-7).tol, 1e-7);
}

TEST(MechanismResults, ComputeQuadricConeIsThePublicEntry) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(0, 1) = A(1, 0) = 0.5;  // a1 a2 = 0: two planes
  const auto cone = screwjet::computeQuadricCone<double>({A}, 1e-8);
  EXPECT_EQ(cone.cone_dim, 0);
  EXPECT_EQ(cone.spaces.size(), 2u);
  EXPECT_THROW(screwjet::computeQuadricCone<double>({}, 1e-8), std::invalid_argument);
}

}  // namespace

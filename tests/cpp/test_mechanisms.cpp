// Mechanism analyses (MATH.md §7.2-7.4) on classic cases whose answers follow from geometry:
// singularity escape of serial arms, and the local mobility of closed loops.
#include <gtest/gtest.h>

#include <cmath>
#include <screwjet/screwjet.hpp>
#include <vector>

#include "test_utils.hpp"

namespace {

using screwjet::Chain;
using screwjet::EscapeSide;
using screwjet::EscapeTask;
using screwjet::Matrix4;
using screwjet::Matrix6X;
using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using V3 = Eigen::Vector3d;

screwjet::Vector6<double> rev(const V3& w, const V3& p) {
  return screwjet::revoluteScrew<double>(w.normalized(), p);
}

Matrix6X<double> columns(const std::vector<screwjet::Vector6<double>>& cols) {
  Matrix6X<double> M(6, Eigen::Index(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) M.col(Eigen::Index(c)) = cols[c];
  return M;
}

// |cos| of the angle between two vectors is 1.
bool sameLine(const VecX& x, const VecX& y, double tol = 1e-8) {
  return std::abs(std::abs(x.dot(y)) / (x.norm() * y.norm()) - 1.0) < tol;
}

Chain planar3RForClosure() {
  const V3 z(0, 0, 1);
  return Chain::fromSpatial(columns({rev(z, V3(0, 0, 0)), rev(z, V3(1, 0, 0)), rev(z, V3(2, 0, 0))}),
                            Matrix4<double>::Identity());
}

// ---------------------------------------------------------------------------------------------
// lie closure conventions shared with the Python API
// ---------------------------------------------------------------------------------------------

TEST(LieClosureConventions, DirectionsHaveTheirLargestComponentPositive) {
  // A translation along (1, -2, 0): the direction is -(1, -2, 0) / sqrt(5), whose largest
  // component (+2 / sqrt(5)) is positive.
  const auto p = screwjet::lieClosure<double>(columns({screwjet::prismaticScrew<double>(V3(1, -2, 0).normalized())}));
  EXPECT_EQ(p.kind, screwjet::SubgroupKind::Prismatic);
  EXPECT_LT((*p.direction - V3(-1, 2, 0) / std::sqrt(5.0)).norm(), 1e-12);
  // A revolute axis (0, 0, -1) through (1, 2, 5): direction +z, foot point (1, 2, 0).
  const auto r = screwjet::lieClosure<double>(columns({rev(V3(0, 0, -1), V3(1, 2, 5))}));
  EXPECT_LT((*r.direction - V3(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((*r.point - V3(1, 2, 0)).norm(), 1e-12);
  EXPECT_EQ(*r.pitch, 0.0);
  EXPECT_THROW(screwjet::lieClosure<double>(Matrix6X<double>(6, 0)), std::invalid_argument);
  const Matrix6X<double> one = columns({rev(V3(0, 0, 1), V3::Zero())});
  EXPECT_THROW(screwjet::motionSpace(planar3RForClosure(), Eigen::Vector3d::Zero().eval(), 9), std::invalid_argument);
  EXPECT_THROW(screwjet::lieClosure<double>(one, 1.5), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// singularity escape
// ---------------------------------------------------------------------------------------------

// Three unit links along x at q = 0 (stretched), revolute about z, tip at (3, 0, 0).
Chain planar3R() {
  const V3 z(0, 0, 1);
  Matrix4<double> home = Matrix4<double>::Identity();
  home(0, 3) = 3.0;
  return Chain::fromSpatial(columns({rev(z, V3(0, 0, 0)), rev(z, V3(1, 0, 0)), rev(z, V3(2, 0, 0))}), home);
}

// Shoulder z, two pitch joints y, a wrist x-y-x centred at c: at q5 = 0 axes 4 and 6 coincide.
Chain arm6R() {
  const double h = 0.4, l1 = 0.5, l2 = 0.45;
  const V3 c(l2, 0, h + l1), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  Matrix4<double> home = Matrix4<double>::Identity();
  home.block<3, 1>(0, 3) = c + V3(0.1, 0, 0);
  return Chain::fromSpatial(columns({rev(z, V3::Zero()), rev(y, V3(0, 0, h)), rev(y, V3(0, 0, h + l1)),
                                     rev(x, c), rev(y, c), rev(x, c)}),
                            home);
}

TEST(SingularityEscape, StretchedPlanarArmMovesInwardOnly) {
  const Chain chain = planar3R();
  const auto r = screwjet::singularityEscape(chain, Eigen::Vector3d::Zero().eval(), EscapeTask::Position);
  // Every joint velocity moves the tip along y: rank 1, complement span{x, z}.
  EXPECT_EQ(r.rank, 1);
  ASSERT_EQ(r.directions.rows(), 3);
  ASSERT_EQ(r.directions.cols(), 2);
  ASSERT_EQ(r.sides.size(), 2u);
  EXPECT_EQ(r.sides[0], EscapeSide::OneSided);
  EXPECT_EQ(r.sides[1], EscapeSide::Undetermined);  // z: a planar arm never leaves its plane
  EXPECT_LT((r.directions.col(0) - V3(-1, 0, 0)).norm(), 1e-12);  // inward
  EXPECT_NEAR(std::abs(r.directions(2, 1)), 1.0, 1e-12);
  // p_x = cos q1 + cos(q1 + q2) + cos(q1 + q2 + q3), so -D^2 p_x[x, x] = x1^2 + (x1 + x2)^2 +
  // (x1 + x2 + x3)^2 = |L x|^2 with L the lower triangle of ones.
  const Eigen::Matrix3d L = Eigen::Matrix3d::Ones().triangularView<Eigen::Lower>();
  EXPECT_LT((r.forms[0] - L.transpose() * L).norm(), 1e-12);
  EXPECT_LT(r.forms[1].norm(), 1e-12);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("third order"), std::string::npos);
  // The reach is 3: no small joint motion gets the tip further out.
  std::mt19937 gen(5);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d dq(0.05 * normal(gen), 0.05 * normal(gen), 0.05 * normal(gen));
    EXPECT_LE(screwjet::forwardKinematics(chain, dq)(0, 3), 3.0);
  }
}

TEST(SingularityEscape, PositionFormsAreSecondDifferencesOfThePoint) {
  const Chain chain = planar3R();
  const V3 point(0.5, 0.2, 0.0);
  const Eigen::Vector3d q(0.3, 0.8, -0.5);
  const auto r = screwjet::singularityEscape(chain, q, EscapeTask::Position, std::optional<V3>(point));
  EXPECT_EQ(r.rank, 2);  // bent: only z is missing
  ASSERT_EQ(r.directions.cols(), 1);
  EXPECT_NEAR(std::abs(r.directions(2, 0)), 1.0, 1e-12);
  EXPECT_EQ(r.sides[0], EscapeSide::Undetermined);
  // At the stretched configuration the forms are u . D^2 p[x, x]: compare with central second
  // differences of the point along straight joint lines.
  const auto s = screwjet::singularityEscape(chain, Eigen::Vector3d::Zero().eval(), EscapeTask::Position,
                                             std::optional<V3>(point));
  auto at = [&](const Eigen::Vector3d& qq) {
    const Matrix4<double> T = screwjet::forwardKinematics(chain, qq);
    return V3(T.block<3, 3>(0, 0) * point + T.block<3, 1>(0, 3));
  };
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.7, 0.2),
                                  Eigen::Vector3d(-0.5, 0.1, 0.9)}) {
    const double t = 1e-4;
    const V3 d2 = (at(t * x) - 2 * at(Eigen::Vector3d::Zero()) + at(-t * x)) / (t * t);
    for (Eigen::Index l = 0; l < s.directions.cols(); ++l) {
      EXPECT_NEAR(s.directions.col(l).dot(d2), x.dot(s.forms[std::size_t(l)] * x), 1e-6);
    }
  }
}

TEST(SingularityEscape, PoseTaskOnTheStretchedArm) {
  const Chain chain = planar3R();
  const Eigen::Vector3d q = Eigen::Vector3d::Zero();
  const auto r = screwjet::singularityEscape(chain, q);
  // Planar screws (z, (0, -x_i, 0)): the image is span{w_z, v_y}, rank 2.
  EXPECT_EQ(r.rank, 2);
  ASSERT_EQ(r.directions.cols(), 4);
  const std::vector<EscapeSide> expected{EscapeSide::TwoSided, EscapeSide::Undetermined,
                                         EscapeSide::Undetermined, EscapeSide::Undetermined};
  EXPECT_EQ(r.sides, expected);
  VecX vx = VecX::Zero(6);
  vx(3) = 1;
  EXPECT_TRUE(sameLine(r.directions.col(0), vx));
  // ker J: sum q'_i = 0 and sum x_i q'_i = 0 with x = (0, 1, 2): the line (1, -2, 1), on which
  // the v_x form is nonzero (one-sided there).
  ASSERT_EQ(r.kernel.cols(), 1);
  EXPECT_TRUE(sameLine(r.kernel.col(0), Eigen::Vector3d(1, -2, 1)));
  EXPECT_EQ(r.kernel_sides[0], EscapeSide::OneSided);
  // The forms are the order-1 twist derivative V' = F_2(x) of the time recursion (MATH.md §6).
  screwjet::TimeData t(chain, 1);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1, 0.5, -2), Eigen::Vector3d(0.2, -1, 0.4)}) {
    screwjet::RowMatrixX<double> qs = screwjet::RowMatrixX<double>::Zero(3, 3);
    qs.row(1) = x.transpose();
    screwjet::computeTwistDerivatives(chain, t, qs);
    for (Eigen::Index l = 0; l < 4; ++l) {
      EXPECT_NEAR(r.directions.col(l).dot(t.twists.col(1)), x.dot(r.forms[std::size_t(l)] * x), 1e-12);
    }
  }
}

TEST(SingularityEscape, WristSingularityAndRegularConfiguration) {
  const Chain chain = arm6R();
  screwjet::Vector6<double> q;
  q << 0.2, 0.3, -0.9, 0.4, 0.0, -0.1;
  const auto r = screwjet::singularityEscape(chain, q);
  // Joints 4 and 6 lie on one line at q5 = 0: S_4 = S_6, rank 5, ker J = e4 - e6.
  EXPECT_EQ(r.rank, 5);
  ASSERT_EQ(r.directions.cols(), 1);
  screwjet::Vector6<double> k;
  k << 0, 0, 0, 1, 0, -1;
  EXPECT_TRUE(sameLine(r.kernel.col(0), k));
  EXPECT_LT((r.directions.transpose() * screwjet::jointScrews(chain, q)).norm(), 1e-12);
  // Turning joint 5 with joint 4 or with joint 6 rotates about w_4 x w_5 one way or the other.
  EXPECT_EQ(r.sides, std::vector<EscapeSide>{EscapeSide::TwoSided});
  q(4) = 0.7;
  const auto regular = screwjet::singularityEscape(chain, q);
  EXPECT_EQ(regular.rank, 6);
  EXPECT_EQ(regular.directions.cols(), 0);
  EXPECT_TRUE(regular.sides.empty());
  const auto position = screwjet::singularityEscape(chain, q, EscapeTask::Position);
  EXPECT_EQ(position.rank, 3);
}

TEST(SingularityEscape, RejectsBadInput) {
  const Chain chain = planar3R();
  const Eigen::Vector3d q = Eigen::Vector3d::Zero();
  EXPECT_THROW(screwjet::parseEscapeTask("speed"), std::invalid_argument);
  EXPECT_EQ(screwjet::parseEscapeTask("position"), EscapeTask::Position);
  EXPECT_THROW(screwjet::singularityEscape(chain, q, EscapeTask(7)), std::invalid_argument);
  EXPECT_THROW(screwjet::singularityEscape(chain, q, EscapeTask::Pose, std::optional<V3>(V3::Zero())),
               std::invalid_argument);
  EXPECT_THROW(screwjet::singularityEscape(chain, q, EscapeTask::Position,
                                           std::optional<V3>(V3(0, std::nan(""), 0))),
               std::invalid_argument);
  EXPECT_THROW(screwjet::singularityEscape(chain, Eigen::Vector2d::Zero().eval()), std::invalid_argument);
  EXPECT_THROW(screwjet::singularityEscape(chain, Eigen::Vector3d(0, INFINITY, 0)), std::invalid_argument);
  EXPECT_THROW(screwjet::singularityEscape(chain, q, EscapeTask::Pose, std::optional<V3>(), 0.0), std::invalid_argument);
  try {
    screwjet::parseEscapeTask("speed");
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "task: expected 'pose' or 'position', got 'speed'");
  }
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// MechanismTpl: cycle basis of the joint graph, closure residual and constraint Jacobian, and
// the Newton closure, on planar linkages whose answers follow from their geometry.
#include "test_utils.hpp"

namespace {

using namespace screwjet_test;

Vec6 planarRevolute(double x, double y) {
  const Vec3 z(0, 0, 1), p(x, y, 0);
  Vec6 X;
  X << z, p.cross(z);
  return X;
}

// A Watt-type planar six-bar: the four-bar 0-1-2-3 and the dyad 2-4-5 back to ground.
struct Linkage {
  std::vector<std::pair<int, int>> joints;
  Mat6X screws;
};

Linkage sixBar() {
  Linkage l;
  l.joints = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {2, 4}, {4, 5}, {5, 0}};
  const double pts[7][2] = {{0, 0},     {0.3, 1.1}, {1.6, 1.3}, {1.9, 0.1},
                            {1.2, 2.2}, {2.6, 2.7}, {3.1, 0.4}};
  l.screws.resize(6, 7);
  for (int i = 0; i < 7; ++i) l.screws.col(i) = planarRevolute(pts[i][0], pts[i][1]);
  return l;
}

// Every joint's displacement consistency, from a spanning walk written here: D_b = D_a
// exp(Y q) must hold for every joint once the bodies' displacements follow a tree.
double independentClosureError(const Linkage& l, const Eigen::VectorXd& q) {
  std::vector<Mat4> D(6);
  std::vector<bool> known(6, false);
  D[0] = Mat4::Identity();
  known[0] = true;
  for (int sweep = 0; sweep < 6; ++sweep) {
    for (std::size_t i = 0; i < l.joints.size(); ++i) {
      const auto [a, b] = l.joints[i];
      const Mat4 E = expRef(l.screws.col(Eigen::Index(i)), q(Eigen::Index(i)));
      if (known[std::size_t(a)] && !known[std::size_t(b)]) {
        D[std::size_t(b)] = D[std::size_t(a)] * E;
        known[std::size_t(b)] = true;
      } else if (known[std::size_t(b)] && !known[std::size_t(a)]) {
        D[std::size_t(a)] = D[std::size_t(b)] * rigidInverse(E);
        known[std::size_t(a)] = true;
      }
    }
  }
  double worst = 0;
  for (std::size_t i = 0; i < l.joints.size(); ++i) {
    const auto [a, b] = l.joints[i];
    const Mat4 E = expRef(l.screws.col(Eigen::Index(i)), q(Eigen::Index(i)));
    worst = std::max(worst, (D[std::size_t(a)] * E - D[std::size_t(b)]).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(Mechanism, CycleBasisHasNMinusBodiesPlusOneLoops) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  EXPECT_EQ(mech.bodyCount(), 6);
  EXPECT_EQ(mech.loopCount(), 7 - 6 + 1);
  for (const auto& loop : mech.loops()) {
    // A closed walk: each joint leaves the body the previous one entered.
    int body = -1, start = -1;
    for (std::size_t k = 0; k < loop.joints.size(); ++k) {
      const auto [a, b] = l.joints[std::size_t(loop.joints[k])];
      const int from = loop.signs[k] > 0 ? a : b, to = loop.signs[k] > 0 ? b : a;
      if (k == 0) start = from;
      if (k > 0) {
        EXPECT_EQ(from, body);
      }
      body = to;
    }
    EXPECT_EQ(body, start);
  }
}

TEST(Mechanism, PlanarSixBarHasOneDegreeOfFreedomAtFirstOrder) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  screwjet::MechanismData data(mech);
  screwjet::computeConstraintJacobian(mech, data, Eigen::VectorXd::Zero(7));
  EXPECT_LT(data.residual.cwiseAbs().maxCoeff(), 1e-15);
  // Planar: 3 independent rows per loop, so rank 6 and 7 - 6 = 1 degree of freedom.
  Eigen::FullPivLU<Eigen::MatrixXd> lu(data.jacobian);
  lu.setThreshold(1e-10);
  EXPECT_EQ(lu.rank(), 6);
}

TEST(Mechanism, CloseHoldsTheFixedJointAndClosesEveryJoint) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  Eigen::VectorXd guess = Eigen::VectorXd::Zero(7);
  guess(0) = 0.15;
  std::vector<bool> fixed(7, false);
  fixed[0] = true;
  const Eigen::VectorXd q = screwjet::closeMechanism(mech, guess, fixed);
  EXPECT_EQ(q(0), 0.15);
  EXPECT_LT(independentClosureError(l, q), 1e-11);
  EXPECT_GT(independentClosureError(l, guess), 1e-3);  // the guess itself was open
}

TEST(Mechanism, JacobianIsTheDerivativeOfTheResidualAtAClosedConfiguration) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  Eigen::VectorXd guess = Eigen::VectorXd::Zero(7);
  guess(0) = -0.2;
  std::vector<bool> fixed(7, false);
  fixed[0] = true;
  const Eigen::VectorXd q = screwjet::closeMechanism(mech, guess, fixed);
  screwjet::MechanismData data(mech);
  screwjet::computeConstraintJacobian(mech, data, q);
  const Eigen::MatrixXd J = data.jacobian;
  const double h = 1e-6;
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    screwjet::computeClosureResidual(mech, data, qp);
    const Eigen::VectorXd rp = data.residual;
    screwjet::computeClosureResidual(mech, data, qm);
    EXPECT_MATRIX_NEAR(((rp - data.residual) / (2 * h)).eval(), J.col(j).eval(), 1e-8);
  }
}

TEST(Mechanism, LogPoseInvertsTheExponential) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat4 T = randomPose(rng);
    const Vec6 xi = screwjet::logPose(screwjet::SE3::fromHomogeneous(T));
    EXPECT_MATRIX_NEAR(expRef(xi, 1.0), T, 1e-12);
  }
  EXPECT_MATRIX_NEAR(screwjet::logPose(screwjet::SE3()), Vec6::Zero(), 0.0);
}

TEST(Mechanism, BadInputNamesTheJointOrBody) {
  const Linkage l = sixBar();
  auto throwsWith = [&](const std::function<void()>& f, const std::string& text) {
    try {
      f();
      ADD_FAILURE() << "no exception; expected one mentioning " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  auto joints = l.joints;
  joints[3] = {3, 3};
  throwsWith([&] { screwjet::Mechanism(joints, l.screws); }, "joints[3]: connects body 3");
  joints = l.joints;
  joints[6] = {5, 7};  // body 6 exists only through its number: unreachable
  throwsWith([&] { screwjet::Mechanism(joints, l.screws); }, "body 6 is not connected");
  throwsWith([&] { screwjet::Mechanism(l.joints, l.screws.leftCols(5)); }, "screws: expected");
  const screwjet::Mechanism mech(l.joints, l.screws);
  Eigen::VectorXd far = Eigen::VectorXd::Zero(7);
  far(0) = 3.0;  // the crank cannot turn that far: no closed configuration
  std::vector<bool> fixed(7, false);
  fixed[0] = true;
  throwsWith([&] { screwjet::closeMechanism(mech, far, fixed); }, "does not close");
}

// The six-bar with its four-bar 0-1-2-3 a flat parallelogram (crank and rocker 1, ground and
// coupler 2, all on the x axis): a bifurcation of the parallelogram and anti-parallelogram
// branches, which the dyad 2-4-5 (generic, off the axis) must not remove.
Linkage flatParallelogramSixBar() {
  Linkage l = sixBar();
  const double pts[4][2] = {{0, 0}, {1, 0}, {3, 0}, {2, 0}};
  for (int i = 0; i < 4; ++i) l.screws.col(i) = planarRevolute(pts[i][0], pts[i][1]);
  return l;
}

TEST(MechanismMobility, SixBarIsRegularWithOneDegreeOfFreedom) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  const auto m = screwjet::localMobility(mech, Eigen::VectorXd::Zero(7), 3);
  EXPECT_EQ(m.first_order_dof, 1);
  EXPECT_EQ(m.dof, 1);
  EXPECT_EQ(m.kind, screwjet::MobilityKind::Regular);
  EXPECT_EQ(m.cokernel.rows(), 12);
  EXPECT_EQ(m.cokernel.cols(), 12 - 6);  // planar: 3 of each loop's 6 rows are never reached
}

TEST(MechanismMobility, LockingTheCrankMakesTheSixBarRigid) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  std::vector<bool> locked(7, false);
  locked[0] = true;
  const auto m = screwjet::localMobility(mech, Eigen::VectorXd::Zero(7), 3, 1e-8, 1e-9, locked);
  EXPECT_EQ(m.first_order_dof, 0);
  EXPECT_EQ(m.dof, 0);
  EXPECT_EQ(m.kernel.rows(), 7);
}

TEST(MechanismMobility, FlatParallelogramKeepsItsBifurcation) {
  const Linkage l = flatParallelogramSixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  const auto m = screwjet::localMobility(mech, Eigen::VectorXd::Zero(7), 3);
  EXPECT_EQ(m.first_order_dof, 2);
  EXPECT_EQ(m.kind, screwjet::MobilityKind::Bifurcation);
  EXPECT_EQ(m.branches.size(), 2u);
  EXPECT_EQ(m.dof, 1);
  // Each branch moves the crank (joint 0) and the rocker (joint 3) together: the
  // parallelogram branch with equal rates, the anti-parallelogram one with rates of ratio
  // -1/... ; on both the crank moves, so row 0 of each one-dimensional branch is nonzero.
  for (const auto& b : m.branches) EXPECT_GT(std::abs(b(0, 0)), 1e-6);
}

TEST(MechanismMobility, OneLoopMechanismIsTheLoop) {
  // The four-bar alone, as a Mechanism and as a Loop (its traversal 0, 1, 2, 3 with signs +).
  const Linkage l = flatParallelogramSixBar();
  const std::vector<std::pair<int, int>> joints{{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  const Mat6X screws = l.screws.leftCols(4);
  const screwjet::Mechanism mech(joints, screws);
  ASSERT_EQ(mech.loopCount(), 1);
  const auto a = screwjet::localMobility(mech, Eigen::VectorXd::Zero(4), 3);
  const auto& loop = mech.loops()[0];
  Eigen::VectorXd ql = Eigen::VectorXd::Zero(4);
  const auto b = screwjet::localMobility(loop.loop, ql, 3);
  EXPECT_EQ(a.first_order_dof, b.first_order_dof);
  EXPECT_EQ(a.dof, b.dof);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.branches.size(), b.branches.size());
}

TEST(MechanismMobility, RefusesAnOpenConfigurationNamingTheLoop) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q(5) = 0.3;
  try {
    screwjet::localMobility(mech, q, 2);
    ADD_FAILURE() << "an open configuration was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not close loop"), std::string::npos) << e.what();
  }
}

// The six-bar closed along the crank path q0(t) = a t + b t^2 / 2 + c t^3 / 6 by the Newton
// solver, then differentiated by O(h^4) central differences: the oracle of the closure
// derivatives.
TEST(ClosureDerivatives, AgreeWithTheNumericalClosureDifferentiatedAlongTheInputPath) {
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  const double a = 0.7, b = -0.4, c = 1.3, h = 1e-2;
  std::vector<bool> fixed(7, false);
  fixed[0] = true;
  auto closedAt = [&](double t) {
    Eigen::VectorXd guess = Eigen::VectorXd::Zero(7);
    guess(0) = a * t + b * t * t / 2 + c * t * t * t / 6;
    return screwjet::closeMechanism(mech, guess, fixed, 1e-15, 100);
  };
  std::vector<Eigen::VectorXd> f;
  for (int k = -3; k <= 3; ++k) f.push_back(closedAt(k * h));
  auto at = [&](int k) { return f[std::size_t(k + 3)]; };
  const Eigen::VectorXd d1 = (-at(2) + 8 * at(1) - 8 * at(-1) + at(-2)) / (12 * h);
  const Eigen::VectorXd d2 =
      (-at(2) + 16 * at(1) - 30 * at(0) + 16 * at(-1) - at(-2)) / (12 * h * h);
  const Eigen::VectorXd d3 =
      (-at(3) + 8 * at(2) - 13 * at(1) + 13 * at(-1) - 8 * at(-2) + at(-3)) / (8 * h * h * h);
  Eigen::Matrix<double, 3, 1> inputs(a, b, c);
  const screwjet::RowMatrixX<double> d =
      screwjet::computeClosureDerivatives(mech, Eigen::VectorXd::Zero(7), {0}, inputs).joints;
  ASSERT_EQ(d.rows(), 3);
  EXPECT_MATRIX_NEAR(d.row(0).transpose().eval(), d1, 1e-8);
  EXPECT_MATRIX_NEAR(d.row(1).transpose().eval(), d2, 1e-7);
  EXPECT_MATRIX_NEAR(d.row(2).transpose().eval(), d3, 1e-6);
}

TEST(ClosureDerivatives, RefuseAForwardSingularity) {
  // The flat parallelogram with its crank driven: the passive joints are not determined.
  const Linkage l = flatParallelogramSixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  try {
    screwjet::computeClosureDerivatives(mech, Eigen::VectorXd::Zero(7), {0},
                                        Eigen::Matrix<double, 1, 1>(1.0));
    ADD_FAILURE() << "a forward singularity was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("forward (type II) singularity"), std::string::npos)
        << e.what();
  }
}

TEST(ClosureDerivatives, RefuseInputsThatAreNotIndependent) {
  // Crank and rocker of the same four-bar both driven: their rates are tied by the loop.
  const Linkage l = sixBar();
  const screwjet::Mechanism mech(l.joints, l.screws);
  Eigen::Matrix<double, 1, 2> rates(1.0, 1.0);
  try {
    screwjet::computeClosureDerivatives(mech, Eigen::VectorXd::Zero(7), {0, 3}, rates);
    ADD_FAILURE() << "dependent inputs were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not independent"), std::string::npos) << e.what();
  }
}

// The planar 3-RRR: base pivots, elbows, platform tips; `concurrent` puts each elbow on the
// line through its tip and the platform centre (the distal links meet there: type II).
Linkage threeRRR(bool concurrent) {
  Linkage l;
  const double base[3][2] = {{0, 0}, {2, 0}, {1, 1.8}};
  const double elbow[3][2] = {{0.6, -0.5}, {2.5, 0.6}, {0.4, 1.9}};
  const Vec3 centre(1.1, 0.65, 0);
  l.screws.resize(6, 9);
  for (int i = 0; i < 3; ++i) {
    const double angle = 0.3 + 2.0 * M_PI * i / 3.0;
    const Vec3 tip = centre + 0.3 * Vec3(std::cos(angle), std::sin(angle), 0);
    Vec3 e(elbow[i][0], elbow[i][1], 0);
    if (concurrent) e = tip + 0.8 * (tip - centre).normalized();
    const int proximal = 2 + 2 * i, distal = 3 + 2 * i;  // the platform is body 1
    l.joints.push_back({0, proximal});
    l.joints.push_back({proximal, distal});
    l.joints.push_back({distal, 1});
    l.screws.col(3 * i) = planarRevolute(base[i][0], base[i][1]);
    l.screws.col(3 * i + 1) = planarRevolute(e(0), e(1));
    l.screws.col(3 * i + 2) = planarRevolute(tip(0), tip(1));
  }
  return l;
}

TEST(MechanismSingularities, GenericThreeRRRHasNone) {
  const Linkage l = threeRRR(false);
  const screwjet::Mechanism mech(l.joints, l.screws);
  const auto s = screwjet::classifySingularities(mech, Eigen::VectorXd::Zero(9), {0, 3, 6}, 1);
  EXPECT_EQ(s.mobility.dof, 3);
  EXPECT_FALSE(s.forward);
  EXPECT_FALSE(s.inverse);
  EXPECT_FALSE(s.configuration_space);
  EXPECT_EQ(s.locked_mobility.first_order_dof, 0);  // rigid with its base joints locked
}

TEST(MechanismSingularities, ConcurrentDistalLinksAreAForwardSingularity) {
  const Linkage l = threeRRR(true);
  const screwjet::Mechanism mech(l.joints, l.screws);
  const auto s = screwjet::classifySingularities(mech, Eigen::VectorXd::Zero(9), {0, 3, 6}, 1);
  EXPECT_TRUE(s.forward);
  EXPECT_EQ(s.passive_count - s.passive_rank, 1);
  EXPECT_EQ(s.locked_mobility.first_order_dof, 1);  // the platform turns about the centre
  EXPECT_EQ(s.mobility.dof, 3);
}

TEST(MechanismSingularities, CrankInLineWithTheCouplerIsAnInverseSingularity) {
  // Four-bar A B C D with A, B, C collinear: the rocker (body 3) is at its extreme position
  // and momentarily still while the crank turns.
  const std::vector<std::pair<int, int>> joints{{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  Mat6X screws(6, 4);
  screws << planarRevolute(0, 0), planarRevolute(1, 0), planarRevolute(2.5, 0),
      planarRevolute(2, 1.5);
  const screwjet::Mechanism mech(joints, screws);
  const auto s = screwjet::classifySingularities(mech, Eigen::VectorXd::Zero(4), {0}, 3);
  EXPECT_TRUE(s.inverse);
  EXPECT_FALSE(s.forward);
  // Generic four-bar: neither.
  screws.col(2) = planarRevolute(2.5, 0.4);
  const screwjet::Mechanism generic(joints, screws);
  const auto g = screwjet::classifySingularities(generic, Eigen::VectorXd::Zero(4), {0}, 3);
  EXPECT_FALSE(g.inverse);
  EXPECT_FALSE(g.forward);
}

TEST(Mechanism, FromTreeClosesTheTreeWithCutJoints) {
  // The six-bar as a tree (crank 0 -> 1 -> 2, dyad 2 -> 4 -> 5) plus two cut joints.
  const Linkage l = sixBar();
  // Tree joints: 0 (ground-1), 1 (1-2), 4 (2-4), 5 (4-5); cuts: 2 (2-3 with 3-0) folded as
  // a body 3 on the ground side: tree joint 3 (ground-3), cut 2 (2-3), cut 6 (5-ground).
  const std::vector<int> parents{-1, 0, 1, 1, -1};
  Mat6X tree_screws(6, 5);
  tree_screws << l.screws.col(0), l.screws.col(1), l.screws.col(4), l.screws.col(5),
      l.screws.col(3);
  const screwjet::Tree tree = screwjet::Tree::fromSpatial(tree_screws, parents);
  Mat6X cut(6, 2);
  cut << l.screws.col(2), l.screws.col(6);
  // Tree bodies: 0 = link 1, 1 = link 2, 2 = link 4, 3 = link 5, 4 = link 3 (on ground).
  const screwjet::Mechanism mech = screwjet::Mechanism::fromTree(tree, {{1, 4}, {3, -1}}, cut);
  EXPECT_EQ(mech.dof(), 7);
  EXPECT_EQ(mech.loopCount(), 2);
  const auto m = screwjet::localMobility(mech, Eigen::VectorXd::Zero(7), 3);
  EXPECT_EQ(m.dof, 1);
  EXPECT_EQ(m.kind, screwjet::MobilityKind::Regular);
}

TEST(ClosureDerivatives, OutputTwistsAndTheInverseProblemRoundTrip) {
  // The 3-RRR driven by its base joints: the platform's twist derivatives, then the joints
  // recovered from them alone, and the platform twist against the derivative of its pose.
  const Linkage l = threeRRR(false);
  const screwjet::Mechanism mech(l.joints, l.screws);
  Eigen::Matrix<double, 3, 3> rates;
  rates << 0.3, -0.2, 0.5, 0.1, 0.4, -0.3, -0.6, 0.2, 0.1;
  const auto forward =
      screwjet::computeClosureDerivatives(mech, Eigen::VectorXd::Zero(9), {0, 3, 6}, rates, 1);
  const auto back = screwjet::computeClosureDerivativesFromOutput(mech, Eigen::VectorXd::Zero(9), 1,
                                                                  forward.output_twists);
  EXPECT_MATRIX_NEAR(back.joints, forward.joints, 1e-10);
  // The platform pose along the closure path q(t) = q' t + ...: its first-order spatial
  // twist is (dC/dt) C^-1 at t = 0, from the path product of the test's own exponentials.
  // Named members, not a structured binding: C++17 lambdas cannot capture those (clang refuses).
  const auto route = mech.pathTo(1);
  const std::vector<int>& path = route.first;
  const std::vector<int>& signs = route.second;
  auto pose = [&](double t) {
    Mat4 C = Mat4::Identity();
    for (std::size_t k = 0; k < path.size(); ++k) {
      const int j = path[k];
      const double qj = forward.joints(0, j) * t + forward.joints(1, j) * t * t / 2;
      C = C * expRef(signs[k] * l.screws.col(j), qj);
    }
    return C;
  };
  const double h = 1e-6;
  const Mat4 dC = (pose(h) - pose(-h)) / (2 * h);
  EXPECT_MATRIX_NEAR(veeRef(dC).eval(), forward.output_twists.row(0).transpose().eval(), 1e-8);
}

TEST(ClosureDerivatives, InverseProblemRefusesAnInverseSingularity) {
  const std::vector<std::pair<int, int>> joints{{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  Mat6X screws(6, 4);
  screws << planarRevolute(0, 0), planarRevolute(1, 0), planarRevolute(2.5, 0.4),
      planarRevolute(2, 1.5);
  const screwjet::Mechanism mech(joints, screws);
  // The coupler (body 2) determines a generic four-bar ...
  Eigen::Matrix<double, 1, 6> twist;
  const auto f = screwjet::computeClosureDerivatives(mech, Eigen::VectorXd::Zero(4), {0},
                                                     Eigen::Matrix<double, 1, 1>(1.0), 2);
  twist = f.output_twists.row(0);
  const auto b =
      screwjet::computeClosureDerivativesFromOutput(mech, Eigen::VectorXd::Zero(4), 2, twist);
  EXPECT_MATRIX_NEAR(b.joints, f.joints, 1e-10);
  // ... but not with crank and coupler in line, where the rocker (body 3) stands still.
  screws.col(2) = planarRevolute(2.5, 0);
  const screwjet::Mechanism singular(joints, screws);
  try {
    screwjet::computeClosureDerivativesFromOutput(singular, Eigen::VectorXd::Zero(4), 3,
                                                  Eigen::Matrix<double, 1, 6>::Zero().eval());
    ADD_FAILURE() << "an inverse singularity was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inverse (type I)"), std::string::npos) << e.what();
  }
}

}  // namespace

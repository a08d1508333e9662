// SPDX-License-Identifier: BSD-3-Clause
// Tree targets: Jacobians of several targets from one pass against the product of exponentials
// over each support and finite differences of the poses; the path chain's screw derivatives
// placed in tree joint numbers against finite differences of the tree Jacobians.
#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
using screwjet::Frame;
using screwjet::SE3;

struct RandomTree {
  ChainSpec<double> joints;
  std::vector<int> parents;
};

RandomTree randomTree(int n, unsigned seed) {
  RandomTree t{randomChainSpec(n, seed), {}};
  std::mt19937 rng(seed + 77);
  for (int r = 0; r < n; ++r) {
    std::uniform_int_distribution<int> pick(-1, r - 1);
    t.parents.push_back(pick(rng));
  }
  return t;
}

screwjet::Tree treeOf(const RandomTree& t, std::vector<std::tuple<std::string, int, Mat4>> frames) {
  return screwjet::Tree::fromSpatial(t.joints.screws, t.parents, t.joints.body_poses,
                                     t.joints.kinds, {}, frames);
}

std::vector<int> supportOf(const RandomTree& t, int r) {
  std::vector<int> path;
  for (int k = r; k >= 0; k = t.parents[std::size_t(k)]) path.insert(path.begin(), k);
  return path;
}

// exp(Y_a q_a) ... exp(Y_r q_r) over the support of r, root first.
Mat4 supportProduct(const RandomTree& t, int r, const Eigen::VectorXd& q) {
  Mat4 m = Mat4::Identity();
  for (int k : supportOf(t, r)) m = m * expRef(t.joints.screws.col(k), q(k));
  return m;
}

Mat4 targetPose(const RandomTree& t, int body, const Mat4& tip, const Eigen::VectorXd& q) {
  return supportProduct(t, body, q) * t.joints.body_poses[std::size_t(body)] * tip;
}

// The (6, n) Jacobian by the reference formulas: S_r = Ad(E_root..E_r) Y_r on the support.
Eigen::MatrixXd referenceJacobian(
    const RandomTree& t, int body, const Mat4& tip, const Eigen::VectorXd& q, Frame frame) {
  const int n = t.joints.dof();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n);
  const Mat4 F = targetPose(t, body, tip, q);
  for (int r : supportOf(t, body)) {
    const Vec6 S = adjointRef(supportProduct(t, r, q)) * t.joints.screws.col(r);
    switch (frame) {
      case Frame::Spatial:
        J.col(r) = S;
        break;
      case Frame::Body:
        J.col(r) = adjointRef(rigidInverse(F)) * S;
        break;
      case Frame::Hybrid: {
        const Vec3 w = S.head<3>(), p = F.topRightCorner<3, 1>();
        J.col(r) << w, S.tail<3>() + w.cross(p);
        break;
      }
    }
  }
  return J;
}

std::vector<screwjet::TreeTarget> someTargets(const screwjet::Tree& tree,
                                              std::mt19937& rng,
                                              std::vector<Mat4>& tips) {
  std::vector<screwjet::TreeTarget> targets;
  for (int b : tree.leaves()) {
    tips.push_back(randomPose(rng));
    targets.push_back(screwjet::TreeTarget::onBody(tree, b, SE3::fromHomogeneous(tips.back())));
  }
  tips.push_back(Mat4::Identity());
  targets.push_back(screwjet::TreeTarget::onBody(tree, 0));
  return targets;
}

TEST(TreeJacobians, EveryTargetAgainstTheSupportProduct) {
  for (unsigned seed = 0; seed < 6; ++seed) {
    const RandomTree t = randomTree(10, seed);
    const screwjet::Tree tree = treeOf(t, {});
    std::mt19937 rng(seed);
    std::vector<Mat4> tips;
    const auto targets = someTargets(tree, rng, tips);
    screwjet::TreeJacobiansData data(tree, int(targets.size()));
    const Eigen::VectorXd q = randomConfiguration(10, seed + 3);
    for (Frame frame : {Frame::Spatial, Frame::Body, Frame::Hybrid}) {
      screwjet::computeTreeJacobians(tree, data, q, targets, frame);
      for (std::size_t k = 0; k < targets.size(); ++k) {
        const int b = targets[k].body;
        EXPECT_MATRIX_NEAR(data.target_poses[k].homogeneous(), targetPose(t, b, tips[k], q), 1e-12);
        EXPECT_MATRIX_NEAR(data.jacobians[k], referenceJacobian(t, b, tips[k], q, frame), 1e-11);
      }
    }
    // The same workspace with the targets in reverse order: each Jacobian now holds another
    // path, and its old path's columns must be zero again.
    std::vector<screwjet::TreeTarget> reversed(targets.rbegin(), targets.rend());
    screwjet::computeTreeJacobians(tree, data, q, reversed, Frame::Body);
    for (std::size_t k = 0; k < reversed.size(); ++k) {
      const std::size_t from = targets.size() - 1 - k;
      EXPECT_MATRIX_NEAR(data.jacobians[k],
                         referenceJacobian(t, reversed[k].body, tips[from], q, Frame::Body), 1e-11);
    }
  }
}

TEST(TreeJacobians, BodyJacobianIsTheDerivativeOfThePose) {
  const RandomTree t = randomTree(9, 5);
  const screwjet::Tree tree = treeOf(t, {{"hand", 8, Mat4::Identity()}});
  std::mt19937 rng(2);
  const Mat4 tip = randomPose(rng);
  const std::vector<screwjet::TreeTarget> targets{
      screwjet::TreeTarget::onBody(tree, 8, SE3::fromHomogeneous(tip))};
  screwjet::TreeJacobiansData data(tree, 1);
  const Eigen::VectorXd q = randomConfiguration(9, 1);
  screwjet::computeTreeJacobians(tree, data, q, targets, Frame::Body);
  const Mat4 F = targetPose(t, 8, tip, q);
  for (int j = 0; j < 9; ++j) {
    const Eigen::MatrixXd dF =
        centralDifference([&](const Eigen::VectorXd& x) { return targetPose(t, 8, tip, x); }, q, j);
    EXPECT_MATRIX_NEAR(data.jacobians[0].col(j), veeRef(rigidInverse(F) * dF), 1e-8);
  }
}

TEST(TreeJacobians, NamedFramesAndTheGround) {
  const RandomTree t = randomTree(6, 9);
  std::mt19937 rng(8);
  const Mat4 placement = randomPose(rng);
  const screwjet::Tree tree = treeOf(t, {{"tool", 3, placement}, {"world", -1, placement}});
  const std::vector<screwjet::TreeTarget> targets{screwjet::TreeTarget::frame(tree, 0),
                                                  screwjet::TreeTarget::frame(tree, 1)};
  screwjet::TreeJacobiansData data(tree, 2);
  const Eigen::VectorXd q = randomConfiguration(6, 4);
  screwjet::computeTreeJacobians(tree, data, q, targets, Frame::Hybrid);
  EXPECT_MATRIX_NEAR(data.jacobians[0], referenceJacobian(t, 3, placement, q, Frame::Hybrid),
                     1e-11);
  EXPECT_MATRIX_NEAR(data.target_poses[1].homogeneous(), placement, 1e-15);
  EXPECT_TRUE(data.jacobians[1].isZero(0.0));
  EXPECT_INVALID_ARGUMENT(screwjet::TreePath::of(tree, targets[1]), "fixed on the ground");
  EXPECT_INVALID_ARGUMENT(screwjet::TreeTarget::frame(tree, 2), "frame index in 0..1");
  EXPECT_INVALID_ARGUMENT(screwjet::TreeTarget::onBody(tree, 6), "body index in 0..5");
  screwjet::TreeJacobiansData one(tree, 1);
  EXPECT_INVALID_ARGUMENT(screwjet::computeTreeJacobians(tree, one, q, targets, Frame::Body),
                          "built for 1 targets, got 2");
}

// The path's compact order-1 block, renamed into tree joint numbers, against central
// differences of the tree Jacobian (an independent computation: the one-pass Jacobians).
TEST(TreePaths, HessianInTreeNumbersIsTheDifferenceOfTheJacobian) {
  for (unsigned seed = 0; seed < 4; ++seed) {
    const RandomTree t = randomTree(8, seed + 20);
    const screwjet::Tree tree = treeOf(t, {});
    const int n = 8;
    std::mt19937 rng(seed);
    const Mat4 tip = randomPose(rng);
    const int body = tree.leaves().back();
    const screwjet::TreeTarget target =
        screwjet::TreeTarget::onBody(tree, body, SE3::fromHomogeneous(tip));
    const screwjet::TreePath path = screwjet::TreePath::of(tree, target);
    const Eigen::VectorXd q = randomConfiguration(n, seed + 9);
    Eigen::VectorXd qp(path.chain.dof());
    path.gather(q, qp);
    for (Frame frame : {Frame::Spatial, Frame::Body, Frame::Hybrid}) {
      screwjet::Data d(path.chain, 1, frame);
      screwjet::computeScrewDerivatives(path.chain, d, qp, 1);
      std::vector<double> dense(screwjet::denseScalarCount(n, 1));
      path.writeDense(d.derivatives[1], frame, 1, dense.data());
      screwjet::TreeJacobiansData jd(tree, 1);
      auto jacobianAt = [&](const Eigen::VectorXd& x) {
        screwjet::computeTreeJacobians(tree, jd, x, {target}, frame);
        return Eigen::MatrixXd(jd.jacobians[0]);
      };
      const screwjet::DerivativeIndex index = path.derivativeIndex(frame, 1);
      ASSERT_EQ(index.rows(), d.derivatives[1].cols());
      for (int a = 0; a < n; ++a) {
        const Eigen::MatrixXd dJ = centralDifference(jacobianAt, q, a);
        for (int i = 0; i < n; ++i) {
          for (int comp = 0; comp < 6; ++comp) {
            EXPECT_NEAR(dense[std::size_t((comp * n + i) * n + a)], dJ(comp, i), 1e-7)
                << "frame " << int(frame) << " i " << i << " a " << a;
          }
        }
      }
      // Each index row (i, b) in tree numbers names the dense entry its column holds, and the
      // multi-indices are sorted.
      for (Eigen::Index c = 0; c < index.rows(); ++c) {
        const auto i = index(c, 0), b = index(c, 1);
        EXPECT_TRUE(std::find(path.joints.begin(), path.joints.end(), int(i)) != path.joints.end());
        for (int comp = 0; comp < 6; ++comp) {
          EXPECT_EQ(dense[std::size_t((comp * n + i) * n + b)], d.derivatives[1](comp, c));
        }
      }
    }
  }
}

TEST(TreePaths, SecondOrderIndexRowsStaySorted) {
  const RandomTree t = randomTree(9, 31);
  const screwjet::Tree tree = treeOf(t, {});
  const screwjet::TreePath path =
      screwjet::TreePath::of(tree, screwjet::TreeTarget::onBody(tree, tree.leaves().front()));
  for (Frame frame : {Frame::Spatial, Frame::Body, Frame::Hybrid}) {
    const screwjet::DerivativeIndex path_rows =
        screwjet::derivativeIndex(frame, int(path.joints.size()), 2);
    const screwjet::DerivativeIndex index = path.derivativeIndex(frame, 2);
    ASSERT_EQ(index.rows(), path_rows.rows());
    for (Eigen::Index c = 0; c < index.rows(); ++c) {
      EXPECT_LE(index(c, 1), index(c, 2));
      for (Eigen::Index k = 0; k < 3; ++k)
        EXPECT_EQ(index(c, k), path.joints[std::size_t(path_rows(c, k))]);
    }
  }
}

// The chain is the tree with one path: the tree Jacobian of the tip equals the chain's.
TEST(TreeJacobians, ChainIsTheTreeWithOnePath) {
  const ChainSpec<double> spec = randomChainSpec(7, 3);
  const screwjet::Chain chain = makeChain(spec);
  const screwjet::Tree tree = screwjet::Tree::fromChain(chain);
  const std::vector<screwjet::TreeTarget> targets{
      screwjet::TreeTarget::frame(tree, tree.frameIndex("tip"))};
  screwjet::TreeJacobiansData data(tree, 1);
  const Eigen::VectorXd q = randomConfiguration(7, 6);
  for (Frame frame : {Frame::Spatial, Frame::Body, Frame::Hybrid}) {
    screwjet::computeTreeJacobians(tree, data, q, targets, frame);
    EXPECT_MATRIX_NEAR(data.jacobians[0], screwjet::jointScrews(chain, q, frame), 1e-12);
  }
}

// pathBetween: the chain from a frame on the path to the tip moves the tip relative to the base.
TEST(TreePaths, ChainBetweenTwoFramesOfAPath) {
  const RandomTree t = randomTree(9, 41);
  const screwjet::Tree tree = treeOf(t, {});
  std::mt19937 rng(5);
  const int leaf = tree.leaves().back();
  const std::vector<int>& support = tree.support(leaf);
  ASSERT_GE(support.size(), 2u);
  const Mat4 base_placement = randomPose(rng), tip_placement = randomPose(rng);
  const int base_body = support[support.size() - 2];
  std::vector<int> joints;
  const screwjet::Chain chain = screwjet::pathBetween(
      tree, screwjet::TreeTarget::onBody(tree, base_body, SE3::fromHomogeneous(base_placement)),
      screwjet::TreeTarget::onBody(tree, leaf, SE3::fromHomogeneous(tip_placement)), &joints);
  EXPECT_EQ(joints, std::vector<int>{leaf});
  const Eigen::VectorXd q = randomConfiguration(9, 8);
  Eigen::VectorXd qc(1);
  qc(0) = q(leaf);
  const Mat4 base = targetPose(t, base_body, base_placement, q);
  EXPECT_MATRIX_NEAR(screwjet::forwardKinematics(chain, qc),
                     rigidInverse(base) * targetPose(t, leaf, tip_placement, q), 1e-12);
  // From the ground: the whole support, the tree's pose of the target.
  const screwjet::Chain whole = screwjet::pathBetween(
      tree, screwjet::TreeTarget{}, screwjet::TreeTarget::onBody(tree, leaf), &joints);
  EXPECT_EQ(joints, support);
  Eigen::VectorXd qw(whole.dof());
  for (int k = 0; k < whole.dof(); ++k) qw(k) = q(support[std::size_t(k)]);
  EXPECT_MATRIX_NEAR(screwjet::forwardKinematics(whole, qw),
                     targetPose(t, leaf, Mat4::Identity(), q), 1e-12);
  const int off_path = tree.leaves().front();
  if (off_path != leaf && std::find(support.begin(), support.end(), off_path) == support.end()) {
    EXPECT_INVALID_ARGUMENT(
        screwjet::pathBetween(tree, screwjet::TreeTarget::onBody(tree, off_path),
                              screwjet::TreeTarget::onBody(tree, leaf)),
        "is not on the path");
  }
  EXPECT_INVALID_ARGUMENT(screwjet::pathBetween(tree, screwjet::TreeTarget::onBody(tree, leaf),
                                                screwjet::TreeTarget::onBody(tree, leaf)),
                          "no joint lies between");
}

}  // namespace

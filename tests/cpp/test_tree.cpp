// SPDX-License-Identifier: BSD-3-Clause
// TreeTpl: topology tables, whole-tree forward kinematics against the product of exponentials
// over each body's support, path chains, the chain as a one-path tree, and bad input.
#include "test_utils.hpp"

namespace {

using namespace screwjet_test;

// A random tree: the joints and poses of a random chain, with random earlier parents.
struct TreeSpec {
  ChainSpec<double> joints;
  std::vector<int> parents;
};

TreeSpec randomTreeSpec(int n, unsigned seed) {
  TreeSpec t{randomChainSpec(n, seed), {}};
  std::mt19937 rng(seed + 1000);
  for (int r = 0; r < n; ++r) {
    std::uniform_int_distribution<int> pick(-1, r - 1);
    t.parents.push_back(pick(rng));
  }
  return t;
}

screwjet::Tree makeTree(const TreeSpec& t) {
  return screwjet::Tree::fromSpatial(t.joints.screws, t.parents, t.joints.body_poses,
                                     t.joints.kinds);
}

// exp(Y_a q_a) ... exp(Y_b q_b) over the support of r, root first: the spatial POE of a tree.
Mat4 supportProduct(const TreeSpec& t, int r, const Eigen::VectorXd& q) {
  std::vector<int> path;
  for (int k = r; k >= 0; k = t.parents[std::size_t(k)]) path.insert(path.begin(), k);
  Mat4 m = Mat4::Identity();
  for (int k : path) m = m * expRef(t.joints.screws.col(k), q(k));
  return m;
}

TEST(Tree, TopologyTables) {
  // 0 -> {1, 3}, 1 -> {2}, ground -> {0, 4}
  const std::vector<int> parents{-1, 0, 1, 0, -1};
  TreeSpec t = randomTreeSpec(5, 3);
  t.parents = parents;
  const screwjet::Tree tree = makeTree(t);
  EXPECT_EQ(tree.support(2), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(tree.support(3), (std::vector<int>{0, 3}));
  EXPECT_EQ(tree.support(4), (std::vector<int>{4}));
  EXPECT_EQ(tree.children(-1), (std::vector<int>{0, 4}));
  EXPECT_EQ(tree.children(0), (std::vector<int>{1, 3}));
  EXPECT_EQ(tree.leaves(), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(tree.jointNames()[3], "joint3");
}

TEST(Tree, ForwardKinematicsIsTheProductOverEachSupport) {
  for (unsigned seed = 0; seed < 10; ++seed) {
    const TreeSpec t = randomTreeSpec(9, seed);
    const screwjet::Tree tree = makeTree(t);
    screwjet::TreeData data(tree);
    const Eigen::VectorXd q = randomConfiguration(9, seed + 7);
    screwjet::computeTreeForwardKinematics(tree, data, q);
    for (int r = 0; r < 9; ++r) {
      const Mat4 E = supportProduct(t, r, q);
      const Mat4 expected = E * t.joints.body_poses[std::size_t(r)];
      EXPECT_MATRIX_NEAR(data.poses[std::size_t(r)].homogeneous(), expected, 1e-12);
      // S_r = Ad(E_root..E_r) Y_r (the factor of joint r itself leaves Y_r unchanged).
      EXPECT_MATRIX_NEAR(data.spatial_screws.col(r), adjointRef(E) * t.joints.screws.col(r), 1e-12);
    }
  }
}

TEST(Tree, PathChainHasTheTreesKinematics) {
  const TreeSpec t = randomTreeSpec(8, 11);
  const screwjet::Tree tree = makeTree(t);
  screwjet::TreeData data(tree);
  const Eigen::VectorXd q = randomConfiguration(8, 5);
  screwjet::computeTreeForwardKinematics(tree, data, q);
  std::mt19937 rng(4);
  for (int b = 0; b < 8; ++b) {
    const Mat4 tip = randomPose(rng);
    const screwjet::Chain path = tree.path(b, screwjet::SE3::fromHomogeneous(tip));
    const std::vector<int>& joints = tree.support(b);
    Eigen::VectorXd qp(path.dof());
    for (int k = 0; k < path.dof(); ++k) qp(k) = q(joints[std::size_t(k)]);
    EXPECT_MATRIX_NEAR(screwjet::forwardKinematics(path, qp),
                       data.poses[std::size_t(b)].homogeneous() * tip, 1e-12);
  }
}

TEST(Tree, ChainIsTheTreeWithOnePath) {
  const ChainSpec<double> spec = randomChainSpec(7, 21);
  const screwjet::Chain chain = makeChain(spec);
  const screwjet::Tree tree = screwjet::Tree::fromChain(chain);
  screwjet::TreeData data(tree);
  const Eigen::VectorXd q = randomConfiguration(7, 2);
  screwjet::computeTreeForwardKinematics(tree, data, q);
  EXPECT_MATRIX_NEAR(screwjet::framePose(tree, data, tree.frameIndex("tip")).homogeneous(),
                     screwjet::forwardKinematics(chain, q), 1e-12);
  EXPECT_EQ(tree.leaves(), (std::vector<int>{6}));
}

TEST(Tree, BadInputNamesTheArgument) {
  TreeSpec t = randomTreeSpec(4, 1);
  auto throwsWith = [&](const std::function<void()>& f, const std::string& text) {
    try {
      f();
      ADD_FAILURE() << "no exception; expected one mentioning " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  t.parents = {-1, 0, 2, 1};
  throwsWith([&] { makeTree(t); }, "parents[2]");
  t.parents = {-1, 0, 1};
  throwsWith([&] { makeTree(t); }, "parents: expected 4");
  t.parents = {-1, 0, 1, 1};
  throwsWith(
      [&] {
        screwjet::Tree::fromSpatial(t.joints.screws, t.parents, {}, {}, {"a", "b", "a", "c"});
      },
      "joint_names[2]");
  throwsWith(
      [&] {
        screwjet::Tree::fromSpatial(t.joints.screws, t.parents, {}, {}, {},
                                    {{"hand", 4, Mat4::Identity()}});
      },
      "frames[0] ('hand')");
  const screwjet::Tree tree = makeTree(t);
  throwsWith([&] { tree.frameIndex("nowhere"); }, "'nowhere'");
  throwsWith([&] { tree.path(4); }, "body: expected a body index in 0..3");
  screwjet::TreeData data(tree);
  throwsWith([&] { screwjet::computeTreeForwardKinematics(tree, data, Eigen::VectorXd(3)); },
             "q: expected 4");
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// screwjet.Tree in the bindings: the immutable tree, how it was built (for pickling), and the
// cached path chains of its targets (each a bound Chain with its own workspace pools).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common.hpp"

namespace screwjet::python {

/// How a Tree was built: the factory and its checked arguments.
struct TreeRecipe {
  bool spatial = true;                 // from_spatial (else from_body)
  Eigen::MatrixXd screws;              // (6, n)
  std::vector<int> parents;            // n entries
  std::vector<Matrix4<double>> poses;  // spatial: body_poses (may be empty); body: offsets
  std::vector<JointType> kinds;        // as given (empty: inferred)
  std::vector<std::string> joint_names;
  std::vector<std::tuple<std::string, int, Matrix4<double>>> frames;
};

/// A target's path: its serial chain as a bound screwjet.Chain (py::object, so that calls on
/// it reuse its workspace pools) and the tree joint of each chain joint.
struct TreePathEntry {
  py::object chain;
  std::vector<int> joints;
};

/// The immutable tree plus the path chains of the targets used so far.
class PyTree {
 public:
  PyTree(Tree tree, std::shared_ptr<const TreeRecipe> recipe)
      : tree_(std::move(tree)), recipe_(std::move(recipe)), cache_(std::make_unique<Cache>()) {}
  const Tree& tree() const { return tree_; }
  const TreeRecipe& recipe() const { return *recipe_; }

  /// The path of a target (frame index f >= 0, or body b with f = -1), built on first use and
  /// cached; needs the GIL (it may create a bound Chain). nullptr for a frame on the ground.
  std::shared_ptr<const TreePathEntry> path(int frame, int body) const;

  /// A workspace of computeTreeJacobians for `targets` targets: the idle one if it fits, else
  /// a new one; give it back with returnJacobians (one is kept, for the next call).
  std::unique_ptr<TreeJacobiansData> takeJacobians(int targets) const;
  void returnJacobians(std::unique_ptr<TreeJacobiansData> workspace) const;

 private:
  struct Cache {
    std::mutex mutex;
    std::map<std::pair<int, int>, std::shared_ptr<const TreePathEntry>> paths;
    std::unique_ptr<TreeJacobiansData> jacobians;  // idle
  };
  Tree tree_;
  std::shared_ptr<const TreeRecipe> recipe_;
  std::unique_ptr<Cache> cache_;  // behind a pointer so that PyTree stays movable
};

/// Checks the arguments of Tree.from_spatial / Tree.from_body into a recipe (ValueError or
/// ArgumentTypeError naming the argument and the entry at fault).
TreeRecipe treeRecipe(bool spatial,
                      const py::handle& parents,
                      const py::handle& screws,
                      const py::handle& poses,
                      const py::handle& kinds,
                      const py::handle& joint_names,
                      const py::handle& frames);

/// Runs the recipe's factory (its errors are ValueErrors naming the argument).
PyTree buildTree(TreeRecipe recipe);

/// (1, factory, parents, screws, poses or None, kinds or None, joint_names, frames).
py::tuple treeState(const PyTree& tree);
/// The tree a treeState() tuple describes, through the same checks as the factories.
PyTree treeFromState(const py::handle& state);

}  // namespace screwjet::python

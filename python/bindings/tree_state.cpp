// SPDX-License-Identifier: BSD-3-Clause
// Tree recipes: the factories' argument checks, the factories, the pickled state, the cached
// path chains.
#include "tree_state.hpp"

#include <pybind11/stl.h>

#include <limits>

#include "arguments.hpp"
#include "chain_state.hpp"
#include "conversions.hpp"
#include "lifecycle.hpp"

namespace screwjet::python {

namespace {

std::string item(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

// A sequence (not a str or a mapping), as a list of its items; ArgumentTypeError otherwise.
py::list sequenceItems(const py::handle& obj, const char* name, const std::string& expected) {
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj)
      || !PySequence_Check(obj.ptr())) {
    wrongType(name, expected, obj);
  }
  try {  // a 0-d array passes PySequence_Check but does not iterate
    return py::list(py::reinterpret_borrow<py::object>(obj));
  } catch (const py::error_already_set&) {
    wrongType(name, expected, obj);
  }
}

std::vector<int> parseParents(const py::handle& obj) {
  const py::list items = sequenceItems(obj, "parents", "a sequence of joint numbers (int)");
  std::vector<int> out;
  for (std::size_t r = 0; r < items.size(); ++r) {
    const std::string name = item("parents", r);
    // The range (parents come first) is checked by the C++ factory, naming the entry.
    out.push_back(int(parseInt(items[r], name.c_str(), -1, std::numeric_limits<int>::max(),
                               "an int >= -1 (-1: the ground)")));
  }
  return out;
}

std::vector<std::tuple<std::string, int, Matrix4<double>>> parseFrames(const py::handle& obj) {
  std::vector<std::tuple<std::string, int, Matrix4<double>>> out;
  if (obj.is_none()) return out;
  const char* expected = "None or a sequence of (name, body, 4x4 placement)";
  const py::list items = sequenceItems(obj, "frames", expected);
  for (std::size_t f = 0; f < items.size(); ++f) {
    const std::string name = item("frames", f);
    const py::handle entry = items[f];
    if (py::isinstance<py::str>(entry) || !PySequence_Check(entry.ptr()) || py::len(entry) != 3) {
      wrongType(name.c_str(), "a (name, body, 4x4 placement) triple", entry);
    }
    const py::tuple triple(py::reinterpret_borrow<py::object>(entry));
    const std::string frame_name =
        parseString(triple[0], (name + "[0]").c_str(), "a frame name (str)");
    const int body =
        int(parseInt(triple[1], (name + "[1]").c_str(), -1, std::numeric_limits<int>::max(),
                     "a body index (int, -1: the ground)"));
    out.emplace_back(frame_name, body, matrix4(triple[2], (name + "[2]").c_str()));
  }
  return out;
}

}  // namespace

std::shared_ptr<const TreePathEntry> PyTree::path(int frame, int body) const {
  const std::pair<int, int> key{frame, frame >= 0 ? -1 : body};
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    const auto found = cache_->paths.find(key);
    if (found != cache_->paths.end()) return found->second;
  }
  const TreeTarget target =
      frame >= 0 ? TreeTarget::frame(tree_, frame) : TreeTarget::onBody(tree_, body);
  std::shared_ptr<const TreePathEntry> entry;
  if (target.body >= 0) {
    TreePath path = TreePath::of(tree_, target);
    auto made = std::make_shared<TreePathEntry>();
    made->chain = py::cast(PyChain(std::move(path.chain)));
    made->joints = std::move(path.joints);
    entry = std::move(made);
  }
  std::lock_guard<std::mutex> lock(cache_->mutex);
  return cache_->paths.emplace(key, entry).first->second;
}

std::unique_ptr<TreeJacobiansData> PyTree::takeJacobians(int targets) const {
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    if (cache_->jacobians && cache_->jacobians->targets() == targets) {
      return std::move(cache_->jacobians);
    }
  }
  return std::make_unique<TreeJacobiansData>(tree_, targets);
}

void PyTree::returnJacobians(std::unique_ptr<TreeJacobiansData> workspace) const {
  std::lock_guard<std::mutex> lock(cache_->mutex);
  cache_->jacobians = std::move(workspace);
}

TreeRecipe treeRecipe(bool spatial,
                      const py::handle& parents,
                      const py::handle& screws,
                      const py::handle& poses,
                      const py::handle& kinds,
                      const py::handle& joint_names,
                      const py::handle& frames) {
  TreeRecipe r;
  r.spatial = spatial;
  r.parents = parseParents(parents);
  r.screws = screwSet(screws, "screws");
  const int n = int(r.screws.cols());
  const char* poses_name = spatial ? "body_poses" : "offsets";
  if (!poses.is_none() || !spatial) r.poses = poseStack(poses, poses_name, n);
  r.kinds = parseKinds(kinds, "kinds");
  if (!joint_names.is_none()) {
    r.joint_names = parseStrings(joint_names, "joint_names", "None or a sequence of names (str)",
                                 "a joint name (str)");
  }
  r.frames = parseFrames(frames);
  return r;
}

PyTree buildTree(TreeRecipe r) {
  auto recipe = std::make_shared<const TreeRecipe>(std::move(r));
  const Matrix6X<double> screws = recipe->screws;
  Tree tree = recipe->spatial
                  ? Tree::fromSpatial(screws, recipe->parents, recipe->poses, recipe->kinds,
                                      recipe->joint_names, recipe->frames)
                  : Tree::fromBody(screws, recipe->parents, recipe->poses, recipe->kinds,
                                   recipe->joint_names, recipe->frames);
  return PyTree(std::move(tree), std::move(recipe));
}

py::tuple treeState(const PyTree& tree) {
  const TreeRecipe& r = tree.recipe();
  py::list frames;
  for (const auto& [name, body, placement] : r.frames)
    frames.append(py::make_tuple(name, body, statePose(placement)));
  return py::make_tuple(1, r.spatial ? "spatial" : "body", py::tuple(py::cast(r.parents)),
                        stateMatrix(r.screws), statePoses(r.poses, !r.spatial), stateKinds(r.kinds),
                        py::tuple(py::cast(tree.tree().jointNames())), py::tuple(frames));
}

PyTree treeFromState(const py::handle& state) {
  return rebuildFromState("Tree", [&] {
    const py::tuple t = checkedState(state, 8);
    const std::string name = stateFactory(t, {"spatial", "body"});
    return buildTree(treeRecipe(name == "spatial", t[2], t[3], t[4], t[5], t[6], t[7]));
  });
}

}  // namespace screwjet::python

// SPDX-License-Identifier: BSD-3-Clause
// The bound DynamicModel and the argument helpers of the motion-equation bindings
// (expose_dynamic_model.cpp, expose_dynamics.cpp, expose_dynamics_derivatives.cpp).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "tree_state.hpp"

namespace screwjet::python {

/// The workspace key of a model's dynamics: the pool's DynamicsKey plus the tree to build a
/// workspace for. WorkspacePool::acquire builds a missing workspace with
/// makeWorkspace(owner.chain(), key); the overload below, found by argument-dependent lookup
/// and an exact match, builds it for the model's tree (what DynamicsData needs) instead.
struct ModelDynamicsKey : DynamicsKey {
  const Tree* tree;
};

inline std::unique_ptr<DynamicsData> makeWorkspace(const Chain&, const ModelDynamicsKey& key) {
  return std::make_unique<DynamicsData>(*key.tree, key.time_order, key.derivative_order,
                                        memoryLimit());
}

/// A DynamicModel with its own workspace pool and what it was built from: a Chain (kept as a
/// copy with its recipe, for `model.chain` and pickling) or a Tree (likewise).
struct PyDynamicModel {
  std::optional<PyChain> source_chain;  // built from a Chain
  std::optional<PyTree> source_tree;    // built from a Tree
  DynamicModel model;
  Chain pool_chain;  // what runBatch hands the pool (ignored for ModelDynamicsKey workspaces)
  std::unique_ptr<WorkspacePool> pool = std::make_unique<WorkspacePool>();

  PyDynamicModel(const PyChain& c, std::vector<Inertia> inertias, const Vector3<double>& gravity)
      : source_chain(std::in_place, c.chain(), c.recipe()),
        model(c.chain(), std::move(inertias), gravity),
        pool_chain(c.chain()) {}
  PyDynamicModel(const PyTree& t, std::vector<Inertia> inertias, const Vector3<double>& gravity)
      : source_tree(std::in_place, t.tree(), std::make_shared<const TreeRecipe>(t.recipe())),
        model(t.tree(), std::move(inertias), gravity),
        pool_chain(t.tree().path(0)) {}

  /// runBatch's owner interface: the workspace pool and a chain for it.
  const WorkspacePool& workspaces() const { return *pool; }
  const Chain& chain() const { return pool_chain; }
  /// The key of a workspace with tau derivatives up to `time_order` and mass-matrix
  /// derivatives up to `derivative_order`, built for this model's tree.
  ModelDynamicsKey key(int time_order, int derivative_order) const {
    return {{time_order, derivative_order}, &model.tree()};
  }
};

/// The model argument of every motion-equation function.
inline const PyDynamicModel& modelArgument(const py::handle& obj) {
  return objectArgument<PyDynamicModel>(obj, "model", "a screwjet.DynamicModel");
}

/// Joint vectors that must share the batch shape of `like`.
inline Configurations alike(const py::handle& obj,
                            const Configurations& like,
                            int n,
                            const char* name,
                            const char* like_name) {
  Configurations c = asConfigurations(obj, n, name);
  if (c.batch != like.batch) {
    throw py::value_error(std::string(name) + ": expected the shape of " + like_name + " "
                          + shapeOf(like.array) + ", got " + shapeOf(c.array));
  }
  return c;
}

/// The arguments of the dynamics functions of a state: the model, num_threads, then q with q'
/// and a third joint vector (q'' or tau), both of q's shape. A named struct, not a tuple, so
/// that the bodies' lambdas can capture it.
struct StateArguments {
  const PyDynamicModel& dm;
  int num_threads;
  int n;
  Configurations q, qd, third;
};

/// Checks the arguments in that order (the first bad one raises, naming itself).
inline StateArguments stateArguments(const py::handle& model,
                                     const py::handle& threads,
                                     const py::handle& q,
                                     const py::handle& qd,
                                     const py::handle& third,
                                     const char* third_name) {
  const PyDynamicModel& dm = modelArgument(model);
  const int num_threads = parseThreads(threads);
  const int n = dm.model.dof();
  Configurations qs = asConfigurations(q, n);
  Configurations qds = alike(qd, qs, n, "qd", "q");
  Configurations thirds = alike(third, qs, n, third_name, "q");
  return {dm, num_threads, n, std::move(qs), std::move(qds), std::move(thirds)};
}

/// `tail` with the batch axis in front for a batch (batch >= 0).
inline std::vector<py::ssize_t> withBatch(py::ssize_t batch, std::vector<py::ssize_t> tail) {
  if (batch >= 0) tail.insert(tail.begin(), batch);
  return tail;
}

using VecMap = Eigen::Map<const Eigen::VectorXd>;
using RowMap = Eigen::Map<RowMatrixX<double>>;

}  // namespace screwjet::python

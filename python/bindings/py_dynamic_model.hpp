// SPDX-License-Identifier: BSD-3-Clause
// The bound DynamicModel and the argument helpers of the motion-equation bindings
// (expose_dynamic_model.cpp, expose_dynamics.cpp, expose_dynamics_derivatives.cpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common.hpp"

namespace screwjet::python {

/// A DynamicModel with its own workspace pool (a PyChain holding a copy of the chain).
struct PyDynamicModel {
  PyChain chain;  // keeps the recipe of the chain it was given, for pickling
  DynamicModel model;
  PyDynamicModel(const PyChain& c, std::vector<Inertia> inertias, const Vector3<double>& gravity)
      : chain(c.chain(), c.recipe()), model(c.chain(), std::move(inertias), gravity) {}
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

/// `tail` with the batch axis in front for a batch (batch >= 0).
inline std::vector<py::ssize_t> withBatch(py::ssize_t batch, std::vector<py::ssize_t> tail) {
  if (batch >= 0) tail.insert(tail.begin(), batch);
  return tail;
}

using VecMap = Eigen::Map<const Eigen::VectorXd>;
using RowMap = Eigen::Map<RowMatrixX<double>>;

}  // namespace screwjet::python

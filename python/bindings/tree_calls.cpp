// SPDX-License-Identifier: BSD-3-Clause
// Tree targets of the kinematic functions: body= resolution, path configurations, the scatter
// of path results into tree joint numbers, and fk / body_poses / jacobian on a tree.
#include "tree_calls.hpp"

#include <cstring>
#include <limits>

#include "arguments.hpp"
#include "interrupt.hpp"

namespace screwjet::python {

namespace {

// One body= entry: a frame (link) name or a body index.
void addTarget(const PyTree& tree, const py::handle& spec, const char* name, TreeTargets& out) {
  const Tree& t = tree.tree();
  if (py::isinstance<py::str>(spec)) {
    // Looked up here (not Tree::frameIndex, whose message says "body") so that an entry of a
    // list is named as body[k].
    const std::string link = spec.cast<std::string>();
    for (std::size_t f = 0; f < t.frames().size(); ++f) {
      if (t.frames()[f].name != link) continue;
      out.targets.push_back(TreeTarget::frame(t, int(f)));
      out.paths.push_back(tree.path(int(f), -1));
      return;
    }
    throw py::value_error(std::string(name) + ": no frame (link) called '" + link
                          + "' in this tree (" + std::to_string(t.frames().size()) + " frames)");
  }
  const int body =
      int(parseInt(spec, name, 0, t.dof() - 1,
                   "a link name (str) or an int body index in 0.." + std::to_string(t.dof() - 1)));
  out.targets.push_back(TreeTarget::onBody(t, body));
  out.paths.push_back(tree.path(-1, body));
}

// (..., 6, m) path columns into (..., 6, n) tree columns, zero off the path.
py::array_t<double> scatterColumns(const py::array_t<double>& path,
                                   const std::vector<int>& joints,
                                   int n) {
  std::vector<py::ssize_t> shape(path.shape(), path.shape() + path.ndim());
  shape.back() = n;
  py::array_t<double> out = emptyArray(shape);
  const py::ssize_t m = py::ssize_t(joints.size());
  const py::ssize_t rows = path.size() / m;
  const double* src = path.data();
  double* dst = out.mutable_data();
  std::fill(dst, dst + rows * n, 0.0);
  for (py::ssize_t row = 0; row < rows; ++row) {
    for (py::ssize_t k = 0; k < m; ++k) dst[row * n + joints[std::size_t(k)]] = src[row * m + k];
  }
  return out;
}

}  // namespace

const PyTree* treeArgument(const py::handle& obj) {
  static const py::detail::type_info* const tinfo = py::detail::get_type_info(typeid(PyTree));
  if (tinfo == nullptr || !PyObject_TypeCheck(obj.ptr(), tinfo->type)) return nullptr;
  return &objectArgument<PyTree>(obj, "tree", "a screwjet.Tree");
}

Configurations treeConfigurations(const py::handle& q_obj, int n) {
  Configurations q = asConfigurations(q_obj, n);
  requireFinite(q.array, "q");
  return q;
}

TreeTargets treeTargets(const PyTree& tree, const py::handle& body) {
  TreeTargets out;
  if (body.is_none()) {
    throw py::value_error(
        "body: a Tree needs a target: a link name (str), a body index (int) or a list of them "
        "(tree.link_names, tree.leaves)");
  }
  if (py::isinstance<py::list>(body) || py::isinstance<py::tuple>(body)) {
    const py::sequence items = py::reinterpret_borrow<py::sequence>(body);
    if (items.size() == 0) throw py::value_error("body: expected at least one target, got []");
    out.several = true;
    for (std::size_t k = 0; k < items.size(); ++k) {
      const std::string name = "body[" + std::to_string(k) + "]";
      addTarget(tree, items[k], name.c_str(), out);
    }
    return out;
  }
  addTarget(tree, body, "body", out);
  return out;
}

py::array_t<double> pathConfigurations(const Configurations& q, const std::vector<int>& joints) {
  const py::ssize_t m = py::ssize_t(joints.size());
  const py::ssize_t n = q.array.shape(q.array.ndim() - 1);
  std::vector<py::ssize_t> shape{m};
  if (q.batch >= 0) shape.insert(shape.begin(), q.batch);
  py::array_t<double> out = emptyArray(shape);
  double* dst = out.mutable_data();
  const double* src = q.array.data();
  for (py::ssize_t b = 0; b < q.count(); ++b) {
    for (py::ssize_t k = 0; k < m; ++k) dst[b * m + k] = src[b * n + joints[std::size_t(k)]];
  }
  return out;
}

py::object stackTargets(const std::vector<py::object>& results, bool several) {
  if (!several) return results.front();
  py::list items;
  for (const py::object& r : results) items.append(r);
  return py::module_::import("numpy").attr("stack")(items);
}

py::array_t<double> scatterJointAxes(const py::array_t<double>& path,
                                     const std::vector<int>& joints,
                                     int n,
                                     int axes,
                                     std::size_t limit) {
  const int lead_axes = int(path.ndim()) - axes;
  std::vector<py::ssize_t> shape(path.shape(), path.shape() + path.ndim());
  for (int a = lead_axes; a < int(shape.size()); ++a) shape[std::size_t(a)] = n;
  py::array_t<double> out = emptyArray(shape, limit);
  const py::ssize_t m = py::ssize_t(joints.size());
  py::ssize_t inner_path = 1, inner_tree = 1;
  for (int a = 0; a < axes; ++a) {
    inner_path *= m;
    inner_tree *= n;
  }
  const py::ssize_t lead = inner_path == 0 ? 0 : path.size() / inner_path;
  const double* src = path.data();
  double* dst = out.mutable_data();
  runInterruptible([&] {
    std::fill(dst, dst + out.size(), 0.0);
    for (py::ssize_t l = 0; l < lead; ++l) {
      CancelScope::poll();
      for (py::ssize_t e = 0; e < inner_path; ++e) {
        // The path multi-index of e (last axis fastest), renamed axis by axis.
        py::ssize_t rest = e, offset = 0, stride = 1;
        for (int a = 0; a < axes; ++a) {
          offset += py::ssize_t(joints[std::size_t(rest % m)]) * stride;
          rest /= m;
          stride *= n;
        }
        dst[l * inner_tree + offset] = src[l * inner_path + e];
      }
    }
  });
  return out;
}

py::object coreFunction(const char* name) {
  return py::module_::import("screwjet._core").attr(name);
}

py::object treeFk(const PyTree& tree,
                  const py::object& q_obj,
                  const py::object& threads,
                  const py::object& body) {
  parseThreads(threads);
  const TreeTargets targets = treeTargets(tree, body);
  const Configurations q = treeConfigurations(q_obj, tree.tree().dof());
  const py::object fk = coreFunction("fk");
  std::vector<py::object> results;
  for (std::size_t t = 0; t < targets.targets.size(); ++t) {
    if (targets.paths[t]) {
      results.push_back(
          fk(targets.paths[t]->chain, pathConfigurations(q, targets.paths[t]->joints), threads));
      continue;
    }
    // A frame on the ground: its placement at every configuration.
    std::vector<py::ssize_t> shape{4, 4};
    if (q.batch >= 0) shape.insert(shape.begin(), q.batch);
    py::array_t<double> out = emptyArray(shape);
    for (py::ssize_t b = 0; b < q.count(); ++b)
      storePose(targets.targets[t].placement, out.mutable_data() + 16 * b);
    results.push_back(out);
  }
  return stackTargets(results, targets.several);
}

py::object treeBodyPoses(const PyTree& tree, const py::object& q_obj, const py::object& threads) {
  const Tree& t = tree.tree();
  const int n = t.dof();
  const Configurations q = treeConfigurations(q_obj, n);
  std::vector<py::ssize_t> shape{n, 4, 4};
  if (q.batch >= 0) shape.insert(shape.begin(), q.batch);
  py::array_t<double> out = emptyArray(shape);
  double* dst = out.mutable_data();
  const py::object body_poses = coreFunction("body_poses");
  // Every body is on the path of a leaf: each leaf's path chain gives its support's poses.
  for (const int leaf : t.leaves()) {
    const auto path = tree.path(-1, leaf);
    const py::array_t<double> poses =
        body_poses(path->chain, pathConfigurations(q, path->joints), threads)
            .cast<py::array_t<double>>();
    const std::size_t m = path->joints.size();
    for (py::ssize_t b = 0; b < q.count(); ++b) {
      for (std::size_t k = 0; k < m; ++k) {
        std::memcpy(dst + 16 * (b * n + path->joints[k]),
                    poses.data() + 16 * (b * py::ssize_t(m) + py::ssize_t(k)), 16 * sizeof(double));
      }
    }
  }
  return out;
}

py::object treeJacobian(const PyTree& tree,
                        const py::object& q_obj,
                        const py::object& frame,
                        const py::object& body,
                        const py::object& threads) {
  const TreeTargets targets = treeTargets(tree, body);
  const int n = tree.tree().dof();
  const Configurations q = treeConfigurations(q_obj, n);
  const Frame parsed_frame = parseFrame(frame);
  parseThreads(threads);
  if (q.batch < 0) {  // one configuration: every target from one whole-tree pass
    const int count = int(targets.targets.size());
    std::unique_ptr<TreeJacobiansData> w = tree.takeJacobians(count);
    computeTreeJacobians(tree.tree(), *w, Eigen::Map<const Eigen::VectorXd>(q.row(0), n),
                         targets.targets, parsed_frame);
    std::vector<py::ssize_t> shape{6, n};
    if (targets.several) shape.insert(shape.begin(), count);
    py::array_t<double> out = emptyArray(shape);
    for (int t = 0; t < count; ++t) {
      Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(
          out.mutable_data() + 6 * n * t, 6, n) = w->jacobians[std::size_t(t)];
    }
    tree.returnJacobians(std::move(w));
    requireFiniteResult(out, "jacobian", {q.array});
    return out;
  }
  // A batch: each target's path chain (its batches and threads).
  const py::object jacobian = coreFunction("jacobian");
  std::vector<py::object> results;
  for (std::size_t t = 0; t < targets.targets.size(); ++t) {
    const auto& path = targets.paths[t];
    if (path) {
      const py::array_t<double> J =
          jacobian(path->chain, pathConfigurations(q, path->joints), frame, py::none(), threads)
              .cast<py::array_t<double>>();
      results.push_back(scatterColumns(J, path->joints, n));
      continue;
    }
    std::vector<py::ssize_t> shape{6, n};
    if (q.batch >= 0) shape.insert(shape.begin(), q.batch);
    py::array_t<double> zeros = emptyArray(shape);
    std::fill(zeros.mutable_data(), zeros.mutable_data() + zeros.size(), 0.0);
    results.push_back(zeros);
  }
  return stackTargets(results, targets.several);
}

py::object treeMotionCall(
    const PyTree& tree,
    const py::object& qs_obj,
    int min_rows,
    int max_rows,
    const char* what,
    const py::object& body,
    bool scatter,
    const std::function<py::object(const py::object&, const py::object&)>& call) {
  const TreeTargets targets = treeTargets(tree, body);
  const int n = tree.tree().dof();
  const Motion qs = asMotion(qs_obj, n, min_rows, max_rows, what);
  requireFinite(qs.array, "qs");  // whole: each path chain sees its own joints only
  const py::ssize_t rows = qs.count() * qs.rows;
  std::vector<py::object> results;
  for (std::size_t t = 0; t < targets.targets.size(); ++t) {
    const auto& path = targets.paths[t];
    if (!path) {
      throw py::value_error("body: the target is a frame fixed on the ground; no joint moves it");
    }
    const py::ssize_t m = py::ssize_t(path->joints.size());
    std::vector<py::ssize_t> shape{qs.rows, m};
    if (qs.batch >= 0) shape.insert(shape.begin(), qs.batch);
    py::array_t<double> qp = emptyArray(shape);
    for (py::ssize_t row = 0; row < rows; ++row) {
      for (py::ssize_t k = 0; k < m; ++k)
        qp.mutable_data()[row * m + k] = qs.array.data()[row * n + path->joints[std::size_t(k)]];
    }
    py::object result = call(path->chain, qp);
    if (scatter) result = scatterColumns(result.cast<py::array_t<double>>(), path->joints, n);
    results.push_back(result);
  }
  return stackTargets(results, targets.several);
}

}  // namespace screwjet::python

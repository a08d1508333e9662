// SPDX-License-Identifier: BSD-3-Clause
// Private _core entry points of the mechanism analyses (MATH.md §7.2-7.4): lie closure, motion
// space, singularity escape, loop checks and local mobility. They return plain data (numpy
// arrays, tuples, strings, dicts); python/screwjet/{motion_spaces,singularity,loops}.py
// validate the input and build the public frozen dataclasses from it.
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "conversions.hpp"
#include "screwjet/algorithm/singularity_escape.hpp"

namespace screwjet::python {

namespace {

using Dense = internal::DenseMatrix<double>;

// A new C-ordered (rows, cols) array holding M.
py::array_t<double> matrixOut(const Dense& M) {
  py::array_t<double> out({py::ssize_t(M.rows()), py::ssize_t(M.cols())});
  if (M.size() > 0) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        out.mutable_data(), M.rows(), M.cols()) = M;
  }
  return out;
}

// A new (count, rows, cols) array from equally sized matrices (rows x cols when count = 0).
py::array_t<double> stackOut(const std::vector<Dense>& Ms, Eigen::Index rows, Eigen::Index cols) {
  py::array_t<double> out({py::ssize_t(Ms.size()), py::ssize_t(rows), py::ssize_t(cols)});
  for (std::size_t k = 0; k < Ms.size(); ++k) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        out.mutable_data() + std::ptrdiff_t(k) * rows * cols, rows, cols) = Ms[k];
  }
  return out;
}

py::object optionalVector(const std::optional<Vector3<double>>& v) {
  if (!v) return py::none();
  py::array_t<double> out(py::ssize_t(3));
  Eigen::Map<Vector3<double>>(out.mutable_data()) = *v;
  return std::move(out);
}

py::tuple names(const std::vector<EscapeSide>& sides) {
  py::tuple out(sides.size());
  for (std::size_t k = 0; k < sides.size(); ++k) out[k] = py::str(escapeSideName(sides[k]));
  return out;
}

py::tuple strings(const std::vector<std::string>& notes) {
  py::tuple out(notes.size());
  for (std::size_t k = 0; k < notes.size(); ++k) out[k] = py::str(notes[k]);
  return out;
}

Eigen::VectorXd configuration(int n, const py::handle& q_obj) {
  const Configurations q = asConfigurations(q_obj, n);
  if (q.batch >= 0) {
    throw py::value_error("q: expected shape (" + std::to_string(n) +
                          ",), a single configuration, got a batch");
  }
  return Eigen::Map<const Eigen::VectorXd>(q.row(0), n);
}

}  // namespace

void exposeMechanisms(py::module_& m) {
  m.def(
      "_lie_closure",
      [](const py::handle& screws_obj, double tol) {
        const Matrix6X<double> screws = screwSet(screws_obj, "screws");
        LieClosureTpl<double> r;
        {
          py::gil_scoped_release release;
          r = lieClosure<double>(screws, tol);
        }
        py::dict out;
        out["dim"] = r.dim;
        out["basis"] = matrixOut(r.basis);
        out["kind"] = subgroupName(r.kind);
        out["direction"] = optionalVector(r.direction);
        out["point"] = optionalVector(r.point);
        out["pitch"] = r.pitch ? py::object(py::float_(*r.pitch)) : py::none();
        out["normal"] = optionalVector(r.normal);
        out["centre"] = optionalVector(r.centre);
        out["rotation_rank"] = r.rotation_rank;
        return out;
      },
      py::arg("screws"), py::arg("tol"),
      R"doc(Private: the C++ lieClosure (MATH.md §7.3); use screwjet.lie_closure.

Returns
-------
dict with dim, basis (6, dim), kind, direction, point, pitch, normal, centre (None where they
do not apply) and rotation_rank.)doc");

  m.def(
      "_motion_space",
      [](const PyChain& c, const py::handle& q_obj, int order, double tol) {
        const Eigen::VectorXd q = configuration(c.chain().dof(), q_obj);
        Matrix6X<double> basis;
        {
          py::gil_scoped_release release;
          basis = motionSpace(c.chain(), q, order, tol);
        }
        return matrixOut(basis);
      },
      py::arg("chain"), py::arg("q"), py::arg("order"), py::arg("tol"),
      R"doc(Private: the C++ motionSpace (MATH.md §7.3); use screwjet.motion_space.

Returns
-------
(6, dim) array (new): an orthonormal basis of the span of S_i(q) and their derivatives.)doc");

  m.def(
      "_singularity_escape",
      [](const PyChain& c, const py::handle& q_obj, const std::string& task_name,
         const py::handle& point_obj, double tol) {
        const Eigen::VectorXd q = configuration(c.chain().dof(), q_obj);
        const EscapeTask task = parseEscapeTask(task_name);
        std::optional<Vector3<double>> point;
        if (!point_obj.is_none()) point = vector3(point_obj, "point");
        SingularityEscape r;
        {
          py::gil_scoped_release release;
          r = singularityEscape(c.chain(), q, task, point, tol);
        }
        const Eigen::Index n = c.chain().dof();
        py::dict out;
        out["rank"] = r.rank;
        out["directions"] = matrixOut(r.directions);
        out["forms"] = stackOut(r.forms, n, n);
        out["sides"] = names(r.sides);
        out["kernel"] = matrixOut(r.kernel);
        out["kernel_sides"] = names(r.kernel_sides);
        out["notes"] = strings(r.notes);
        return out;
      },
      py::arg("chain"), py::arg("q"), py::arg("task"), py::arg("point"), py::arg("tol"),
      R"doc(Private: the C++ singularityEscape (MATH.md §7.4); use screwjet.singularity_escape.

Returns
-------
dict with rank, directions (rows, c), forms (c, n, n), sides, kernel (n, n - rank),
kernel_sides and notes.)doc");
}

}  // namespace screwjet::python

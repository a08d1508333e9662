// SPDX-License-Identifier: BSD-3-Clause
// se(3)/SE(3) primitives for numpy: hat, vee, skew, lie_bracket, ad_matrix, adjoint_matrix,
// se3_inverse, exp_screw; the Frame enum; the memory limit.
#include <pybind11/eigen.h>
#include <pybind11/native_enum.h>

#include "common.hpp"
#include "conversions.hpp"

namespace screwjet::python {

void exposeCore(py::module_& m) {
  py::native_enum<Frame>(m, "Frame", "enum.Enum",
                         "Frame a screw is written in: SPATIAL (Pinocchio WORLD), BODY (LOCAL), "
                         "HYBRID (LOCAL_WORLD_ALIGNED: body origin, spatial axes).")
      .value("SPATIAL", Frame::Spatial)
      .value("BODY", Frame::Body)
      .value("HYBRID", Frame::Hybrid)
      .finalize();

  m.def(
      "skew", [](const hints::ArrayLike& w) { return Eigen::Matrix3d(skew(vector3(w, "w"))); },
      py::arg("w"),
      R"doc(Skew matrix of a 3-vector: skew(w) @ x == cross(w, x). Returns (3, 3).)doc");
  m.def(
      "hat", [](const hints::ArrayLike& X) { return Eigen::Matrix4d(hat(vector6(X, "X"))); },
      py::arg("X"),
      R"doc(hat(X) = [[skew(w), v], [0, 0]] of a (6,) screw X = (w, v). Returns (4, 4).)doc");
  m.def(
      "vee", [](const py::object& M) { return Vector6<double>(vee(matrix4(M, "M"))); },
      py::arg("M"),
      R"doc(Inverse of hat: the screw (w, v) of a 4x4 se(3) matrix (from its lower triangle).)doc");
  m.def(
      "lie_bracket",
      [](const py::object& X1, const py::object& X2) {
        return finiteResult(Vector6<double>(lieBracket(vector6(X1, "X1"), vector6(X2, "X2"))),
                            "lie_bracket");
      },
      py::arg("X1"), py::arg("X2"),
      R"doc(Lie bracket [X1, X2] = (w1 x w2, w1 x v2 + v1 x w2) = ad(X1) X2 (MATH.md §1).)doc");
  m.def(
      "ad_matrix",
      [](const hints::ArrayLike& X) { return Matrix6<double>(adMatrix(vector6(X, "X"))); },
      py::arg("X"),
      R"doc(ad(X) = [[skew(w), 0], [skew(v), skew(w)]], 6x6, with [X, Y] = ad(X) Y.)doc");
  m.def(
      "adjoint_matrix",
      [](const py::object& T) {
        return finiteResult(Matrix6<double>(rigidPose(T, "T").adjointMatrix()), "adjoint_matrix");
      },
      py::arg("T"),
      R"doc(Ad(C) = [[R, 0], [skew(p) R, R]] of a 4x4 pose: hat(Ad(C) X) = C hat(X) C^-1.)doc");
  m.def(
      "se3_inverse",
      [](const py::object& T) {
        return finiteResult(Matrix4<double>(rigidPose(T, "T").inverse().homogeneous()),
                            "se3_inverse");
      },
      py::arg("T"), R"doc(Inverse of a rigid 4x4 pose, [[R^T, -R^T p], [0, 1]].)doc");
  m.def(
      "exp_screw",
      [](const hints::ArrayLike& X, const hints::Float& t_arg) {
        // The type of t here, its value (finite) and the screw in expJointScrew.
        const double t = parseNumber(t_arg, "t", "a finite real number");
        return finiteResult(Matrix4<double>(expJointScrew(vector6(X, "X"), t).homogeneous()),
                            "exp_screw");
      },
      py::arg("X"), py::arg("t"),
      R"doc(exp(hat(X) t) in closed form for a joint screw X: unit w (revolute, helical: Rodrigues)
or w = 0 and unit v (prismatic: translation v t). Returns (4, 4).)doc");

  m.def(
      "get_memory_limit", [] { return memoryLimit(); },
      R"doc(Bytes allowed for a workspace or tensor growing like n^order (default 1 GiB).)doc");
  m.def(
      "set_memory_limit",
      [](const py::object& bytes) { memoryLimit() = parseByteCount(bytes, "bytes"); },
      py::arg("bytes"),
      R"doc(Sets the byte limit checked before allocating workspaces and dense tensors.)doc");
  m.def(
      "_pooled_bytes", [] { return pooledBytes().load(); },
      R"doc(Private: bytes held by the idle pooled workspaces of all chains and models (kept within
get_memory_limit()); for tests of the workspace pools.)doc");
}

}  // namespace screwjet::python

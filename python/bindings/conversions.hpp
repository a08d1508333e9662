// SPDX-License-Identifier: BSD-3-Clause
// numpy -> Eigen conversions with ValueErrors that state the expected and the actual shape.
#pragma once

#include <string>
#include <vector>

#include "common.hpp"

namespace screwjet::python {

/// Checks a's shape against `expected` (-1: any extent); raises ValueError naming `name`.
void requireShape(const Array& a, const std::vector<py::ssize_t>& expected, const char* name);

Vector3<double> vector3(const py::handle& obj, const char* name);
Vector6<double> vector6(const py::handle& obj, const char* name);
/// Any finite 4x4 matrix.
Matrix4<double> matrix4(const py::handle& obj, const char* name);
/// A validated rigid transformation.
SE3 rigidPose(const py::handle& obj, const char* name);
/// A (6, n) array of screws as columns.
Matrix6X<double> screwSet(const py::handle& obj, const char* name);
/// A (6, n) array of screws with n >= 1, or a single screw (6,) as one column.
Matrix6X<double> screwsOrScrew(const py::handle& obj, const char* name);
/// One configuration: a finite (n,) array (no batch).
Eigen::VectorXd singleConfiguration(const py::handle& obj, int n, const char* name = "q");
/// A (n, 4, 4) stack of poses (validated later by the Chain factories).
std::vector<Matrix4<double>> poseStack(const py::handle& obj, const char* name, int n);

}  // namespace screwjet::python

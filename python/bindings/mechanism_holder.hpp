// SPDX-License-Identifier: BSD-3-Clause
// The bound Mechanism: the C++ screwjet::Mechanism and the joint kinds it was asked for (its
// pickled state), shared by expose_mechanism.cpp and the analyses that take a mechanism.
#pragma once

#include <vector>

#include "common.hpp"
#include "screwjet/model/mechanism.hpp"

namespace screwjet::python {

struct PyMechanism {
  Mechanism mechanism;
  std::vector<JointType> kinds;  // as given (empty: inferred from the screws)
};

/// A Mechanism argument, or ArgumentTypeError naming `name`.
const PyMechanism& mechanismArgument(const py::handle& obj, const char* name = "mechanism");

/// The n flags of a sequence of joint numbers (None: none flagged); ValueError naming `name`
/// for a number out of range or named twice.
std::vector<bool> jointFlags(const py::handle& obj, int n, const char* name);

/// A sequence of distinct joint numbers in 0..n-1.
std::vector<int> jointList(const py::handle& obj, int n, const char* name);

}  // namespace screwjet::python

// SPDX-License-Identifier: BSD-3-Clause
// Object lifecycle of the bound classes: instances made by __new__ alone, re-initialisation,
// pickling with every protocol, and the writing and checks of a pickled state (the Chain's and
// the Tree's recipes, chain_state.cpp and tree_state.cpp, share them).
#pragma once

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"

namespace screwjet::python {

/// Run once after every class of `m` is bound. For each pybind11 class of the module:
/// - an instance made by Cls.__new__ without __init__ or __setstate__ raises TypeError
///   wherever it is used (pybind11 3.1 would run the call on unconstructed memory);
/// - __init__ or __setstate__ on an instance that is already initialised raises TypeError
///   (pybind11 ignores the call silently);
/// - a class with __getstate__ gets __reduce__, so that it pickles with every protocol
///   (protocols 0 and 1 abort the interpreter otherwise).
void guardLifecycles(py::module_& m);

/// The items of a pickled state after checking that it is a tuple of `size` items whose first
/// is the state version 1 (ValueError otherwise; call it inside rebuildFromState).
py::tuple checkedState(const py::handle& state, std::size_t size);

/// Runs rebuild() and turns any error it raises (a bad array, a number of the wrong type, a
/// value a constructor rejects) into ValueError "<cls> state: <what>".
template <typename Rebuild>
auto rebuildFromState(const char* cls, Rebuild&& rebuild) -> decltype(rebuild()) {
  const auto fail = [cls](const std::string& what) {
    return py::value_error(std::string(cls) + " state: " + what);
  };
  try {
    return rebuild();
  } catch (const py::error_already_set& e) {
    if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
    throw fail(py::str(e.value()).cast<std::string>());
  } catch (const std::exception& e) {  // py::value_error, py::cast_error, invalid_argument
    throw fail(e.what());
  }
}

/// The factory's name, state item 1: one of `factories` (ValueError listing them otherwise).
std::string stateFactory(const py::tuple& state, std::initializer_list<const char*> factories);

/// State items of a recipe: a matrix (rows, cols), a pose (4, 4), and a stack of poses
/// (k, 4, 4), or None when `poses` is empty and not `required`; joint kinds as a tuple of
/// names, or None when empty (inferred).
py::array_t<double> stateMatrix(const Eigen::MatrixXd& M);
py::array_t<double> statePose(const Matrix4<double>& T);
py::object statePoses(const std::vector<Matrix4<double>>& poses, bool required);
py::object stateKinds(const std::vector<JointType>& kinds);

/// state item `i` as a Python float or int (not bool); ValueError naming `name` otherwise.
double stateNumber(const py::tuple& state, std::size_t i, const char* name);
/// state item `i` as a Python int (not bool) in lo..hi; ValueError naming `name` otherwise.
int stateInt(const py::tuple& state, std::size_t i, const char* name, int lo, int hi);

/// state item `obj` as a float64 ndarray of shape `tail` or (B, *tail): returned as a new
/// read-only C-ordered copy (bit for bit) and its batch B (-1 without the batch axis).
std::pair<py::array_t<double>, py::ssize_t> stateArray(const py::handle& obj,
                                                       const std::vector<py::ssize_t>& tail,
                                                       const char* name);

}  // namespace screwjet::python

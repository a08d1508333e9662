// SPDX-License-Identifier: BSD-3-Clause
// What the bound mechanism results (Loop, LocalMobility, LieClosure, ...) share: read-only
// numpy views of their C++ matrices, their dataclass-style repr, and the readers of their
// pickled states.
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"

namespace screwjet::python {

/// A read-only (rows, cols) view of the column-major matrix at `data`, kept alive by `owner`
/// (the bound object holding the matrix): no copy; its writeable flag cannot be set again.
py::array_t<double> readOnlyView(const double* data,
                                 Eigen::Index rows,
                                 Eigen::Index cols,
                                 const py::handle& owner);

template <typename Derived>
py::array_t<double> readOnlyView(const Eigen::PlainObjectBase<Derived>& M,
                                 const py::handle& owner) {
  static_assert(!Derived::IsRowMajor, "readOnlyView: column-major matrices only");
  return readOnlyView(M.data(), M.rows(), M.cols(), owner);
}

/// A read-only (3,) view of *v, or None.
std::optional<py::array_t<double>> optionalView(const std::optional<Vector3<double>>& v,
                                                const py::handle& owner);

/// A new read-only (count, rows, cols) array from equally sized matrices (a copy: the C++
/// result holds them apart).
py::array_t<double> stackCopy(const std::vector<Eigen::MatrixXd>& Ms,
                              Eigen::Index rows,
                              Eigen::Index cols);

/// A tuple of str.
py::tuple stringTuple(const std::vector<std::string>& items);

/// "Name(field=repr(self.field), ...)", the repr of the dataclasses these classes replace.
std::string fieldsRepr(const py::handle& self, std::initializer_list<const char*> fields);

/// State readers (call them inside rebuildFromState): ValueError naming `name` otherwise.
/// A float64 ndarray of shape (rows, cols) (-1: any extent), copied bit for bit.
Eigen::MatrixXd stateMatrix(const py::handle& obj,
                            const char* name,
                            Eigen::Index rows,
                            Eigen::Index cols);
/// A float64 ndarray of shape (count, rows, cols) (-1: any extent) as `count` matrices; the
/// shape found is returned in *shape when it is not null.
std::vector<Eigen::MatrixXd> stateStack(const py::handle& obj,
                                        const char* name,
                                        Eigen::Index count,
                                        Eigen::Index rows,
                                        Eigen::Index cols,
                                        std::vector<Eigen::Index>* shape = nullptr);
/// None or a float64 ndarray of shape (3,).
std::optional<Vector3<double>> stateOptionalVector(const py::handle& obj, const char* name);
/// A tuple of str (of `count` items unless count < 0).
std::vector<std::string> stateStrings(const py::handle& obj, const char* name, py::ssize_t count);
/// A tuple of items (of `count` items unless count < 0).
py::tuple stateTuple(const py::handle& obj, const char* name, py::ssize_t count);

/// The enum value whose name() is `text` among values 0..count-1; ValueError otherwise.
template <typename Enum, typename Name>
Enum enumFromName(const std::string& text, int count, Name&& name, const char* what) {
  std::string choices;
  for (int k = 0; k < count; ++k) {
    if (text == name(Enum(k))) return Enum(k);
    choices += std::string(k ? ", '" : "'") + name(Enum(k)) + "'";
  }
  throw py::value_error(std::string(what) + ": expected one of " + choices + ", got '" + text
                        + "'");
}

}  // namespace screwjet::python

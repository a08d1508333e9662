// SPDX-License-Identifier: BSD-3-Clause
// Views, reprs and state readers of the bound mechanism results (mechanism_results.hpp).
#include "mechanism_results.hpp"

namespace screwjet::python {

namespace {

std::string typeName(const py::handle& obj) {
  return py::str(py::type::of(obj).attr("__name__")).cast<std::string>();
}

std::string extents(const std::vector<Eigen::Index>& shape) {
  std::string out = "(";
  for (std::size_t k = 0; k < shape.size(); ++k) {
    out += (k ? ", " : "") + (shape[k] < 0 ? std::string("n") : std::to_string(shape[k]));
  }
  return out + (shape.size() == 1 ? ",)" : ")");
}

// obj as a C-ordered float64 array of the expected shape (-1: any extent), no cast.
Array stateArrayOf(const py::handle& obj,
                   const char* name,
                   const std::vector<Eigen::Index>& shape) {
  const std::string expected = "a float64 array of shape " + extents(shape);
  if (!py::isinstance<py::array>(obj)) {
    throw py::value_error(std::string(name) + ": expected " + expected + ", got " + typeName(obj));
  }
  const py::array a = py::reinterpret_borrow<py::array>(obj);
  bool ok = a.dtype().equal(py::dtype::of<double>()) && std::size_t(a.ndim()) == shape.size();
  for (std::size_t k = 0; ok && k < shape.size(); ++k) {
    ok = shape[k] < 0 || a.shape(py::ssize_t(k)) == shape[k];
  }
  if (!ok) {
    throw py::value_error(std::string(name) + ": expected " + expected + ", got "
                          + py::str(a.dtype()).cast<std::string>() + " of shape " + shapeOf(a));
  }
  return Array::ensure(a);  // float64 already: at most a C-ordered copy, bit for bit
}

}  // namespace

py::array_t<double> readOnlyView(const double* data,
                                 Eigen::Index rows,
                                 Eigen::Index cols,
                                 const py::handle& owner) {
  // An empty matrix has no data: a view of a dummy keeps it a view of owner (numpy would give
  // a null pointer an array of its own, whose writeable flag could be set again).
  static const double kNoData = 0.0;
  const auto item = py::ssize_t(sizeof(double));
  py::array_t<double> out({py::ssize_t(rows), py::ssize_t(cols)},
                          {item, item * std::max<py::ssize_t>(py::ssize_t(rows), 1)},
                          data != nullptr ? data : &kNoData, owner);
  makeReadOnly(out);
  return out;
}

std::optional<py::array_t<double>> optionalView(const std::optional<Vector3<double>>& v,
                                                const py::handle& owner) {
  if (!v) return std::nullopt;
  py::array_t<double> out({py::ssize_t(3)}, {py::ssize_t(sizeof(double))}, v->data(), owner);
  makeReadOnly(out);
  return out;
}

py::array_t<double> stackCopy(const std::vector<Eigen::MatrixXd>& Ms,
                              Eigen::Index rows,
                              Eigen::Index cols) {
  py::array_t<double> out =
      emptyArray({py::ssize_t(Ms.size()), py::ssize_t(rows), py::ssize_t(cols)});
  for (std::size_t k = 0; k < Ms.size(); ++k) {
    Eigen::Map<RowMatrixX<double>>(out.mutable_data() + std::ptrdiff_t(k) * rows * cols, rows,
                                   cols) = Ms[k];
  }
  makeReadOnly(out);
  return out;
}

py::tuple stringTuple(const std::vector<std::string>& items) {
  py::tuple out(items.size());
  for (std::size_t k = 0; k < items.size(); ++k) out[k] = py::str(items[k]);
  return out;
}

std::string fieldsRepr(const py::handle& self, std::initializer_list<const char*> fields) {
  std::string out = py::str(py::type::of(self).attr("__qualname__")).cast<std::string>() + "(";
  bool first = true;
  for (const char* field : fields) {
    out += (first ? "" : ", ") + std::string(field) + "="
           + py::repr(self.attr(field)).cast<std::string>();
    first = false;
  }
  return out + ")";
}

Eigen::MatrixXd stateMatrix(const py::handle& obj,
                            const char* name,
                            Eigen::Index rows,
                            Eigen::Index cols) {
  const Array a = stateArrayOf(obj, name, {rows, cols});
  return Eigen::Map<const RowMatrixX<double>>(a.data(), a.shape(0), a.shape(1));
}

std::vector<Eigen::MatrixXd> stateStack(const py::handle& obj,
                                        const char* name,
                                        Eigen::Index count,
                                        Eigen::Index rows,
                                        Eigen::Index cols,
                                        std::vector<Eigen::Index>* shape) {
  const Array a = stateArrayOf(obj, name, {count, rows, cols});
  const Eigen::Index c = a.shape(0), r = a.shape(1), k = a.shape(2);
  if (shape != nullptr) *shape = {c, r, k};
  std::vector<Eigen::MatrixXd> out;
  for (Eigen::Index l = 0; l < c; ++l) {
    out.emplace_back(Eigen::Map<const RowMatrixX<double>>(a.data() + l * r * k, r, k));
  }
  return out;
}

std::optional<Vector3<double>> stateOptionalVector(const py::handle& obj, const char* name) {
  if (obj.is_none()) return std::nullopt;
  const Array a = stateArrayOf(obj, name, {3});
  return Vector3<double>(Eigen::Map<const Vector3<double>>(a.data()));
}

py::tuple stateTuple(const py::handle& obj, const char* name, py::ssize_t count) {
  if (!PyTuple_Check(obj.ptr())) {
    throw py::value_error(std::string(name) + ": expected a tuple, got " + typeName(obj));
  }
  const py::tuple t = py::reinterpret_borrow<py::tuple>(obj);
  if (count >= 0 && py::ssize_t(t.size()) != count) {
    throw py::value_error(std::string(name) + ": expected " + std::to_string(count) + " items, got "
                          + std::to_string(t.size()));
  }
  return t;
}

std::vector<std::string> stateStrings(const py::handle& obj, const char* name, py::ssize_t count) {
  const py::tuple t = stateTuple(obj, name, count);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!PyUnicode_Check(t[k].ptr())) {
      throw py::value_error(std::string(name) + "[" + std::to_string(k) + "]: expected a str, got "
                            + typeName(t[k]));
    }
    out.push_back(t[k].cast<std::string>());
  }
  return out;
}

}  // namespace screwjet::python

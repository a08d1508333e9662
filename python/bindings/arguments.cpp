// SPDX-License-Identifier: BSD-3-Clause
// Scalar argument parsers shared by every binding (see arguments.hpp for the rule).
#include "arguments.hpp"

#include <cmath>
#include <limits>

#include "common.hpp"

namespace screwjet::python {

namespace {

PyObject* argumentTypeErrorClass = nullptr;  // set once by exposeArgumentErrors

// A Python or numpy bool (numpy's bool_ is no subclass of bool).
bool isBool(const py::handle& obj) {
  if (PyBool_Check(obj.ptr())) return true;
  static PyObject* numpy_bool =
      py::object(py::module_::import("numpy").attr("bool_")).release().ptr();
  return PyObject_IsInstance(obj.ptr(), numpy_bool) == 1;
}

// numbers.Real covers numpy's float and int scalars and fractions; complex is not one.
bool isReal(const py::handle& obj) {
  static PyObject* real = py::object(py::module_::import("numbers").attr("Real")).release().ptr();
  const int r = PyObject_IsInstance(obj.ptr(), real);
  if (r < 0) PyErr_Clear();
  return r == 1;
}

std::string typeName(const py::handle& obj) {
  return std::string(py::str(py::type::of(obj).attr("__name__")));
}

}  // namespace

void exposeArgumentErrors(py::module_& m) {
  const py::tuple bases = py::make_tuple(py::handle(PyExc_TypeError), py::handle(PyExc_ValueError));
  argumentTypeErrorClass = PyErr_NewExceptionWithDoc(
      "screwjet._core.ArgumentTypeError",
      "An argument of the wrong type. A TypeError, and a ValueError too for callers that catch "
      "the ValueError earlier versions raised.",
      bases.ptr(), nullptr);
  if (argumentTypeErrorClass == nullptr) throw py::error_already_set();
  m.add_object("ArgumentTypeError", py::handle(argumentTypeErrorClass));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ArgumentTypeError& e) {
      PyErr_SetString(argumentTypeErrorClass, e.what());
    }
  });
}

std::string describe(const py::handle& obj) {
  std::string text;
  try {
    text = std::string(py::repr(obj));
  } catch (const py::error_already_set&) {
    text = "?";
  }
  constexpr std::size_t kMaxText = 60;
  if (text.size() > kMaxText) text = text.substr(0, kMaxText - 3) + "...";
  return text + " (" + typeName(obj) + ")";
}

void wrongType(const char* name, const std::string& expected, const py::handle& obj) {
  throw ArgumentTypeError(std::string(name) + ": expected " + expected + ", got " + describe(obj));
}

void wrongValue(const char* name, const std::string& expected, const py::handle& obj) {
  throw py::value_error(std::string(name) + ": expected " + expected + ", got " + describe(obj));
}

long long parseInt(const py::handle& obj,
                   const char* name,
                   long long lo,
                   long long hi,
                   const std::string& expected) {
  long long value = 0;
  int overflow = 0;
  if (PyLong_CheckExact(obj.ptr())) {  // the common case: a plain int
    value = PyLong_AsLongLongAndOverflow(obj.ptr(), &overflow);
  } else {
    if (isBool(obj) || !PyIndex_Check(obj.ptr())) wrongType(name, expected, obj);
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
    if (!index) {
      PyErr_Clear();
      wrongType(name, expected, obj);
    }
    value = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  }
  if (overflow != 0 || value < lo || value > hi) wrongValue(name, expected, obj);
  return value;
}

int parseOrder(const py::handle& obj, int lo, int hi, const char* name) {
  long long value = 0;
  if (exactIntInRange(obj, lo, hi, &value)) return int(value);
  // The type here (an int, not a bool; an int too large for C++ is refused as a value), the
  // range by screwjet::checkOrder, the one check and wording of an order.
  constexpr long long kMax = std::numeric_limits<long long>::max();
  value = parseInt(obj, name, -kMax, kMax, orderRangeText(lo, hi));
  checkOrder(value, lo, hi, name);
  return int(value);
}

int parseThreads(const py::handle& obj) {
  constexpr int kMaxThreads = 1024;
  long long value = 0;
  if (exactIntInRange(obj, 1, kMaxThreads, &value)) return int(value);
  return int(parseInt(obj, "num_threads", 1, kMaxThreads, "an int in 1..1024"));
}

int parseBody(const py::handle& obj, int n) {
  if (obj.is_none()) return -1;
  long long value = 0;
  if (exactIntInRange(obj, 0, n - 1, &value)) return int(value);
  return int(parseInt(obj, "body", 0, n - 1,
                      "None (the tip) or an int body index in 0.." + std::to_string(n - 1)));
}

std::size_t parseByteCount(const py::handle& obj, const char* name) {
  return std::size_t(
      parseInt(obj, name, 1, std::numeric_limits<long long>::max(), "a positive int byte count"));
}

std::size_t parseMaxBytes(const py::handle& obj) {
  if (obj.is_none()) return memoryLimit();
  const char* expected = "None (the memory limit) or a non-negative byte count (int or float)";
  if (isBool(obj) || !isReal(obj)) wrongType("max_bytes", expected, obj);
  const double bytes = py::reinterpret_borrow<py::object>(obj).cast<double>();
  if (!(bytes >= 0) || !std::isfinite(bytes)) wrongValue("max_bytes", expected, obj);
  const long double cap = (long double)std::numeric_limits<std::size_t>::max();
  return (long double)bytes >= cap ? std::numeric_limits<std::size_t>::max() : std::size_t(bytes);
}

double parseReal(const py::handle& obj,
                 const char* name,
                 double lo,
                 double hi,
                 bool lo_closed,
                 bool hi_closed,
                 const std::string& expected) {
  const double x = parseNumber(obj, name, expected);
  const bool above = lo_closed ? x >= lo : x > lo;
  const bool below = hi_closed ? x <= hi : x < hi;
  if (!std::isfinite(x) || !above || !below) wrongValue(name, expected, obj);
  return x;
}

double parseTolerance(const py::handle& obj, const char* name) {
  return parseReal(obj, name, 0.0, 1.0, false, false, "a real number in (0, 1)");
}

double parseFinite(const py::handle& obj, const char* name) {
  const double inf = std::numeric_limits<double>::infinity();
  return parseReal(obj, name, -inf, inf, false, false, "a finite real number");
}

double parseNumber(const py::handle& obj, const char* name, const std::string& expected) {
  if (PyFloat_Check(obj.ptr())) return PyFloat_AS_DOUBLE(obj.ptr());
  if (isBool(obj) || !isReal(obj)) wrongType(name, expected, obj);
  const double x = PyFloat_AsDouble(obj.ptr());  // a huge int overflows: OverflowError
  if (x == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    wrongValue(name, expected, obj);
  }
  return x;
}

bool parseFlag(const py::handle& obj, const char* name) {
  if (obj.ptr() == Py_True) return true;
  if (obj.ptr() == Py_False) return false;
  if (!isBool(obj)) wrongType(name, "True or False", obj);
  return PyObject_IsTrue(obj.ptr()) == 1;
}

std::string parseString(const py::handle& obj, const char* name, const std::string& expected) {
  if (!PyUnicode_Check(obj.ptr())) wrongType(name, expected, obj);
  return obj.cast<std::string>();
}

std::vector<std::string> parseStrings(const py::handle& obj,
                                      const char* name,
                                      const std::string& expected,
                                      const std::string& expected_item) {
  const bool text = PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr());
  if (text || !PySequence_Check(obj.ptr())) wrongType(name, expected, obj);
  const py::ssize_t size = PySequence_Size(obj.ptr());  // -1 for a 0-d numpy array
  if (size < 0) {
    PyErr_Clear();
    wrongType(name, expected, obj);
  }
  const py::sequence items = py::reinterpret_borrow<py::sequence>(obj);
  std::vector<std::string> out;
  for (py::ssize_t i = 0; i < size; ++i) {
    const std::string item_name = std::string(name) + "[" + std::to_string(i) + "]";
    out.push_back(parseString(items[py::size_t(i)], item_name.c_str(), expected_item));
  }
  return out;
}

}  // namespace screwjet::python

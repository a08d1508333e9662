// SPDX-License-Identifier: BSD-3-Clause
// The parsers of every scalar argument of the bindings (ints, byte counts, tolerances, flags,
// option names). Each argument is checked here once, with one rule: a wrong type is an
// ArgumentTypeError (a TypeError that is also a ValueError, so that callers catching the
// ValueError of earlier versions still do), a wrong value a ValueError; both name the
// argument, what was expected and what came ("order: expected an int in 1..8
// (screwjet.MAX_ORDER), got 2.5 (float)"). bool is never an int.
#pragma once

#include <pybind11/pybind11.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace screwjet::python {

namespace py = pybind11;

/// A wrong argument type; translated to screwjet._core.ArgumentTypeError (TypeError, ValueError).
class ArgumentTypeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Creates screwjet._core.ArgumentTypeError and registers its translator.
void exposeArgumentErrors(py::module_& m);

/// "2.5 (float)": the value (repr, shortened) and its type, for "got ..." in messages.
std::string describe(const py::handle& obj);

/// `name: <expected>, got <describe(obj)>` as an ArgumentTypeError / a ValueError.
[[noreturn]] void wrongType(const char* name, const std::string& expected, const py::handle& obj);
[[noreturn]] void wrongValue(const char* name, const std::string& expected, const py::handle& obj);

/// The hot path of the int parsers: true with *value set when obj is an exact Python int in
/// lo..hi (no message text is built); anything else goes to the general parser.
inline bool exactIntInRange(const py::handle& obj, long long lo, long long hi, long long* value) {
  if (!PyLong_CheckExact(obj.ptr())) return false;
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(obj.ptr(), &overflow);
  if (overflow != 0 || v < lo || v > hi) return false;
  *value = v;
  return true;
}

/// An integer in lo..hi: a Python int or a numpy integer (anything with __index__), never a
/// bool; `expected` is the text after "expected " in the messages.
long long parseInt(const py::handle& obj,
                   const char* name,
                   long long lo,
                   long long hi,
                   const std::string& expected);

/// A derivative order in lo..hi: its type checked here, its range by screwjet::checkOrder
/// ("order: expected an int in 1..8 (screwjet.MAX_ORDER), got 9").
int parseOrder(const py::handle& obj, int lo, int hi, const char* name = "order");

/// num_threads: an int in 1..1024.
int parseThreads(const py::handle& obj);

/// body: None -> -1 (the tip), else an int body index 0 <= body < n.
int parseBody(const py::handle& obj, int n);

/// A positive byte count (int) such as set_memory_limit's.
std::size_t parseByteCount(const py::handle& obj, const char* name);

/// max_bytes of the dense exports: None -> the memory limit, else a non-negative int or
/// float byte count (floats such as 1e9 are customary for sizes).
std::size_t parseMaxBytes(const py::handle& obj);

/// A finite real number (Python or numpy float or int, not bool) with lo < x < hi, or
/// lo <= x when lo_closed (and likewise hi_closed); `expected` describes the range.
double parseReal(const py::handle& obj,
                 const char* name,
                 double lo,
                 double hi,
                 bool lo_closed,
                 bool hi_closed,
                 const std::string& expected);

/// A relative tolerance: a real number in (0, 1) ("tol: expected a real number in (0, 1)").
double parseTolerance(const py::handle& obj, const char* name = "tol");

/// A finite real number (any value).
double parseFinite(const py::handle& obj, const char* name);

/// A real number of any value (NaN and inf included), for an argument whose value the C++
/// constructor it is passed to checks and names itself: only its type is checked here.
double parseNumber(const py::handle& obj, const char* name, const std::string& expected);

/// A flag: True or False (Python or numpy bool), nothing else.
bool parseFlag(const py::handle& obj, const char* name);

/// A str argument (its choices are checked by the caller).
std::string parseString(const py::handle& obj, const char* name, const std::string& expected);

/// A sequence of str (a str itself is refused): item i is named "name[i]" in the errors.
std::vector<std::string> parseStrings(const py::handle& obj,
                                      const char* name,
                                      const std::string& expected,
                                      const std::string& expected_item);

/// A bound object argument (a Chain, a DynamicModel): T, else an ArgumentTypeError naming it.
/// An exact, initialised instance is read straight from its pybind11 layout (the type found
/// once per process); anything else goes through one caster load, which also refuses an
/// instance made by __new__ alone (lifecycle.hpp).
template <typename T>
const T& objectArgument(const py::handle& obj, const char* name, const char* expected) {
  static const py::detail::type_info* const tinfo = py::detail::get_type_info(typeid(T));
  if (tinfo != nullptr && Py_TYPE(obj.ptr()) == tinfo->type) {
    auto* inst = reinterpret_cast<py::detail::instance*>(obj.ptr());
    const py::detail::value_and_holder vh = inst->get_value_and_holder(tinfo, false);
    if (vh && vh.holder_constructed()) return *static_cast<const T*>(vh.value_ptr());
  }
  py::detail::make_caster<T> caster;
  if (!caster.load(obj, false)) wrongType(name, expected, obj);
  return py::detail::cast_op<const T&>(caster);
}

}  // namespace screwjet::python

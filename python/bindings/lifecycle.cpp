// SPDX-License-Identifier: BSD-3-Clause
// guardLifecycles: the checks pybind11 3.1 leaves out (see lifecycle.hpp).
#include "lifecycle.hpp"

#include <array>
#include <deque>
#include <limits>
#include <map>

namespace screwjet::python {

using namespace pybind11::literals;

namespace {

// pybind11 builds the C++ value of an instance that has none (one made by Cls.__new__ alone)
// through type_info::operator_new, on memory no constructor has run on; nothing else calls it.
// A refuser in its place makes that first use raise instead. It only gets the size, so each
// class has its own refuser, reading that class's message.
constexpr std::size_t kMaxClasses = 32;

std::array<std::string, kMaxClasses>& refusalMessages() {
  static std::array<std::string, kMaxClasses> messages;
  return messages;
}

template <std::size_t I>
void* refuseUnconstructed(std::size_t) {
  throw py::type_error(refusalMessages()[I]);
}

template <std::size_t... I>
constexpr std::array<void* (*)(std::size_t), sizeof...(I)> makeRefusers(std::index_sequence<I...>) {
  return {&refuseUnconstructed<I>...};
}

// How to get a usable instance, for the message.
std::string howToBuild(const std::string& cls) {
  static const std::map<std::string, std::string> how{
      {"Chain",
       "construct it with Chain.from_spatial, Chain.from_body, Chain.from_dh or "
       "Chain.from_urdf"},
      {"Inertia", "construct it with Inertia(mass, com, inertia)"},
      {"DynamicModel", "construct it with DynamicModel(chain, inertias, gravity)"},
      {"ScrewDerivatives", "get one from screwjet.screw_derivatives(...)"},
      {"FkDerivatives", "get one from screwjet.fk_derivatives(...)"},
      {"Loop", "construct it with Loop.from_spatial(screws) or Loop(chain, screws)"},
      {"LocalMobility", "get one from screwjet.local_mobility(...)"},
      {"CompatibilityCondition", "get one from screwjet.local_mobility(...).conditions"},
      {"LieClosure", "get one from screwjet.lie_closure(...)"},
      {"MotionSpace", "get one from screwjet.motion_space(...)"},
      {"SingularityEscape", "get one from screwjet.singularity_escape(...)"},
      {"Mechanism", "construct it with Mechanism(joints, screws, ground, kinds)"},
      {"ClosureDerivatives", "get one from screwjet.closure_derivatives(...)"},
      {"MechanismSingularities", "get one from screwjet.classify_singularities(...)"},
  };
  const auto it = how.find(cls);
  return it != how.end() ? it->second : "construct it through its constructor or factory";
}

bool isInitialised(const py::handle& self, const py::detail::type_info* tinfo) {
  auto* inst = reinterpret_cast<py::detail::instance*>(self.ptr());
  const py::detail::value_and_holder vh = inst->get_value_and_holder(tinfo, false);
  return vh && vh.holder_constructed();
}

// Replaces cls.<method> (an __init__-like binding) by one that refuses an initialised self.
void refuseReinitialisation(const py::type& cls,
                            const py::detail::type_info* tinfo,
                            const std::string& name,
                            const char* method) {
  const py::object members = cls.attr("__dict__");  // a mappingproxy
  if (!members.contains(method)) return;
  const py::object original = members[method];
  // The original's docstring holds its signatures; keep it (and not "(*args, **kwargs)").
  static std::deque<std::string> docs;  // pybind11 keeps the pointer
  docs.push_back(py::getattr(original, "__doc__", py::str("")).is_none()
                     ? std::string()
                     : py::str(original.attr("__doc__")).cast<std::string>());
  py::options options;
  options.disable_function_signatures();
  const std::string refusal = name + "." + method +
                              "(): the object is already initialised (screwjet objects are "
                              "immutable: build a new one instead)";
  py::cpp_function wrapper(
      [original, cls, tinfo, refusal](const py::handle& self, const py::args& args,
                                      const py::kwargs& kwargs) {
        if (py::isinstance(self, cls) && isInitialised(self, tinfo)) {
          throw py::type_error(refusal);
        }
        original(self, *args, **kwargs);
      },
      py::name(method), py::is_method(cls), py::doc(docs.back().c_str()));
  // pybind11 takes any function named __init__ or __setstate__ for a constructor, whose call
  // on an initialised self it skips before the function runs: this one must run.
  py::detail::function_record_ptr_from_PyObject(
      PyCFunction_GET_SELF(py::detail::get_function(wrapper).ptr()))
      ->is_constructor = false;
  cls.attr(method) = wrapper;
}

// __reduce__ = (copyreg.__newobj__, (type(self),), self.__getstate__()): what protocols 2+
// do by default, and protocols 0 and 1 then take the same way instead of copyreg._reduce_ex
// (which cannot make a pybind11 instance and aborts).
void addReduce(const py::type& cls) {
  const py::object newobj = py::module_::import("copyreg").attr("__newobj__");
  cls.attr("__reduce__") = py::cpp_function(
      [newobj](const py::handle& self) {
        return py::make_tuple(newobj, py::make_tuple(py::type::of(self)),
                              self.attr("__getstate__")());
      },
      py::name("__reduce__"), py::is_method(cls),
      "Pickling support: rebuilt through __new__ and __setstate__ (every protocol).");
}

}  // namespace

void guardLifecycles(py::module_& m) {
  static constexpr auto refusers = makeRefusers(std::make_index_sequence<kMaxClasses>());
  std::size_t next = 0;
  const py::list names = py::module_::import("builtins").attr("sorted")(m.attr("__dict__"));
  for (const py::handle& key : names) {
    const py::object obj = m.attr(key);
    if (!PyType_Check(obj.ptr())) continue;
    const py::type cls = obj.cast<py::type>();
    py::detail::type_info* tinfo =
        py::detail::get_type_info(reinterpret_cast<PyTypeObject*>(cls.ptr()));
    if (tinfo == nullptr) continue;  // not a pybind11 class (the Frame enum)
    if (next == kMaxClasses) throw std::logic_error("guardLifecycles: raise kMaxClasses");
    const std::string name = key.cast<std::string>();
    refusalMessages()[next] = name + " was not initialised (it was made by " + name
                              + ".__new__ without __init__ or __setstate__): " + howToBuild(name);
    tinfo->operator_new = refusers[next++];
    refuseReinitialisation(cls, tinfo, name, "__init__");
    refuseReinitialisation(cls, tinfo, name, "__setstate__");
    if (cls.attr("__dict__").contains("__getstate__")) addReduce(cls);
  }
}

py::tuple checkedState(const py::handle& state, std::size_t size) {
  if (!PyTuple_Check(state.ptr())) {
    throw py::value_error("expected a tuple, got "
                          + py::str(py::type::of(state).attr("__name__")).cast<std::string>());
  }
  const py::tuple t = py::reinterpret_borrow<py::tuple>(state);
  if (t.size() != size) {
    throw py::value_error("expected " + std::to_string(size) + " items, got "
                          + std::to_string(t.size()));
  }
  const py::handle version = t[0];
  const bool is_int = PyLong_Check(version.ptr()) && !PyBool_Check(version.ptr());
  const long long v = is_int ? PyLong_AsLongLong(version.ptr()) : 0;
  if (is_int && v == -1 && PyErr_Occurred()) PyErr_Clear();
  if (!is_int || v != 1) {
    throw py::value_error("expected version 1 as item 0, got "
                          + py::repr(version).cast<std::string>());
  }
  return t;
}

std::string stateFactory(const py::tuple& state, std::initializer_list<const char*> factories) {
  const py::handle factory = state[1];
  const std::string name = py::isinstance<py::str>(factory) ? factory.cast<std::string>() : "";
  std::string expected;
  std::size_t k = 0;
  for (const char* f : factories) {
    if (name == f) return name;
    expected += (k == 0 ? "'" : k + 1 == factories.size() ? " or '" : ", '") + std::string(f) + "'";
    ++k;
  }
  throw py::value_error("factory: expected " + expected + ", got "
                        + py::repr(factory).cast<std::string>());
}

py::array_t<double> stateMatrix(const Eigen::MatrixXd& M) {
  py::array_t<double> out = emptyArray({py::ssize_t(M.rows()), py::ssize_t(M.cols())});
  Eigen::Map<RowMatrixX<double>>(out.mutable_data(), M.rows(), M.cols()) = M;
  return out;
}

py::array_t<double> statePose(const Matrix4<double>& T) {
  py::array_t<double> out = emptyArray({py::ssize_t(4), py::ssize_t(4)});
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.mutable_data()) = T;
  return out;
}

py::object statePoses(const std::vector<Matrix4<double>>& poses, bool required) {
  if (poses.empty() && !required) return py::none();
  py::array_t<double> out = emptyArray({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  for (std::size_t r = 0; r < poses.size(); ++r) {
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.mutable_data() + 16 * r) =
        poses[r];
  }
  return std::move(out);
}

py::object stateKinds(const std::vector<JointType>& kinds) {
  if (kinds.empty()) return py::none();
  py::list names;
  for (JointType k : kinds) names.append(jointTypeName(k));
  return py::tuple(names);
}

double stateNumber(const py::tuple& state, std::size_t i, const char* name) {
  const py::handle x = state[i];
  if (PyBool_Check(x.ptr()) || !(PyFloat_Check(x.ptr()) || PyLong_Check(x.ptr()))) {
    throw py::value_error(std::string(name) + ": expected a float, got "
                          + py::str(py::type::of(x).attr("__name__")).cast<std::string>());
  }
  return x.cast<double>();
}

int stateInt(const py::tuple& state, std::size_t i, const char* name, int lo, int hi) {
  const py::handle x = state[i];
  if (PyBool_Check(x.ptr()) || !PyLong_Check(x.ptr())) {
    throw py::value_error(std::string(name) + ": expected an int, got "
                          + py::str(py::type::of(x).attr("__name__")).cast<std::string>());
  }
  long long v = PyLong_AsLongLong(x.ptr());
  if (v == -1 && PyErr_Occurred()) {  // beyond long long: out of range below
    PyErr_Clear();
    v = std::numeric_limits<long long>::min();
  }
  if (v < lo || v > hi) {
    throw py::value_error(std::string(name) + ": expected an int in " + std::to_string(lo) + ".."
                          + std::to_string(hi) + ", got " + py::repr(x).cast<std::string>());
  }
  return int(v);
}

std::pair<py::array_t<double>, py::ssize_t> stateArray(const py::handle& obj,
                                                       const std::vector<py::ssize_t>& tail,
                                                       const char* name) {
  std::string expected = "(";
  for (std::size_t k = 0; k < tail.size(); ++k) {
    expected += (k ? ", " : "") + std::to_string(tail[k]);
  }
  expected = "a float64 array of shape " + expected + ") or (B, " + expected.substr(1) + ")";
  if (!py::isinstance<py::array>(obj)) {
    throw py::value_error(std::string(name) + ": expected " + expected + ", got "
                          + py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
  }
  const py::array a = py::reinterpret_borrow<py::array>(obj);
  const auto nd = std::size_t(a.ndim());
  bool ok =
      a.dtype().equal(py::dtype::of<double>()) && (nd == tail.size() || nd == tail.size() + 1);
  for (std::size_t k = 0; ok && k < tail.size(); ++k) {
    ok = a.shape(py::ssize_t(nd - tail.size() + k)) == tail[k];
  }
  if (!ok) {
    throw py::value_error(std::string(name) + ": expected " + expected + ", got "
                          + py::str(a.dtype()).cast<std::string>() + " of shape " + shapeOf(a));
  }
  py::array_t<double> copy = emptyArray(std::vector<py::ssize_t>(a.shape(), a.shape() + nd));
  // numpy copies element by element: NaN payloads and signed zeros stay as they were.
  if (copy.size() > 0) {
    py::module_::import("numpy").attr("copyto")(copy, a, "casting"_a = "no");
  }
  makeReadOnly(copy);
  return {copy, nd == tail.size() ? py::ssize_t(-1) : a.shape(0)};
}

}  // namespace screwjet::python

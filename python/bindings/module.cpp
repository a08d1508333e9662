// SPDX-License-Identifier: BSD-3-Clause
// PYBIND11_MODULE(_core): version, then one expose*() per area.
#include "common.hpp"
#include "lifecycle.hpp"

namespace screwjet::python {
void exposeMechanisms(py::module_& m);  // expose_mechanisms.cpp
void exposeTree(py::module_& m);        // expose_tree.cpp
}  // namespace screwjet::python

#define SCREWJET_STRINGIFY(x) #x
#define SCREWJET_MACRO_STRING(x) SCREWJET_STRINGIFY(x)

PYBIND11_MODULE(_core, m, pybind11::mod_gil_not_used()) {
  using namespace screwjet::python;
  m.doc() = R"doc(screwjet._core: the compiled extension (see the screwjet package docstring).

Conventions: screws (w, v), angular first; frames 'spatial' | 'body' | 'hybrid'.)doc";
#ifdef SCREWJET_VERSION_INFO
  m.attr("__version__") = SCREWJET_MACRO_STRING(SCREWJET_VERSION_INFO);
#else
  m.attr("__version__") = "dev";
#endif
  m.attr("CPP_VERSION") = SCREWJET_VERSION_STRING;
  m.attr("MAX_ORDER") = screwjet::kMaxOrder;
  exposeArgumentErrors(m);
  exposeCore(m);
  exposeChain(m);
  exposeTree(m);
  exposeKinematics(m);
  exposeDerivatives(m);
  exposeTime(m);
  exposeTaylor(m);
  exposeDynamics(m);
  exposeMechanisms(m);
  guardLifecycles(m);  // last: it goes through every class bound above
}

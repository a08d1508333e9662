# SPDX-License-Identifier: BSD-3-Clause
# The pybind11 extension screwjet._core.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 3 CONFIG REQUIRED)

file(GLOB _screwjet_binding_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp")
pybind11_add_module(_core MODULE ${_screwjet_binding_sources})
target_link_libraries(_core PRIVATE screwjet::screwjet)
target_compile_definitions(_core PRIVATE SCREWJET_VERSION_INFO=${PROJECT_VERSION})
screwjet_target_warnings(_core)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
target_link_libraries(_core PRIVATE Threads::Threads)

install(TARGETS _core LIBRARY DESTINATION screwjet COMPONENT python)

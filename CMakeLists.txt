# SPDX-License-Identifier: BSD-3-Clause
# screwjet: header-only C++17 library (screwjet::screwjet), its ctest suite, and the Python
# extension screwjet._core when built by scikit-build-core.
cmake_minimum_required(VERSION 3.18...3.31)

file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/screwjet/version.hpp" _screwjet_version_lines
     REGEX "#define SCREWJET_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_line IN LISTS _screwjet_version_lines)
  if(_line MATCHES "#define SCREWJET_VERSION_(MAJOR|MINOR|PATCH) ([0-9]+)")
    set(_screwjet_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
  endif()
endforeach()
set(_screwjet_version "${_screwjet_MAJOR}.${_screwjet_MINOR}.${_screwjet_PATCH}")

project(screwjet VERSION ${_screwjet_version} LANGUAGES CXX)

if(DEFINED SKBUILD_PROJECT_VERSION AND NOT SKBUILD_PROJECT_VERSION VERSION_EQUAL PROJECT_VERSION)
  message(FATAL_ERROR "pyproject version ${SKBUILD_PROJECT_VERSION} differs from version.hpp "
                      "${PROJECT_VERSION}")
endif()

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_screwjet_top ON)
else()
  set(_screwjet_top OFF)
endif()
if(_screwjet_top AND NOT SKBUILD)
  set(_screwjet_standalone ON)
else()
  set(_screwjet_standalone OFF)
endif()

option(SCREWJET_INSTALL "Install the headers and the CMake package" ${_screwjet_standalone})
option(SCREWJET_BUILD_TESTS "Build the GoogleTest suite and register it with ctest"
       ${_screwjet_standalone})
option(SCREWJET_BUILD_PYTHON "Build the Python extension screwjet._core" ${SKBUILD})
option(SCREWJET_BUILD_BENCHMARKS "Build the Google Benchmark programs in cpp/bench" OFF)
option(SCREWJET_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()

include(GNUInstallDirs)

# Where the headers and the CMake package go: the usual prefix layout, or inside the Python
# package of a wheel (screwjet/include, screwjet/share/cmake/screwjet, as pybind11 does),
# where screwjet.get_include() and screwjet.get_cmake_dir() find them.
if(SKBUILD AND SCREWJET_BUILD_PYTHON)
  set(_screwjet_include_dir "screwjet/include")
  set(_screwjet_cmake_dir "screwjet/share/cmake/screwjet")
else()
  set(_screwjet_include_dir "${CMAKE_INSTALL_INCLUDEDIR}")
  set(_screwjet_cmake_dir "${CMAKE_INSTALL_DATADIR}/cmake/screwjet")
endif()

add_library(screwjet INTERFACE)
add_library(screwjet::screwjet ALIAS screwjet)
target_include_directories(
  screwjet INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
                     $<INSTALL_INTERFACE:${_screwjet_include_dir}>)
target_link_libraries(screwjet INTERFACE Eigen3::Eigen)
target_compile_features(screwjet INTERFACE cxx_std_17)

# Warnings for screwjet's own test, benchmark and binding targets (never the exported target).
function(screwjet_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
endfunction()

include(CMakePackageConfigHelpers)
configure_package_config_file(cpp/cmake/screwjetConfig.cmake.in
                              "${PROJECT_BINARY_DIR}/screwjetConfig.cmake"
                              INSTALL_DESTINATION ${_screwjet_cmake_dir})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/screwjetConfigVersion.cmake"
                                 COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
# Build-tree package, so the consumer test finds screwjet without an install.
export(TARGETS screwjet NAMESPACE screwjet:: FILE "${PROJECT_BINARY_DIR}/screwjetTargets.cmake")

if(SCREWJET_INSTALL OR (SKBUILD AND SCREWJET_BUILD_PYTHON))
  if(SKBUILD)
    set(_screwjet_component COMPONENT python) # the only component the wheel installs
  else()
    set(_screwjet_component "")
  endif()
  install(TARGETS screwjet EXPORT screwjetTargets ${_screwjet_component})
  install(DIRECTORY cpp/include/screwjet DESTINATION ${_screwjet_include_dir}
          ${_screwjet_component})
  install(EXPORT screwjetTargets NAMESPACE screwjet:: DESTINATION ${_screwjet_cmake_dir}
          ${_screwjet_component})
  install(FILES "${PROJECT_BINARY_DIR}/screwjetConfig.cmake"
                "${PROJECT_BINARY_DIR}/screwjetConfigVersion.cmake"
          DESTINATION ${_screwjet_cmake_dir} ${_screwjet_component})
endif()

if(SCREWJET_BUILD_TESTS)
  include(CTest)
  add_subdirectory(tests/cpp)
endif()

if(SCREWJET_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(SCREWJET_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SCREWJET_BUILD_BENCHMARKS)
  add_subdirectory(cpp/bench)
endif()

# SPDX-License-Identifier: BSD-3-Clause
# Google Benchmark programs (top level: -DSCREWJET_BUILD_BENCHMARKS=ON).
#   bench_screw_derivatives  screwjet kernels on preallocated workspaces
#   bench_pinocchio          optional Pinocchio C++ baseline for order 1, built only when
#                            Pinocchio's headers (and Boost's) are found: a source install,
#                            or the pin wheel's cmeel prefix (found through python3), or
#                            -DSCREWJET_PINOCCHIO_PREFIX=<prefix holding include/pinocchio>.
#   bench_dynamics_pinocchio the motion equations and tree kinematics against Pinocchio (same
#                            condition), alternating rounds; see its file comment.
#   bench_dynamics_second_derivatives  the second-order inverse-dynamics derivatives against
#                            Pinocchio's C++ ComputeRNEASecondOrderDerivatives (same condition)
#   bench_mechanism          closure derivatives and local mobility of the Stewart-Gough
#                            platform against the differentiated numerical closure
find_package(benchmark CONFIG REQUIRED)

function(screwjet_add_benchmark target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE screwjet::screwjet benchmark::benchmark)
  target_compile_options(${target} PRIVATE -O3)
  screwjet_target_warnings(${target})
endfunction()

screwjet_add_benchmark(bench_screw_derivatives bench_screw_derivatives.cpp)
screwjet_add_benchmark(bench_mechanism bench_mechanism.cpp)

# ----------------------------------------------------------------- optional Pinocchio baseline
set(SCREWJET_PINOCCHIO_PREFIX "" CACHE PATH "Prefix holding include/pinocchio (optional)")
set(_pin_hints ${SCREWJET_PINOCCHIO_PREFIX})
find_program(SCREWJET_BENCH_PYTHON NAMES python3 python)
if(SCREWJET_BENCH_PYTHON)
  execute_process(
    COMMAND ${SCREWJET_BENCH_PYTHON} -c
            "import cmeel, os; print(os.path.join(os.path.dirname(list(cmeel.__path__)[0]), 'cmeel.prefix'))"
    OUTPUT_VARIABLE _cmeel_prefix OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND IS_DIRECTORY "${_cmeel_prefix}")
    list(APPEND _pin_hints "${_cmeel_prefix}")
  endif()
endif()
find_path(SCREWJET_PINOCCHIO_INCLUDE_DIR pinocchio/algorithm/kinematics-derivatives.hpp
          HINTS ${_pin_hints} PATH_SUFFIXES include)
find_path(SCREWJET_BOOST_INCLUDE_DIR boost/variant.hpp
          HINTS ${_pin_hints} PATH_SUFFIXES include)
find_library(SCREWJET_PINOCCHIO_LIBRARY NAMES pinocchio_default pinocchio
             HINTS ${_pin_hints} PATH_SUFFIXES lib)
if(SCREWJET_PINOCCHIO_INCLUDE_DIR AND SCREWJET_BOOST_INCLUDE_DIR)
  message(STATUS "bench_pinocchio: Pinocchio headers in ${SCREWJET_PINOCCHIO_INCLUDE_DIR}")
  screwjet_add_benchmark(bench_pinocchio bench_pinocchio.cpp)
  target_include_directories(bench_pinocchio SYSTEM PRIVATE ${SCREWJET_PINOCCHIO_INCLUDE_DIR}
                                                            ${SCREWJET_BOOST_INCLUDE_DIR})
  # As pinocchio::pinocchio_headers exports them; header-only use of the templates (no
  # PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), so they are compiled with the flags above.
  target_compile_definitions(
    bench_pinocchio PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
                            BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12)
  if(SCREWJET_PINOCCHIO_LIBRARY)
    target_link_libraries(bench_pinocchio PRIVATE ${SCREWJET_PINOCCHIO_LIBRARY})
  endif()
  # Motion equations and tree kinematics against Pinocchio, alternating rounds (own timer).
  screwjet_add_benchmark(bench_dynamics_pinocchio bench_dynamics_pinocchio.cpp)
  target_include_directories(bench_dynamics_pinocchio SYSTEM PRIVATE
                             ${SCREWJET_PINOCCHIO_INCLUDE_DIR} ${SCREWJET_BOOST_INCLUDE_DIR})
  target_compile_definitions(
    bench_dynamics_pinocchio PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
                                     BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12)
  if(SCREWJET_PINOCCHIO_LIBRARY)
    target_link_libraries(bench_dynamics_pinocchio PRIVATE ${SCREWJET_PINOCCHIO_LIBRARY})
  endif()
  screwjet_add_benchmark(bench_dynamics_second_derivatives bench_dynamics_second_derivatives.cpp)
  target_include_directories(bench_dynamics_second_derivatives SYSTEM PRIVATE
                             ${SCREWJET_PINOCCHIO_INCLUDE_DIR} ${SCREWJET_BOOST_INCLUDE_DIR})
  target_compile_definitions(
    bench_dynamics_second_derivatives PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30
    BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12)
  if(SCREWJET_PINOCCHIO_LIBRARY)
    target_link_libraries(bench_dynamics_second_derivatives PRIVATE ${SCREWJET_PINOCCHIO_LIBRARY})
  endif()
else()
  message(STATUS "bench_pinocchio: Pinocchio headers not found, target skipped "
                 "(set SCREWJET_PINOCCHIO_PREFIX)")
endif()

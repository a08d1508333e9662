# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (clang only): configure with -DSCREWJET_BUILD_FUZZERS=ON and
# -DCMAKE_CXX_COMPILER=clang++, or just run tests/fuzz/run.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SCREWJET_BUILD_FUZZERS needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}. "
                      "Configure with -DCMAKE_CXX_COMPILER=clang++ (Debian: apt-get install clang "
                      "libclang-rt-<version>-dev).")
endif()

set(SCREWJET_FUZZ_SANITIZERS "fuzzer,address,undefined"
    CACHE STRING "-fsanitize= list for the fuzz targets")

add_executable(fuzz_chain fuzz_chain.cpp)
target_link_libraries(fuzz_chain PRIVATE screwjet::screwjet)
screwjet_target_warnings(fuzz_chain)
# Eigen's and screwjet's assertions stay on (no NDEBUG): an out-of-range index is a finding.
target_compile_options(fuzz_chain PRIVATE -fsanitize=${SCREWJET_FUZZ_SANITIZERS}
                                          -fno-sanitize-recover=all -fno-omit-frame-pointer
                                          -UNDEBUG -g -O1)
target_link_options(fuzz_chain PRIVATE -fsanitize=${SCREWJET_FUZZ_SANITIZERS})

cmake_minimum_required(VERSION 3.20)
project(multigoal VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)

option(MULTIGOAL_BUILD_TESTS "Build the GoogleTest suite" ON)

# Most sources instantiate nlohmann/json's templates, and the commands CLI11's: compiled
# up to 16 files to a unit, each instantiation is compiled once per unit rather than once
# per file, which halves a clean build (16 rather than 8: the command line's files in one
# unit compile CLI11 once). A helper in an anonymous namespace must therefore have a
# name no other file of its target uses. CI's sanitizer build turns this off, which
# checks that every file compiles on its own includes.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16 CACHE STRING "Source files per unity-build unit")

# Release at -O2, not CMake's -O3: the solves run as fast and give the same energies and
# NLP counts, and a clean build takes a tenth less time. The command line, the reports,
# the benchmark runner and the process plumbing build at -O1: their compile time goes into
# CLI11's and nlohmann/json's templates, their run time into the solvers they call.
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
function(multigoal_light_optimisation target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
endfunction()

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(BONMIN REQUIRED IMPORTED_TARGET bonmin)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)

# Ipopt's headers warn under -Wall; treat them as system headers.
get_target_property(_ipopt_inc PkgConfig::IPOPT INTERFACE_INCLUDE_DIRECTORIES)
set_target_properties(PkgConfig::IPOPT PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_ipopt_inc}")
get_target_property(_bonmin_inc PkgConfig::BONMIN INTERFACE_INCLUDE_DIRECTORIES)
set_target_properties(PkgConfig::BONMIN PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_bonmin_inc}")

# The sanitizers go on every project target; system libraries (Ipopt, MUMPS, ...) stay
# uninstrumented. CI builds one clang tree with both options on (.ci/sanitize.sh, .ci/fuzz.sh).
option(MULTIGOAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MULTIGOAL_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; implies MULTIGOAL_SANITIZE)" OFF)
if(MULTIGOAL_SANITIZE OR MULTIGOAL_FUZZ)
  set(_sanitize_flags -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${_sanitize_flags})
  add_link_options(${_sanitize_flags})
endif()
if(MULTIGOAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MULTIGOAL_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT MULTIGOAL_BUILD_TESTS)
    message(FATAL_ERROR "MULTIGOAL_FUZZ needs MULTIGOAL_BUILD_TESTS (the harnesses are in tests/fuzz)")
  endif()
  # Coverage instrumentation of the libraries, which is what guides the fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(src)
add_subdirectory(heuristic)
add_subdirectory(reports)
add_subdirectory(baselines)
add_subdirectory(minlp)
add_subdirectory(src/cli)

option(MULTIGOAL_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks (target multigoal_benchmarks)" ON)
if(MULTIGOAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/benchmarks)
endif()

if(MULTIGOAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

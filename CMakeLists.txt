cmake_minimum_required(VERSION 3.25)
project(gbm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GBM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GBM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GBM_BUILD_PERF "Build the benchmarks in perf/" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# Results must not depend on how the compiler schedules arithmetic: no contraction of a * b + c
# into fused multiply-adds (so a vectorised loop and its scalar remainder round alike, whatever
# the split), no errno from math functions and no floating-point traps (so sqrt, divisions and
# comparisons vectorise; nothing reads errno or enables traps). None of these changes a value.
add_compile_options(-ffp-contract=off -fno-math-errno -fno-trapping-math)

# Code for this machine's instruction set (AVX2 / AVX-512 where present), which vectorises the zone
# and sub-contact passes. On by default for a local Release build; turn it off for a portable
# package. A native and a portable build differ in the last bits (Eigen uses fused multiply-adds
# in the tessellation under AVX); each is bit-identical at any thread count.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(GBM_NATIVE_DEFAULT ON)
else()
  set(GBM_NATIVE_DEFAULT OFF)
endif()
option(GBM_NATIVE "Compile for the host's instruction set (-march=native)" ${GBM_NATIVE_DEFAULT})
if(GBM_NATIVE)
  add_compile_options(-march=native)
  # GCC 12 reports its own AVX-512 intrinsics (_mm512_undefined_pd, as Eigen uses them) as "may be
  # used uninitialized" (GCC bug 105593, fixed in GCC 13); the portable and sanitizer builds keep
  # the warning for our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(GBM_SANITIZE)
  # vptr is left out: oneTBB's flow graph destroys a task before a checked downcast of it
  # (graph_task::destruct_and_deallocate), which the vptr check reports although nothing is read.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(CGAL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
# One model across processes (docs/scaling.md): ON where Open MPI is installed (setup.sh
# --with-mpi), OFF otherwise; without it the build and every test are as they were.
set(GBM_MPI AUTO CACHE STRING "Build the MPI layer: ON, OFF or AUTO (where MPI is found)")
set_property(CACHE GBM_MPI PROPERTY STRINGS AUTO ON OFF)
if(GBM_MPI STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX QUIET)
  set(GBM_WITH_MPI ${MPI_CXX_FOUND})
elseif(GBM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(GBM_WITH_MPI ON)
else()
  set(GBM_WITH_MPI OFF)
endif()
message(STATUS "gbm: MPI layer ${GBM_WITH_MPI}")

add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(io)
add_subdirectory(apps)

if(GBM_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GBM_BUILD_PERF)
  add_subdirectory(perf)
endif()

cmake_minimum_required(VERSION 3.25)
project(emb_guard VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)  # the supervisor's decision core (supervisor/src/supervisor_core.c)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)

option(EMB_BUILD_TESTS "Build unit tests" ON)
option(EMB_BUILD_PERF "Build Google Benchmark programs" ON)
option(EMB_BUILD_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(EMB_WERROR "Warnings are errors for our code" ON)
# The hot path's scalar type (controller/include/emb/controller/real.h, issue 17 item 2): float
# on the Cortex-M4F (single-precision FPU), double on the host unless the float32 preset asks.
option(EMB_REAL_FLOAT "The node computes in float (emb::Real = float)" OFF)
if(EMB_REAL_FLOAT)
  add_compile_definitions(EMB_REAL_FLOAT=1)
endif()
# No fused multiply-add contraction anywhere: the Cortex-M4F has vfma.f32, x86-64's baseline has no
# FMA, and a contracted a*b+c rounds once where the other end rounds twice. With it off, the
# float32 host build and the target compute the node's same bits (controller/sincos.hpp).
add_compile_options(-ffp-contract=off)

# Warnings as errors for our own code only (STYLE.md item 14).
add_library(emb_warnings INTERFACE)
target_compile_options(emb_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion $<$<BOOL:${EMB_WERROR}>:-Werror>)

# The microcontroller build (preset cortex-m4, cmake/arm-none-eabi.cmake; issue 17): only the
# portable node (controller/, supervisor/, node/, the portable part of can/) and the bare-metal
# firmware (target/). No plant, no JSON, no bench, no tests: those run on the host.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  enable_language(ASM)
  # Eigen is headers only: the host's, found outside the cross toolchain's sysroot.
  find_package(Eigen3 3.3 REQUIRED NO_MODULE NO_CMAKE_FIND_ROOT_PATH)
  add_subdirectory(controller)
  add_subdirectory(supervisor)
  add_subdirectory(estimator)
  add_subdirectory(node)
  add_subdirectory(can)
  add_subdirectory(target)
  include(cmake/NoHeapCheck.cmake)
  emb_check_no_heap(emb_controller emb_supervisor emb_estimator emb_node emb_can)
  return()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(plant)
add_subdirectory(controller)
add_subdirectory(supervisor)
add_subdirectory(node)
add_subdirectory(target)
add_subdirectory(estimator)
find_package(fmt REQUIRED)
add_subdirectory(params)
add_subdirectory(sim)
add_subdirectory(vehicle)
add_subdirectory(testbench)
add_subdirectory(can)

# The portable node: nothing in these libraries may need the heap, exceptions or iostreams.
include(cmake/NoHeapCheck.cmake)
emb_check_no_heap(emb_controller emb_supervisor emb_node emb_can emb_estimator)
include(cmake/Install.cmake)

if(EMB_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
  add_subdirectory(property_tests)
endif()

if(EMB_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(EMB_BUILD_PERF)
  find_package(benchmark REQUIRED)
  add_subdirectory(perf)
endif()

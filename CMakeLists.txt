# SPDX-License-Identifier: BSD-3-Clause
# Copyright (c) 2026 the sphcore developers
cmake_minimum_required(VERSION 3.24)
project(sphcore VERSION 0.1.0 LANGUAGES CXX)

option(SPHCORE_ENABLE_CUDA "Build the CUDA backend (sm_90 by default)" OFF)
option(SPHCORE_BUILD_TESTS "Build the C++ tests (run with ctest)" ON)
option(SPHCORE_BUILD_BENCHMARKS "Build the C++ benchmark executables" OFF)
option(SPHCORE_BUILD_PYTHON "Build the Python extension module" ON)
set(SPHCORE_CUDA_ARCHITECTURES "90" CACHE STRING "CUDA architectures to build for")
# The compiled effect sets: one choice per axis of cpp/sphcore/effects.json, kernel:viscosity:wall[:diffusion];
# each is built for 2D and 3D, float and double, on every enabled backend. The defaults are what the built-in
# cases and the common studies use.
# Not a cache default: a build tree picks up a changed default; -DSPHCORE_EFFECT_SETS=... overrides it.
if(NOT DEFINED SPHCORE_EFFECT_SETS)
  set(SPHCORE_EFFECT_SETS
      "wendland:artificial:lj;cubic:artificial:lj;wendland:artificial:lj:delta;wendland:artificial:lj_friction;wendland:vorticity:lj;wendland:vorticity:lj_friction;wendland:laminar:lj")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)

# Header-only core: physics, backends, storage. Everything below compiles it for one backend.
add_library(sphcore_headers INTERFACE)
target_include_directories(sphcore_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cpp ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sphcore_headers INTERFACE OpenMP::OpenMP_CXX)

include(cmake/SphcoreEffectSets.cmake)
target_include_directories(sphcore_headers INTERFACE ${SPHCORE_GENERATED_INCLUDE_DIR})

# Host (OpenMP) implementation.
add_library(sphcore_host STATIC
  cpp/src/build_info.cpp
  cpp/src/grid_host.cpp
  cpp/src/solver_host.cpp
  ${SPHCORE_HOST_EFFECT_SOURCES})
target_link_libraries(sphcore_host PUBLIC sphcore_headers)
target_compile_definitions(sphcore_host PRIVATE SPHCORE_VERSION="${PROJECT_VERSION}"
  SPHCORE_CXX_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  SPHCORE_CUDA_ARCHS="${SPHCORE_CUDA_ARCHITECTURES}" SPHCORE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SPHCORE_CXX_COMPILER_PATH="${CMAKE_CXX_COMPILER}" SPHCORE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(sphcore_host PUBLIC ${CMAKE_DL_LIBS})
target_compile_options(sphcore_host PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unknown-pragmas>)

if(SPHCORE_ENABLE_CUDA)
  include(cmake/SphcoreCuda.cmake)
  target_compile_definitions(sphcore_host PUBLIC SPHCORE_HAVE_CUDA=1)
  string(REPLACE ";" " " _pass_options "${SPHCORE_CUDA_PASS_OPTIONS}")
  target_compile_definitions(sphcore_host PRIVATE SPHCORE_CUDA_COMPILER_PATH="${CMAKE_CUDA_COMPILER}"
    SPHCORE_CUDA_PASS_OPTIONS_TEXT="${_pass_options}")
  target_link_libraries(sphcore_host PUBLIC sphcore_cuda)
  # Everything CUDA touches (the backend, the module against it, the CUDA tests and benchmarks): what CI's
  # compile-only check builds (`--target sphcore_cuda_check`); each CUDA target adds itself.
  add_custom_target(sphcore_cuda_check)
  add_dependencies(sphcore_cuda_check sphcore_cuda)
endif()

if(SPHCORE_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    cpp/bindings/module.cpp
    cpp/bindings/bind_build_info.cpp
    cpp/bindings/bind_particles.cpp
    cpp/bindings/bind_grid.cpp
    cpp/bindings/bind_solver.cpp
    cpp/bindings/bind_domains.cpp
    cpp/bindings/bind_formulas.cpp)
  target_link_libraries(_core PRIVATE sphcore_host)
  install(TARGETS _core LIBRARY DESTINATION sphcore)
  # the sources an effect set built on demand is made from (python/sphcore/model/effect_sets.py), in the same
  # layout as here: the core's headers and effects.json, the templates, the plugin project, the CMake module
  install(DIRECTORY cpp/sphcore DESTINATION sphcore/_cxx/cpp)
  install(DIRECTORY cuda DESTINATION sphcore/_cxx FILES_MATCHING PATTERN "*.cuh") # a plugin's CUDA passes
  install(FILES cpp/src/effect_set.cpp.in cpp/src/effect_plugin.cpp.in cpp/src/effect_registry.cpp.in
    cpp/src/effect_vocabulary.hpp.in cpp/src/effect_terms.hpp.in DESTINATION sphcore/_cxx/cpp/src)
  install(FILES cpp/plugin/CMakeLists.txt DESTINATION sphcore/_cxx/cpp/plugin)
  install(FILES cmake/SphcoreEffectSets.cmake DESTINATION sphcore/_cxx/cmake)
  if(SPHCORE_ENABLE_CUDA)
    add_dependencies(sphcore_cuda_check _core)
  endif()
endif()

if(SPHCORE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(SPHCORE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file build_info.hpp
/// \brief What this build of sphcore contains.

#include <string>
#include <vector>

namespace sphcore {
struct BuildInfo
{
    std::string version;
    std::vector<std::string> backends;         ///< "omp", and "cuda" when built
    std::vector<std::string> precisions;       ///< "float", "double"
    std::vector<std::string> effect_sets;      ///< every set with a pass on some backend
    std::vector<std::string> cuda_effect_sets; ///< the sets with a CUDA pass (compiled or loaded)
    std::string cxx_compiler;
    std::string cuda_version; ///< empty without CUDA
    std::string cuda_architectures;
    std::vector<std::string> gpus; ///< visible GPUs (empty without CUDA or without a device)
    int openmp_threads = 1;
    // what an effect set built on demand needs to match this build (python/sphcore/engine/effect_sets.py)
    std::string plugin_abi;         ///< version, compiler and the sizes of what crosses (effect_registry.hpp)
    std::string source_dir;         ///< the sources this build was made from (absent after a wheel's install)
    std::string cxx_compiler_path;  ///< the compiler that built it
    std::string build_type;         ///< CMake's build type (Release)
    std::string cuda_compiler_path; ///< the CUDA compiler that built the CUDA backend (empty without it)
    std::string cuda_pass_options; ///< nvcc options of its CUDA pair loops (SPHCORE_CUDA_PASS_OPTIONS), space-separated
};

BuildInfo build_info();

/// Loads an effect set built on demand (a plugin: a shared library exporting sphcore_effect_set_v1, and
/// sphcore_effect_set_cuda_v1 when it was built with its CUDA passes) and adds its host entries, and its CUDA
/// entries in a build with CUDA, to the pass tables; returns the set's name. InputError when it cannot be used.
std::string load_effect_set(const std::string& path);
} // namespace sphcore

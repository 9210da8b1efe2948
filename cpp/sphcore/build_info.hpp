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
    std::vector<std::string> backends;   ///< "omp", and "cuda" when built
    std::vector<std::string> precisions; ///< "float", "double"
    std::vector<std::string> effect_sets;
    std::string cxx_compiler;
    std::string cuda_version; ///< empty without CUDA
    std::string cuda_architectures;
    std::vector<std::string> gpus; ///< visible GPUs (empty without CUDA or without a device)
    int openmp_threads = 1;
};

BuildInfo build_info();
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#include "sphcore/build_info.hpp"
#include "sphcore/device_memory.hpp"
#include "sphcore/effect_registry.hpp"

#include <algorithm>

#ifdef _OPENMP
#include <omp.h>
#endif

#ifndef SPHCORE_VERSION
#define SPHCORE_VERSION "unknown"
#endif
#ifndef SPHCORE_CXX_COMPILER
#define SPHCORE_CXX_COMPILER "unknown"
#endif
#ifndef SPHCORE_CUDA_ARCHS
#define SPHCORE_CUDA_ARCHS ""
#endif

namespace sphcore {
BuildInfo build_info()
{
    BuildInfo info;
    info.version = SPHCORE_VERSION;
    info.backends = {"omp"};
    info.precisions = {"float", "double"};
    info.cxx_compiler = SPHCORE_CXX_COMPILER;
#ifdef SPHCORE_HAVE_CUDA
    info.backends.push_back("cuda");
    info.cuda_version = cuda::runtime_version();
    info.cuda_architectures = SPHCORE_CUDA_ARCHS;
    info.gpus = cuda::visible_devices();
#endif
    for (const CompiledSet& e : compiled_sets())
        if (std::find(info.effect_sets.begin(), info.effect_sets.end(), e.key.name()) == info.effect_sets.end())
            info.effect_sets.push_back(e.key.name());
#ifdef _OPENMP
    info.openmp_threads = omp_get_max_threads();
#endif
    return info;
}
} // namespace sphcore

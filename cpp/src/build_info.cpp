// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#include "sphcore/build_info.hpp"
#include "sphcore/device_memory.hpp"
#include "sphcore/effect_registry.hpp"

#include "sphcore/error.hpp"

#include <algorithm>
#include <dlfcn.h>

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
#ifndef SPHCORE_SOURCE_DIR
#define SPHCORE_SOURCE_DIR ""
#endif
#ifndef SPHCORE_CXX_COMPILER_PATH
#define SPHCORE_CXX_COMPILER_PATH ""
#endif
#ifndef SPHCORE_BUILD_TYPE
#define SPHCORE_BUILD_TYPE ""
#endif

namespace sphcore {
BuildInfo build_info()
{
    BuildInfo info;
    info.version = SPHCORE_VERSION;
    info.backends = {"omp"};
    info.precisions = {"float", "double"};
    info.cxx_compiler = SPHCORE_CXX_COMPILER;
    info.plugin_abi = SPHCORE_PLUGIN_ABI;
    info.source_dir = SPHCORE_SOURCE_DIR;
    info.cxx_compiler_path = SPHCORE_CXX_COMPILER_PATH;
    info.build_type = SPHCORE_BUILD_TYPE;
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
std::string load_effect_set(const std::string& path)
{
    using Entry = int (*)(const char*, PluginEntries*);
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle)
        throw InputError("the effect set " + path + " cannot be loaded (" + dlerror() +
                         "): delete it, and sphcore builds it again on the next run that needs it");
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "sphcore_effect_set_v1"));
    if (!entry)
    {
        dlclose(handle);
        throw InputError(path + " is not an effect set of sphcore (no sphcore_effect_set_v1): delete it");
    }
    PluginEntries e{};
    const std::string abi = build_info().plugin_abi;
    if (entry(abi.c_str(), &e) != 0)
    {
        dlclose(handle);
        throw InputError("the effect set " + path + " was built for another build of sphcore (this one: " + abi +
                         "): delete it, and sphcore builds it again for this one");
    }
    // the library stays loaded for the life of the process: its passes are in the tables from now on
    add_pass<float, 2>(e.f2);
    add_pass<double, 2>(e.d2);
    add_pass<float, 3>(e.f3);
    add_pass<double, 3>(e.d3);
    return e.d3.key.name();
}
} // namespace sphcore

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
#ifndef SPHCORE_CUDA_COMPILER_PATH
#define SPHCORE_CUDA_COMPILER_PATH ""
#endif
#ifndef SPHCORE_CUDA_PASS_OPTIONS_TEXT
#define SPHCORE_CUDA_PASS_OPTIONS_TEXT ""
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
    info.cuda_compiler_path = SPHCORE_CUDA_COMPILER_PATH;
    info.cuda_pass_options = SPHCORE_CUDA_PASS_OPTIONS_TEXT;
    info.gpus = cuda::visible_devices();
#endif
    const auto add = [](std::vector<std::string>& names, const std::string& name) {
        if (std::find(names.begin(), names.end(), name) == names.end())
            names.push_back(name);
    };
    for (const CompiledSet& e : compiled_sets())
    {
        add(info.effect_sets, e.key.name());
        if (e.backend == BackendId::cuda)
            add(info.cuda_effect_sets, e.key.name());
    }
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
    const auto add_all = [](const PluginEntries& entries) {
        add_pass<float, 2>(entries.f2);
        add_pass<double, 2>(entries.d2);
        add_pass<float, 3>(entries.f3);
        add_pass<double, 3>(entries.d3);
    };
    add_all(e);
#ifdef SPHCORE_HAVE_CUDA
    // the same set's CUDA passes, when the plugin was built with them (a build without CUDA leaves them alone)
    if (const auto cuda_entry = reinterpret_cast<Entry>(dlsym(handle, "sphcore_effect_set_cuda_v1")))
    {
        PluginEntries c{};
        if (cuda_entry(abi.c_str(), &c) == 0)
            add_all(c);
    }
#endif
    return e.d3.key.name();
}
} // namespace sphcore

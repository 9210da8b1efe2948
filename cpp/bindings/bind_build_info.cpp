// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#include "bindings.hpp"
#include "sphcore/build_info.hpp"
#ifdef SPHCORE_HAVE_CUDA
#include "sphcore/device_memory.hpp"
#endif

#include <pybind11/stl.h>

namespace py = pybind11;

namespace sphcore::bindings {
void bind_build_info(py::module_& m)
{
    m.def(
        "build_info",
        []() {
            const BuildInfo b = build_info();
            py::dict d;
            d["version"] = b.version;
            d["backends"] = b.backends;
            d["precisions"] = b.precisions;
            d["effect_sets"] = b.effect_sets;
            d["cuda_effect_sets"] = b.cuda_effect_sets;
            d["cxx_compiler"] = b.cxx_compiler;
            d["cuda_version"] = b.cuda_version.empty() ? py::object(py::none()) : py::object(py::str(b.cuda_version));
            d["cuda_architectures"] = b.cuda_architectures;
            d["gpus"] = b.gpus;
            d["openmp_threads"] = b.openmp_threads;
            py::dict plugin;
            plugin["abi"] = b.plugin_abi;
            plugin["source_dir"] = b.source_dir;
            plugin["cxx_compiler_path"] = b.cxx_compiler_path;
            plugin["build_type"] = b.build_type;
            plugin["cuda_compiler_path"] = b.cuda_compiler_path;
            plugin["cuda_pass_options"] = b.cuda_pass_options;
            d["effect_set_builds"] = plugin;
            return d;
        },
        "What this build contains: backends, precisions, compiled effect sets, compilers, CUDA, GPUs.");
    m.def(
        "gpu_memory",
        []() -> py::object {
#ifdef SPHCORE_HAVE_CUDA
            if (cuda::visible_devices().empty())
                return py::none();
            std::size_t free_bytes = 0, total_bytes = 0;
            cuda::memory_info(free_bytes, total_bytes);
            return py::make_tuple(free_bytes, total_bytes);
#else
            return py::none();
#endif
        },
        "(free, total) bytes of the current GPU's memory, or None without a CUDA backend or a GPU.");
    m.def("load_effect_set", &load_effect_set, py::arg("path"),
          "Loads an effect set built on demand (a plugin of this build) and adds its host passes; returns its name.");
}
} // namespace sphcore::bindings

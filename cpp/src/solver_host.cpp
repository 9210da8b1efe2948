// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file solver_host.cpp
/// \brief The OpenMP solvers, and make_solver(), which picks a backend and a compiled pair loop.
#include "sphcore/backend_host.hpp"
#include "sphcore/effect_registry.hpp"
#include "sphcore/solver_impl.hpp"

namespace sphcore
{
std::unique_ptr<Solver> make_host_solver(const SolverConfig& c, void* pass, const std::string& name)
{
    return make_solver_for<Host>(c, pass, name);
}

std::vector<MemoryItem> memory_plan(const SolverConfig& c, Index capacity, Index walls)
{
    require(capacity >= 0 && walls >= 0 && walls <= capacity, "memory_plan: 0 <= walls <= capacity");
#ifdef SPHCORE_HAVE_CUDA
    if (c.backend == "cuda")
        return cuda_memory_plan(c, capacity, walls);
#endif
    return memory_plan_for<Host>(c, capacity, walls);
}

std::unique_ptr<Solver> make_solver(const SolverConfig& c)
{
    require(c.backend == "omp" || c.backend == "cuda", "backend must be 'omp' or 'cuda' (got '" + c.backend + "')");
#ifndef SPHCORE_HAVE_CUDA
    require(c.backend != "cuda", "this sphcore was built without CUDA: reinstall with SPHCORE_ENABLE_CUDA=ON "
                                 "(see the README) or run with --backend omp");
#endif
    std::string compiled;
    for (const EffectSetEntry& e : effect_registry())
    {
        if (e.backend != c.backend || e.dim != c.dim || e.precision != c.precision)
            continue;
        compiled += (compiled.empty() ? "" : ", ") + e.name();
        if (e.kernel == c.kernel && e.viscosity == c.viscosity && e.wall == c.wall && e.diffusion == c.diffusion)
        {
#ifdef SPHCORE_HAVE_CUDA
            if (c.backend == "cuda")
                return make_cuda_solver(c, e.pass, e.name());
#endif
            return make_host_solver(c, e.pass, e.name());
        }
    }
    const std::string wanted = c.kernel + ":" + c.viscosity + ":" + c.wall + ":" + c.diffusion;
    const std::string name = c.kernel + "-" + c.viscosity + "-" + c.wall + (c.diffusion == "none" ? "" : "-" + c.diffusion);
    throw InputError("the effect set " + name + " is not compiled for " + c.backend + " " + std::to_string(c.dim) +
                     "D " + c.precision + " (compiled: " + compiled + "); add \"" + wanted +
                     "\" to the CMake option SPHCORE_EFFECT_SETS and reinstall (README, 'Compiled effect sets')");
}
} // namespace sphcore

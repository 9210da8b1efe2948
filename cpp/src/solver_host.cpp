// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file solver_host.cpp
/// \brief The OpenMP solvers, make_solver() (which picks a backend and a compiled pair loop), and the one place
/// the order of a step is written (step_solvers).
#include "sphcore/backend_host.hpp"
#include "sphcore/effect_registry.hpp"
#include "sphcore/solver_impl.hpp"

#include <cmath>

namespace sphcore {
std::vector<MemoryItem> memory_plan(const SolverConfig& c, Index capacity, Index walls)
{
    require(capacity >= 0 && walls >= 0 && walls <= capacity, "memory_plan: 0 <= walls <= capacity");
#ifdef SPHCORE_HAVE_CUDA
    if (c.backend == BackendId::cuda)
        return cuda_memory_plan(c, capacity, walls);
#endif
    return memory_plan_for<Host>(c, capacity, walls);
}

std::unique_ptr<Solver> make_solver(const SolverConfig& c)
{
#ifndef SPHCORE_HAVE_CUDA
    require(c.backend != BackendId::cuda, "this sphcore was built without CUDA: reinstall with SPHCORE_ENABLE_CUDA=ON "
                                          "(see the README) or run with --backend omp");
#else
    if (c.backend == BackendId::cuda)
        return make_cuda_solver(c);
#endif
    return make_solver_for<Host>(c);
}

bool step_solvers(const std::vector<Solver*>& solvers, StepHooks& hooks, DtChoice& dt)
{
    dt = DtChoice{};
    bool begun = true;
    for (Solver* s : solvers)
        begun = s->domain().begin_step() && begun; // every domain bins, even after one failed
    if (!hooks.after_binning(begun))
        return false;
    double step_dt = 0;
    for (int stage = 0; stage < 3; ++stage)
    {
        if (stage > 0)
            hooks.before_pass(stage);
        for (Solver* s : solvers)
            s->domain().pass();
        if (stage == 0)
        {
            DtChoice local{0, 0};
            bool first = true;
            for (Solver* s : solvers) // the first smallest, in the domains' order
            {
                const double d = s->domain().local_dt();
                if (first || d < local.dt)
                    local = DtChoice{d, s->domain().local_dt_criterion()};
                first = false;
            }
            dt = hooks.combine_dt(local);
            if (!(dt.dt > 0) || !std::isfinite(dt.dt))
                return false;
            step_dt = dt.dt;
            for (Solver* s : solvers) // every domain's history is the run's
                s->domain().record_dt(step_dt, dt.criterion);
        }
        for (Solver* s : solvers)
            s->domain().update_stage(stage, step_dt);
    }
    for (Solver* s : solvers) // nothing unless the scene shifts particles
        s->domain().shift(step_dt);
    if (!solvers.empty() && solvers.front()->domain().filters_density())
    {
        // the filter's mean and spread over all domains' fluid (halos are not counted)
        FilterMoments local;
        for (Solver* s : solvers)
        {
            const FilterMoments m = s->domain().density_filter_moments();
            local.count += m.count;
            local.sum += m.sum;
            local.sum2 += m.sum2;
        }
        const FilterMoments all = hooks.combine_filter(local);
        for (Solver* s : solvers)
            s->domain().apply_density_filter(all);
    }
    for (Solver* s : solvers)
        s->domain().advance_clock(step_dt);
    return true;
}
} // namespace sphcore

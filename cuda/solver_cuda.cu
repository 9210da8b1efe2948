// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file solver_cuda.cu
/// \brief The CUDA solvers: the same SolverImpl as the host, instantiated for the Cuda tag.
#include "cuda/backend_cuda.cuh"
#include "sphcore/device_memory.hpp"
#include "sphcore/solver_impl.hpp"

namespace sphcore {
std::unique_ptr<Solver> make_cuda_solver(const SolverConfig& c)
{
    if (c.device >= 0)
        cuda::select_device(c.device); // before any allocation: the solver's memory lives on that GPU
    return make_solver_for<Cuda>(c);
}

std::vector<MemoryItem> cuda_memory_plan(const SolverConfig& c, Index capacity, Index walls)
{
    return memory_plan_for<Cuda>(c, capacity, walls);
}
} // namespace sphcore

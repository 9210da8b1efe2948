// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#include "cuda/backend_cuda.cuh"
#include "sphcore/neighbour_query.hpp"

namespace sphcore {
NeighbourQueryResult neighbour_query_cuda(const NeighbourQueryInput& in)
{
    require(in.dim == 2 || in.dim == 3, "dim must be 2 or 3");
    return in.dim == 2 ? neighbour_query<Cuda, 2>(in) : neighbour_query<Cuda, 3>(in);
}
} // namespace sphcore

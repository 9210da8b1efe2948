// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#include "sphcore/backend_host.hpp"
#include "sphcore/neighbour_query.hpp"

namespace sphcore {
NeighbourQueryResult neighbour_query_host(const NeighbourQueryInput& in)
{
    require(in.dim == 2 || in.dim == 3, "dim must be 2 or 3");
    return in.dim == 2 ? neighbour_query<Host, 2>(in) : neighbour_query<Host, 3>(in);
}
} // namespace sphcore

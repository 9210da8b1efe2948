// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_grid_threads.cpp
/// \brief The CPU binning is bitwise the same with 1 and 2 threads, and binning sorted data is the identity.
#include "check.hpp"
#include "sphcore/backend_host.hpp"
#include "sphcore/neighbour_query.hpp"

#include <omp.h>

#include <random>

namespace sphcore::test {
void same_with_one_and_two_threads()
{
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> pos(3 * 20000);
    for (auto& x : pos)
        x = u(rng);
    NeighbourQueryInput in;
    in.dim = 3;
    in.pos = pos.data();
    in.n = 20000;
    for (int d = 0; d < 3; ++d)
        in.hi[d] = 1.0;
    in.radius = 0.05;
    omp_set_num_threads(1);
    const auto one = neighbour_query<Host, 3>(in);
    omp_set_num_threads(2);
    const auto two = neighbour_query<Host, 3>(in);
    SPHCORE_CHECK(one.order == two.order);
    SPHCORE_CHECK(one.first == two.first && one.second == two.second);
    SPHCORE_CHECK(one.cell_start == two.cell_start);

    // Binning positions that are already in cell order leaves them in place.
    std::vector<double> sorted(pos.size());
    for (std::size_t j = 0; j < one.order.size(); ++j)
        for (int d = 0; d < 3; ++d)
            sorted[3 * j + d] = pos[3 * one.order[j] + d];
    in.pos = sorted.data();
    const auto again = neighbour_query<Host, 3>(in);
    bool identity = true;
    for (std::size_t j = 0; j < again.order.size(); ++j)
        identity = identity && again.order[j] == j;
    SPHCORE_CHECK(identity);
}
SPHCORE_TEST("binning identical with 1 and 2 threads; sorted input is the identity", same_with_one_and_two_threads);
} // namespace sphcore::test

int main()
{
    return sphcore::test::run_tests("grid_threads/omp");
}

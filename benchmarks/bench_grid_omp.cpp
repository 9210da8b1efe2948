// SPDX-License-Identifier: BSD-3-Clause
#include "sphcore/backend_host.hpp"
#include "bench_grid.hpp"
int main(int argc, char** argv)
{
    return sphcore::bench::run_grid_benchmark<sphcore::Host>(argc, argv, {100000, 1000000, 10000000});
}

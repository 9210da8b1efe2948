// SPDX-License-Identifier: BSD-3-Clause
#include "bench_solver.hpp"
#include "sphcore/build_info.hpp"
int main(int argc, char** argv)
{
    const bool cuda = sphcore::bench::has_flag(argc, argv, "--cuda");
    if (sphcore::bench::has_flag(argc, argv, "--effects"))
    {
        const auto n = sphcore::bench::sizes_from_args(argc, argv, {cuda ? 1000000LL : 100000LL});
        for (long long size : n)
            sphcore::bench::run_effect_benchmark(cuda ? "cuda" : "omp", size,
                                                 sphcore::bench::has_flag(argc, argv, "--quick") ? 5 : 20);
        return 0;
    }
    return sphcore::bench::run_solver_benchmark(cuda ? "cuda" : "omp", argc, argv,
                                                cuda ? std::vector<long long>{1000000, 10000000}
                                                     : std::vector<long long>{100000, 1000000});
}

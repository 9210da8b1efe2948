// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bench_grid.hpp
/// \brief Time to bin and reorder N particles: atomics counting sort (plain and deterministic) against the
/// radix sort, and the device memory the binning holds per particle. Written once, compiled per backend.
#include "bench_common.hpp"
#include "sphcore/neighbour_grid.hpp"

#include <cmath>
#include <random>

namespace sphcore::bench {
template <class B> int run_grid_benchmark(int argc, char** argv, std::vector<long long> defaults)
{
    using Real = float;
    constexpr int Dim = 3;
    const auto sizes = sizes_from_args(argc, argv, defaults);
    // "random": sort of particles in random memory order (the first binning of a run);
    // "in a run": bin + reorder of particles already in cell order, as at every step of a run.
    std::printf("| backend | N | cells | counting sort, random ms | deterministic, random ms | radix sort, random ms | "
                "radix / counting | counting bin+reorder, in a run ms | radix bin+reorder, in a run ms | "
                "bytes/particle (store + grid) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (long long n_ll : sizes)
    {
        const Index n = static_cast<Index>(n_ll);
        // A fluid-like cloud: spacing dx, support 3 dx (h = 1.5 dx), random positions in a cube.
        const double dx = 1.0;
        const double L = dx * std::cbrt(double(n));
        double lo[3] = {0, 0, 0}, hi[3] = {L, L, L};
        bool periodic[3] = {false, false, false};
        const auto geometry = make_grid_geometry<Real, Dim>(lo, hi, 3 * dx, periodic);
        std::mt19937 rng(1);
        std::uniform_real_distribution<double> u(0, L);
        std::vector<Vec<Real, Dim>> x(static_cast<std::size_t>(n));
        std::vector<Kind> kind(static_cast<std::size_t>(n), Kind::Fluid);
        for (auto& p : x)
            for (int d = 0; d < Dim; ++d)
                p[d] = Real(u(rng));
        auto counter = std::make_shared<MemoryCounter>();
        MemoryScope counted(counter); // the store, the grid and the binning's scratch below
        ParticleStore<B, Real, Dim> store(n);
        store.append(n, x.data(), nullptr, nullptr, kind.data());
        NeighbourGrid<B, Real, Dim> grid(geometry, Real(3 * dx));
        grid.bin(store); // allocate scratch
        synchronize(B{});
        counted.end();
        const double bytes = double(counter->stats().peak_bytes) / double(n);
        const int repeats = n > 20000000 ? 3 : 7;
        // Shuffle once so every timed bin starts from the same unsorted order.
        ParticleStore<B, Real, Dim> shuffled(n);
        shuffled.append(n, x.data(), nullptr, nullptr, kind.data());
        auto timed = [&](BinningMethod method, bool deterministic, bool with_reorder) {
            grid.set_method(method);
            grid.set_deterministic(deterministic);
            return 1e3 * median_seconds(repeats, [&] {
                       if (with_reorder)
                           grid.bin(store);
                       else
                           grid.sort(shuffled);
                       synchronize(B{});
                   });
        };
        const double count_sort = timed(BinningMethod::CountingSort, false, false);
        const double count_all = timed(BinningMethod::CountingSort, false, true);
        const double determ = timed(BinningMethod::CountingSort, true, false);
        const double radix_sort = timed(BinningMethod::RadixSort, false, false);
        const double radix_all = timed(BinningMethod::RadixSort, false, true);
        std::printf("| %s | %lld | %d | %.3f | %.3f | %.3f | %.2f | %.3f | %.3f | %.1f |\n", B::name, n_ll,
                    geometry.total_cells, count_sort, determ, radix_sort, radix_sort / count_sort, count_all, radix_all,
                    bytes);
        std::fflush(stdout);
    }
    return 0;
}
} // namespace sphcore::bench

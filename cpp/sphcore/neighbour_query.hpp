// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file neighbour_query.hpp
/// \brief All neighbour pairs of a point set through the cell grid, for tests and benchmarks: bins the
/// points, counts each point's neighbours, scans, and writes the pairs as ids. The solver never stores
/// pairs; this exists to compare the grid with a brute-force search.

#include "neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sphcore {
struct NeighbourQueryResult
{
    std::vector<std::uint64_t> first, second; ///< id pairs (i, j), i != j, |x_i - x_j| < radius
    BinningStats stats;
    std::vector<std::uint64_t> order;     ///< ids in binned (cell) order
    std::vector<std::int32_t> cell_start; ///< 2 total_cells + 2 entries (GridGeometry::key_count)
};

/// Everything the query needs, in doubles; positions n x dim.
struct NeighbourQueryInput
{
    int dim = 3;
    const double* pos = nullptr;
    Index n = 0;
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    bool periodic[3] = {false, false, false};
    double radius = 0.1;
    bool deterministic = false;
    bool radix = false;
    int cells_per_support = 1;
    /// The particles' ids (n, unique), or null for the row numbers. Ids that do not follow the rows let a test
    /// see whether deterministic mode really orders each cell by id (with row-order ids a stable sort does too).
    const std::uint64_t* ids = nullptr;
    /// Positions after the binning (n x dim, rows as pos), or null: the pairs are then searched at these
    /// positions through the grid binned at pos, as a step's later stages are (the clip allows for the farthest
    /// move, GridView::clip); with clip_rows false the whole block of cells is visited.
    const double* moved = nullptr;
    bool clip_rows = true;
    /// Per row, nonzero for a wall particle (binned in the walls' block of cells after the fluid's), or null for
    /// none. The walls are searched within wall_radius (0: radius), as the derivative pass searches them within
    /// the wall force's reach; the fluid within radius.
    const std::uint8_t* walls = nullptr;
    double wall_radius = 0;
};

template <class Backend, int Dim> NeighbourQueryResult neighbour_query(const NeighbourQueryInput& in)
{
    using Real = double;
    const int R = in.cells_per_support;
    const GridGeometry<Real, Dim> g = make_grid_geometry<Real, Dim>(in.lo, in.hi, in.radius / R, in.periodic, R);
    NeighbourGrid<Backend, Real, Dim> grid(g, Real(in.radius), R);
    grid.set_deterministic(in.deterministic);
    grid.set_method(in.radix ? BinningMethod::RadixSort : BinningMethod::CountingSort);
    ParticleStore<Backend, Real, Dim> store(in.n);
    std::vector<Vec<Real, Dim>> x(static_cast<std::size_t>(in.n));
    std::vector<Kind> kind(static_cast<std::size_t>(in.n));
    for (Index i = 0; i < in.n; ++i)
    {
        for (int d = 0; d < Dim; ++d)
            x[i][d] = in.pos[i * Dim + d];
        kind[i] = in.walls != nullptr && in.walls[i] ? Kind::Wall : Kind::Fluid;
    }
    store.append(in.n, x.data(), nullptr, nullptr, kind.data());
    if (in.ids != nullptr)
        store.id().copy_from_host(in.ids, static_cast<std::size_t>(in.n));

    NeighbourQueryResult result;
    result.stats = grid.bin(store);
    require(result.stats.nan == 0,
            std::to_string(result.stats.nan) + " particle(s) have a NaN or infinite position: fix the input positions");
    const Index inside = result.stats.inside;
    double moved = 0; // nothing moved since the binning
    if (in.moved != nullptr)
    {
        require(in.ids == nullptr, "moved positions go with the row ids: leave ids out");
        std::vector<Vec<Real, Dim>> now(static_cast<std::size_t>(in.n));
        std::vector<std::uint64_t> row(static_cast<std::size_t>(in.n));
        store.pos().copy_to_host(now.data(), now.size());
        store.id().copy_to_host(row.data(), row.size());
        for (std::size_t k = 0; k < now.size(); ++k)
        {
            double moved2 = 0;
            for (int d = 0; d < Dim; ++d)
            {
                const double step = in.moved[row[k] * Dim + d] - in.pos[row[k] * Dim + d];
                now[k][d] += step; // from the binned (wrapped) position
                moved2 += step * step;
            }
            moved = std::max(moved, std::sqrt(moved2));
        }
        store.pos().copy_from_host(now.data(), now.size());
    }
    const GridView<Real, Dim> view = grid.view(store, in.clip_rows ? moved : -1.0);
    const GridView<Real, Dim> walls = in.wall_radius > 0 ? view.with_support(Real(in.wall_radius)) : view;
    const ParticleView<Real, Dim> p = store.view();

    Buffer<Index, Backend> count(static_cast<std::size_t>(inside) + 1);
    Index* c = count.data();
    parallel_for(
        Backend{}, inside, SPHCORE_LAMBDA(Index i) {
            Index k = 0;
            auto count_one = [&](Index j, const Vec<Real, Dim>&, Real) { k += (j != i) ? 1 : 0; };
            view.for_each_fluid_neighbour(p.pos[i], count_one);
            walls.for_each_wall_neighbour(p.pos[i], count_one);
            c[i] = k;
        });
    const Index total = exclusive_scan(Backend{}, c, c, inside);
    Buffer<ParticleId, Backend> first(static_cast<std::size_t>(total) + 1), second(static_cast<std::size_t>(total) + 1);
    ParticleId* f = first.data();
    ParticleId* s = second.data();
    parallel_for(
        Backend{}, inside, SPHCORE_LAMBDA(Index i) {
            Index k = c[i];
            auto write_one = [&](Index j, const Vec<Real, Dim>&, Real) {
                if (j != i)
                {
                    f[k] = p.id[i];
                    s[k] = p.id[j];
                    ++k;
                }
            };
            view.for_each_fluid_neighbour(p.pos[i], write_one);
            walls.for_each_wall_neighbour(p.pos[i], write_one);
        });
    result.first.resize(static_cast<std::size_t>(total));
    result.second.resize(static_cast<std::size_t>(total));
    first.copy_to_host(result.first.data(), static_cast<std::size_t>(total));
    second.copy_to_host(result.second.data(), static_cast<std::size_t>(total));
    result.order.resize(static_cast<std::size_t>(in.n));
    store.id().copy_to_host(result.order.data(), static_cast<std::size_t>(in.n));
    result.cell_start.resize(grid.cell_start().size());
    grid.cell_start().copy_to_host(result.cell_start.data(), grid.cell_start().size());
    return result;
}

NeighbourQueryResult neighbour_query_host(const NeighbourQueryInput& in);
#ifdef SPHCORE_HAVE_CUDA
NeighbourQueryResult neighbour_query_cuda(const NeighbourQueryInput& in);
#endif
} // namespace sphcore

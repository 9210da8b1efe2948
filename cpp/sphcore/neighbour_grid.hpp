// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file neighbour_grid.hpp
/// \brief Binning of a particle store into the cell grid, written once for every backend.
///
/// bin(): wrap periodic positions, key each particle by its cell (walls in a block of keys after the fluid's,
/// particles outside the grid in the last key, so they end up after all others: GridGeometry::key_count),
/// counting sort (per-thread histograms on the host, atomics on
/// the GPU), optionally order each cell by id (deterministic mode), then reorder every field of the store.
/// Alternatively the radix-sort path (kept to measure the method's claim that counting is faster).

#include "backend.hpp"
#include "buffer.hpp"
#include "grid.hpp"
#include "outlets.hpp"
#include "particle_store.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sphcore {
enum class BinningMethod
{
    CountingSort, ///< atomics/histogram counting sort (the method's choice)
    RadixSort,    ///< sort of (cell, index) pairs: CUB radix sort on the GPU, parallel stable sort on the host
};

/// What a binning found.
struct BinningStats
{
    Index inside = 0;  ///< particles inside the grid, now at the front of the store: the fluid, then the walls
    Index outside = 0; ///< particles outside the grid (or NaN), now at the back of the store
    Index nan = 0;     ///< particles whose position is NaN or infinite (counted among outside)
    Index out = 0;     ///< fluid particles beyond an outlet plane (counted among outside)
};

template <class Backend, class Real, int Dim> class NeighbourGrid
{
  public:
    using Geometry = GridGeometry<Real, Dim>;

    /// reach: how many cells the support spans (1: cells >= support; 2: cells >= support / 2).
    NeighbourGrid(const Geometry& geometry, Real support, int reach = 1)
        : m_geometry(geometry), m_support(support), m_reach(reach)
    {
        require(support > 0 && std::isfinite(static_cast<double>(support)), "the neighbour radius must be positive");
        require(reach >= 1 && reach <= 3, "cells per support must be 1, 2 or 3");
        for (int d = 0; d < Dim; ++d)
            require(geometry.cell[d] * reach >= support * Real(1 - 1e-6),
                    "the cell side is smaller than the neighbour radius over cells per support: build the grid with "
                    "a cell size >= 2h / cells_per_support");
        m_cell_start.resize(static_cast<std::size_t>(geometry.key_count()) + 1);
    }

    const Geometry& geometry() const { return m_geometry; }
    Real support() const { return m_support; }
    /// When set, particles within a cell are ordered by id, so the order (and every sum over neighbours) is the
    /// same on every backend and every run. Costs one small sort per cell.
    void set_deterministic(bool on) { m_deterministic = on; }
    bool deterministic() const { return m_deterministic; }
    void set_method(BinningMethod method) { m_method = method; }

    /// Bins and reorders the store. Positions on periodic axes are wrapped into the domain first.
    BinningStats bin(ParticleStore<Backend, Real, Dim>& store, const OutletPlanes<Real, Dim>& outlets = {})
    {
        const BinningStats stats = sort(store, outlets);
        reorder(store);
        return stats;
    }

    /// Reorders every field of the store into the order found by the last sort().
    void reorder(ParticleStore<Backend, Real, Dim>& store) { store.permute(m_perm.data(), store.size()); }

    /// First half of bin(): wraps periodic positions, computes cells and the cell-order permutation and
    /// cell starts; the store's order is unchanged until reorder(). Fluid beyond an outlet plane gets the
    /// outside key too (counted in stats.out), so it is dropped with what left the grid.
    BinningStats sort(ParticleStore<Backend, Real, Dim>& store, const OutletPlanes<Real, Dim>& outlets = {})
    {
        const Index n = store.size();
        ensure_scratch(n);
        ParticleView<Real, Dim> p = store.view();
        const Geometry g = m_geometry;
        // The keys and ranks are dead once perm is known: they live in the store's stage-start positions.
        Index* key = store.stage_start_scratch(2 * static_cast<std::size_t>(n));
        Index* rank = key + n;
        const Index nkeys = g.key_count(); // fluid cells, wall cells, and the last bin for what is outside

        // One loop (one parallel region or launch): wrap, key, and count what is not finite and what is beyond
        // an outlet.
        const Vec<Index, 2> counts = reduce(
            Backend{}, n, Vec<Index, 2>::zero(), SumOp<Vec<Index, 2>>{}, SPHCORE_LAMBDA(Index i)->Vec<Index, 2> {
                Vec<Index, 2> c = Vec<Index, 2>::zero();
                Vec<Real, Dim> x = p.pos[i];
                bool finite = true;
                for (int d = 0; d < Dim; ++d)
                    finite = finite && (x[d] == x[d]) && fabs(x[d]) <= Real(1e30);
                if (finite)
                {
                    x = g.wrap(x);
                    p.pos[i] = x;
                }
                // halo copies beyond an outlet go too (their owner drops the original), but only fluid is counted out
                const bool wall = p.kind[i] == Kind::Wall;
                const bool beyond = outlets.count > 0 && !wall && outlets.beyond(x);
                const Index cell = beyond ? g.total_cells : g.cell_of(x);
                key[i] = cell == g.total_cells ? 2 * g.total_cells : (wall ? g.total_cells + cell : cell);
                c[0] = finite ? 0 : 1;
                c[1] = finite && beyond && p.kind[i] == Kind::Fluid ? 1 : 0;
                return c;
            });
        BinningStats stats;
        stats.nan = counts[0];
        stats.out = stats.nan == 0 ? counts[1] : 0;

        Index* start = m_cell_start.data();
        Index* perm = m_perm.data();
        if (m_method == BinningMethod::CountingSort)
        {
            std::size_t hist_bytes = 0;
            void* hist = store.stage_start_velocity_scratch(hist_bytes);
            counting_sort(Backend{}, key, n, nkeys, start, rank, perm, hist, hist_bytes);
        }
        else
        {
            Index* value = perm;
            parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) { value[i] = i; });
            int bits = 1;
            while ((Index(1) << bits) <= nkeys && bits < 31)
                ++bits;
            radix_sort_pairs(Backend{}, key, value, n, bits);
            // Cell starts from the sorted keys: the first slot of each key run marks where it begins.
            parallel_for(Backend{}, nkeys + 1, SPHCORE_LAMBDA(Index c) { start[c] = n; });
            const Index* sorted = key;
            parallel_for(
                Backend{}, n, SPHCORE_LAMBDA(Index j) {
                    const Index k = sorted[j];
                    const Index previous = j == 0 ? -1 : sorted[j - 1];
                    for (Index c = previous + 1; c <= k; ++c)
                        start[c] = j;
                });
        }
        if (m_deterministic)
            order_cells_by_id(store, nkeys);

        Index last[2] = {0, 0};
        copy_cell_start_entries(2 * g.total_cells, last);
        stats.inside = last[0];
        stats.outside = n - stats.inside;
        return stats;
    }

    /// The view for neighbour queries over the current store positions, `moved` the farthest any particle went
    /// since the binning: the rows of cells beyond the support plus that are skipped (GridView::clip). No rows
    /// are skipped when a particle moved a cell or more (the binning no longer says where particles are) or a
    /// periodic axis has fewer than 2 reach + 3 cells (a particle's nearest image may be in another cell).
    GridView<Real, Dim> view(const ParticleStore<Backend, Real, Dim>& store, double moved) const
    {
        const Geometry& g = m_geometry;
        double extent = 0, smallest_cell = 1e300;
        bool clipped = moved >= 0;
        for (int d = 0; d < Dim; ++d)
        {
            extent = std::max(extent, std::fabs(double(g.lo[d])) + double(g.length[d]));
            smallest_cell = std::min(smallest_cell, double(g.cell[d]));
            clipped = clipped && !(g.periodic[d] && g.ncell[d] < 2 * m_reach + 3);
        }
        clipped = clipped && moved < smallest_cell;
        // the cells of the binning and the distances of the query are rounded in Real: a margin of their error
        const double margin = 16 * double(std::numeric_limits<Real>::epsilon()) * (extent + double(m_support));
        const Real clip = clipped ? Real(double(m_support) + moved + margin) : std::numeric_limits<Real>::infinity();
        return {m_geometry,
                m_cell_start.data(),
                const_cast<ParticleStore<Backend, Real, Dim>&>(store).view().pos,
                m_support * m_support,
                m_reach,
                clip};
    }

    /// The permutation of the last sort(): slot j takes what was in slot permutation()[j].
    const Index* permutation() const { return m_perm.data(); }

    /// Start index of every key (GridGeometry::key_count() + 1 entries: the fluid's cells, the walls', outside),
    /// on the backend.
    const Buffer<Index, Backend>& cell_start() const { return m_cell_start; }

  private:
    void ensure_scratch(Index n)
    {
        const auto want = static_cast<std::size_t>(n);
        if (m_perm.size() < want)
        {
            // exact the first time (most runs never grow), a quarter more when a run grows (inflow)
            const std::size_t grow = m_perm.size() == 0 ? want : want + want / 4 + 16;
            m_perm.resize(grow);
        }
    }

    void copy_cell_start_entries(Index cell, Index* out) const
    {
        m_cell_start.copy_to_host(out, 2, static_cast<std::size_t>(cell));
    }

  public:
    // Public only because CUDA extended lambdas cannot live in private member functions.
    /// Insertion sort of each cell's slice of perm by particle id (cells hold tens of particles).
    void order_cells_by_id(ParticleStore<Backend, Real, Dim>& store, Index nkeys)
    {
        const Index* start = m_cell_start.data();
        Index* perm = m_perm.data();
        const ParticleId* id = store.view().id;
        parallel_for(
            Backend{}, nkeys, SPHCORE_LAMBDA(Index c) {
                const Index b = start[c], e = start[c + 1];
                for (Index j = b + 1; j < e; ++j)
                {
                    const Index moving = perm[j];
                    const ParticleId moving_id = id[moving];
                    Index k = j;
                    while (k > b && id[perm[k - 1]] > moving_id)
                    {
                        perm[k] = perm[k - 1];
                        --k;
                    }
                    perm[k] = moving;
                }
            });
    }

  private:
    Geometry m_geometry;
    Real m_support;
    int m_reach = 1;
    bool m_deterministic = false;
    BinningMethod m_method = BinningMethod::CountingSort;
    Buffer<Index, Backend> m_cell_start, m_perm;
};
} // namespace sphcore

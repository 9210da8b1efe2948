// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file grid.hpp
/// \brief The Cartesian cell grid and its trivially copyable view, which visits the particles of the cells
/// around a point that the support can reach. Cells are numbered x fastest, so the cells of a row are contiguous
/// in memory and one row is visited as a single index range.

#include "config.hpp"
#include "error.hpp"
#include "vec.hpp"

#include <cmath>
#include <string>

namespace sphcore {
/// Geometry of the cell grid. Built on the host by make_grid_geometry(), then copied into kernels.
template <class Real, int Dim> struct GridGeometry
{
    Vec<Real, Dim> lo;       ///< lower corner of the domain
    Vec<Real, Dim> length;   ///< domain extent per axis
    Vec<Real, Dim> cell;     ///< cell side per axis (>= the kernel support)
    Vec<Real, Dim> inv_cell; ///< 1 / cell
    int ncell[Dim];          ///< cells per axis
    bool periodic[Dim];      ///< periodic axes
    Index total_cells;       ///< product of ncell

    /// Binning keys: a fluid particle's (or a halo copy's) is its cell, a wall particle's total_cells + its
    /// cell, and every particle outside the grid gets the last, 2 total_cells. The store then holds the fluid in
    /// cell order, the walls in cell order after it, and what is outside at the back; the cell starts are two
    /// blocks of total_cells (fluid, walls) and the outside bin's start and end.
    SPHCORE_INLINE Index key_count() const { return 2 * total_cells + 1; }

    /// Cell coordinate of x along axis d, or -1 / ncell when outside a non-periodic axis.
    /// A point exactly on the upper face of a non-periodic domain belongs to the last cell.
    SPHCORE_INLINE int coordinate(Real x, int d) const
    {
        Real u = (x - lo[d]) * inv_cell[d];
        if (periodic[d])
        {
            int c = static_cast<int>(floor(u));
            c %= ncell[d];
            return c < 0 ? c + ncell[d] : c;
        }
        if (u < Real(0))
            return -1;
        if (x > lo[d] + length[d])
            return ncell[d]; // beyond the upper face, even inside the last (partial) cell
        int c = static_cast<int>(u);
        if (c >= ncell[d])
            c = ncell[d] - 1; // exactly on the upper face
        return c;
    }

    /// Linear cell index of a position, or total_cells when the position is outside the grid or NaN.
    SPHCORE_INLINE Index cell_of(const Vec<Real, Dim>& x) const
    {
        Index index = 0;
        Index stride = 1;
        for (int d = 0; d < Dim; ++d)
        {
            if (!(x[d] == x[d]) || fabs(x[d]) > Real(1e30))
                return total_cells;
            const int c = coordinate(x[d], d);
            if (c < 0 || c >= ncell[d])
                return total_cells;
            index += c * stride;
            stride *= ncell[d];
        }
        return index;
    }

    /// Maps x into [lo, lo + length) on periodic axes; other axes are left alone.
    SPHCORE_INLINE Vec<Real, Dim> wrap(Vec<Real, Dim> x) const
    {
        for (int d = 0; d < Dim; ++d)
            if (periodic[d])
            {
                Real u = x[d] - lo[d];
                u -= length[d] * floor(u / length[d]);
                if (u >= length[d]) // rounding of floor for u just below zero
                    u -= length[d];
                x[d] = lo[d] + u;
            }
        return x;
    }

    /// Minimum-image displacement on periodic axes.
    SPHCORE_INLINE Vec<Real, Dim> displacement(Vec<Real, Dim> r) const
    {
        for (int d = 0; d < Dim; ++d)
            if (periodic[d])
            {
                const Real half = Real(0.5) * length[d];
                if (r[d] > half)
                    r[d] -= length[d];
                else if (r[d] < -half)
                    r[d] += length[d];
            }
        return r;
    }
};

/// Builds the grid geometry, validating the input with messages that say how to fix it.
template <class Real, int Dim>
GridGeometry<Real, Dim> make_grid_geometry(const double* lo, const double* hi, double min_cell, const bool* periodic,
                                           int reach = 1)
{
    static const char* axis = "xyz";
    require(std::isfinite(min_cell) && min_cell > 0, "the cell size must be a positive number (got " +
                                                         std::to_string(min_cell) +
                                                         "); it is the kernel support, 2h: check h_over_dx and dx");
    GridGeometry<Real, Dim> g{};
    long long total = 1;
    for (int d = 0; d < Dim; ++d)
    {
        const double length = hi[d] - lo[d];
        require(std::isfinite(lo[d]) && std::isfinite(hi[d]) && length > 0,
                std::string("the domain has no extent along ") + axis[d] + " (lo = " + std::to_string(lo[d]) +
                    ", hi = " + std::to_string(hi[d]) + "): give hi > lo on every axis");
        int n;
        double cell;
        if (periodic[d])
        {
            n = static_cast<int>(std::floor(length / min_cell * (1 + 1e-12)));
            require(n >= 2 * reach + 1, std::string("the periodic axis ") + axis[d] + " is " + std::to_string(length) +
                                            " m long, less than 3 kernel supports (" +
                                            std::to_string((2 * reach + 1) * min_cell) +
                                            " m): make the periodic domain longer or the particles smaller");
            cell = length / n;
        }
        else
        {
            n = std::max(1, static_cast<int>(std::ceil(length / min_cell * (1 - 1e-12))));
            cell = min_cell;
        }
        g.lo[d] = static_cast<Real>(lo[d]);
        g.length[d] = static_cast<Real>(length);
        g.cell[d] = static_cast<Real>(cell);
        g.inv_cell[d] = static_cast<Real>(1.0 / cell);
        g.ncell[d] = n;
        g.periodic[d] = periodic[d];
        total *= n;
    }
    require(total < (1LL << 30), "the cell grid would have " + std::to_string(total) +
                                     " cells (more than 2^30): the domain is too large for the kernel support; "
                                     "shrink the domain box around the fluid or use a larger dx");
    g.total_cells = static_cast<Index>(total);
    return g;
}

/// A read-only view of a binned particle set: the geometry, the start of each cell's particles (the fluid's
/// block of cells, then the walls', GridGeometry::key_count), and the positions in cell order. Visit the
/// neighbours of a point with for_each_neighbour (fluid, then walls), for_each_fluid_neighbour (fluid and halo
/// copies) or for_each_wall_neighbour.
template <class Real, int Dim> struct GridView
{
    GridGeometry<Real, Dim> geometry;
    /// 2 total_cells + 2 entries: the fluid of cell c is [cell_start[c], cell_start[c+1]), its walls
    /// [cell_start[total_cells + c], cell_start[total_cells + c + 1])
    const Index* cell_start;
    const Vec<Real, Dim>* pos;
    Real support2; ///< squared neighbour radius
    int reach;     ///< cells visited on each side: the support spans this many cells
    /// Rows of cells (and cells at a row's ends) whose box lies this far or farther from the query are skipped:
    /// the support plus the farthest any particle moved since the binning (and a rounding margin), so no
    /// particle within the support is ever skipped. Infinite: every row of the block is visited.
    Real clip;

    /// Calls f(j, r_ij, r2) for every particle j with |r_ij|^2 < support2, where r_ij = x - pos[j] is the
    /// minimum-image displacement: the fluid (and halo copies) first, then the walls. Includes the query particle
    /// itself (r2 = 0) when x is its position. Visits the cells around x (up to reach + 1 on a side: a neighbour
    /// may have moved a cell's fraction since the binning) that come nearer to x than `clip`: per axis the cells
    /// whose slab is within it (query), and per row of cells along x, the row is skipped when its box is beyond the
    /// clip radius, else its cells are cut to those within it, found by comparing squared gaps (spheric-2 at reach 2:
    /// 291 candidates per fluid particle instead of 451). The neighbours of each block come in the same order
    /// whatever the clip and the loop's inner shape (visit_range), so every sum over them is the same to the bit.
    template <class F> SPHCORE_INLINE void for_each_neighbour(const Vec<Real, Dim>& x, F&& f) const
    {
        const Query q = query(x);
        visit_block(q, cell_start, f);
        visit_block(q, cell_start + geometry.total_cells, f);
    }
    /// The same over the fluid and the halo copies of other domains' fluid alone.
    template <class F> SPHCORE_INLINE void for_each_fluid_neighbour(const Vec<Real, Dim>& x, F&& f) const
    {
        visit_block(query(x), cell_start, f);
    }
    /// The same over the wall particles alone (with_support narrows it to a wall force's reach).
    template <class F> SPHCORE_INLINE void for_each_wall_neighbour(const Vec<Real, Dim>& x, F&& f) const
    {
        visit_block(query(x), cell_start + geometry.total_cells, f);
    }

    /// The same view for a smaller neighbour radius (the clip shrinks by as much).
    SPHCORE_INLINE GridView with_support(Real radius) const
    {
        GridView v = *this;
        const Real old = sqrt(support2);
        if (radius < old)
        {
            v.support2 = radius * radius;
            v.clip = clip - (old - radius);
        }
        return v;
    }

    /// Candidates tested per chunk of a row before the body runs on the chunk's hits (a row of cells holds about
    /// 17 candidates at reach 2 in 3D, so one chunk is mostly one row). SPHCORE_HIT_CHUNK overrides it for the
    /// GPU's leave-one-out timings (benchmarks/RESULTS.md); the order of the sums does not depend on it.
#ifdef SPHCORE_HIT_CHUNK
    static constexpr int hit_chunk = SPHCORE_HIT_CHUNK;
#else
    static constexpr int hit_chunk = 32;
#endif

  private:
    static SPHCORE_INLINE Real square(Real x) { return x * x; }

    /// Where a query point lies: its centre cell, where it lies in that cell (in cells; outside [0, 1) where
    /// clamped to a border cell), and the cells on each side per axis that can come within the clip radius.
    struct Query
    {
        Vec<Real, Dim> x;
        int centre[Dim];
        Real t[Dim];
        int from[Dim], to[Dim]; ///< the cells visited per axis, from..to around the centre cell
        bool periodic;
    };

    SPHCORE_INLINE Query query(const Vec<Real, Dim>& x) const
    {
        const GridGeometry<Real, Dim>& g = geometry;
        Query q;
        q.x = x;
        q.periodic = false;
        for (int d = 0; d < Dim; ++d)
        {
            q.periodic = q.periodic || g.periodic[d];
            // Points that moved slightly out of a non-periodic grid since binning look in the border cells.
            const int c = g.coordinate(x[d], d);
            q.centre[d] = c < 0 ? 0 : (c >= g.ncell[d] ? g.ncell[d] - 1 : c);
            const Real u = (x[d] - g.lo[d]) * g.inv_cell[d];
            q.t[d] = g.periodic[d] ? u - floor(u) : u - Real(q.centre[d]);
            // The cells whose slab along d comes within the clip of the point: from floor(t - clip / cell) to
            // floor(t + clip / cell) (5 per axis at 2 cells per support, 6 where the point is within what the
            // particles moved of its cell's face; a narrow view, as the walls' within r0, visits 2-3). The clip is
            // the support plus what particles moved since the binning (less than a cell), so a neighbour's binned
            // cell can lie one cell beyond the support's `reach`, never two: reach + 1 at most, and all of those
            // where the clip is infinite (until 2026-12-22 the query stopped at reach and missed such neighbours
            // at the support's edge). A periodic axis too short for that is visited once around, every cell once.
            const Real cells = clip * g.inv_cell[d];
            int from = -(reach + 1), to = reach + 1;
            if (cells < Real(reach + 1))
            {
                const int lo_cell = static_cast<int>(floor(q.t[d] - cells)),
                          hi_cell = static_cast<int>(floor(q.t[d] + cells));
                from = lo_cell > from ? lo_cell : from;
                to = hi_cell < to ? hi_cell : to;
            }
            const bool around = g.periodic[d] && to - from + 1 > g.ncell[d];
            q.from[d] = around ? -(g.ncell[d] / 2) : from;
            q.to[d] = around ? g.ncell[d] - 1 - g.ncell[d] / 2 : to;
        }
        return q;
    }

    /// The cells of one block (the fluid's or the walls' cell starts) around the query.
    template <class F> SPHCORE_INLINE void visit_block(const Query& q, const Index* start, F& f) const
    {
        const GridGeometry<Real, Dim>& g = geometry;
        const Real clip2 = clip * clip;
        const int z_from = Dim == 3 ? q.from[Dim - 1] : 0, z_to = Dim == 3 ? q.to[Dim - 1] : 0;
        for (int dz = z_from; dz <= z_to; ++dz)
        {
            Index plane = 0;
            Real gz2 = Real(0);
            if (Dim == 3)
            {
                int cz = q.centre[Dim - 1] + dz;
                if (g.periodic[Dim - 1])
                    cz = (cz + g.ncell[Dim - 1]) % g.ncell[Dim - 1];
                else if (cz < 0 || cz >= g.ncell[Dim - 1])
                    continue;
                plane = static_cast<Index>(cz) * g.ncell[1];
                const Real gz = gap(q.t[Dim - 1], dz) * g.cell[Dim - 1];
                gz2 = gz * gz;
            }
            for (int dy = q.from[1]; dy <= q.to[1]; ++dy)
            {
                int cy = q.centre[1] + dy;
                if (g.periodic[1])
                    cy = (cy + g.ncell[1]) % g.ncell[1];
                else if (cy < 0 || cy >= g.ncell[1])
                    continue;
                const Real gy = gap(q.t[1], dy) * g.cell[1];
                const Real rest = clip2 - gz2 - gy * gy;
                if (rest <= Real(0))
                    continue; // the whole row is beyond the clip radius
                // the row's cells nearer than the clip radius (infinite: the whole row), found by comparing their
                // squared gaps along x with what is left of the clip radius squared: no square root or floor
                int k0 = q.from[0], k1 = q.to[0];
                while (k0 < 0 && !(square(gap(q.t[0], k0) * g.cell[0]) < rest))
                    ++k0;
                while (k1 > 0 && !(square(gap(q.t[0], k1) * g.cell[0]) < rest))
                    --k1;
                const Index row_base = (plane + cy) * g.ncell[0];
                const int x0 = q.centre[0] + k0, x1 = q.centre[0] + k1;
                if (!g.periodic[0] || (x0 >= 0 && x1 < g.ncell[0]))
                {
                    // One contiguous range for the whole row.
                    const int a = x0 < 0 ? 0 : x0;
                    const int b = x1 >= g.ncell[0] ? g.ncell[0] - 1 : x1;
                    if (a <= b)
                        visit_range(start[row_base + a], start[row_base + b + 1], q.x, q.periodic, f);
                }
                else
                {
                    for (int dx = k0; dx <= k1; ++dx)
                    {
                        const int cx = (q.centre[0] + dx + g.ncell[0]) % g.ncell[0];
                        visit_range(start[row_base + cx], start[row_base + cx + 1], q.x, q.periodic, f);
                    }
                }
            }
        }
    }

    /// How far (in cells) the cell `k` cells from the centre cell lies from a point at t in the centre cell.
    static SPHCORE_INLINE Real gap(Real t, int k)
    {
        const Real below = Real(k) - t, above = t - Real(k + 1);
        const Real g = below > above ? below : above;
        return g > Real(0) ? g : Real(0);
    }

    /// The candidates [begin, end) in two phases per chunk: first the distance test alone, branch-free, writing
    /// the hits' slots (on a GPU every lane busy, on a CPU no mispredicted branch), then the body on the hits
    /// alone (a warp runs it as often as its lane with most hits, not once per candidate of any lane). The
    /// displacement is recomputed from the same operands, so f sees the same values as in one loop. Closed
    /// domains (no periodic axis: the usual tank) skip the minimum-image test, decided once per query.
    template <class F>
    SPHCORE_INLINE void visit_range(Index begin, Index end, const Vec<Real, Dim>& x, bool periodic, F& f) const
    {
        Index hits[hit_chunk];
        for (Index j0 = begin; j0 < end; j0 += hit_chunk)
        {
            const Index j1 = end - j0 < hit_chunk ? end : j0 + hit_chunk;
            int n = 0;
            if (periodic)
                for (Index j = j0; j < j1; ++j)
                {
                    hits[n] = j;
                    n += norm2(geometry.displacement(x - pos[j])) < support2 ? 1 : 0;
                }
            else
                for (Index j = j0; j < j1; ++j)
                {
                    hits[n] = j;
                    n += norm2(x - pos[j]) < support2 ? 1 : 0;
                }
            for (int k = 0; k < n; ++k)
            {
                const Index j = hits[k];
                const Vec<Real, Dim> r = periodic ? geometry.displacement(x - pos[j]) : x - pos[j];
                f(j, r, norm2(r));
            }
        }
    }
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file decomposition.hpp
/// \brief Slab domain decomposition (issue 13, first part: the geometry, no communication yet). The domain is cut
/// along one axis into one slab per rank; rank r owns the particles with cut[r] <= x < cut[r + 1]. The cuts are
/// placed at quantiles of the particle coordinates so every rank holds about the same number of particles (load
/// balance), with every slab at least as wide as the halo, so a particle's halo copies go to the two neighbouring
/// slabs at most. What a rank sends before each derivative pass (halo) and after each binning (migration) is
/// decided here, per particle, from its coordinate alone: the transport (MPI, one GPU per rank) comes next.

#include "error.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace sphcore
{
class SlabDecomposition
{
  public:
    /// Equal-width slabs of [lo, hi) along `axis` (the start before any particle count is known).
    SlabDecomposition(int axis, double lo, double hi, bool periodic, int ranks, double halo_width)
        : m_axis(axis), m_lo(lo), m_hi(hi), m_periodic(periodic), m_halo(halo_width)
    {
        require(ranks >= 1, "a decomposition needs at least one rank");
        require(hi > lo && halo_width > 0, "a decomposition needs hi > lo and a positive halo width");
        require(ranks == 1 || (hi - lo) / ranks >= halo_width,
                "the domain is too short for " + std::to_string(ranks) + " slabs of at least the halo width " +
                    std::to_string(halo_width) + " m along axis " + std::to_string(axis) + ": use fewer ranks");
        m_cuts.resize(static_cast<std::size_t>(ranks) + 1);
        for (int r = 0; r <= ranks; ++r)
            m_cuts[static_cast<std::size_t>(r)] = lo + (hi - lo) * r / ranks;
    }

    int axis() const { return m_axis; }
    int ranks() const { return static_cast<int>(m_cuts.size()) - 1; }
    const std::vector<double>& cuts() const { return m_cuts; }
    double halo_width() const { return m_halo; }

    /// Moves the cuts to the quantiles of `coords` (every particle's coordinate along the axis, all ranks
    /// together), keeping each slab at least the halo width wide. Returns the largest slab's share of the
    /// particles over the ideal 1 / ranks (1: perfect balance).
    double rebalance(std::vector<double> coords)
    {
        const int R = ranks();
        if (R == 1 || coords.empty())
            return 1.0;
        std::sort(coords.begin(), coords.end());
        const std::size_t n = coords.size();
        for (int r = 1; r < R; ++r)
        {
            const std::size_t k = n * static_cast<std::size_t>(r) / static_cast<std::size_t>(R);
            double cut = k < n ? coords[k] : m_hi;
            // each slab at least the halo wide, and room left for the slabs still to come
            cut = std::max(cut, m_cuts[static_cast<std::size_t>(r) - 1] + m_halo);
            cut = std::min(cut, m_hi - (R - r) * m_halo);
            m_cuts[static_cast<std::size_t>(r)] = cut;
        }
        std::vector<std::size_t> counts(static_cast<std::size_t>(R), 0);
        for (double x : coords)
            ++counts[static_cast<std::size_t>(owner(x))];
        const std::size_t most = *std::max_element(counts.begin(), counts.end());
        return double(most) * R / double(n);
    }

    /// The rank that owns coordinate x (x wrapped into [lo, hi) on a periodic axis; clamped to the end slabs
    /// otherwise: a particle outside the box is the binning's to drop).
    int owner(double x) const
    {
        x = wrap(x);
        const auto it = std::upper_bound(m_cuts.begin() + 1, m_cuts.end() - 1, x);
        return static_cast<int>(it - (m_cuts.begin() + 1));
    }

    /// The ranks other than the owner that need a halo copy of a particle at x: those whose slab lies within the
    /// halo width of x (through the periodic boundary too). At most two, since every slab is at least the halo
    /// wide; out[0..count) are filled.
    int halo_targets(double x, int out[2]) const
    {
        const int R = ranks();
        int count = 0;
        if (R == 1)
            return 0;
        x = wrap(x);
        const int r = owner(x);
        const double below = x - m_cuts[static_cast<std::size_t>(r)];
        const double above = m_cuts[static_cast<std::size_t>(r) + 1] - x;
        if (below < m_halo && (r > 0 || m_periodic))
            out[count++] = r > 0 ? r - 1 : R - 1;
        if (above <= m_halo && (r < R - 1 || m_periodic))
        {
            const int next = r < R - 1 ? r + 1 : 0;
            if (count == 0 || out[0] != next)
                out[count++] = next;
        }
        return count;
    }

  private:
    double wrap(double x) const
    {
        if (!m_periodic)
            return x;
        const double L = m_hi - m_lo;
        x = std::fmod(x - m_lo, L);
        if (x < 0)
            x += L;
        return m_lo + x;
    }

    int m_axis;
    double m_lo, m_hi;
    bool m_periodic;
    double m_halo;
    std::vector<double> m_cuts;
};

/// The longest axis of a box: the slab axis (slabs first, boxes later).
inline int longest_axis(const double* lo, const double* hi, int dim)
{
    int axis = 0;
    for (int d = 1; d < dim; ++d)
        if (hi[d] - lo[d] > hi[axis] - lo[axis])
            axis = d;
    return axis;
}
} // namespace sphcore

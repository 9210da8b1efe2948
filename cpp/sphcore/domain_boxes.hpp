// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file domain_boxes.hpp
/// \brief The boxes of a domain decomposition (issue 13), as every domain's solver reads them on its device and
/// python/sphcore/engine/layout.py reads them on the host (through _core): which domain owns a position, and which
/// domains need it as a halo. layout.py decides where the boxes go (at the fluid's quantiles); this file only
/// answers per position, once for both sides.
///
/// Domain d owns lo[d] <= x < hi[d] on every axis (the outer boxes reach to +-infinity, so every finite position
/// has exactly one owner; a NaN has none and goes to domain 0, whose solver reports the divergence). A position
/// is near box d when, on every axis, it lies within `width` of the box; on a periodic axis also one period
/// further either way, measured to the part of the box within the period (each domain's solver wraps its
/// neighbour search round the period, so a halo keeps its owner's position).

#include "config.hpp"

namespace sphcore {
template <int Dim> struct DomainBoxes
{
    const double* lo = nullptr; ///< count x Dim lower corners (-inf where an axis is not cut)
    const double* hi = nullptr; ///< count x Dim upper corners (+inf where an axis is not cut)
    int count = 1;
    double width = 0;           ///< the halo width
    double period_lo[Dim] = {}; ///< the scene's box on periodic axes
    double period_hi[Dim] = {};
    bool periodic[Dim] = {};

    SPHCORE_INLINE bool contains(int d, const double* x) const
    {
        for (int a = 0; a < Dim; ++a)
            if (!(x[a] >= lo[d * Dim + a] && x[a] < hi[d * Dim + a]))
                return false;
        return true;
    }

    SPHCORE_INLINE int owner(const double* x) const
    {
        for (int d = 0; d < count; ++d)
            if (contains(d, x))
                return d;
        return 0;
    }

    /// Within the halo width plus `extra` of box d (inside it or not).
    SPHCORE_INLINE bool near(int d, const double* x, double extra = 0) const
    {
        const double w = width + extra;
        for (int a = 0; a < Dim; ++a)
        {
            const double l = lo[d * Dim + a], h = hi[d * Dim + a];
            bool hit = x[a] >= l - w && x[a] < h + w;
            if (!hit && periodic[a])
            {
                const double pl = l > period_lo[a] ? l : period_lo[a];
                const double ph = h < period_hi[a] ? h : period_hi[a];
                const double length = period_hi[a] - period_lo[a];
                hit = (x[a] - length >= pl - w && x[a] - length < ph + w) ||
                      (x[a] + length >= pl - w && x[a] + length < ph + w);
            }
            if (!hit)
                return false;
        }
        return true;
    }
};
} // namespace sphcore

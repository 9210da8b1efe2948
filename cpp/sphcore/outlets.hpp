// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file outlets.hpp
/// \brief Outlet planes: fluid that crosses one leaves the run (counted as particles_out), as opposed to
/// fluid that leaves the domain box elsewhere (particles_lost). The binning gives such particles the
/// outside-the-grid key, so they are dropped with those that left the box; one reduction before it counts them.

#include "config.hpp"
#include "vec.hpp"

namespace sphcore {
constexpr int max_outlets = 4;

/// Up to max_outlets planes, each a point and a unit normal pointing out of the domain: a fluid particle x
/// with (x - point) . normal > 0 for any plane has left through it. Passed by value into the loops.
template <class Real, int Dim> struct OutletPlanes
{
    int count = 0;
    Vec<Real, Dim> point[max_outlets];
    Vec<Real, Dim> normal[max_outlets];

    SPHCORE_INLINE bool beyond(const Vec<Real, Dim>& x) const
    {
        for (int k = 0; k < count; ++k)
        {
            Real s = 0;
            for (int d = 0; d < Dim; ++d)
                s += (x[d] - point[k][d]) * normal[k][d];
            if (s > Real(0))
                return true;
        }
        return false;
    }
};
} // namespace sphcore

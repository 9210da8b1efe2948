// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file density_filter.hpp
/// \brief The reference density of the statistical density filters (METHOD.md "Density filter").
/// `global` filters the densities themselves (reference 0); `hydrostatic` filters their deviation from the
/// hydrostatic density rho_h(z) = rho0 (1 + rho0 g (level - z) / B)^(1/7) under a still-water level
/// (validation README 6.4), so the filter does not flatten the real hydrostatic density gradient.

#include "../vec.hpp"

namespace sphcore {
template <class Real, int Dim> struct FilterReference
{
    bool hydrostatic;
    Real level, rho0, g_over_B; ///< g_over_B = rho0 g / B

    SPHCORE_INLINE Real operator()(const Vec<Real, Dim>& x) const
    {
        if (!hydrostatic)
            return Real(0);
        const Real depth = level - x[Dim - 1];
        return depth > Real(0) ? rho0 * pow(Real(1) + g_over_B * depth, Real(1.0 / 7.0)) : rho0;
    }
};
} // namespace sphcore

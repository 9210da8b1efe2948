// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file tait_eos.hpp
/// \brief Tait equation of state (Monaghan 1994; METHOD.md eq. 5) with gamma = 7:
///   p = B ((rho/rho0)^7 - 1),  B = rho0 c0^2 / 7,  local sound speed c = c0 (rho/rho0)^3.
/// The power is written as multiplications: it is evaluated for every neighbour in the pair loop,
/// which is cheaper than storing a pressure array (4 bytes per particle we do not spend).

#include "../config.hpp"

#include <cmath>

namespace sphcore {
template <class Real> struct TaitEos
{
    Real rho0, inv_rho0, B, c0;

    static TaitEos make(Real rho0, Real c0) { return {rho0, Real(1) / rho0, rho0 * c0 * c0 / Real(7), c0}; }

    SPHCORE_INLINE Real pressure(Real rho) const
    {
        const Real x = rho * inv_rho0;
        const Real x2 = x * x;
        return B * (x2 * x2 * x2 * x - Real(1));
    }
    SPHCORE_INLINE Real sound_speed(Real rho) const
    {
        const Real x = rho * inv_rho0;
        return c0 * x * x * x;
    }
    /// Internal (elastic) energy per unit mass, e(rho) = integral of p / rho^2 from rho0:
    ///   e = (B / rho0) ((x^6 - 1) / 6 + 1 / x - 1),  x = rho / rho0;  e >= 0, de/drho = p / rho^2.
    /// In double: the terms cancel to O((x - 1)^2), which float would lose (the energy monitor needs it).
    SPHCORE_INLINE double internal_energy(double rho) const
    {
        const double x = rho / double(rho0);
        const double x2 = x * x;
        return double(B) / double(rho0) * ((x2 * x2 * x2 - 1.0) / 6.0 + 1.0 / x - 1.0);
    }
};

/// The density at rest at `depth` under a free surface (0 above it), the Tait equation inverted:
/// rho = rho0 (1 + rho0 g depth / B)^(1/7), B = rho0 c0^2 / 7 (validation README 6.4): a still tank starts at it.
inline double hydrostatic_density(double depth, double rho0, double c0, double g)
{
    const double B = rho0 * c0 * c0 / 7.0;
    const double d = depth > 0.0 ? depth : 0.0;
    return rho0 * std::pow(1.0 + rho0 * g * d / B, 1.0 / 7.0);
}
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file wall_lennard_jones.hpp
/// \brief Lennard-Jones wall repulsion (Monaghan 1994; METHOD.md eq. 6 without the friction term):
///   f_a = d0 ((r0/r)^p1 - (r0/r)^p2) r_ab / r^2   for r < r0, else 0,
/// an acceleration of fluid particle a away from wall particle b. Wall particles do not enter the SPH sums
/// (the method's choice; see ARCHITECTURE.md "Walls").

#include "../vec.hpp"

namespace sphcore {
template <class Real> struct LennardJonesWall
{
    static constexpr const char* name = "lj";
    Real d0, r0, r0_2;
    int p1, p2;

    SPHCORE_INLINE static Real ipow(Real x, int p)
    {
        Real y = Real(1);
        for (int i = 0; i < p; ++i)
            y *= x;
        return y;
    }
    /// Acceleration factor F with f_a = F * r_ab, or 0 beyond r0.
    SPHCORE_INLINE Real factor(Real r2) const
    {
        if (r2 >= r0_2 || r2 <= Real(0))
            return Real(0);
        const Real s = sqrt(r0_2 / r2); // r0 / r
        return d0 * (ipow(s, p1) - ipow(s, p2)) / r2;
    }
    /// Potential energy per unit fluid mass whose gradient gives factor(): zero at r0 and beyond,
    ///   phi = d0 ((s^p1 - 1) / p1 - (s^p2 - 1) / p2),  s = r0 / r  (ln s for p2 = 0).
    SPHCORE_INLINE double potential(double r2) const
    {
        if (r2 >= double(r0_2) || r2 <= 0.0)
            return 0.0;
        const double s = sqrt(double(r0_2) / r2);
        double sp1 = 1.0, sp2 = 1.0;
        for (int i = 0; i < p1; ++i)
            sp1 *= s;
        for (int i = 0; i < p2; ++i)
            sp2 *= s;
        const double attractive = p2 > 0 ? (sp2 - 1.0) / p2 : log(s);
        return double(d0) * ((sp1 - 1.0) / p1 - attractive);
    }
};
} // namespace sphcore

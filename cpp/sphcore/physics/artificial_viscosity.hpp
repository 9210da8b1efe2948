// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file artificial_viscosity.hpp
/// \brief Monaghan (1992) artificial viscosity, METHOD.md eqs. 3-4:
///   Pi_ab = (-alpha cbar mu + beta mu^2) / rhobar  when v_ab . r_ab < 0, else 0,
///   mu = h v_ab . r_ab / (r^2 + eta^2),  eta^2 = 0.01 h^2, cbar and rhobar the pair means.

#include "../vec.hpp"

namespace sphcore {
template <class Real> struct ArtificialViscosity
{
    static constexpr const char* name = "artificial";
    Real alpha, beta, h, eta2;

    SPHCORE_INLINE Real pi_ab(Real vr, Real r2, Real c_mean, Real rho_mean) const
    {
        if (vr >= Real(0))
            return Real(0);
        const Real mu = h * vr / (r2 + eta2);
        return (-alpha * c_mean * mu + beta * mu * mu) / rho_mean;
    }
};
} // namespace sphcore

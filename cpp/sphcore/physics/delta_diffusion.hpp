// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file delta_diffusion.hpp
/// \brief delta-SPH density diffusion (Molteni & Colagrossi 2009) less its hydrostatic part (Fourtakas et al.
/// 2019): drho_a/dt += 2 delta h c0 sum_b (m / rho_b) (rho_a - rho_b - rho0 g . r_ab / c0^2) (r_ab . grad W) /
/// (r^2 + eta^2). Pairs with a particle in the wall band diffuse nothing (physics/wall_band.hpp). The choice
/// `delta` of the diffusion axis.

#include "../vec.hpp"
#include "pair_terms.hpp"

#include <cstdint>

namespace sphcore {
template <class Real, int Dim> struct DeltaTerm : NoTerm<Real, Dim>
{
    struct State
    {
        Real diffusion;
        bool diffuse_a; ///< a is outside the wall band
    };
    Real mass, delta_coef, hydrostatic_coef, eta2;
    Vec<Real, Dim> gravity;
    const std::uint8_t* wall_band;

    template <class Params> static DeltaTerm make(const Params& prm, const Derivatives<Real, Dim>& out)
    {
        DeltaTerm t;
        t.mass = prm.mass;
        t.delta_coef = prm.delta_coef;
        t.hydrostatic_coef = prm.hydrostatic_coef;
        t.eta2 = prm.viscosity.eta2;
        t.gravity = prm.gravity;
        t.wall_band = out.wall_band;
        return t;
    }
    SPHCORE_INLINE State begin(const PairA<Real, Dim>& a) const
    {
        return {Real(0), wall_band == nullptr || wall_band[a.a] == 0};
    }
    SPHCORE_INLINE void after_momentum(State& s, PairSums<Real, Dim>&, const SphPair<Real, Dim>& pair,
                                       const PairA<Real, Dim>& a) const
    {
        if (s.diffuse_a && (wall_band == nullptr || wall_band[pair.b] == 0))
        {
            // (rho_a - rho_b) less its hydrostatic part rho0 g . r_ab / c0^2 (linearised Tait).
            const Real drho_dyn = a.rho - pair.rho_b - hydrostatic_coef * dot(gravity, pair.r_ab);
            s.diffusion += (mass / pair.rho_b) * drho_dyn * dot(pair.r_ab, pair.grad) / (pair.r2 + eta2);
        }
    }
    SPHCORE_INLINE void finish(State& s, PairSums<Real, Dim>& sums, const PairA<Real, Dim>&) const
    {
        sums.drho += delta_coef * s.diffusion;
    }
};

/// The diffusion axis's choice `delta` (effects.json): reads the wall band.
struct DiffusionDelta
{
    static constexpr bool delta = true;
    template <class Real, int Dim> using Term = DeltaTerm<Real, Dim>;
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file laminar_viscosity.hpp
/// \brief Morris, Fox & Zhu (1997) laminar viscosity: dv_a/dt += sum_b m nu (rho_a + rho_b) / (rho_a rho_b)
/// (r_ab . grad W) / (r^2 + eta^2) v_ab, walls included with their own velocity and rho0 (no-slip walls); the
/// choice `laminar` of the viscosity axis, which then has no artificial viscosity.

#include "../vec.hpp"
#include "pair_terms.hpp"

namespace sphcore {
template <class Real> struct LaminarViscosity
{
    Real nu, eta2;

    /// Factor F with dv_a += F v_ab for one neighbour of mass m.
    SPHCORE_INLINE Real factor(Real m, Real rho_a, Real rho_b, Real r_dot_grad, Real r2) const
    {
        return m * nu * (rho_a + rho_b) / (rho_a * rho_b) * r_dot_grad / (r2 + eta2);
    }
};

/// The laminar viscous sum in the fused loop: every SPH pair, walls included, before the pressure force.
template <class Real, int Dim> struct LaminarTerm : NoTerm<Real, Dim>
{
    using State = typename NoTerm<Real, Dim>::State;
    static constexpr bool walls_in_sph_sums = true;
    LaminarViscosity<Real> law;
    Real mass;

    template <class Params> static LaminarTerm make(const Params& prm, const Derivatives<Real, Dim>&)
    {
        LaminarTerm t;
        t.law = prm.laminar;
        t.mass = prm.mass;
        return t;
    }
    SPHCORE_INLINE void before_momentum(State&, PairSums<Real, Dim>& sums, const SphPair<Real, Dim>& pair,
                                        const PairA<Real, Dim>& a) const
    {
        sums.acc += pair.v_ab * law.factor(mass, a.rho, pair.rho_b, dot(pair.r_ab, pair.grad), pair.r2);
    }
};

/// The viscosity axis's choice `laminar` (effects.json): no artificial viscosity, walls in the viscous sum.
struct ViscosityLaminar
{
    static constexpr bool artificial = false, vorticity_alpha = false, laminar = true;
    template <class Real, int Dim> using Term = LaminarTerm<Real, Dim>;
};
} // namespace sphcore

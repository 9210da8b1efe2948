// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file derivative_pass.hpp
/// \brief The fused neighbour search + derivative evaluation (METHOD.md eqs. 1-3, 6). For each fluid
/// particle it visits the neighbouring cells of the fluid, then those of the walls within their force's reach,
/// and accumulates dv/dt and drho/dt together; no pair list is stored. The core terms are always there: continuity, the
/// pressure force with Monaghan's artificial viscosity (unless the viscosity is laminar), the Lennard-Jones push of
/// wall particles (which are not in the SPH sums) and gravity. The terms of the effect set's choices
/// (physics/pair_terms.hpp: laminar viscosity, the vorticity viscosity's alpha, wall friction, delta-SPH) are called at
/// fixed points of the same loop.

#include "effects.hpp"
#include "grid.hpp"
#include "particle_store.hpp"
#include "physics_params.hpp"

namespace sphcore {
template <class Real, int Dim, class Effects> struct DerivativePass
{
    using Kernel = typename Effects::template Kernel<Real, Dim>;
    using Visc = typename Effects::Viscosity;
    using ViscosityTerm = typename Effects::Viscosity::template Term<Real, Dim>;
    using WallTerm = typename Effects::Wall::template Term<Real, Dim>;
    using DiffusionTerm = typename Effects::Diffusion::template Term<Real, Dim>;
    /// walls enter the SPH pair geometry when a term sums over them (the laminar viscosity)
    static constexpr bool walls_in_sph_sums =
        ViscosityTerm::walls_in_sph_sums || WallTerm::walls_in_sph_sums || DiffusionTerm::walls_in_sph_sums;

    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    PhysicsParams<Real, Dim> prm;
    Kernel kernel;
    Derivatives<Real, Dim> out;
    ViscosityTerm viscosity_term;
    WallTerm wall_term;
    DiffusionTerm diffusion_term;

    static DerivativePass make(const ParticleView<Real, Dim>& p, const GridView<Real, Dim>& grid,
                               const PhysicsParams<Real, Dim>& prm, const Derivatives<Real, Dim>& out)
    {
        return {p,
                grid,
                prm,
                Kernel::make(prm.h),
                out,
                ViscosityTerm::make(prm, out),
                WallTerm::make(prm, out),
                DiffusionTerm::make(prm, out)};
    }

    SPHCORE_HD void operator()(Index a) const
    {
        if (p.kind[a] != Kind::Fluid)
        {
            out.acc[a] = Vec<Real, Dim>::zero();
            out.drho[a] = Real(0);
            viscosity_term.not_fluid(a);
            wall_term.not_fluid(a);
            diffusion_term.not_fluid(a);
            return;
        }
        const Real rho_a = p.rho[a];
        const Real p_a = prm.eos.pressure(rho_a);
        const PairA<Real, Dim> A{a, p.pos[a], p.vel[a], rho_a, p_a / (rho_a * rho_a), prm.eos.sound_speed(rho_a)};
        const Real m = prm.mass;
        const Real rho0 = prm.eos.rho0;

        PairSums<Real, Dim> sums{Vec<Real, Dim>::zero(), Real(0)};
        auto viscosity_state = viscosity_term.begin(A);
        auto wall_state = wall_term.begin(A);
        auto diffusion_state = diffusion_term.begin(A);

        // An SPH pair: every fluid (or halo) neighbour, and the walls too where a term sums over them.
        auto sph_pair = [&](Index b, const Vec<Real, Dim>& r_ab, Real r2, bool fluid_b) {
            const Real r = sqrt(r2);
            const Vec<Real, Dim> grad = r_ab * kernel.grad_factor(r);
            // Walls enter only the terms that sum over them, with the reference density.
            const SphPair<Real, Dim> P{b, fluid_b, r_ab, r2, r, grad, A.v - p.vel[b], fluid_b ? p.rho[b] : rho0};
            viscosity_term.before_momentum(viscosity_state, sums, P, A);
            wall_term.before_momentum(wall_state, sums, P, A);
            diffusion_term.before_momentum(diffusion_state, sums, P, A);
            if (fluid_b)
            {
                sums.drho += m * dot(P.v_ab, grad);
                const Real pb_term = prm.eos.pressure(P.rho_b) / (P.rho_b * P.rho_b);
                Real pi = Real(0);
                if constexpr (Visc::artificial)
                {
                    ArtificialViscosity<Real> visc = prm.viscosity;
                    visc.alpha = viscosity_term.pair_alpha(viscosity_state, b, visc.alpha);
                    pi = visc.pi_ab(dot(P.v_ab, r_ab), r2, Real(0.5) * (A.sound_speed + prm.eos.sound_speed(P.rho_b)),
                                    Real(0.5) * (rho_a + P.rho_b));
                }
                sums.acc -= grad * (m * (A.pressure_term + pb_term + pi));
                diffusion_term.after_momentum(diffusion_state, sums, P, A);
                viscosity_term.after_momentum(viscosity_state, sums, P, A);
                wall_term.after_momentum(wall_state, sums, P, A);
            }
        };
        // The wall push (and what a term adds per wall particle): zero beyond r0.
        auto wall_pair = [&](Index b, const Vec<Real, Dim>& r_ab, Real r2) {
            const Real f = prm.wall.factor(r2);
            sums.acc += r_ab * f;
            const WallPair<Real, Dim> W{b, r_ab, r2, f};
            wall_term.wall_pair(wall_state, sums, W, A);
            viscosity_term.wall_pair(viscosity_state, sums, W, A);
            diffusion_term.wall_pair(diffusion_state, sums, W, A);
        };
        // The fluid first (no kind to load: the grid keeps the walls in a block of their own), then the walls,
        // searched only within r0 unless a term sums over them (no wall candidate enters the fluid's 2h sweep).
        grid.for_each_fluid_neighbour(A.x, [&](Index b, const Vec<Real, Dim>& r_ab, Real r2) {
            if (b != a)
                sph_pair(b, r_ab, r2, true);
        });
        if constexpr (walls_in_sph_sums)
            grid.for_each_wall_neighbour(A.x, [&](Index b, const Vec<Real, Dim>& r_ab, Real r2) {
                sph_pair(b, r_ab, r2, false);
                wall_pair(b, r_ab, r2);
            });
        else
            grid.with_support(prm.wall.r0).for_each_wall_neighbour(A.x, wall_pair);
        wall_term.finish(wall_state, sums, A);
        diffusion_term.finish(diffusion_state, sums, A);
        viscosity_term.finish(viscosity_state, sums, A);
        out.acc[a] = sums.acc + prm.gravity;
        out.drho[a] = sums.drho;
    }
};

/// Launches the fused pass over all particles on the backend.
template <class Backend, class Real, int Dim, class Effects>
void run_derivative_pass(const ParticleView<Real, Dim>& p, const GridView<Real, Dim>& grid,
                         const PhysicsParams<Real, Dim>& prm, const Derivatives<Real, Dim>& out)
{
    parallel_for_uneven(Backend{}, p.n, DerivativePass<Real, Dim, Effects>::make(p, grid, prm, out));
}

/// Type of a compiled pass, as the effect-set registry holds it.
template <class Real, int Dim>
using DerivativePassFn = void (*)(const ParticleView<Real, Dim>&, const GridView<Real, Dim>&,
                                  const PhysicsParams<Real, Dim>&, const Derivatives<Real, Dim>&);
} // namespace sphcore

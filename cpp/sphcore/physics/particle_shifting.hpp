// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file particle_shifting.hpp
/// \brief Particle shifting (a step of every effect set, run after a step's last stage when the scene asks for
/// it: SolverConfig::shifting). Fickian shifting (Lind et al. 2012) with the diffusion coefficient of Skillen et
/// al. (2013): each fluid particle moves by
///     dr_a = -D_a grad C_a,   grad C_a = sum_b V_b grad_a W_ab,   D_a = A h max(|u_a|, c0 / 10) dt,
/// towards where its neighbours are sparser, so the particles stay evenly spread (the disorder that makes the
/// pressure noisy and still water creep is smoothed away). The speed floor c0 / 10 (the nominal largest speed of
/// a weakly compressible run) keeps it acting in still water, where |u| is only the noise it removes.
/// Where the kernel support is cut, grad C measures the cut, not disorder, and would push particles out:
///   - near a wall (a wall particle within 2h; the Lennard-Jones walls are not in the SPH sums) the shift keeps
///     only its part along the wall: the wall's normal is the kernel-weighted mean direction from the wall
///     particles, so the shift never pushes a particle into the wall;
///   - near the free surface (div r = -sum_b V_b r_ab . grad_a W_ab, dim in the bulk, about dim / 2 on the
///     surface, below dim - shift_surface_band) it keeps only its part along the surface, whose normal is the
///     first moment of the neighbours sum_b V_b (x_b - x_a) W_ab.
/// The density moves with the particle to first order (rho += dr . grad rho), so a shift across the hydrostatic
/// gradient does not leave a pressure error behind. The shift is at most shift_max_over_dx dx per step.
/// Walls, halo copies and fluid carried by an inlet's or a level outlet's zone do not move.

#include "../neighbour_grid.hpp"
#include "../particle_store.hpp"
#include "../step_kernels.hpp"

namespace sphcore {
/// What a shift needs besides the particles, in the run's precision.
template <class Real> struct ShiftParams
{
    Real mass;          ///< of a fluid particle
    Real coef;          ///< A h dt: D_a = coef max(|u_a|, speed_floor)
    Real speed_floor;   ///< c0 / 10
    Real surface_div;   ///< dim - shift_surface_band: below it a particle is near the free surface
    Real max_shift;     ///< the largest shift (m)
};

template <class Real, int Dim, class Kernel> struct ShiftStep
{
    using VecT = Vec<Real, Dim>;
    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    Kernel kernel;
    ShiftParams<Real> prm;
    InflowBuffers<Real, Dim> buffers;
    LevelZones<Real, Dim> zones;
    VecT* new_pos; ///< the shifted positions (the stage-start positions, free after the step)
    Real* new_rho; ///< the densities carried with them (the stage-start densities)

    /// Removes from d its part along n (n need not be of unit length; nothing happens when n is zero).
    static SPHCORE_INLINE void remove_normal(VecT& d, const VecT& n)
    {
        const Real n2 = norm2(n);
        if (n2 > Real(0))
            d -= n * (dot(d, n) / n2);
    }

    SPHCORE_INLINE void operator()(Index a) const
    {
        const VecT x = p.pos[a];
        const Real rho_a = p.rho[a];
        new_pos[a] = x;
        new_rho[a] = rho_a;
        VecT carried;
        if (p.kind[a] != Kind::Fluid || carried_velocity(buffers, zones, x, carried))
            return;
        VecT grad_c = VecT::zero(), grad_rho = VecT::zero(), moment = VecT::zero(), wall_normal = VecT::zero();
        Real div_r = Real(0);
        grid.for_each_neighbour(x, [&](Index b, const VecT& r_ab, Real r2) {
            if (b == a)
                return;
            const Real r = sqrt(r2);
            if (p.kind[b] == Kind::Wall)
            {
                // from the wall into the fluid, weighted so that a flat wall's sideways parts cancel
                if (r > Real(0))
                    wall_normal += r_ab * (kernel.W(r) / r);
                return;
            }
            const Real v_b = prm.mass / p.rho[b];
            const VecT grad = r_ab * kernel.grad_factor(r);
            grad_c += grad * v_b;
            grad_rho += grad * (v_b * (p.rho[b] - rho_a));
            div_r -= v_b * dot(r_ab, grad);
            moment -= r_ab * (v_b * kernel.W(r));
        });
        const Real u = sqrt(norm2(p.vel[a]));
        VecT d = grad_c * (-prm.coef * (u > prm.speed_floor ? u : prm.speed_floor));
        remove_normal(d, wall_normal);
        if (div_r < prm.surface_div)
            remove_normal(d, moment);
        const Real s2 = norm2(d);
        if (s2 > prm.max_shift * prm.max_shift)
            d = d * (prm.max_shift / sqrt(s2));
        new_pos[a] = x + d;
        new_rho[a] = rho_a + dot(d, grad_rho);
    }
};

/// Takes the shifted positions and densities (fluid only; everything else was copied as it is).
template <class Real, int Dim> struct TakeShift
{
    ParticleView<Real, Dim> p;
    SPHCORE_INLINE void operator()(Index i) const
    {
        p.pos[i] = p.pos0[i];
        p.rho[i] = p.rho0[i];
    }
};

/// Everything a shift reads, as the step hands it over.
template <class Real, int Dim> struct ShiftInput
{
    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    ShiftParams<Real> prm;
    InflowBuffers<Real, Dim> buffers;
    LevelZones<Real, Dim> zones;
    Real h;
};

/// One shift of every particle on the backend, with the kernel of the compiled set: computes the shifted
/// positions and densities into the stage-start buffers, then takes them.
template <class Backend, class Real, int Dim, class Kernel> void run_shift_step(const ShiftInput<Real, Dim>& in)
{
    ParticleView<Real, Dim> p = in.p;
    parallel_for(Backend{}, p.n,
                 ShiftStep<Real, Dim, Kernel>{p, in.grid, Kernel::make(in.h), in.prm, in.buffers, in.zones, p.pos0,
                                              p.rho0});
    parallel_for(Backend{}, p.n, TakeShift<Real, Dim>{p});
}

/// Type of a compiled shift, as the effect-set registry holds it (one per set: the set's kernel).
template <class Real, int Dim> using ShiftStepFn = void (*)(const ShiftInput<Real, Dim>&);
} // namespace sphcore

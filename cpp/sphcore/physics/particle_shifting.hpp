// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file particle_shifting.hpp
/// \brief Particle shifting (a step of every effect set, run after a step's last stage when the scene asks for
/// it: SolverConfig::shifting). Fickian shifting (Lind et al. 2012) with the diffusion coefficient of Skillen et
/// al. (2013): each fluid particle moves by
///     dr_a = -D_a grad C_a,   grad C_a = sum_b V_b grad_a W_ab,   D_a = A h max(|u_a|, floor c0) dt,
/// towards where its neighbours are sparser, so the particles stay evenly spread. The floor (0 by default:
/// Skillen's D = A h |u| dt) would keep it acting in still water; at c0 / 10 it made long still water worse.
/// Where the kernel support is cut, grad C measures the cut, not disorder, and would push particles out:
///   - near a wall (a wall particle within 2h; the Lennard-Jones walls are not in the SPH sums) the shift keeps
///     only its part along the wall: off the wall's normal (the kernel-weighted mean direction from the wall
///     particles) and off the direction to the nearest wall particle (in a corner, the two span both walls'
///     normals), so the shift does not push a particle into a wall; the first row (within max(dx, 2 r0) of a
///     wall particle, where the Lennard-Jones force acts and three walls may meet) does not shift;
///   - on and near the free surface it keeps only its part along the surface. A first loop marks the surface:
///     div r = -sum_b V_b r_ab . grad_a W_ab (dim in the bulk, about dim / 2 on the surface) below
///     dim - shift_surface_band, where the cut is not the wall's; its normal is the first moment of the
///     neighbours sum_b V_b (x_b - x_a) W_ab. A particle within 2h of the surface takes its surface neighbours'
///     kernel-weighted normal (the cut reaches 2h deep: without this, the rows under the surface are pushed up
///     into it and the water rises).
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
    Real mass;        ///< of a fluid particle
    Real coef;        ///< A h dt: D_a = coef max(|u_a|, speed_floor)
    Real speed_floor; ///< shift_speed_floor_over_c0 c0
    Real surface_div; ///< dim - shift_surface_band: below it a particle is near the free surface
    Real max_shift;   ///< the largest shift (m)
    Real wall_gap2;   ///< no shift this close to a wall particle (squared: max(dx, 2 r0)^2, the first row)
};

/// Removes from d its part along n (n need not be of unit length; nothing happens when n is zero).
template <class Real, int Dim> SPHCORE_INLINE void remove_normal(Vec<Real, Dim>& d, const Vec<Real, Dim>& n)
{
    const Real n2 = norm2(n);
    if (n2 > Real(0))
        d -= n * (dot(d, n) / n2);
}

/// Adds the direction from wall particle b into the fluid, weighted by W(r_ab): summed over a flat wall's particles
/// the sideways parts cancel and the wall's normal is left.
template <class Real, int Dim, class Kernel>
SPHCORE_INLINE void add_wall_direction(Vec<Real, Dim>& sum, const Kernel& kernel, const Vec<Real, Dim>& r_ab, Real r)
{
    if (r > Real(0))
        sum += r_ab * (kernel.W(r) / r);
}

/// The first of the shift's two loops: marks the free surface. A fluid particle whose div r is below
/// surface_div (its support is cut) and whose cut is not the wall's alone gets the surface's normal into the
/// fluid (the neighbours' first moment less its part along the wall), every other particle zero.
template <class Real, int Dim, class Kernel> struct SurfaceMarker
{
    using VecT = Vec<Real, Dim>;
    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    Kernel kernel;
    ShiftParams<Real> prm;
    VecT* normal; ///< out: the surface normal or zero (the stage-start velocities, free after the step)

    SPHCORE_INLINE void operator()(Index a) const
    {
        normal[a] = VecT::zero();
        if (p.kind[a] != Kind::Fluid)
            return;
        VecT moment = VecT::zero(), wall_normal = VecT::zero();
        Real div_r = Real(0);
        grid.for_each_neighbour(p.pos[a], [&](Index b, const VecT& r_ab, Real r2) {
            if (b == a)
                return;
            const Real r = sqrt(r2);
            if (p.kind[b] == Kind::Wall)
            {
                add_wall_direction(wall_normal, kernel, r_ab, r);
                return;
            }
            const Real v_b = prm.mass / p.rho[b];
            div_r -= v_b * r2 * kernel.grad_factor(r);
            moment -= r_ab * (v_b * kernel.W(r));
        });
        if (div_r >= prm.surface_div)
            return;
        const Real m2 = norm2(moment);
        remove_normal(moment, wall_normal);
        // a cut the wall explains (most of the moment along the wall's normal) is not a free surface
        if (norm2(moment) > Real(0.1) * m2)
            normal[a] = moment;
    }
};

/// The second loop: the shift of each fluid particle into the stage-start positions and densities.
template <class Real, int Dim, class Kernel> struct ShiftStep
{
    using VecT = Vec<Real, Dim>;
    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    Kernel kernel;
    ShiftParams<Real> prm;
    InflowBuffers<Real, Dim> buffers;
    LevelZones<Real, Dim> zones;
    const VecT* surface; ///< the first loop's surface normals (zero off the surface)
    VecT* new_pos;       ///< the shifted positions (the stage-start positions, free after the step)
    Real* new_rho;       ///< the densities carried with them (the stage-start densities)

    SPHCORE_INLINE void operator()(Index a) const
    {
        const VecT x = p.pos[a];
        const Real rho_a = p.rho[a];
        new_pos[a] = x;
        new_rho[a] = rho_a;
        VecT carried;
        if (p.kind[a] != Kind::Fluid || carried_velocity(buffers, zones, x, carried))
            return;
        VecT grad_c = VecT::zero(), grad_rho = VecT::zero(), wall_normal = VecT::zero(), nearest = VecT::zero();
        Real nearest_r2 = grid.support2;
        VecT surface_normal = surface[a]; // its own if it is on the surface, else its surface neighbours'
        const bool on_surface = norm2(surface_normal) > Real(0);
        grid.for_each_neighbour(x, [&](Index b, const VecT& r_ab, Real r2) {
            if (b == a)
                return;
            const Real r = sqrt(r2);
            if (p.kind[b] == Kind::Wall)
            {
                add_wall_direction(wall_normal, kernel, r_ab, r);
                if (r2 < nearest_r2)
                {
                    nearest_r2 = r2;
                    nearest = r_ab;
                }
                return;
            }
            const Real v_b = prm.mass / p.rho[b];
            const VecT grad = r_ab * kernel.grad_factor(r);
            grad_c += grad * v_b;
            grad_rho += grad * (v_b * (p.rho[b] - rho_a));
            if (!on_surface)
            {
                const VecT& n_b = surface[b];
                const Real n2 = norm2(n_b);
                if (n2 > Real(0))
                    surface_normal += n_b * (kernel.W(r) / sqrt(n2));
            }
        });
        if (nearest_r2 < prm.wall_gap2)
            return; // the first row, in the Lennard-Jones wall's reach: left to the wall
        const Real u = sqrt(norm2(p.vel[a]));
        VecT d = grad_c * (-prm.coef * (u > prm.speed_floor ? u : prm.speed_floor));
        // Along the walls only: off the mean wall normal and off the direction to the nearest wall particle (in
        // a corner the two span both walls' normals; each less the ones before, so that a removal keeps the
        // earlier ones removed), then off the surface's normal.
        remove_normal(d, wall_normal);
        remove_normal(nearest, wall_normal);
        remove_normal(d, nearest);
        remove_normal(surface_normal, wall_normal);
        remove_normal(surface_normal, nearest);
        remove_normal(d, surface_normal);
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

/// One shift of every particle on the backend, with the kernel of the compiled set: marks the free surface (its
/// normals into the stage-start velocities), computes the shifted positions and densities into the stage-start
/// positions and densities, then takes them.
template <class Backend, class Real, int Dim, class Kernel> void run_shift_step(const ShiftInput<Real, Dim>& in)
{
    ParticleView<Real, Dim> p = in.p;
    const Kernel kernel = Kernel::make(in.h);
    parallel_for_uneven(Backend{}, p.n, SurfaceMarker<Real, Dim, Kernel>{p, in.grid, kernel, in.prm, p.vel0});
    parallel_for_uneven(
        Backend{}, p.n,
        ShiftStep<Real, Dim, Kernel>{p, in.grid, kernel, in.prm, in.buffers, in.zones, p.vel0, p.pos0, p.rho0});
    parallel_for(Backend{}, p.n, TakeShift<Real, Dim>{p});
}

/// Type of a compiled shift, as the effect-set registry holds it (one per set: the set's kernel).
template <class Real, int Dim> using ShiftStepFn = void (*)(const ShiftInput<Real, Dim>&);
} // namespace sphcore

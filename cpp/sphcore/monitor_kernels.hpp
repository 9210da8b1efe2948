// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file monitor_kernels.hpp
/// \brief The two reductions of the monitors (monitors.hpp), as named functors: the sums and extremes over
/// fluid particles, and the wall potential and signed wall distance over each fluid particle's wall neighbours.

#include "grid.hpp"
#include "monitors.hpp"
#include "particle_store.hpp"
#include "physics/tait_eos.hpp"
#include "physics/wall_lennard_jones.hpp"

namespace sphcore {
/// The energy of one fluid particle (J; J/m in 2D) in its three parts: what the monitors sum, what the binning
/// drops with the fluid that leaves, and what an inlet's new particles bring in.
struct FluidEnergy
{
    double kinetic = 0, potential = 0, internal = 0;
};
template <class Real, int Dim>
SPHCORE_INLINE FluidEnergy fluid_energy(double mass, const TaitEos<Real>& eos, const Vec<Real, Dim>& gravity,
                                        const Vec<Real, Dim>& x, double v2, double rho)
{
    return {0.5 * mass * v2, mass * -double(dot(gravity, x)), mass * eos.internal_energy(rho)};
}

template <class Real, int Dim> struct ParticleSumsOf
{
    ParticleView<Real, Dim> p;
    double mass;
    TaitEos<Real> eos;
    Vec<Real, Dim> gravity;
    Index first = 0; ///< sums over p[first + i] (the particles a binning moved to the end to drop them)

    SPHCORE_INLINE ParticleSums operator()(Index j) const
    {
        const Index i = first + j;
        ParticleSums e;
        if (p.kind[i] != Kind::Fluid)
            return e;
        const double rho = double(p.rho[i]);
        const double v2 = double(norm2(p.vel[i]));
        const double height = -double(dot(gravity, p.pos[i]));
        const double check = rho + v2 + height;
        if (!(check - check == 0.0) || !(rho > 0.0))
        {
            e.nonfinite = 1;
            return e;
        }
        e.fluid = 1;
        e.speed2_max = v2;
        e.speed_at = i;
        const FluidEnergy energy = fluid_energy(mass, eos, gravity, p.pos[i], v2, rho);
        e.kinetic = energy.kinetic;
        e.potential = energy.potential;
        e.internal = energy.internal;
        e.volume = mass / rho;
        e.rho_min = e.rho_max = rho;
        e.rho_min_at = e.rho_max_at = i;
        return e;
    }
};

template <class Real, int Dim> struct WallSumsOf
{
    using VecT = Vec<Real, Dim>;
    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid; ///< one ring of cells of side >= h (or the full support)
    double mass;
    LennardJonesWall<Real> lj;
    const VecT* normals; ///< by wall id - base, or null
    ParticleId base, count;
    double lateral2; ///< a particle through a wall has a wall particle this close across (squared, lateral)
    double beside2;  ///< the wall particles beside it that `enclosed` weighs: this close across (squared)
    double edge2;    ///< ... and their weighted mean offset across at most this (squared) where the wall goes on

    /// Behind its nearest wall particle (normal n), a particle is through the wall only where the wall goes on
    /// around it: the wall particles of the same surface (normals within about 25 degrees of n) beside it,
    /// projected on the plane of n and weighted by (1 - d^2 / R^2)^2 (d their distance across, R^2 = beside2),
    /// centre on it. On a regular wall of spacing s (R = 1.5 s) that mean is within 0.05 s of the particle
    /// wherever the wall goes on around it; past an open end (water falling off a floor's edge or creeping round
    /// it) the wall particles lie on one side and it is 0.24 s under the last one, 0.1 s at 0.3 s inside it: with
    /// edge2 = (0.2 s)^2 a particle within 0.1 s of an end or past it is beside the wall, not through it.
    SPHCORE_INLINE bool enclosed(Index a, const VecT& n) const
    {
        VecT sum = VecT::zero();
        double weight = 0;
        grid.for_each_wall_neighbour(p.pos[a], [&](Index b, const VecT& r_ab, Real) {
            if (p.id[b] < base || p.id[b] - base >= count)
                return;
            if (double(dot(normals[p.id[b] - base], n)) < 0.9)
                return;
            const VecT across = r_ab - dot(r_ab, n) * n;
            const double q = 1.0 - double(dot(across, across)) / beside2;
            if (q <= 0)
                return;
            sum += Real(q * q) * across;
            weight += q * q;
        });
        return weight > 0 && double(dot(sum, sum)) <= edge2 * weight * weight;
    }

    SPHCORE_INLINE WallSums operator()(Index a) const
    {
        WallSums e;
        if (p.kind[a] != Kind::Fluid)
            return e;
        double phi = 0, nearest2 = 1e300;
        Index nearest = -1;
        VecT r_nearest = VecT::zero();
        grid.for_each_wall_neighbour(p.pos[a], [&](Index b, const VecT& r_ab, Real r2) {
            phi += lj.potential(double(r2));
            if (double(r2) < nearest2)
            {
                nearest2 = double(r2);
                nearest = b;
                r_nearest = r_ab;
            }
        });
        e.wall = mass * phi;
        if (nearest >= 0)
        {
            e.near = 1;
            const ParticleId k = p.id[nearest] - base;
            if (normals != nullptr && p.id[nearest] >= base && k < count)
            {
                // Behind the wall only within the layer's extent: a particle past an open end (water falling
                // off a floor's edge) is beside the last wall particle, not through it.
                const double normal_part = double(dot(r_nearest, normals[k]));
                if (normal_part >= 0 || (nearest2 - normal_part * normal_part <= lateral2 && enclosed(a, normals[k])))
                {
                    e.distance = normal_part;
                    e.at = a;
                }
            }
        }
        return e;
    }
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file monitors.hpp
/// \brief What a run watches (issue 8, docs/stability.md): the energy budget E = kinetic + gravitational +
/// the equation of state's internal energy + the Lennard-Jones wall potential, the fluid volume sum m / rho,
/// the density range, non-finite values, and how far the worst fluid particle is past a wall surface (signed
/// distance along the nearest wall particle's normal: negative = beyond the wall's particle layer). Two
/// reductions on the backend: one over particles, one over each fluid particle's wall neighbours.

#include "config.hpp"
#include "vec.hpp"

#include <limits>

namespace sphcore {
/// One evaluation of the monitors (energies in J, or J per metre of width in 2D).
struct MonitorSample
{
    double kinetic = 0, potential = 0, internal = 0, wall = 0;
    double volume = 0;
    double rho_min = 0, rho_max = 0;
    ParticleId rho_min_id = 0, rho_max_id = 0;
    std::int64_t nonfinite = 0;
    std::int64_t near_wall = 0; ///< fluid particles with a wall particle within one cell side (>= h)
    double wall_distance_min = std::numeric_limits<double>::infinity();
    ParticleId wall_distance_id = 0;
    double wall_distance_position[3] = {0, 0, 0};
    std::int64_t fluid_count = 0;
    double speed_max = 0; ///< the fastest fluid particle's speed, its id and position
    ParticleId speed_max_id = 0;
    double speed_max_position[3] = {0, 0, 0};
    double total() const { return kinetic + potential + internal + wall; }
};

/// Per-particle sums and extremes of the first reduction.
struct ParticleSums
{
    double kinetic = 0, potential = 0, internal = 0, volume = 0;
    double rho_min = 1e300, rho_max = -1e300;
    Index rho_min_at = -1, rho_max_at = -1;
    std::int64_t nonfinite = 0, fluid = 0;
    double speed2_max = -1;
    Index speed_at = -1;

    SPHCORE_INLINE ParticleSums combine(const ParticleSums& o) const
    {
        ParticleSums r;
        r.kinetic = kinetic + o.kinetic;
        r.potential = potential + o.potential;
        r.internal = internal + o.internal;
        r.volume = volume + o.volume;
        r.nonfinite = nonfinite + o.nonfinite;
        r.fluid = fluid + o.fluid;
        const bool fast =
            o.speed2_max > speed2_max || (o.speed2_max == speed2_max && o.speed_at >= 0 && o.speed_at < speed_at);
        r.speed2_max = fast ? o.speed2_max : speed2_max;
        r.speed_at = fast ? o.speed_at : speed_at;
        const bool lo = o.rho_min < rho_min || (o.rho_min == rho_min && o.rho_min_at >= 0 && o.rho_min_at < rho_min_at);
        r.rho_min = lo ? o.rho_min : rho_min;
        r.rho_min_at = lo ? o.rho_min_at : rho_min_at;
        const bool hi = o.rho_max > rho_max || (o.rho_max == rho_max && o.rho_max_at >= 0 && o.rho_max_at < rho_max_at);
        r.rho_max = hi ? o.rho_max : rho_max;
        r.rho_max_at = hi ? o.rho_max_at : rho_max_at;
        return r;
    }
};

/// Wall potential and the most negative signed wall distance of the second reduction.
struct WallSums
{
    double wall = 0;
    double distance = 1e300;
    Index at = -1;
    std::int64_t near = 0;

    SPHCORE_INLINE WallSums combine(const WallSums& o) const
    {
        WallSums r;
        r.wall = wall + o.wall;
        r.near = near + o.near;
        const bool take = o.distance < distance || (o.distance == distance && o.at >= 0 && o.at < at);
        r.distance = take ? o.distance : distance;
        r.at = take ? o.at : at;
        return r;
    }
};

template <class T> struct CombineOp
{
    SPHCORE_INLINE T operator()(const T& a, const T& b) const { return a.combine(b); }
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file step_kernels.hpp
/// \brief The loop bodies of a step, as named functors (a CUDA extended lambda cannot live in a private member
/// function; a functor can, and a profile names it): the stage-start copy, the third-order TVD Runge-Kutta
/// stage update, the per-step extremes that choose dt and catch divergence, and the density filter's moments
/// and clip.

#include "inflow_buffers.hpp"
#include "particle_store.hpp"
#include "physics/density_filter.hpp"

#include <cstdint>

namespace sphcore {
/// Per-step maxima over fluid particles, reduced in one pass.
template <class Real> struct StepExtremes
{
    Real acc2 = 0, vel2 = 0;
    Index bad = -1;    ///< index of a particle with a non-finite acceleration, density or position, or -1
    Index acc_at = -1; ///< index of the largest acceleration

    SPHCORE_INLINE StepExtremes combine(const StepExtremes& o) const
    {
        StepExtremes r;
        const bool other = o.acc2 > acc2 || (o.acc2 == acc2 && o.acc_at >= 0 && (acc_at < 0 || o.acc_at < acc_at));
        r.acc2 = other ? o.acc2 : acc2;
        r.acc_at = other ? o.acc_at : acc_at;
        r.vel2 = vel2 > o.vel2 ? vel2 : o.vel2;
        r.bad = bad >= 0 ? (o.bad >= 0 && o.bad < bad ? o.bad : bad) : o.bad;
        return r;
    }
};
template <class Real> struct StepExtremesOp
{
    SPHCORE_INLINE StepExtremes<Real> operator()(const StepExtremes<Real>& a, const StepExtremes<Real>& b) const
    {
        return a.combine(b);
    }
};

/// u0 = u: the state at the start of the step, which every stage blends with.
template <class Real, int Dim> struct CopyStageStart
{
    ParticleView<Real, Dim> p;
    SPHCORE_INLINE void operator()(Index i) const
    {
        p.pos0[i] = p.pos[i];
        p.vel0[i] = p.vel[i];
        p.rho0[i] = p.rho[i];
    }
};

/// The squared distance a particle moved since its stage start (the max of it sizes the grid's clip).
template <class Real, int Dim> struct DisplacementOf
{
    ParticleView<Real, Dim> p;
    SPHCORE_INLINE Real operator()(Index i) const { return norm2(p.pos[i] - p.pos0[i]); }
};

/// The velocity a zone imposes at x: an inlet's buffer zone (inflow_buffers.hpp) or a level outlet's zone
/// (outlets.hpp); false where neither holds x.
template <class Real, int Dim>
SPHCORE_INLINE bool carried_velocity(const InflowBuffers<Real, Dim>& buffers, const LevelZones<Real, Dim>& zones,
                                     const Vec<Real, Dim>& x, Vec<Real, Dim>& u)
{
    int k = buffers.find(x);
    if (k >= 0)
    {
        u = buffers.velocity[k];
        return true;
    }
    k = zones.find(x);
    if (k >= 0)
        u = zones.velocity[k];
    return k >= 0;
}

/// u = a u0 + b (u + dt L(u)) for fluid particles; walls stay where they are unless they move (a lid), halos are
/// their owner's to integrate; fluid in an inlet's buffer zone moves at the inlet's velocity.
template <class Real, int Dim> struct StageUpdate
{
    using VecT = Vec<Real, Dim>;
    ParticleView<Real, Dim> p;
    InflowBuffers<Real, Dim> buffers;
    LevelZones<Real, Dim> zones;
    const VecT* acc;
    const Real* drho;
    Real a, b, dt;

    SPHCORE_INLINE void operator()(Index i) const
    {
        const VecT v = p.vel[i];
        if (p.kind[i] == Kind::Halo)
            return; // its owner integrates it; the halo exchange brings the new state
        if (p.kind[i] != Kind::Fluid)
        {
            // Walls keep their velocity; a moving wall (e.g. Couette's lid) is carried along exactly.
            if (norm2(v) > Real(0))
                p.pos[i] = p.pos0[i] * a + (p.pos[i] + v * dt) * b;
            return;
        }
        VecT u;
        if (carried_velocity(buffers, zones, p.pos[i], u))
        {
            // in an inlet's buffer zone or a level outlet's zone: carried at its velocity
            p.pos[i] = p.pos0[i] * a + (p.pos[i] + u * dt) * b;
            p.vel[i] = u;
            p.rho[i] = p.rho0[i] * a + (p.rho[i] + drho[i] * dt) * b;
            return;
        }
        p.pos[i] = p.pos0[i] * a + (p.pos[i] + v * dt) * b;
        p.vel[i] = p.vel0[i] * a + (v + acc[i] * dt) * b;
        p.rho[i] = p.rho0[i] * a + (p.rho[i] + drho[i] * dt) * b;
    }
};

/// The power (W; W/m in 2D) the zones that carry fluid at an imposed velocity put into it (the inlets' buffer
/// zones, the level outlets' zones): a particle in one moves at its velocity U whatever the forces, so the zone
/// replaces its acceleration a by zero with a force -m a, whose power is -m a . U (the flow work of a submerged
/// inlet, which pushes against the water's pressure; a held outlet's, which the water pushes).
template <class Real, int Dim> struct BufferPower
{
    ParticleView<Real, Dim> p;
    InflowBuffers<Real, Dim> buffers;
    LevelZones<Real, Dim> zones;
    const Vec<Real, Dim>* acc;
    double mass;

    SPHCORE_INLINE double operator()(Index i) const
    {
        Vec<Real, Dim> u;
        if (p.kind[i] != Kind::Fluid || !carried_velocity(buffers, zones, p.pos[i], u))
            return 0.0;
        return -mass * double(dot(acc[i], u));
    }
};

/// The largest acceleration and speed of the fluid, and the first particle whose state is not finite or whose
/// density left rho0 (1 +- density_band).
template <class Real, int Dim> struct StepExtremesOf
{
    ParticleView<Real, Dim> p;
    const Vec<Real, Dim>* acc;
    const Real* drho;
    Real rho_lo, rho_hi;

    SPHCORE_INLINE StepExtremes<Real> operator()(Index i) const
    {
        StepExtremes<Real> e;
        if (p.kind[i] != Kind::Fluid)
            return e;
        e.acc2 = norm2(acc[i]);
        e.acc_at = i;
        e.vel2 = norm2(p.vel[i]);
        const Real check = e.acc2 + e.vel2 + drho[i] + p.rho[i] + norm2(p.pos[i]);
        if (!(check == check) || fabs(check) > Real(1e30) || !(p.rho[i] >= rho_lo && p.rho[i] <= rho_hi))
            e.bad = i;
        return e;
    }
};

/// Which particles the density filter reads and clips: fluid, and for the hydrostatic filter only outside the
/// wall band (physics/wall_band.hpp); the global filter is the paper's and takes all fluid.
struct FilterSelection
{
    const Kind* kind;
    const std::uint8_t* band; ///< null: no band
    SPHCORE_INLINE bool operator()(Index i) const
    {
        return kind[i] == Kind::Fluid && (band == nullptr || band[i] == 0);
    }
};

/// Count, sum and sum of squares of the filtered densities' deviations from their reference.
template <class Real, int Dim> struct FilterMomentsOf
{
    using Moments = Vec<double, 3>;
    ParticleView<Real, Dim> p;
    FilterReference<Real, Dim> reference;
    FilterSelection filtered;

    SPHCORE_INLINE Moments operator()(Index i) const
    {
        Moments s = Moments::zero();
        if (filtered(i))
        {
            const double d = double(p.rho[i] - reference(p.pos[i]));
            s[0] = 1;
            s[1] = d;
            s[2] = d * d;
        }
        return s;
    }
};

/// Each filtered density's deviation clipped to [lo, hi] (mean +- 2 std of the deviations).
template <class Real, int Dim> struct ClipDensities
{
    ParticleView<Real, Dim> p;
    FilterReference<Real, Dim> reference;
    FilterSelection filtered;
    Real lo, hi;

    SPHCORE_INLINE void operator()(Index i) const
    {
        if (!filtered(i))
            return;
        const Real ref = reference(p.pos[i]);
        const Real d = p.rho[i] - ref;
        p.rho[i] = ref + (d < lo ? lo : (d > hi ? hi : d));
    }
};

/// 1 for a halo copy among the particles the binning moved to the end (from `first` on), else 0.
struct IsHaloFrom
{
    const Kind* kind;
    Index first;
    SPHCORE_INLINE Index operator()(Index j) const { return kind[first + j] == Kind::Halo ? 1 : 0; }
};
} // namespace sphcore

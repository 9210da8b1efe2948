// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file outlets.hpp
/// \brief Outlet planes: fluid that crosses one leaves the run (counted as particles_out), as opposed to
/// fluid that leaves the domain box elsewhere (particles_lost). The binning gives such particles the
/// outside-the-grid key, so they are dropped with those that left the box; one reduction before it counts them.

#include "config.hpp"
#include "particle_store.hpp"
#include "vec.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sphcore {
constexpr int max_outlets = 4;

/// Up to max_outlets planes, each a point and a unit normal pointing out of the domain: a fluid particle x
/// with (x - point) . normal > 0 for any plane has left through it. Passed by value into the loops.
template <class Real, int Dim> struct OutletPlanes
{
    int count = 0;
    Vec<Real, Dim> point[max_outlets];
    Vec<Real, Dim> normal[max_outlets];

    SPHCORE_INLINE bool beyond(const Vec<Real, Dim>& x) const
    {
        for (int k = 0; k < count; ++k)
        {
            Real s = 0;
            for (int d = 0; d < Dim; ++d)
                s += (x[d] - point[k][d]) * normal[k][d];
            if (s > Real(0))
                return true;
        }
        return false;
    }
};

/// Outlets held at a level (docs/inflow.md): the zone of length L beyond each one's plane carries its fluid along
/// the normal at the gate velocity U, whatever the forces (an inlet's buffer zone, in reverse), and an ordinary
/// outlet plane at the zone's end removes it. U = 0 holds the water back; U > 0 lets it go. Passed by value into
/// the stage update.
constexpr int max_level_outlets = 4;
template <class Real, int Dim> struct LevelZones
{
    int count = 0;
    Vec<Real, Dim> point[max_level_outlets], normal[max_level_outlets], velocity[max_level_outlets];
    Real length[max_level_outlets];

    /// The zone holding x, or -1.
    SPHCORE_INLINE int find(const Vec<Real, Dim>& x) const
    {
        for (int k = 0; k < count; ++k)
        {
            const Real s = dot(x - point[k], normal[k]);
            if (s >= Real(0) && s < length[k])
                return k;
        }
        return -1;
    }
};

/// The state of the water at a level outlet's section, from the fluid in the slab of width w upstream of its plane:
/// sums of W(s) V and W(s) V u.n, with W the triangle over s in [-w, 0] (peak at -w/2, unit integral; zero at both
/// ends, so a particle crossing into or out of the slab changes nothing abruptly) and V = m / rho.
template <class Real, int Dim> struct SectionSumsOf
{
    ParticleView<Real, Dim> p;
    Vec<Real, Dim> point, normal;
    double slab, mass;

    SPHCORE_INLINE Vec<double, 2> operator()(Index i) const
    {
        Vec<double, 2> out = Vec<double, 2>::zero();
        if (p.kind[i] != Kind::Fluid)
            return out;
        const double s = double(dot(p.pos[i] - point, normal));
        if (!(s < 0.0 && s > -slab))
            return out;
        const double w = 2.0 / slab * (1.0 - fabs(2.0 * s / slab + 1.0));
        const double wv = w * mass / double(p.rho[i]);
        out[0] = wv;
        out[1] = wv * double(dot(p.vel[i], normal));
        return out;
    }
};

/// A level outlet's control (host side): the imposed level eta(t) (piecewise linear in a table, constant outside
/// it), the section's bed and (3D) width, and the gate law U = clamp(u + K (level - eta), 0, u_max) with
/// K = gain sqrt(g / (eta - bed)): u, the mean velocity through the section, is what the zone must carry at
/// steady flow, so the level settles where it is imposed; above it U grows and the water drains, below it U falls
/// to zero and the water is held back. u_max = max(u, 0) + 2 sqrt(g (eta - bed)): the correction is bounded by
/// twice the long-wave speed, but never so that the gate carries less than what arrives (a supercritical jet
/// leaving a flip bucket at 15 m/s into a tailwater 2.9 m deep, where 2 sqrt(g d) is 10.6 m/s: the gate would
/// hold it back and the water would back up into the conduit).
struct LevelControl
{
    /// The defaults of a level outlet for kernel half-width h and spacing dx: the zone, 2h + dx, gives the fluid
    /// upstream of the plane a full support; the slab, max(4h, 4 dx), averages the level over about 8 particles.
    static double default_zone(double h, double dx) { return 2 * h + dx; }
    static double default_slab(double h, double dx) { return std::max(4 * h, 4 * dx); }
    static constexpr double default_gain = 1.0;

    double slab = 0, bed = 0, width = 0, gain = 1; ///< width: the section's width (3D), unused in 2D
    std::vector<double> t, eta;                    ///< the level's table
    double level = 0, target = 0, velocity = 0;    ///< the last step's measured level, imposed level, gate U

    double eta_at(double time) const
    {
        if (t.size() == 1 || time <= t.front())
            return eta.front();
        if (time >= t.back())
            return eta.back();
        const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
        const double f = (time - t[k - 1]) / (t[k] - t[k - 1]);
        return eta[k - 1] + f * (eta[k] - eta[k - 1]);
    }

    /// The gate velocity for the section sums (sum W V, sum W V u.n) at `time`, g the gravity's magnitude.
    double gate(const Vec<double, 2>& sums, double time, double g, double dx, int dim)
    {
        target = eta_at(time);
        level = bed + sums[0] / (dim == 3 ? width : 1.0);
        const double u = sums[0] > 0 ? sums[1] / sums[0] : 0.0;
        const double depth = std::max(target - bed, dx);
        const double k = gain * std::sqrt(g / depth);
        velocity = std::min(std::max(u + k * (level - target), 0.0), std::max(u, 0.0) + 2.0 * std::sqrt(g * depth));
        return velocity;
    }
};
} // namespace sphcore

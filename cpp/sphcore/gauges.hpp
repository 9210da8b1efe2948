// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file gauges.hpp
/// \brief What engineers read, computed on the backend over the binned store (issue 12, docs/gauges.md):
/// - probes: Shepard interpolation at points of velocity and pressure, and the fill fraction
///   phi = sum_b V_b W(x - x_b) (about 1 inside the water, 1/2 at the free surface, 0 in air), from which the
///   Python layer reads levels along vertical columns of probes;
/// - sections: discharge through a polygon in a plane, Q = sum_b V_b (v_b . n) / delta over the fluid in the
///   slab |(x_b - c) . n| < delta / 2 whose projection lies in the polygon;
/// - patches: the force of the fluid on the wall particles in a box, minus the sum of their Lennard-Jones
///   pushes on the fluid (friction, when on, is not included).
/// Interpolation uses the Wendland C2 kernel of the run's h whatever the run's kernel: the sums are normalised.

#include "backend.hpp"
#include "buffer.hpp"
#include "grid.hpp"
#include "kernels.hpp"
#include "particle_store.hpp"
#include "physics/tait_eos.hpp"
#include "physics/wall_lennard_jones.hpp"

#include <vector>

namespace sphcore {
constexpr int max_section_vertices = 16;

/// A discharge section: a polygon in the plane through `centre` with unit normal `normal`; vertices in the
/// plane's coordinates along `u` and `v` (2D: a segment, v unused, vertices [a, b] along u).
struct SectionSpec
{
    double centre[3] = {0, 0, 0}, normal[3] = {0, 0, 0}, u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    double thickness = 0;
    int vertex_count = 0;
    double vertices[max_section_vertices][2] = {};
};

/// A force patch: the wall particles inside the box [lo, hi].
struct PatchSpec
{
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
};

/// Everything a solver samples: probe points (n x dim), sections, patches.
struct GaugeSpec
{
    std::vector<double> probes;
    std::vector<SectionSpec> sections;
    std::vector<PatchSpec> patches;
};

/// One sample: per probe (dim velocity components, pressure, fill fraction), per section Q (m^3/s; m^2/s in
/// 2D), per patch the force (dim components; N, or N/m in 2D).
struct GaugeSample
{
    std::vector<double> probes, discharge, force;
};

template <class Real, int Dim> struct SectionView
{
    Vec<Real, Dim> centre, normal, u, v;
    Real half_thickness, inv_thickness;
    int vertex_count;
    Real vx[max_section_vertices], vy[max_section_vertices];

    static SectionView make(const SectionSpec& s)
    {
        SectionView r{};
        for (int d = 0; d < Dim; ++d)
        {
            r.centre[d] = Real(s.centre[d]);
            r.normal[d] = Real(s.normal[d]);
            r.u[d] = Real(s.u[d]);
            r.v[d] = Real(s.v[d]);
        }
        r.half_thickness = Real(0.5 * s.thickness);
        r.inv_thickness = Real(1.0 / s.thickness);
        r.vertex_count = s.vertex_count;
        for (int k = 0; k < s.vertex_count; ++k)
        {
            r.vx[k] = Real(s.vertices[k][0]);
            r.vy[k] = Real(s.vertices[k][1]);
        }
        return r;
    }

    /// Inside the slab and, projected onto the plane, inside the polygon (2D: between the segment's ends).
    SPHCORE_INLINE bool contains(const Vec<Real, Dim>& x) const
    {
        const Vec<Real, Dim> r = x - centre;
        if (fabs(dot(r, normal)) >= half_thickness)
            return false;
        const Real a = dot(r, u);
        if (Dim == 2)
            return a >= vx[0] && a < vx[1];
        const Real b = dot(r, v);
        bool inside = false; // even-odd rule
        for (int i = 0, j = vertex_count - 1; i < vertex_count; j = i++)
            if ((vy[i] > b) != (vy[j] > b) && a < (vx[j] - vx[i]) * (b - vy[i]) / (vy[j] - vy[i]) + vx[i])
                inside = !inside;
        return inside;
    }
};

/// Shepard sums at each probe: out[k * (Dim + 2) + ...] = velocity, pressure, fill fraction (velocity and
/// pressure 0 where no fluid particle is within 2h: the fill fraction 0 says so, and the host makes them NaN).
template <class Backend, class Real, int Dim>
void sample_probes(const ParticleView<Real, Dim>& p, const GridView<Real, Dim>& grid, const WendlandC2<Real, Dim>& w,
                   Real mass, const TaitEos<Real>& eos, const Vec<Real, Dim>* probes, Index n, double* out)
{
    parallel_for(
        Backend{}, n, SPHCORE_LAMBDA(Index k) {
            double s0 = 0, sp = 0, sv[Dim];
            for (int d = 0; d < Dim; ++d)
                sv[d] = 0;
            // fluid and halo copies: a domain reads a probe in its slab as the undivided run does
            grid.for_each_fluid_neighbour(probes[k], [&](Index b, const Vec<Real, Dim>&, Real r2) {
                const double vw = double(mass / p.rho[b]) * double(w.W(sqrt(r2)));
                s0 += vw;
                sp += vw * double(eos.pressure(p.rho[b]));
                for (int d = 0; d < Dim; ++d)
                    sv[d] += vw * double(p.vel[b][d]);
            });
            double* o = out + k * (Dim + 2);
            for (int d = 0; d < Dim; ++d)
                o[d] = s0 > 0 ? sv[d] / s0 : 0.0;
            o[Dim] = s0 > 0 ? sp / s0 : 0.0;
            o[Dim + 1] = s0;
        });
}

/// Q through one section.
template <class Backend, class Real, int Dim>
double sample_section(const ParticleView<Real, Dim>& p, const SectionView<Real, Dim>& s, Real mass)
{
    const double flux = reduce(
        Backend{}, p.n, 0.0, SumOp<double>{}, SPHCORE_LAMBDA(Index b)->double {
            if (p.kind[b] != Kind::Fluid || !s.contains(p.pos[b]))
                return 0.0;
            return double(mass / p.rho[b]) * double(dot(p.vel[b], s.normal));
        });
    return flux * double(s.inv_thickness);
}

/// The fluid's force on the wall particles in the box [lo, hi]: minus their Lennard-Jones pushes on the fluid.
/// Only the wall particles in the box search their neighbours, so a patch costs in proportion to its size.
template <class Backend, class Real, int Dim>
Vec<double, Dim> sample_patch(const ParticleView<Real, Dim>& p, const GridView<Real, Dim>& grid,
                              const LennardJonesWall<Real>& lj, Real mass, const Vec<Real, Dim>& lo,
                              const Vec<Real, Dim>& hi)
{
    using Force = Vec<double, Dim>;
    return reduce(
        Backend{}, p.n, Force::zero(), SumOp<Force>{}, SPHCORE_LAMBDA(Index b)->Force {
            Force f = Force::zero();
            if (p.kind[b] != Kind::Wall)
                return f;
            for (int d = 0; d < Dim; ++d)
                if (p.pos[b][d] < lo[d] || p.pos[b][d] > hi[d])
                    return f;
            // r = x_b - x_a: the push on fluid a is mass factor (x_a - x_b), so its reaction on b is mass factor r.
            grid.for_each_fluid_neighbour(p.pos[b], [&](Index a, const Vec<Real, Dim>& r, Real r2) {
                if (p.kind[a] != Kind::Fluid)
                    return; // a domain's own fluid only: the patch's force is the sum over domains
                const double factor = double(mass) * double(lj.factor(r2));
                for (int d = 0; d < Dim; ++d)
                    f[d] += factor * double(r[d]);
            });
            return f;
        });
}
} // namespace sphcore

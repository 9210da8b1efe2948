// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file derivative_pass.hpp
/// \brief The fused neighbour search + derivative evaluation (METHOD.md eqs. 1-3, 6). For each fluid
/// particle it visits the 3^d neighbouring cells once and accumulates dv/dt and drho/dt together;
/// no pair list is stored. Wall particles only push fluid away (Lennard-Jones) and are not in the SPH sums.

#include "effects.hpp"
#include "grid.hpp"
#include "particle_store.hpp"
#include "physics_params.hpp"

#include <cstdint>
#include <type_traits>

namespace sphcore
{
/// Outputs of a derivative pass, and the per-particle alpha of the vorticity-dependent viscosity
/// (read from alpha_in, written for the next pass to alpha_out; null when the set lacks it).
template <class Real, int Dim> struct Derivatives
{
    Vec<Real, Dim>* acc; ///< dv/dt
    Real* drho;          ///< drho/dt
    const Real* alpha_in = nullptr;
    Real* alpha_out = nullptr;
    const std::uint8_t* wall_band = nullptr; ///< delta-SPH skips pairs with a particle in the wall band
};

/// 2D: the z component of a x b; 3D: the full cross product. Used for the SPH curl of the velocity.
template <class Real> SPHCORE_INLINE Real cross(const Vec<Real, 2>& a, const Vec<Real, 2>& b)
{
    return a[0] * b[1] - a[1] * b[0];
}
template <class Real> SPHCORE_INLINE Vec<Real, 3> cross(const Vec<Real, 3>& a, const Vec<Real, 3>& b)
{
    return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
template <class Real> SPHCORE_INLINE Real magnitude(Real w) { return fabs(w); }
template <class Real> SPHCORE_INLINE Real magnitude(const Vec<Real, 3>& w) { return sqrt(norm2(w)); }

template <class Real, int Dim, class Effects> struct DerivativePass
{
    using Kernel = typename Effects::template Kernel<Real, Dim>;
    using Visc = typename Effects::Viscosity;
    using WallModel = typename Effects::Wall;
    using Diffusion = typename Effects::Diffusion;
    using Curl = std::conditional_t<Dim == 2, Real, Vec<Real, 3>>;

    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    PhysicsParams<Real, Dim> prm;
    Kernel kernel;
    Derivatives<Real, Dim> out;

    SPHCORE_HD void operator()(Index a) const
    {
        if (p.kind[a] != Kind::Fluid)
        {
            out.acc[a] = Vec<Real, Dim>::zero();
            out.drho[a] = Real(0);
            if constexpr (Visc::vorticity_alpha)
                out.alpha_out[a] = prm.vorticity.alpha0;
            return;
        }
        const Vec<Real, Dim> xa = p.pos[a];
        const Vec<Real, Dim> va = p.vel[a];
        const Real rho_a = p.rho[a];
        const Real p_a = prm.eos.pressure(rho_a);
        const Real c_a = prm.eos.sound_speed(rho_a);
        const Real pa_term = p_a / (rho_a * rho_a);
        const Real m = prm.mass;
        const Real rho0 = prm.eos.rho0;

        Vec<Real, Dim> acc = Vec<Real, Dim>::zero();
        Real drho = Real(0);
        Real diffusion = Real(0);
        // delta-SPH leaves the wall band alone (physics/wall_band.hpp): pairs with a particle in it diffuse nothing.
        const bool diffuse_a = out.wall_band == nullptr || out.wall_band[a] == 0;
        Vec<Real, Dim> wall_normal = Vec<Real, Dim>::zero(); // sum of LJ pushes: the local wall normal
        Curl curl{};
        Real alpha_a = prm.viscosity.alpha;
        if constexpr (Visc::vorticity_alpha)
            alpha_a = out.alpha_in[a];

        grid.for_each_neighbour(xa, [&](Index b, const Vec<Real, Dim>& r_ab, Real r2) {
            if (b == a)
                return;
            const bool fluid_b = p.kind[b] != Kind::Wall; // fluid or a halo copy of another domain's fluid
            if (fluid_b || Visc::laminar)
            {
                const Real r = sqrt(r2);
                const Vec<Real, Dim> grad = r_ab * kernel.grad_factor(r);
                const Vec<Real, Dim> v_ab = va - p.vel[b];
                // Walls enter only the laminar viscous sum, with the reference density.
                const Real rho_b = fluid_b ? p.rho[b] : rho0;
                if constexpr (Visc::laminar)
                    acc += v_ab * prm.laminar.factor(m, rho_a, rho_b, dot(r_ab, grad), r2);
                if (fluid_b)
                {
                    drho += m * dot(v_ab, grad);
                    const Real pb_term = prm.eos.pressure(rho_b) / (rho_b * rho_b);
                    Real pi = Real(0);
                    if constexpr (Visc::artificial)
                    {
                        ArtificialViscosity<Real> visc = prm.viscosity;
                        if constexpr (Visc::vorticity_alpha)
                            visc.alpha = Real(0.5) * (alpha_a + out.alpha_in[b]);
                        pi = visc.pi_ab(dot(v_ab, r_ab), r2, Real(0.5) * (c_a + prm.eos.sound_speed(rho_b)),
                                        Real(0.5) * (rho_a + rho_b));
                    }
                    acc -= grad * (m * (pa_term + pb_term + pi));
                    if constexpr (Diffusion::delta)
                    {
                        if (diffuse_a && (out.wall_band == nullptr || out.wall_band[b] == 0))
                        {
                            // (rho_a - rho_b) less its hydrostatic part rho0 g . r_ab / c0^2 (linearised Tait).
                            const Real drho_dyn = rho_a - rho_b - prm.hydrostatic_coef * dot(prm.gravity, r_ab);
                            diffusion += (m / rho_b) * drho_dyn * dot(r_ab, grad) / (r2 + prm.viscosity.eta2);
                        }
                    }
                    if constexpr (Visc::vorticity_alpha)
                        curl += cross(grad, v_ab) * (m / rho_b);
                }
            }
            if (!fluid_b)
            {
                const Real f = prm.wall.factor(r2);
                acc += r_ab * f;
                if constexpr (WallModel::friction)
                    if (f != Real(0))
                        wall_normal += r_ab * (Real(1) / sqrt(r2));
            }
        });
        if constexpr (WallModel::friction)
        {
            // Once per fluid particle within r0 of the wall: -C_rough |v_t| v_t / r0, v_t tangential to the
            // local wall normal (the mean direction of the wall particles' pushes).
            const Real n2 = norm2(wall_normal);
            if (n2 > Real(0))
            {
                const Vec<Real, Dim> n = wall_normal * (Real(1) / sqrt(n2));
                const Vec<Real, Dim> vt = va - n * dot(va, n);
                acc -= vt * (prm.c_rough * sqrt(norm2(vt)) / prm.wall.r0);
            }
        }
        if constexpr (Diffusion::delta)
            drho += prm.delta_coef * diffusion;
        if constexpr (Visc::vorticity_alpha)
            out.alpha_out[a] = prm.vorticity.alpha(magnitude(curl));
        out.acc[a] = acc + prm.gravity;
        out.drho[a] = drho;
    }
};

/// Launches the fused pass over all particles on the backend.
template <class Backend, class Real, int Dim, class Effects>
void run_derivative_pass(const ParticleView<Real, Dim>& p, const GridView<Real, Dim>& grid,
                         const PhysicsParams<Real, Dim>& prm, const Derivatives<Real, Dim>& out)
{
    DerivativePass<Real, Dim, Effects> pass{p, grid, prm,
                                            Effects::template Kernel<Real, Dim>::make(prm.h), out};
    parallel_for(Backend{}, p.n, pass);
}

/// Type of a compiled pass, as stored in the effect-set registry.
template <class Real, int Dim>
using DerivativePassFn = void (*)(const ParticleView<Real, Dim>&, const GridView<Real, Dim>&,
                                  const PhysicsParams<Real, Dim>&, const Derivatives<Real, Dim>&);
} // namespace sphcore

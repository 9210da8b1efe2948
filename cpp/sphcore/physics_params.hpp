// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file physics_params.hpp
/// \brief Run parameters as the solver receives them (plain doubles, set from Python) and the same
/// parameters converted to the run's precision for the kernels.

#include "backend.hpp"
#include "outlets.hpp"
#include "physics/artificial_viscosity.hpp"
#include "physics/laminar_viscosity.hpp"
#include "physics/tait_eos.hpp"
#include "physics/vorticity_alpha.hpp"
#include "physics/wall_lennard_jones.hpp"
#include "sphcore/effect_vocabulary.hpp"
#include "vec.hpp"

#include <string>

namespace sphcore {
/// The statistical density filter run after each step (METHOD.md "Density filter").
enum class DensityFilter : int
{
    none = 0,
    global = 1,      ///< every fluid density to mean +- 2 std (the paper's)
    hydrostatic = 2, ///< the deviations from the hydrostatic density under a still-water level
};
inline const char* name_of(DensityFilter f)
{
    static const char* names[] = {"none", "global", "hydrostatic"};
    return names[static_cast<int>(f)];
}

/// The particle shifting run after each step (physics/particle_shifting.hpp).
enum class Shifting : int
{
    none = 0,
    fickian = 1, ///< dr = -D grad C, along the free surface and the walls near them (Lind et al. 2012)
};
inline const char* name_of(Shifting s)
{
    static const char* names[] = {"none", "fickian"};
    return names[static_cast<int>(s)];
}

/// Everything a solver needs, in SI units, with C++ the only home of its defaults (the bindings export the
/// class, Python sets what a scene decides). Validated by the Python layer and again where the solver uses it.
struct SolverConfig : EffectParameters // the effect choices' parameters (effects.json): alpha_max, nu, c_rough, ...
{
    int dim = 2;
    std::string precision = "double"; ///< "float" or "double"
    BackendId backend = BackendId::omp;
    Kernel kernel = default_kernel; ///< the effect set: one choice per axis (effects.json)
    Viscosity viscosity = default_viscosity;
    Wall wall = default_wall;
    Diffusion diffusion = default_diffusion;

    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    bool periodic[3] = {false, false, false};

    double dx = 0.01;        ///< initial particle spacing
    double h = 0.013;        ///< smoothing length
    double rho0 = 1000;      ///< reference density
    double c0 = 10;          ///< reference sound speed
    double fluid_mass = 0.1; ///< mass of every fluid particle
    double gravity[3] = {0, 0, 0};

    double alpha = 0.01, beta = 0.0, eta2_over_h2 = 0.01; ///< artificial viscosity
    double lj_d0 = 1, lj_r0 = 0.005;                      ///< Lennard-Jones wall
    double wall_spacing = 0;                              ///< wall particle spacing (0: dx), for the monitors
    int lj_p1 = 4, lj_p2 = 2;

    DensityFilter density_filter = DensityFilter::none;
    int device = -1;                ///< CUDA: the GPU this solver runs on (-1: the current one)
    double wall_band_over_dx = 2.0; ///< fluid within this many dx of a wall particle is in the band
    bool wall_band = true;   ///< the hydrostatic filter and delta-SPH leave fluid with a wall in its support alone
    double filter_level = 0; ///< still-water level for the hydrostatic filter (m)

    Shifting shifting = Shifting::none;     ///< particle shifting after each step (physics/particle_shifting.hpp)
    double shift_coef = 2.0;                ///< A of the shift's D = A h max(|u|, floor c0) dt (Skillen et al. 2013)
    double shift_speed_floor_over_c0 = 0.0; ///< the floor of the speed in D, over c0 (0: Skillen's D = A h |u| dt)
    double shift_surface_band = 0.5;        ///< div r below dim - this: near the free surface (shift along it only)
    double shift_max_over_dx = 0.1;         ///< the largest shift of one step, over dx

    double dt_acoustic_coef = 0.4; ///< dt <= coef h / (c0 (1 + 0.6 alpha) + |v|max)
    double dt_force_coef = 0.25;   ///< dt <= coef sqrt(h / |a|max)
    double dt_fixed = 0;           ///< > 0: use this dt, ignoring the criteria
    double dt_max = 1e30;          ///< never exceed this
    double dt_force_length = 0;    ///< the length L of the force criterion dt = C sqrt(L / |a|) (default: h)
    double dt_floor = 0;           ///< a variable dt below this stops the run (the onset of a blow-up)

    int outlet_count = 0; ///< outlet planes (outlets.hpp), at most max_outlets
    double outlet_point[max_outlets][3] = {}, outlet_normal[max_outlets][3] = {}; ///< a point and outward normal

    bool deterministic = false; ///< order each cell by id (parity and restart tests)
    int cells_per_support = 2;  ///< grid cells of side 2h (1), h (2, fewer distance checks) or 2h/3 (3)
    bool clip_rows = true;      ///< skip the rows of cells beyond the support (the same neighbours; off: timings)
    double density_band = 0.5;  ///< a fluid density outside rho0 (1 +- band) stops the run as diverged

    EffectKey effects() const { return {kernel, viscosity, wall, diffusion}; }
};

/// The acoustic time step dt = C_a h / (c0 (1 + 0.6 alpha) + v_max), alpha the largest any particle can have
/// (alpha_max where alpha follows the vorticity): the one home of the formula (the Python estimate calls it).
inline double acoustic_dt(const SolverConfig& c, double v_max)
{
    const double alpha =
        c.viscosity == Viscosity::vorticity ? (c.alpha > c.alpha_max ? c.alpha : c.alpha_max) : c.alpha;
    return c.dt_acoustic_coef * c.h / (c.c0 * (1 + 0.6 * alpha) + v_max);
}

/// The parameters the pair loop reads, in the run's precision.
template <class Real, int Dim> struct PhysicsParams
{
    Real h, support, mass;
    TaitEos<Real> eos;
    ArtificialViscosity<Real> viscosity;
    LennardJonesWall<Real> wall;
    LaminarViscosity<Real> laminar;
    VorticityAlpha<Real> vorticity;
    Real c_rough;
    Real delta_coef;       ///< 2 delta h c0
    Real hydrostatic_coef; ///< rho0 / c0^2, times g . r_ab: the hydrostatic density difference
    Vec<Real, Dim> gravity;
    EffectParameters effect; ///< the effect choices' parameters as given (a new term converts what it reads)

    static PhysicsParams make(const SolverConfig& c)
    {
        PhysicsParams p{};
        p.effect = c;
        p.h = Real(c.h);
        p.support = Real(2 * c.h);
        p.mass = Real(c.fluid_mass);
        p.eos = TaitEos<Real>::make(Real(c.rho0), Real(c.c0));
        p.viscosity = {Real(c.alpha), Real(c.beta), Real(c.h), Real(c.eta2_over_h2 * c.h * c.h)};
        p.wall = {Real(c.lj_d0), Real(c.lj_r0), Real(c.lj_r0 * c.lj_r0), c.lj_p1, c.lj_p2};
        p.laminar = {Real(c.nu), Real(c.eta2_over_h2 * c.h * c.h)};
        p.vorticity = {Real(c.alpha), Real(c.alpha_max),
                       Real(2.0 * (Dim + 2) * c.c_vorticity * c.c_vorticity * c.h / c.c0)};
        p.c_rough = Real(c.c_rough);
        p.delta_coef = Real(2.0 * c.delta * c.h * c.c0);
        p.hydrostatic_coef = Real(c.rho0 / (c.c0 * c.c0));
        for (int d = 0; d < Dim; ++d)
            p.gravity[d] = Real(c.gravity[d]);
        return p;
    }
};
} // namespace sphcore

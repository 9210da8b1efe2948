// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file effects.hpp
/// \brief Compiled effect sets. A scene names one choice per axis of cpp/sphcore/effects.json (kernel,
/// viscosity, wall, diffusion); the pair loop is a template specialised on an EffectSet of the choices' tag
/// types below. Each tag names its term (physics/pair_terms.hpp: what it adds to the fused loop) and the traits
/// the step reads (what the solver must hold or do for it), so what a set does not contain is not in the loop,
/// and no step compares a string. CMake's SPHCORE_EFFECT_SETS lists the compiled sets.
///
/// A new choice: its term in a header of physics/, its tag here, its entry in effects.json (docs in
/// ARCHITECTURE.md, "A new effect").

#include "kernels.hpp"
#include "physics/delta_diffusion.hpp"
#include "physics/laminar_viscosity.hpp"
#include "physics/pair_terms.hpp"
#include "physics/vorticity_alpha.hpp"
#include "physics/wall_friction.hpp"

namespace sphcore
{
// ---- kernel ---------------------------------------------------------------------------------------------------
struct KernelWendland
{
    template <class Real, int Dim> using type = WendlandC2<Real, Dim>;
};
struct KernelCubic
{
    template <class Real, int Dim> using type = CubicSpline<Real, Dim>;
};

// ---- viscosity -------------------------------------------------------------------------------------------------
/// Monaghan artificial viscosity with one alpha.
struct ViscosityArtificial
{
    static constexpr bool artificial = true, vorticity_alpha = false, laminar = false;
    template <class Real, int Dim> using Term = NoTerm<Real, Dim>;
};
/// Monaghan artificial viscosity with a per-particle, vorticity-dependent alpha (the field alpha).
struct ViscosityVorticity
{
    static constexpr bool artificial = true, vorticity_alpha = true, laminar = false;
    template <class Real, int Dim> using Term = VorticityTerm<Real, Dim>;
};
/// Morris et al. (1997) laminar viscosity, walls in the viscous sum (no artificial viscosity).
struct ViscosityLaminar
{
    static constexpr bool artificial = false, vorticity_alpha = false, laminar = true;
    template <class Real, int Dim> using Term = LaminarTerm<Real, Dim>;
};

// ---- wall ------------------------------------------------------------------------------------------------------
/// Lennard-Jones wall repulsion.
struct WallLennardJones
{
    static constexpr bool friction = false;
    template <class Real, int Dim> using Term = NoTerm<Real, Dim>;
};
/// Lennard-Jones wall repulsion with the C_rough friction term of METHOD.md eq. 6.
struct WallLennardJonesFriction
{
    static constexpr bool friction = true;
    template <class Real, int Dim> using Term = FrictionTerm<Real, Dim>;
};

// ---- diffusion -------------------------------------------------------------------------------------------------
/// No density diffusion.
struct DiffusionNone
{
    static constexpr bool delta = false;
    template <class Real, int Dim> using Term = NoTerm<Real, Dim>;
};
/// delta-SPH density diffusion, hydrostatic part removed; reads the wall band.
struct DiffusionDelta
{
    static constexpr bool delta = true;
    template <class Real, int Dim> using Term = DeltaTerm<Real, Dim>;
};

template <class KernelTag, class ViscosityTag, class WallTag, class DiffusionTag = DiffusionNone> struct EffectSet
{
    template <class Real, int Dim> using Kernel = typename KernelTag::template type<Real, Dim>;
    using Viscosity = ViscosityTag;
    using Wall = WallTag;
    using Diffusion = DiffusionTag;
};

/// What the step must hold or do for an effect set (read from its registry entry, effect_registry.hpp).
struct EffectTraits
{
    bool vorticity_alpha = false; ///< keeps the field alpha (two buffers), read and written by every pass
    bool laminar = false;         ///< walls are in the viscous sum
    bool friction = false;
    bool delta = false;           ///< reads the wall band

    template <class E> static constexpr EffectTraits of()
    {
        return {E::Viscosity::vorticity_alpha, E::Viscosity::laminar, E::Wall::friction, E::Diffusion::delta};
    }
};
} // namespace sphcore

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
/// A new choice: its tag and term in a header of physics/ and its entry in effects.json (ARCHITECTURE.md, "A new
/// effect"). A tag of the viscosity axis says artificial, vorticity_alpha and laminar; of the wall axis,
/// friction; of the diffusion axis, delta; each names its Term.

#include "physics/pair_terms.hpp"
#include "sphcore/effect_terms.hpp" // the headers effects.json names: the tags and terms of the choices

namespace sphcore {
// The choices that add no term (the core of the loop) have their tags here; every other choice's tag is in the
// header effects.json names for it (kernels.hpp, physics/*.hpp), beside its term.

/// Monaghan artificial viscosity with one alpha.
struct ViscosityArtificial
{
    static constexpr bool artificial = true, vorticity_alpha = false, laminar = false;
    template <class Real, int Dim> using Term = NoTerm<Real, Dim>;
};
/// Lennard-Jones wall repulsion.
struct WallLennardJones
{
    static constexpr bool friction = false;
    template <class Real, int Dim> using Term = NoTerm<Real, Dim>;
};
/// No density diffusion.
struct DiffusionNone
{
    static constexpr bool delta = false;
    template <class Real, int Dim> using Term = NoTerm<Real, Dim>;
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
    bool delta = false; ///< reads the wall band

    template <class E> static constexpr EffectTraits of()
    {
        return {E::Viscosity::vorticity_alpha, E::Viscosity::laminar, E::Wall::friction, E::Diffusion::delta};
    }
};
} // namespace sphcore

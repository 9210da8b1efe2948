// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file pair_terms.hpp
/// \brief The shape every optional term of the fused pair loop has (derivative_pass.hpp calls them), and what it
/// is given. A term keeps its own per-particle State; the loop calls, for each fluid particle a:
///   begin(a)                             -> State
///   before_momentum(State, sums, pair, a)   every SPH pair (fluid and halo neighbours, and wall neighbours for
///                                           a term that puts walls in the SPH sums), before the pressure force
///   pair_alpha(State, b, alpha)             the artificial viscosity's alpha for the pair (the viscosity term)
///   after_momentum(State, sums, pair, a)    every fluid or halo neighbour, after the pressure force
///   wall_pair(State, sums, wall, a)         every wall neighbour, after its Lennard-Jones push
///   finish(State, sums, a)                  once, before gravity is added
/// and not_fluid(a) for the particles the loop skips. A term is made from the run's parameters and the pass's
/// outputs (make). NoTerm is the term of a choice that adds nothing; a term derives from it and overrides what
/// it uses. A new term: a header in physics/ with its tag (effects.hpp's shape), its State and hooks.

#include "../config.hpp"
#include "../vec.hpp"

#include <cstdint>

namespace sphcore {
/// The fluid particle a whose derivatives the loop sums.
template <class Real, int Dim> struct PairA
{
    Index a;
    Vec<Real, Dim> x, v;
    Real rho, pressure_term, sound_speed; ///< pressure_term = p_a / rho_a^2
};

/// One neighbour b in the SPH sums (fluid, halo, or a wall for a term with walls_in_sph_sums).
template <class Real, int Dim> struct SphPair
{
    Index b;
    bool fluid_b;        ///< fluid or halo (false: a wall particle)
    Vec<Real, Dim> r_ab; ///< x_a - x_b
    Real r2, r;
    Vec<Real, Dim> grad; ///< grad_a W_ab
    Vec<Real, Dim> v_ab; ///< v_a - v_b
    Real rho_b;          ///< walls: rho0
};

/// One wall neighbour and its Lennard-Jones push factor f (the push is f r_ab).
template <class Real, int Dim> struct WallPair
{
    Index b;
    Vec<Real, Dim> r_ab;
    Real r2, f;
};

/// What the loop accumulates for particle a.
template <class Real, int Dim> struct PairSums
{
    Vec<Real, Dim> acc; ///< dv/dt less gravity
    Real drho;
};

/// Outputs of a derivative pass, and the per-particle inputs and outputs of the terms that keep a field (the
/// vorticity viscosity's alpha: read from alpha_in, the next value written to alpha_out; null without it).
template <class Real, int Dim> struct Derivatives
{
    Vec<Real, Dim>* acc; ///< dv/dt
    Real* drho;          ///< drho/dt
    const Real* alpha_in = nullptr;
    Real* alpha_out = nullptr;
    const std::uint8_t* wall_band = nullptr; ///< delta-SPH skips pairs with a particle in the wall band
};

/// The term of a choice that adds nothing to the loop; the base of the others.
template <class Real, int Dim> struct NoTerm
{
    struct State
    {};
    static constexpr bool walls_in_sph_sums = false;
    template <class Params> static NoTerm make(const Params&, const Derivatives<Real, Dim>&) { return {}; }
    SPHCORE_INLINE State begin(const PairA<Real, Dim>&) const { return {}; }
    template <class S>
    SPHCORE_INLINE void before_momentum(S&, PairSums<Real, Dim>&, const SphPair<Real, Dim>&,
                                        const PairA<Real, Dim>&) const
    {}
    template <class S> SPHCORE_INLINE Real pair_alpha(const S&, Index, Real alpha) const { return alpha; }
    template <class S>
    SPHCORE_INLINE void after_momentum(S&, PairSums<Real, Dim>&, const SphPair<Real, Dim>&,
                                       const PairA<Real, Dim>&) const
    {}
    template <class S>
    SPHCORE_INLINE void wall_pair(S&, PairSums<Real, Dim>&, const WallPair<Real, Dim>&, const PairA<Real, Dim>&) const
    {}
    template <class S> SPHCORE_INLINE void finish(S&, PairSums<Real, Dim>&, const PairA<Real, Dim>&) const {}
    SPHCORE_INLINE void not_fluid(Index) const {}
};
} // namespace sphcore

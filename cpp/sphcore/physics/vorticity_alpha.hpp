// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file vorticity_alpha.hpp
/// \brief Vorticity-dependent artificial viscosity coefficient alpha_vor (METHOD.md item 4).
///
/// The law of López, Marivela & Garrote (2010, J. Hydraulic Research 48 extra issue, 142-158) could not be
/// found in the material available to us, so sphcore uses its own law, documented in docs/physics.md:
/// the artificial viscosity is read as an eddy viscosity of the Smagorinsky kind built on the vorticity,
///   nu_art(alpha) = alpha h c0 / (2 (d + 2))          (Monaghan's equivalent viscosity, d = dimension)
///   nu_art(alpha_a) = nu_art(alpha0) + (C_vor h)^2 |omega_a|
///   => alpha_a = min(alpha_max, alpha0 + 2 (d + 2) C_vor^2 h |omega_a| / c0),
/// so alpha equals the base alpha0 in irrotational flow and grows with the local vorticity in rollers and
/// jumps. |omega_a| is the SPH curl of the velocity, computed in the same fused pass and used by the next
/// pass (one stage later), so no extra neighbour sweep is spent on it.

#include "../fields.hpp"
#include "../vec.hpp"
#include "pair_terms.hpp"

#include <type_traits>

namespace sphcore {
/// The per-particle field the vorticity viscosity keeps (the store holds it, the exchange carries it, a
/// checkpoint writes it).
inline const FieldInfo alpha_field = {"alpha",
                                      FieldShape::Scalar,
                                      true,
                                      true,
                                      true,
                                      "",
                                      "artificial viscosity coefficient of the vorticity-dependent viscosity"};

/// 2D: the z component of a x b; 3D: the full cross product. Used for the SPH curl of the velocity.
template <class Real> SPHCORE_INLINE Real cross(const Vec<Real, 2>& a, const Vec<Real, 2>& b)
{
    return a[0] * b[1] - a[1] * b[0];
}
template <class Real> SPHCORE_INLINE Vec<Real, 3> cross(const Vec<Real, 3>& a, const Vec<Real, 3>& b)
{
    return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
template <class Real> SPHCORE_INLINE Real magnitude(Real w)
{
    return fabs(w);
}
template <class Real> SPHCORE_INLINE Real magnitude(const Vec<Real, 3>& w)
{
    return sqrt(norm2(w));
}

template <class Real> struct VorticityAlpha
{
    Real alpha0, alpha_max, coef; ///< coef = 2 (d + 2) C_vor^2 h / c0

    SPHCORE_INLINE Real alpha(Real vorticity_magnitude) const
    {
        const Real a = alpha0 + coef * vorticity_magnitude;
        return a < alpha_max ? a : alpha_max;
    }
};

/// The vorticity viscosity in the fused loop: the pair's alpha is the mean of the two particles' (read from the
/// field), the SPH curl of the velocity is summed over fluid neighbours, and its magnitude sets the next alpha.
template <class Real, int Dim> struct VorticityTerm : NoTerm<Real, Dim>
{
    using Curl = std::conditional_t<Dim == 2, Real, Vec<Real, 3>>;
    struct State
    {
        Curl curl;
        Real alpha_a;
    };
    VorticityAlpha<Real> law;
    Real mass;
    const Real* alpha_in;
    Real* alpha_out;

    template <class Params> static VorticityTerm make(const Params& prm, const Derivatives<Real, Dim>& out)
    {
        VorticityTerm t;
        t.law = prm.vorticity;
        t.mass = prm.mass;
        t.alpha_in = out.alpha_in;
        t.alpha_out = out.alpha_out;
        return t;
    }
    SPHCORE_INLINE State begin(const PairA<Real, Dim>& a) const { return {Curl{}, alpha_in[a.a]}; }
    SPHCORE_INLINE Real pair_alpha(const State& s, Index b, Real) const
    {
        return Real(0.5) * (s.alpha_a + alpha_in[b]);
    }
    SPHCORE_INLINE void after_momentum(State& s, PairSums<Real, Dim>&, const SphPair<Real, Dim>& pair,
                                       const PairA<Real, Dim>&) const
    {
        s.curl += cross(pair.grad, pair.v_ab) * (mass / pair.rho_b);
    }
    SPHCORE_INLINE void finish(State& s, PairSums<Real, Dim>&, const PairA<Real, Dim>& a) const
    {
        alpha_out[a.a] = law.alpha(magnitude(s.curl));
    }
    SPHCORE_INLINE void not_fluid(Index a) const { alpha_out[a] = law.alpha0; }
};

/// The viscosity axis's choice `vorticity` (effects.json).
struct ViscosityVorticity
{
    static constexpr bool artificial = true, vorticity_alpha = true, laminar = false;
    template <class Real, int Dim> using Term = VorticityTerm<Real, Dim>;
};
} // namespace sphcore

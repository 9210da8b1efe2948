// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file wall_friction.hpp
/// \brief The wall friction of METHOD.md eq. 6: once per fluid particle within r0 of a wall, -C_rough |v_t| v_t
/// / r0, v_t its velocity tangential to the local wall normal (the mean direction of the wall particles'
/// Lennard-Jones pushes on it). The choice `lj_friction` of the wall axis.

#include "../vec.hpp"
#include "pair_terms.hpp"

namespace sphcore {
template <class Real, int Dim> struct FrictionTerm : NoTerm<Real, Dim>
{
    struct State
    {
        Vec<Real, Dim> wall_normal; ///< sum of the unit pushes: the local wall normal
    };
    Real c_rough, r0;

    template <class Params> static FrictionTerm make(const Params& prm, const Derivatives<Real, Dim>&)
    {
        FrictionTerm t;
        t.c_rough = prm.c_rough;
        t.r0 = prm.wall.r0;
        return t;
    }
    SPHCORE_INLINE State begin(const PairA<Real, Dim>&) const { return {Vec<Real, Dim>::zero()}; }
    SPHCORE_INLINE void wall_pair(State& s, PairSums<Real, Dim>&, const WallPair<Real, Dim>& w,
                                  const PairA<Real, Dim>&) const
    {
        if (w.f != Real(0))
            s.wall_normal += w.r_ab * (Real(1) / sqrt(w.r2));
    }
    SPHCORE_INLINE void finish(State& s, PairSums<Real, Dim>& sums, const PairA<Real, Dim>& a) const
    {
        const Real n2 = norm2(s.wall_normal);
        if (n2 > Real(0))
        {
            const Vec<Real, Dim> n = s.wall_normal * (Real(1) / sqrt(n2));
            const Vec<Real, Dim> vt = a.v - n * dot(a.v, n);
            sums.acc -= vt * (c_rough * sqrt(norm2(vt)) / r0);
        }
    }
};

/// The wall axis's choice `lj_friction` (effects.json).
struct WallLennardJonesFriction
{
    static constexpr bool friction = true;
    template <class Real, int Dim> using Term = FrictionTerm<Real, Dim>;
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file exchange_kernels.hpp
/// \brief The loop bodies of the domain exchange (domain_exchange.hpp), as named functors: which rows are
/// mobile (fluid and halos), which move to another box or are near one, and the packing of rows into doubles
/// (pos, vel, rho, then every exchanged scalar field of the store) and back.

#include "domain_boxes.hpp"
#include "particle_store.hpp"

#include <cstdint>

namespace sphcore {
/// How many exchanged scalar fields a packed row carries at most.
constexpr int max_packed_scalars = 4;

/// The exchanged scalar fields of a store, as pointers a kernel can hold.
template <class Real> struct PackedScalars
{
    int count = 0;
    Real* field[max_packed_scalars] = {};
};

/// flag[i] = 1 for fluid and halo rows (the mobile ones), 0 for walls.
struct FlagMobile
{
    const Kind* kind;
    Index* flag;
    SPHCORE_INLINE void operator()(Index i) const { flag[i] = kind[i] != Kind::Wall ? 1 : 0; }
};

/// rows[slot[i]] = i for the mobile rows (slot: the exclusive scan of FlagMobile).
struct ScatterMobile
{
    const Kind* kind;
    const Index* slot;
    Index* rows;
    SPHCORE_INLINE void operator()(Index i) const
    {
        if (kind[i] != Kind::Wall)
            rows[slot[i]] = i;
    }
};

/// rows[slot[i]] = i where the scanned flags step (flag was 1), the compaction of a selection.
struct ScatterFlagged
{
    const Index* slot;
    Index n, count;
    Index* rows;
    SPHCORE_INLINE void operator()(Index i) const
    {
        const Index next = i + 1 < n ? slot[i + 1] : count;
        if (next != slot[i])
            rows[slot[i]] = i;
    }
};

/// out[j] = in[rows[j]].
template <class T> struct GatherRows
{
    T* out;
    const T* in;
    const Index* rows;
    SPHCORE_INLINE void operator()(Index j) const { out[j] = in[rows[j]]; }
};

/// rows[j] = mobile[pick[j]] (pick null: mobile[j]): store rows of positions in the mobile order.
struct MobileToStoreRows
{
    const Index* mobile;
    const Index* pick;
    Index* rows;
    SPHCORE_INLINE void operator()(Index j) const { rows[j] = mobile[pick != nullptr ? pick[j] : j]; }
};

/// Row j of `packed`: pos, vel, rho, then the exchanged scalars of store row rows[j], as doubles.
template <class Real, int Dim> struct PackRows
{
    ParticleView<Real, Dim> view;
    PackedScalars<Real> scalars;
    const Index* rows;
    int width;
    double* packed;
    SPHCORE_INLINE void operator()(Index j) const
    {
        const Index i = rows[j];
        double* o = packed + static_cast<std::size_t>(j) * width;
        for (int c = 0; c < Dim; ++c)
        {
            o[c] = static_cast<double>(view.pos[i][c]);
            o[Dim + c] = static_cast<double>(view.vel[i][c]);
        }
        o[2 * Dim] = static_cast<double>(view.rho[i]);
        for (int k = 0; k < scalars.count; ++k)
            o[2 * Dim + 1 + k] = static_cast<double>(scalars.field[k][i]);
    }
};

/// The inverse of PackRows into store rows rows[pick[j]] (rows: the mobile rows).
template <class Real, int Dim> struct UnpackRows
{
    ParticleView<Real, Dim> view;
    PackedScalars<Real> scalars;
    const Index* rows;
    const Index* pick;
    int width;
    const double* packed;
    SPHCORE_INLINE void operator()(Index j) const
    {
        const Index i = rows[pick[j]];
        const double* o = packed + static_cast<std::size_t>(j) * width;
        for (int c = 0; c < Dim; ++c)
        {
            view.pos[i][c] = static_cast<Real>(o[c]);
            view.vel[i][c] = static_cast<Real>(o[Dim + c]);
        }
        view.rho[i] = static_cast<Real>(o[2 * Dim]);
        for (int k = 0; k < scalars.count; ++k)
            scalars.field[k][i] = static_cast<Real>(o[2 * Dim + 1 + k]);
    }
};

/// The scalars of packed rows (from column 2 dim + 1 on) into store rows first + j.
template <class Real> struct UnpackScalarsFrom
{
    PackedScalars<Real> scalars;
    const double* packed;
    int width, first_column;
    Index first;
    SPHCORE_INLINE void operator()(Index j) const
    {
        const double* o = packed + static_cast<std::size_t>(j) * width;
        for (int k = 0; k < scalars.count; ++k)
            scalars.field[k][first + j] = static_cast<Real>(o[first_column + k]);
    }
};

/// Where each row goes: -1 stays (walls, own fluid), -2 goes without being sent (halos), d to domain d.
template <class Real, int Dim> struct MigrantDestination
{
    ParticleView<Real, Dim> view;
    DomainBoxes<Dim> boxes;
    int self;
    Index* dest;
    SPHCORE_INLINE void operator()(Index i) const
    {
        if (view.kind[i] == Kind::Wall)
            dest[i] = -1;
        else if (view.kind[i] == Kind::Halo)
            dest[i] = -2;
        else
        {
            double x[Dim];
            for (int a = 0; a < Dim; ++a)
                x[a] = static_cast<double>(view.pos[i][a]);
            const int o = boxes.owner(x);
            dest[i] = o == self ? -1 : o;
        }
    }
};

/// flag[i] = (dest[i] == value) (equal) or (dest[i] != value) (!equal).
struct FlagDestination
{
    const Index* dest;
    Index value;
    bool equal;
    Index* flag;
    SPHCORE_INLINE void operator()(Index i) const { flag[i] = (dest[i] == value) == equal ? 1 : 0; }
};

/// flag[i] = 1 for the fluid rows within the halo width of box d.
template <class Real, int Dim> struct FlagFluidNear
{
    ParticleView<Real, Dim> view;
    DomainBoxes<Dim> boxes;
    int d;
    Index* flag;
    SPHCORE_INLINE void operator()(Index i) const
    {
        double x[Dim];
        for (int a = 0; a < Dim; ++a)
            x[a] = static_cast<double>(view.pos[i][a]);
        flag[i] = view.kind[i] == Kind::Fluid && boxes.near(d, x) ? 1 : 0;
    }
};

/// flag[i] = 1 for the rows of one kind.
struct FlagKind
{
    const Kind* kind;
    Kind wanted;
    Index* flag;
    SPHCORE_INLINE void operator()(Index i) const { flag[i] = kind[i] == wanted ? 1 : 0; }
};

/// About one in `every` fluid rows, chosen by a hash of the id (splitmix64's finaliser: ids on a lattice map to
/// well-spread values, so no row or column is favoured), the same particles whatever the decomposition.
struct FlagSample
{
    const ParticleId* id;
    const Kind* kind;
    std::uint64_t every;
    Index* flag;
    SPHCORE_INLINE void operator()(Index i) const
    {
        std::uint64_t z = static_cast<std::uint64_t>(id[i]) + 0x9e3779b97f4a7c15ull;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        flag[i] = kind[i] == Kind::Fluid && z % every == 0 ? 1 : 0;
    }
};
} // namespace sphcore

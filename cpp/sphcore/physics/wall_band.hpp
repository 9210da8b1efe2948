// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file wall_band.hpp
/// \brief The wall band: fluid particles with a wall particle inside their kernel support.
/// sphcore's walls are not in the SPH sums, so the first fluid rows hold a density excess that carries the
/// wall's pressure (docs/physics.md "Density treatments"). It is part of the wall model, not noise: the
/// hydrostatic filter and delta-SPH leave the band alone (`wall_band`), else the fluid settles onto the walls.
/// Marked once per step after binning, one byte per particle, only when a density treatment asks for it.

#include "../neighbour_grid.hpp"
#include "../particle_store.hpp"

#include <cstdint>

namespace sphcore {
template <class Real, int Dim> struct WallBandMarker
{
    ParticleView<Real, Dim> p;
    GridView<Real, Dim> grid;
    std::uint8_t* band;
    Real radius2; ///< squared width of the band, measured from the wall particles

    SPHCORE_INLINE void operator()(Index i) const
    {
        bool wall = false;
        if (p.kind[i] != Kind::Wall) // fluid and halo copies alike, so a domain marks its halos as their owner does
            grid.for_each_wall_neighbour(p.pos[i],
                                         [&](Index, const Vec<Real, Dim>&, Real r2) { wall = wall || r2 < radius2; });
        band[i] = wall ? 1 : 0;
    }
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file fields.hpp
/// \brief The per-particle fields, each declared once (after SPlisHSPlasH's field descriptions): its name, its
/// shape, and whether a checkpoint keeps it, the domain exchange carries it and a restart may set it. The store
/// holds the built-in fields; an effect declares the fields it adds (the vorticity viscosity's alpha) and the
/// store holds those generically: the binning permutes them, the exchange packs them, field() copies them out,
/// and the Python layer writes every checkpointed field (Solver.fields()). A new per-particle field of an effect
/// is one FieldInfo in that effect's header, nothing else.

#include <cstdint>
#include <string>
#include <vector>

namespace sphcore {
enum class FieldShape : std::uint8_t
{
    Vector = 0, ///< dim values per particle (doubles outside the solver)
    Scalar = 1, ///< one value per particle (a double outside the solver)
    Id = 2,     ///< uint64
    Kind = 3,   ///< uint8: 0 fluid, 1 wall, 2 halo
};

struct FieldInfo
{
    const char* name;
    FieldShape shape;
    bool stored;       ///< held per particle; false: derived when read (pressure from the density)
    bool checkpointed; ///< a restart needs it: the checkpoint writes it, set_field restores it
    bool exchanged;    ///< migrants and halo copies carry it (the packed rows of the domain exchange)
    const char* unit;
    const char* doc;
    double initial = 0; ///< what a new particle starts at (an effect's field; filled in when a store lists it)
};

/// The fields every solver has, in the order field listings give them.
inline const std::vector<FieldInfo>& builtin_fields()
{
    static const std::vector<FieldInfo> fields = {
        {"pos", FieldShape::Vector, true, true, true, "m", "position"},
        {"vel", FieldShape::Vector, true, true, true, "m/s", "velocity"},
        {"rho", FieldShape::Scalar, true, true, true, "kg/m^3", "density"},
        {"id", FieldShape::Id, true, true, false, "",
         "stable particle identity (the exchange sends it beside the rows)"},
        {"kind", FieldShape::Kind, true, true, false, "", "0 fluid, 1 wall, 2 halo copy of another domain's fluid"},
        {"pressure", FieldShape::Scalar, false, false, false, "Pa", "pressure from the equation of state"},
        {"acc", FieldShape::Vector, true, false, false, "m/s^2", "dv/dt of the last derivative pass"},
        {"drho", FieldShape::Scalar, true, false, false, "kg/m^3/s", "drho/dt of the last derivative pass"},
    };
    return fields;
}
} // namespace sphcore

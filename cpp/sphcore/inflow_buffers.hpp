// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file inflow_buffers.hpp
/// \brief Inlet buffer zones (docs/inflow.md): the fluid in the region of length L downstream of an inlet's plane
/// (over the inlet's extent) moves at the inlet's velocity U, whatever the pressure, so an inlet can face water
/// under pressure (a submerged inlet) without its newest layers being pushed back. Its density still evolves.

#include "config.hpp"
#include "vec.hpp"

namespace sphcore {
constexpr int max_inflow_buffers = 4;

template <class Real, int Dim> struct InflowBuffers
{
    int count = 0;
    Vec<Real, Dim> centre[max_inflow_buffers], normal[max_inflow_buffers], tangent[max_inflow_buffers],
        bitangent[max_inflow_buffers], velocity[max_inflow_buffers];
    Real length[max_inflow_buffers], half_width[max_inflow_buffers], half_height[max_inflow_buffers];
    Real radius[max_inflow_buffers]; ///< > 0: a circle of this radius instead of the rectangle

    /// The index of the buffer holding x, or -1.
    SPHCORE_INLINE int find(const Vec<Real, Dim>& x) const
    {
        for (int k = 0; k < count; ++k)
        {
            const Vec<Real, Dim> r = x - centre[k];
            const Real s = dot(r, normal[k]);
            if (s < Real(0) || s >= length[k])
                continue;
            const Real a = dot(r, tangent[k]);
            if (Dim == 2)
            {
                if (fabs(a) <= half_width[k])
                    return k;
                continue;
            }
            const Real b = dot(r, bitangent[k]);
            if (radius[k] > Real(0) ? a * a + b * b <= radius[k] * radius[k]
                                    : fabs(a) <= half_width[k] && fabs(b) <= half_height[k])
                return k;
        }
        return -1;
    }
};
} // namespace sphcore

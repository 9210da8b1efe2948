// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file diagnostics.hpp
/// \brief What a run watches and what engineers read, on the backend over the binned store: the monitors
/// (monitors.hpp, monitor_kernels.hpp: energies, volume, density range, wall penetration) and the gauges
/// (gauges.hpp: probes, discharge sections, force patches). Only values cross to the host.

#include "gauges.hpp"
#include "monitor_kernels.hpp"
#include "solver_core.hpp"
#include "step_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace sphcore {
template <class Backend, class Real, int Dim> class Diagnostics
{
  public:
    using Core = SolverCore<Backend, Real, Dim>;
    using VecT = Vec<Real, Dim>;

    Diagnostics(Core& core, StepPipeline<Backend, Real, Dim>& pipeline) : m_core(core), m_pipeline(pipeline) {}

    void set_wall_normals(ParticleId first_id, Index n, const double* normals)
    {
        std::vector<VecT> tmp(static_cast<std::size_t>(n));
        for (Index i = 0; i < n; ++i)
            for (int d = 0; d < Dim; ++d)
                tmp[i][d] = Real(normals[i * Dim + d]);
        m_wall_normals.resize(static_cast<std::size_t>(n));
        m_wall_normals.copy_from_host(tmp.data(), tmp.size());
        m_wall_id_base = first_id;
        m_wall_count = n;
    }

    MonitorSample monitor()
    {
        const auto range = profile_range(Backend{}, "monitors");
        if (!m_pipeline.ensure_binned())
            return MonitorSample{};
        Core& c = m_core;
        const ParticleView<Real, Dim> p = c.store.view();
        const double mass = double(c.params.mass);
        const ParticleSums sums = reduce(Backend{}, p.n, ParticleSums{}, CombineOp<ParticleSums>{},
                                         ParticleSumsOf<Real, Dim>{p, mass, c.params.eos, c.params.gravity});
        // Walls matter within r0 (the potential) and about dx (a particle through a wall): one ring of cells, of
        // side >= h, is enough, a fifth of the cells of the full support in 3D.
        GridView<Real, Dim> grid = m_pipeline.grid_view();
        Real side = Real(1) / grid.geometry.inv_cell[0];
        for (int d = 1; d < Dim; ++d)
            side = std::min(side, Real(1) / grid.geometry.inv_cell[d]);
        if (Real(c.config.lj_r0) <= side)
        {
            grid = grid.with_support(side);
            grid.reach = 1;
        }
        // A particle through a wall of spacing s has a wall particle within s/2 across in 2D, s/sqrt(2) in 3D,
        // and the wall particles within 1.5 s across centre on it within 0.2 s (WallSumsOf::enclosed).
        const double spacing = c.config.wall_spacing > 0 ? c.config.wall_spacing : c.config.dx;
        const WallSums walls = reduce(Backend{}, p.n, WallSums{}, CombineOp<WallSums>{},
                                      WallSumsOf<Real, Dim>{p, grid, mass, c.params.wall,
                                                            m_wall_count > 0 ? m_wall_normals.data() : nullptr,
                                                            m_wall_id_base, static_cast<ParticleId>(m_wall_count),
                                                            1.1 * 0.25 * spacing * spacing * (Dim - 1),
                                                            2.25 * spacing * spacing, 0.04 * spacing * spacing});
        MonitorSample out;
        out.kinetic = sums.kinetic;
        out.potential = sums.potential;
        out.internal = sums.internal;
        out.wall = walls.wall;
        out.volume = sums.volume;
        out.nonfinite = sums.nonfinite;
        out.near_wall = walls.near;
        if (sums.rho_min_at >= 0)
        {
            out.rho_min = sums.rho_min;
            out.rho_max = sums.rho_max;
            c.store.id().copy_to_host(&out.rho_min_id, 1, static_cast<std::size_t>(sums.rho_min_at));
            c.store.id().copy_to_host(&out.rho_max_id, 1, static_cast<std::size_t>(sums.rho_max_at));
        }
        out.fluid_count = sums.fluid;
        if (sums.speed_at >= 0)
        {
            out.speed_max = std::sqrt(sums.speed2_max);
            c.store.id().copy_to_host(&out.speed_max_id, 1, static_cast<std::size_t>(sums.speed_at));
            copy_position(sums.speed_at, out.speed_max_position);
        }
        if (walls.at >= 0)
        {
            out.wall_distance_min = walls.distance;
            c.store.id().copy_to_host(&out.wall_distance_id, 1, static_cast<std::size_t>(walls.at));
            copy_position(walls.at, out.wall_distance_position);
        }
        return out;
    }

    void set_gauges(const GaugeSpec& spec)
    {
        const std::size_t n = spec.probes.size() / Dim;
        std::vector<VecT> probes(n);
        for (std::size_t k = 0; k < n; ++k)
            for (int d = 0; d < Dim; ++d)
                probes[k][d] = Real(spec.probes[k * Dim + d]);
        m_probes.resize(n);
        m_probes.copy_from_host(probes.data(), n);
        m_probe_values.resize(n * (Dim + 2));
        m_sections.clear();
        for (const SectionSpec& s : spec.sections)
            m_sections.push_back(SectionView<Real, Dim>::make(s));
        m_patches.clear();
        for (const PatchSpec& patch : spec.patches)
        {
            std::pair<VecT, VecT> box;
            for (int d = 0; d < Dim; ++d)
            {
                box.first[d] = Real(patch.lo[d]);
                box.second[d] = Real(patch.hi[d]);
            }
            m_patches.push_back(box);
        }
    }

    GaugeSample sample_gauges()
    {
        const auto range = profile_range(Backend{}, "gauges");
        GaugeSample out;
        if (!m_pipeline.ensure_binned())
            return out;
        Core& c = m_core;
        const ParticleView<Real, Dim> p = c.store.view();
        const GridView<Real, Dim> grid = m_pipeline.grid_view();
        const Index n_probes = static_cast<Index>(m_probes.size());
        if (n_probes > 0)
        {
            sample_probes<Backend>(p, grid, WendlandC2<Real, Dim>::make(c.params.h), c.params.mass, c.params.eos,
                                   m_probes.data(), n_probes, m_probe_values.data());
            out.probes.resize(m_probe_values.size());
            m_probe_values.copy_to_host(out.probes.data(), out.probes.size());
        }
        for (const auto& s : m_sections)
            out.discharge.push_back(sample_section<Backend>(p, s, c.params.mass));
        for (const auto& box : m_patches)
        {
            const Vec<double, Dim> f =
                sample_patch<Backend>(p, grid, c.params.wall, c.params.mass, box.first, box.second);
            for (int d = 0; d < Dim; ++d)
                out.force.push_back(f[d]);
        }
        return out;
    }

  private:
    void copy_position(Index i, double* out) const
    {
        VecT x;
        m_core.store.pos().copy_to_host(&x, 1, static_cast<std::size_t>(i));
        for (int d = 0; d < Dim; ++d)
            out[d] = double(x[d]);
    }

    Core& m_core;
    StepPipeline<Backend, Real, Dim>& m_pipeline;
    Buffer<VecT, Backend> m_wall_normals; ///< by wall id - m_wall_id_base (monitors only)
    ParticleId m_wall_id_base = 0;
    Index m_wall_count = 0;
    Buffer<VecT, Backend> m_probes;         ///< gauge probe points
    Buffer<double, Backend> m_probe_values; ///< (Dim + 2) per probe
    std::vector<SectionView<Real, Dim>> m_sections;
    std::vector<std::pair<VecT, VecT>> m_patches;
};
} // namespace sphcore

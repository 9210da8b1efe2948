// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file solver_core.hpp
/// \brief What the parts of a solver share (the HOOMD pattern of one system definition that the updaters
/// read): the configuration and its parameters in the run's precision, the effect set's traits and pass, the one
/// particle store and the one neighbour grid, the derivatives, the run's clock and counters. The parts that work
/// on it each do one job: StepPipeline (step_pipeline.hpp) the step, Diagnostics (diagnostics.hpp) the monitors
/// and gauges, DomainExchange (domain_exchange.hpp) what a driver of domains moves; field_io.hpp reads and writes
/// fields by name.

#include "derivative_pass.hpp"
#include "physics/particle_shifting.hpp"
#include "inflow_buffers.hpp"
#include "neighbour_grid.hpp"
#include "outlets.hpp"
#include "physics/vorticity_alpha.hpp"
#include "solver.hpp"

#include <chrono>
#include <cstdint>
#include <limits>

namespace sphcore {
template <class Backend, class Real, int Dim> struct SolverCore
{
    using VecT = Vec<Real, Dim>;
    using Clock = std::chrono::steady_clock;

    SolverCore(const SolverConfig& c, const EffectTraits& effect_traits, DerivativePassFn<Real, Dim> derivative_pass,
               ShiftStepFn<Real, Dim> shift_step)
        : config(c), params(PhysicsParams<Real, Dim>::make(c)), traits(effect_traits), pass(derivative_pass),
          shift(shift_step), grid(make_grid_geometry<Real, Dim>(c.lo, c.hi, 2 * c.h / c.cells_per_support, c.periodic,
                                                                c.cells_per_support),
                                  Real(2 * c.h), c.cells_per_support)
    {
        grid.set_deterministic(c.deterministic);
        dt.min = std::numeric_limits<double>::infinity();
        if (config.dt_force_length <= 0)
            config.dt_force_length = config.h;
        uses_wall_band = c.wall_band && (c.density_filter == DensityFilter::hydrostatic || traits.delta);
        require(c.outlet_count >= 0 && c.outlet_count <= max_outlets,
                "at most " + std::to_string(max_outlets) + " outlet planes");
        outlets.count = c.outlet_count;
        for (int k = 0; k < c.outlet_count; ++k)
            for (int d = 0; d < Dim; ++d)
            {
                outlets.point[k][d] = Real(c.outlet_point[k][d]);
                outlets.normal[k][d] = Real(c.outlet_normal[k][d]);
            }
        if (traits.vorticity_alpha) // the per-particle alpha, starting at the base alpha
            alpha = store.add_scalar_field(alpha_field, Real(c.alpha));
    }

    SolverConfig config;
    PhysicsParams<Real, Dim> params;
    EffectTraits traits;
    DerivativePassFn<Real, Dim> pass;
    ShiftStepFn<Real, Dim> shift; ///< the particle shifting step (run after each step when config.shifting)
    ParticleStore<Backend, Real, Dim> store;
    NeighbourGrid<Backend, Real, Dim> grid;
    Buffer<VecT, Backend> acc;               ///< dv/dt of the last pass
    Buffer<Real, Backend> drho;              ///< drho/dt of the last pass
    Buffer<std::uint8_t, Backend> wall_band; ///< 1: fluid with a wall in its support (after each binning)
    bool uses_wall_band = false;             ///< the hydrostatic filter or delta-SPH leave the band alone
    int alpha = -1;                          ///< the store's scalar field of the vorticity viscosity, or -1
    OutletPlanes<Real, Dim> outlets;
    LevelZones<Real, Dim> level_zones;        ///< the outlets held at a level: their zones and gate velocities
    std::vector<LevelControl> level_controls; ///< and their control, on the host
    InflowBuffers<Real, Dim> buffers;

    double time = 0;
    std::int64_t steps = 0, force_passes = 0;
    DtStats dt;
    int dt_criterion = 0; ///< what set the last local_dt()
    Index lost = 0, out = 0;
    double energy_removed = 0; ///< J (J/m in 2D): the energy of the fluid the binnings dropped (outlets, lost)
    double energy_fed = 0;     ///< J (J/m in 2D): the work of the inlets' buffer zones on the fluid
    PhaseTimes phase;
    bool profiling = false;
    Divergence divergence;
    bool binned = false;             ///< the grid describes the store (a step or a query built it)
    bool stage_start_binned = false; ///< pos0 holds the positions of the last binning (from a step's start on)
    std::uint64_t store_version = 0; ///< changes with the store's order or content (what the exchange caches)

    /// The store changed (particles added, removed, reordered): the grid no longer describes it.
    void store_changed()
    {
        binned = false;
        stage_start_binned = false;
        ++store_version;
    }

    /// The derivatives and the wall band sized to the store's capacity.
    void ensure_work()
    {
        const auto capacity = static_cast<std::size_t>(store.capacity());
        if (acc.size() < capacity)
        {
            acc.resize(capacity);
            drho.resize(capacity);
        }
        if (uses_wall_band && wall_band.size() < capacity)
            wall_band.resize(capacity);
    }

    /// Adds the time since t0 to a phase and restarts t0 (synchronising first when profiling).
    void mark(double& phase_seconds, Clock::time_point& t0)
    {
        if (profiling)
            synchronize(Backend{});
        const auto t1 = Clock::now();
        phase_seconds += std::chrono::duration<double>(t1 - t0).count();
        t0 = t1;
    }
};
} // namespace sphcore

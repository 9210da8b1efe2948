// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file step_pipeline.hpp
/// \brief The pieces of a step (the third-order TVD Runge-Kutta integrator with a variable time step):
///   begin_step: bin and reorder (dropping what left the grid or crossed an outlet), mark the wall band if a
///               density treatment reads it, keep the stage-start state u0
///   pass:       the fused derivative pass of the effect set
///   local_dt:   after the first pass: the extremes, the divergence check, dt and what set it
///   update_stage(k, dt): u1 = u0 + dt L(u0); u2 = 3/4 u0 + 1/4 (u1 + dt L(u1)); u = 1/3 u0 + 2/3 (u2 + dt L(u2))
///   shift:      the particle shifting after the last stage (when the scene asks for it)
///   the density filter's moments and clip, and the clock.
/// The order of the pieces is written once, in step_solvers() (solver_host.cpp), for one solver and for the
/// domains of a decomposition alike (Gottlieb & Shu 1998).

#include "monitor_kernels.hpp"
#include "physics/wall_band.hpp"
#include "solver_core.hpp"
#include "step_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sphcore {
template <class Backend, class Real, int Dim> class StepPipeline
{
  public:
    using Core = SolverCore<Backend, Real, Dim>;
    using VecT = Vec<Real, Dim>;
    using Clock = typename Core::Clock;

    explicit StepPipeline(Core& core) : m_core(core) {}

    /// The grid is built by each step; before the first one (or after a restart) a query builds it here. A
    /// stable sort of the same keys gives the next step the same order it would have had, so runs do not change.
    /// False when a position is not finite.
    /// The derivatives of the last pass follow their particles (a snapshot after an inlet added particles reads
    /// each particle's own dv/dt), through the stage-start buffers, which hold nothing between steps.
    bool ensure_binned()
    {
        if (m_core.binned)
            return true;
        auto t0 = Clock::now();
        if (!bin(t0))
            return false;
        Core& c = m_core;
        const ParticleView<Real, Dim> p = c.store.view();
        const Index* perm = c.grid.permutation();
        VecT* acc = c.acc.data();
        Real* drho = c.drho.data();
        parallel_for(Backend{}, p.n, GatherByPermutation<VecT>{p.pos0, acc, perm});
        parallel_for(Backend{}, p.n, GatherByPermutation<Real>{p.rho0, drho, perm});
        parallel_for(
            Backend{}, p.n, SPHCORE_LAMBDA(Index j) {
                acc[j] = p.pos0[j];
                drho[j] = p.rho0[j];
            });
        return true;
    }

    /// The grid's view for a query now. The rows of cells beyond the support plus the farthest any particle
    /// moved since the binning are skipped (GridView::clip): that distance is measured (the stage-start positions
    /// are the binning's from a step's start on; after a binning outside a step nothing has moved).
    GridView<Real, Dim> grid_view()
    {
        Core& c = m_core;
        double moved = c.config.clip_rows ? 0.0 : -1.0; // negative: visit every row
        if (c.config.clip_rows && c.stage_start_binned)
        {
            const ParticleView<Real, Dim> p = c.store.view();
            moved = std::sqrt(double(reduce(Backend{}, p.n, Real(0), MaxOp<Real>{}, DisplacementOf<Real, Dim>{p})));
        }
        return c.grid.view(c.store, moved);
    }

    bool begin_step()
    {
        const auto range = profile_range(Backend{}, "begin_step: bin, wall band, u0");
        Core& c = m_core;
        auto t0 = Clock::now();
        if (!bin(t0))
            return false;
        ParticleView<Real, Dim> p = c.store.view();
        if (c.uses_wall_band)
        {
            const double width = c.config.wall_band_over_dx * c.config.dx;
            parallel_for(Backend{}, p.n,
                         WallBandMarker<Real, Dim>{p, grid_view(), c.wall_band.data(), Real(width * width)});
            c.mark(c.phase.binning, t0);
        }
        parallel_for(Backend{}, p.n, CopyStageStart<Real, Dim>{p});
        c.stage_start_binned = true;
        c.mark(c.phase.integrate, t0);
        if (c.level_zones.count > 0)
        {
            control_level_outlets();
            c.mark(c.phase.reductions, t0);
        }
        return true;
    }

    /// The gate velocity of each level outlet for this step, from the water at its section now (outlets.hpp).
    void control_level_outlets()
    {
        Core& c = m_core;
        const double g = std::sqrt(double(norm2(c.params.gravity)));
        for (int k = 0; k < c.level_zones.count; ++k)
        {
            LevelControl& control = c.level_controls[static_cast<std::size_t>(k)];
            const Vec<double, 2> sums =
                reduce(Backend{}, c.store.size(), Vec<double, 2>::zero(), SumOp<Vec<double, 2>>{},
                       SectionSumsOf<Real, Dim>{c.store.view(), c.level_zones.point[k], c.level_zones.normal[k],
                                                control.slab, double(c.params.mass)});
            const double u = control.gate(sums, c.time, g, c.config.dx, Dim);
            c.level_zones.velocity[k] = c.level_zones.normal[k] * Real(u);
        }
    }

    void pass()
    {
        const auto range = profile_range(Backend{}, "derivative pass");
        auto t0 = Clock::now();
        derivatives();
        m_core.mark(m_core.phase.derivatives, t0);
    }

    /// One derivative pass on the current state, nothing integrated (for tests); false if it could not bin.
    bool evaluate_derivatives()
    {
        if (!ensure_binned())
            return false;
        derivatives();
        return true;
    }

    double local_dt()
    {
        const auto range = profile_range(Backend{}, "dt and divergence check");
        auto t0 = Clock::now();
        const double dt = choose_dt();
        m_core.mark(m_core.phase.reductions, t0);
        return dt;
    }

    void update_stage(int stage, double dt)
    {
        static constexpr Real a[3] = {Real(0), Real(0.75), Real(1.0 / 3.0)};
        static constexpr Real b[3] = {Real(1), Real(0.25), Real(2.0 / 3.0)};
        require(stage >= 0 && stage < 3, "update_stage: the stage must be 0, 1 or 2");
        // the stages' weights in the step, u_{n+1} = u_n + dt (L0 + L1 + 4 L2) / 6: the work of the buffer zones
        static constexpr double weight[3] = {1.0 / 6.0, 1.0 / 6.0, 4.0 / 6.0};
        Core& c = m_core;
        const auto range = profile_range(Backend{}, "stage update");
        auto t0 = Clock::now();
        if (c.buffers.count > 0 || c.level_zones.count > 0)
            c.energy_fed += weight[stage] * dt *
                            reduce(Backend{}, c.store.size(), 0.0, SumOp<double>{},
                                   BufferPower<Real, Dim>{c.store.view(), c.buffers, c.level_zones, c.acc.data(),
                                                          double(c.params.mass)});
        parallel_for(Backend{}, c.store.size(),
                     StageUpdate<Real, Dim>{c.store.view(), c.buffers, c.level_zones, c.acc.data(), c.drho.data(),
                                            a[stage], b[stage], Real(dt)});
        c.mark(c.phase.integrate, t0);
    }

    /// Particle shifting after the step's last stage (physics/particle_shifting.hpp), with the grid of the step's
    /// binning (the stages move particles far less than a cell); nothing when the scene does not ask for it.
    void shift(double dt)
    {
        Core& c = m_core;
        if (c.config.shifting == Shifting::none)
            return;
        const auto range = profile_range(Backend{}, "particle shifting");
        auto t0 = Clock::now();
        const SolverConfig& cfg = c.config;
        const double gap = std::max(cfg.dx, 2 * cfg.lj_r0);
        const ShiftParams<Real> prm{c.params.mass,
                                    Real(cfg.shift_coef * cfg.h * dt),
                                    Real(cfg.shift_speed_floor_over_c0 * cfg.c0),
                                    Real(Dim - cfg.shift_surface_band),
                                    Real(cfg.shift_max_over_dx * cfg.dx),
                                    Real(gap * gap)};
        c.shift(ShiftInput<Real, Dim>{c.store.view(), grid_view(), prm, c.buffers, c.level_zones, Real(cfg.h)});
        c.mark(c.phase.shifting, t0);
    }

    void record_dt(double dt, int criterion)
    {
        require(criterion >= 0 && criterion < dt_criterion_count, "record_dt: no such time-step criterion");
        DtStats& s = m_core.dt;
        s.min = std::min(s.min, dt);
        s.max = std::max(s.max, dt);
        s.sum += dt;
        ++s.count;
        ++s.limited_by[criterion];
        s.last = dt;
        s.last_criterion = criterion;
    }

    void advance_clock(double dt)
    {
        m_core.time += dt;
        ++m_core.steps;
    }

    /// The method's statistical density filter: fluid densities (or, for "hydrostatic", their deviations from
    /// the hydrostatic density rho_h(z) under the still-water level) are clipped to mean +- 2 std, every step.
    /// In two halves so that a driver of domains can sum the moments of all domains before clipping.
    FilterMoments density_filter_moments()
    {
        Core& c = m_core;
        if (c.config.density_filter == DensityFilter::none)
            return FilterMoments{};
        const auto range = profile_range(Backend{}, "density filter: moments");
        auto t0 = Clock::now();
        using Moments = Vec<double, 3>;
        const ParticleView<Real, Dim> p = c.store.view();
        const Moments m = reduce(Backend{}, p.n, Moments::zero(), SumOp<Moments>{},
                                 FilterMomentsOf<Real, Dim>{p, filter_reference(), filter_selection(p)});
        c.mark(c.phase.reductions, t0);
        return FilterMoments{m[0], m[1], m[2]};
    }

    void apply_density_filter(const FilterMoments& m)
    {
        Core& c = m_core;
        if (c.config.density_filter == DensityFilter::none || m.count < 2)
            return;
        const auto range = profile_range(Backend{}, "density filter: clip");
        auto t0 = Clock::now();
        const ParticleView<Real, Dim> p = c.store.view();
        const double mean = m.sum / m.count;
        const double stdev = std::sqrt(std::max(0.0, m.sum2 / m.count - mean * mean));
        parallel_for(Backend{}, p.n,
                     ClipDensities<Real, Dim>{p, filter_reference(), filter_selection(p), Real(mean - 2 * stdev),
                                              Real(mean + 2 * stdev)});
        c.mark(c.phase.reductions, t0);
    }

  private:
    /// Sorts the particles into cell order and reorders every field with them (the store's own and its effect
    /// fields); drops those that left the grid. False when a position is not finite (the divergence is reported).
    bool bin(typename Clock::time_point& t0)
    {
        Core& c = m_core;
        const BinningStats stats = c.grid.sort(c.store, c.outlets);
        c.mark(c.phase.binning, t0);
        c.grid.reorder(c.store);
        c.mark(c.phase.reorder, t0);
        c.store_changed();
        c.binned = true;
        if (stats.nan > 0 || stats.outside > 0)
        {
            if (stats.nan > 0)
            {
                report_nonfinite_position();
                return false;
            }
            // Particles that left the grid or crossed an outlet were moved to the end by the binning: drop them.
            // Halo copies among them are dropped uncounted: their owners count the originals.
            const Index halos = reduce(Backend{}, stats.outside, Index(0), SumOp<Index>{},
                                       IsHaloFrom{c.store.view().kind, stats.inside});
            // what the dropped fluid takes out of the energy budget (halo copies and walls count nothing)
            const ParticleSums gone = reduce(Backend{}, stats.outside, ParticleSums{}, CombineOp<ParticleSums>{},
                                             ParticleSumsOf<Real, Dim>{c.store.view(), double(c.params.mass),
                                                                       c.params.eos, c.params.gravity, stats.inside});
            c.energy_removed += gone.kinetic + gone.potential + gone.internal;
            c.out += stats.out;
            c.lost += stats.outside - stats.out - halos;
            c.store.truncate(stats.inside);
        }
        return true;
    }

    void derivatives()
    {
        Core& c = m_core;
        Derivatives<Real, Dim> out{c.acc.data(), c.drho.data()};
        if (c.alpha >= 0)
        {
            auto& field = c.store.scalar_fields()[static_cast<std::size_t>(c.alpha)];
            out.alpha_in = field.value.data();
            out.alpha_out = field.spare.data();
        }
        if (c.uses_wall_band)
            out.wall_band = c.wall_band.data();
        c.pass(c.store.view(), grid_view(), c.params, out);
        if (c.alpha >= 0)
            c.store.take_next(c.alpha);
        ++c.force_passes;
    }

    double choose_dt()
    {
        Core& c = m_core;
        const SolverConfig& cfg = c.config;
        const ParticleView<Real, Dim> p = c.store.view();
        const StepExtremes<Real> ext =
            reduce(Backend{}, p.n, StepExtremes<Real>{}, StepExtremesOp<Real>{},
                   StepExtremesOf<Real, Dim>{p, c.acc.data(), c.drho.data(), Real(cfg.rho0 * (1 - cfg.density_band)),
                                             Real(cfg.rho0 * (1 + cfg.density_band))});
        if (ext.bad >= 0)
        {
            report_divergence(ext.bad);
            return 0;
        }
        double dt;
        int criterion;
        if (cfg.dt_fixed > 0)
        {
            dt = cfg.dt_fixed;
            criterion = int(DtCriterion::Fixed);
        }
        else
        {
            const double vmax = std::sqrt(double(ext.vel2));
            const double amax = std::sqrt(double(ext.acc2));
            const double dt_acoustic = acoustic_dt(cfg, vmax);
            const double dt_force = amax > 0 ? cfg.dt_force_coef * std::sqrt(cfg.dt_force_length / amax) : 1e30;
            dt = std::min(dt_acoustic, dt_force);
            criterion = dt_acoustic <= dt_force ? int(DtCriterion::Acoustic) : int(DtCriterion::Force);
            if (cfg.dt_max < dt)
            {
                dt = cfg.dt_max;
                criterion = int(DtCriterion::Maximum);
            }
            if (dt < cfg.dt_floor && ext.acc_at >= 0)
            {
                // The force criterion collapses when accelerations blow up: stop before the run crawls.
                c.dt.last = dt;
                c.dt.last_criterion = c.dt_criterion = criterion;
                report_divergence(ext.acc_at);
                c.divergence.field = "time step";
                c.divergence.value = dt;
                return 0;
            }
        }
        c.dt_criterion = criterion;
        return dt;
    }

    FilterReference<Real, Dim> filter_reference() const
    {
        const Core& c = m_core;
        return {c.config.density_filter == DensityFilter::hydrostatic, Real(c.config.filter_level), c.params.eos.rho0,
                Real(c.params.eos.rho0 * std::sqrt(double(norm2(c.params.gravity))) / double(c.params.eos.B))};
    }

    FilterSelection filter_selection(const ParticleView<Real, Dim>& p) const
    {
        const Core& c = m_core;
        return {p.kind, c.config.density_filter == DensityFilter::hydrostatic && c.uses_wall_band ? c.wall_band.data()
                                                                                                  : nullptr};
    }

    void report_divergence(Index i)
    {
        Core& c = m_core;
        const auto one = [&](auto& buffer, auto& value) {
            buffer.copy_to_host(&value, 1, static_cast<std::size_t>(i));
        };
        VecT acc, pos, vel;
        Real rho, drho;
        ParticleId id;
        one(c.acc, acc);
        one(c.store.pos(), pos);
        one(c.store.vel(), vel);
        one(c.store.rho(), rho);
        one(c.drho, drho);
        one(c.store.id(), id);
        Divergence& d = c.divergence;
        d.diverged = true;
        d.id = id;
        for (int k = 0; k < Dim; ++k)
            d.position[k] = double(pos[k]);
        auto finite = [](double x) { return std::isfinite(x) && std::fabs(x) <= 1e30; };
        if (!finite(norm2(pos)))
            d.field = "position", d.value = double(norm2(pos));
        else if (!finite(rho))
            d.field = "density", d.value = double(rho);
        else if (!finite(norm2(vel)))
            d.field = "velocity", d.value = double(norm2(vel));
        else if (!finite(drho))
            d.field = "density rate", d.value = double(drho);
        else if (std::fabs(double(rho) / c.config.rho0 - 1) > c.config.density_band)
            d.field = "density", d.value = double(rho); // outside rho0 (1 +- density_band)
        else
            d.field = "acceleration", d.value = double(norm2(acc));
        d.step = c.steps;
        d.time = c.time;
    }

    void report_nonfinite_position()
    {
        // The binning put non-finite positions last; find the first of them on the host.
        Core& c = m_core;
        const auto n = static_cast<std::size_t>(c.store.size());
        std::vector<VecT> pos(n);
        c.store.pos().copy_to_host(pos.data(), n);
        for (std::size_t i = n; i-- > 0;)
        {
            const double s = double(norm2(pos[i]));
            if (!std::isfinite(s) || s > 1e60)
            {
                report_divergence(static_cast<Index>(i));
                c.divergence.field = "position";
                return;
            }
        }
    }

    Core& m_core;
};
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file solver_impl.hpp
/// \brief The solver for one backend, dimension and precision: the shared core (solver_core.hpp) and the parts
/// that each do one job on it, the step (step_pipeline.hpp), the monitors and gauges (diagnostics.hpp), the
/// domain exchange (domain_exchange.hpp) and fields by name (field_io.hpp), behind the Solver and DomainAccess
/// interfaces. Every public call makes the solver's GPU current and charges what it allocates to the solver.

#include "diagnostics.hpp"
#include "domain_exchange.hpp"
#include "effect_registry.hpp"
#include "field_io.hpp"
#include "memory.hpp"
#include "solver_core.hpp"
#include "step_pipeline.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace sphcore {
template <class Backend, class Real, int Dim> class SolverImpl final : public Solver, public DomainAccess
{
  public:
    using VecT = Vec<Real, Dim>;
    using Core = SolverCore<Backend, Real, Dim>;

    SolverImpl(const SolverConfig& config, const PassEntry<Real, Dim>& entry)
        : m_memory(std::make_shared<MemoryCounter>()), m_device(bind_device(config.device)),
          m_construction_scope(m_memory), m_kernel_name(entry.key.name()),
          m_core(config, entry.traits, entry.pass, entry.shift), m_pipeline(m_core), m_diagnostics(m_core, m_pipeline),
          m_exchange(m_core), m_fields(m_core)
    {
        m_construction_scope.end();
    }

    ~SolverImpl() override { activate_device(Backend{}, m_device); } // the members free on this solver's GPU

    /// The buffers this solver holds for `capacity` particles of which `walls` are wall particles, as the code
    /// allocates them (the same sizes, not a model): what `sphcore info CASE` reports before anything is
    /// allocated. The test compares it with the counted high-water mark of a run.
    static std::vector<MemoryItem> memory_plan(const SolverConfig& c, const EffectTraits& traits, Index capacity,
                                               Index walls)
    {
        const auto n = static_cast<std::size_t>(std::max<Index>(capacity, 16));
        const auto geometry =
            make_grid_geometry<Real, Dim>(c.lo, c.hi, 2 * c.h / c.cells_per_support, c.periodic, c.cells_per_support);
        const auto keys = static_cast<std::size_t>(geometry.key_count());
        const std::size_t grid_scratch = n; // NeighbourGrid::ensure_scratch: exact the first time
        std::vector<MemoryItem> items = {
            {"store", "state: pos, vel, rho", n * (2 * sizeof(VecT) + sizeof(Real))},
            {"store", "stage start: pos0, vel0, rho0 (between steps the binning's keys, ranks and host histograms)",
             n * (2 * sizeof(VecT) + sizeof(Real))},
            {"store", "id, kind", n * (sizeof(ParticleId) + sizeof(Kind))},
            {"grid", "permutation", sizeof(Index) * grid_scratch},
            {"grid", "cell starts (fluid, walls)", sizeof(Index) * (keys + 1)},
            {"solver", "derivatives: dv/dt, drho/dt", n * (sizeof(VecT) + sizeof(Real))},
        };
        if (traits.vorticity_alpha)
            items.push_back({"effects", "alpha (vorticity viscosity), two copies", 2 * n * sizeof(Real)});
        if (c.wall_band && (c.density_filter == DensityFilter::hydrostatic || traits.delta))
            items.push_back({"effects", "wall band flags", n});
        if (walls > 0)
            items.push_back({"monitors", "wall normals", static_cast<std::size_t>(walls) * sizeof(VecT)});
        // the host's histograms live in the free stage-start velocities when they fit
        const std::size_t sort = sort_scratch_bytes(Backend{}, n, static_cast<Index>(keys), n * sizeof(VecT));
        if (sort > 0)
            items.push_back({"scratch", "binning (histograms or CUB)", sort});
        const std::size_t reduce = reduce_scratch_bytes(Backend{}, std::max(sizeof(ParticleSums), sizeof(WallSums)));
        if (reduce > 0)
            items.push_back({"scratch", "reduction partials", reduce});
        return items;
    }

    // ---- Solver: particles and steps ----------------------------------------------------------------------
    void add_particles(Index n, const double* pos, const double* vel, const double* rho,
                       const std::uint8_t* kind) override
    {
        const auto entry = enter();
        std::vector<VecT> p(static_cast<std::size_t>(n)), v(static_cast<std::size_t>(n));
        std::vector<Real> r(static_cast<std::size_t>(n));
        std::vector<Kind> k(static_cast<std::size_t>(n));
        for (Index i = 0; i < n; ++i)
        {
            for (int d = 0; d < Dim; ++d)
            {
                p[i][d] = Real(pos[i * Dim + d]);
                v[i][d] = vel ? Real(vel[i * Dim + d]) : Real(0);
            }
            r[i] = rho ? Real(rho[i]) : Real(m_core.config.rho0);
            require(kind[i] <= 2, "particle kind must be 0 (fluid), 1 (wall) or 2 (halo)");
            k[i] = static_cast<Kind>(kind[i]);
        }
        m_core.store.append(n, p.data(), v.data(), r.data(), k.data());
        m_core.ensure_work();
        m_core.store_changed();
    }

    std::int64_t advance(double t_target, std::int64_t max_steps) override
    {
        const auto entry = enter();
        std::int64_t done = 0;
        StepHooks alone;
        const std::vector<Solver*> solvers = {this};
        DtChoice dt;
        while (m_core.time < t_target && done < max_steps && !m_core.divergence.diverged)
        {
            const bool finished = step_solvers(solvers, alone, dt);
            ++done;
            if (!finished)
                break;
        }
        synchronize(Backend{});
        return done;
    }

    void evaluate_derivatives() override
    {
        const auto entry = enter();
        m_pipeline.evaluate_derivatives();
        synchronize(Backend{});
    }

    void set_inflow_buffers(const std::vector<double>& rows) override
    {
        // per buffer: centre, normal, tangent, bitangent, velocity (Dim each), length, half width, half height, radius
        const std::size_t per = 5 * Dim + 4;
        require(rows.size() % per == 0 && rows.size() / per <= std::size_t(max_inflow_buffers),
                "inflow buffers: " + std::to_string(max_inflow_buffers) + " at most, " + std::to_string(per) +
                    " values each");
        InflowBuffers<Real, Dim> b;
        b.count = static_cast<int>(rows.size() / per);
        for (int k = 0; k < b.count; ++k)
        {
            const double* r = rows.data() + k * per;
            for (int d = 0; d < Dim; ++d)
            {
                b.centre[k][d] = Real(r[d]);
                b.normal[k][d] = Real(r[Dim + d]);
                b.tangent[k][d] = Real(r[2 * Dim + d]);
                b.bitangent[k][d] = Real(r[3 * Dim + d]);
                b.velocity[k][d] = Real(r[4 * Dim + d]);
            }
            b.length[k] = Real(r[5 * Dim]);
            b.half_width[k] = Real(r[5 * Dim + 1]);
            b.half_height[k] = Real(r[5 * Dim + 2]);
            b.radius[k] = Real(r[5 * Dim + 3]);
        }
        m_core.buffers = b;
    }

    void set_level_outlets(const std::vector<std::vector<double>>& rows) override
    {
        require(rows.size() <= std::size_t(max_level_outlets),
                "at most " + std::to_string(max_level_outlets) + " outlets held at a level");
        LevelZones<Real, Dim> zones;
        std::vector<LevelControl> controls;
        for (const std::vector<double>& r : rows)
        {
            const std::size_t fixed = 2 * Dim + 5;
            require(r.size() >= fixed + 2 && (r.size() - fixed) % 2 == 0,
                    "a level outlet is point, normal, zone length, slab, bed, width, gain and (t, level) pairs");
            const int k = zones.count++;
            for (int d = 0; d < Dim; ++d)
            {
                zones.point[k][d] = Real(r[d]);
                zones.normal[k][d] = Real(r[Dim + d]);
            }
            zones.velocity[k] = VecT::zero();
            zones.length[k] = Real(r[2 * Dim]);
            LevelControl c;
            c.slab = r[2 * Dim + 1];
            c.bed = r[2 * Dim + 2];
            c.width = r[2 * Dim + 3];
            c.gain = r[2 * Dim + 4];
            require(zones.length[k] > 0 && c.slab > 0 && c.gain >= 0 && (Dim == 2 || c.width > 0),
                    "a level outlet needs a positive zone length and slab, a gain >= 0 and (3D) a positive width");
            for (std::size_t j = fixed; j < r.size(); j += 2)
            {
                require(c.t.empty() || r[j] > c.t.back(), "a level outlet's table must have increasing times");
                c.t.push_back(r[j]);
                c.eta.push_back(r[j + 1]);
            }
            controls.push_back(c);
        }
        m_core.level_zones = zones;
        m_core.level_controls = controls;
        const auto entry = enter();
        m_pipeline.control_level_outlets(); // the gates for the particles held now (what a gauge at t reads)
    }
    std::vector<std::vector<double>> level_outlet_state() const override
    {
        std::vector<std::vector<double>> out;
        for (const LevelControl& c : m_core.level_controls)
            out.push_back({c.level, c.target, c.velocity});
        return out;
    }

    // ---- Solver: fields -------------------------------------------------------------------------------------
    std::vector<FieldInfo> fields() const override { return m_fields.fields(); }
    void copy_field(const std::string& name, void* out) const override
    {
        const auto entry = enter();
        m_fields.copy(name, out);
    }
    void set_field(const std::string& name, const void* in) override
    {
        const auto entry = enter();
        m_fields.set(name, in);
        if (name == "pos" || name == "id") // the grid (and a deterministic order) no longer describe the store
            m_core.store_changed();
    }
    int dimension() const override { return Dim; }

    // ---- Solver: counters ---------------------------------------------------------------------------------
    Index size() const override { return m_core.store.size(); }
    double time() const override { return m_core.time; }
    std::int64_t steps() const override { return m_core.steps; }
    std::int64_t force_passes() const override { return m_core.force_passes; }
    const DtStats& dt_stats() const override { return m_core.dt; }
    const PhaseTimes& phase_times() const override { return m_core.phase; }
    const Divergence& divergence() const override { return m_core.divergence; }
    Index particles_lost() const override { return m_core.lost; }
    Index particles_out() const override { return m_core.out; }
    double fluid_energy(Index n, const double* pos, const double* vel, const double* rho) const override
    {
        double sum = 0;
        const auto& prm = m_core.params;
        for (Index i = 0; i < n; ++i)
        {
            VecT x, v;
            for (int d = 0; d < Dim; ++d)
            {
                x[d] = Real(pos[i * Dim + d]);
                v[d] = Real(vel[i * Dim + d]);
            }
            const FluidEnergy e = sphcore::fluid_energy(double(prm.mass), prm.eos, prm.gravity, x, double(norm2(v)),
                                                        double(Real(rho[i])));
            sum += e.kinetic + e.potential + e.internal;
        }
        return sum;
    }
    ParticleId next_id() const override { return m_core.store.next_id(); }
    std::string kernel_name() const override { return m_kernel_name; }
    MemoryStats memory() const override { return m_memory->stats(); }
    Index capacity() const override { return m_core.store.capacity(); }
    int device() const override { return m_device; }
    void set_profiling(bool on) override { m_core.profiling = on; }
    RunCounters counters() const override
    {
        RunCounters c;
        c.time = m_core.time;
        c.steps = m_core.steps;
        c.force_passes = m_core.force_passes;
        c.next_id = m_core.store.next_id();
        c.lost = m_core.lost;
        c.out = m_core.out;
        c.energy_removed = m_core.energy_removed;
        c.energy_fed = m_core.energy_fed;
        c.dt = m_core.dt;
        return c;
    }
    void restore_counters(const RunCounters& c) override
    {
        m_core.time = c.time;
        m_core.steps = c.steps;
        m_core.force_passes = c.force_passes;
        m_core.store.set_next_id(c.next_id);
        m_core.lost = c.lost;
        m_core.out = c.out;
        m_core.energy_removed = c.energy_removed;
        m_core.energy_fed = c.energy_fed;
        m_core.dt = c.dt;
    }

    // ---- Solver: diagnostics --------------------------------------------------------------------------------
    void set_wall_normals(ParticleId first_id, Index n, const double* normals) override
    {
        const auto entry = enter();
        m_diagnostics.set_wall_normals(first_id, n, normals);
    }
    MonitorSample monitor() override
    {
        const auto entry = enter();
        return m_diagnostics.monitor();
    }
    void set_gauges(const GaugeSpec& spec) override
    {
        const auto entry = enter();
        m_diagnostics.set_gauges(spec);
    }
    GaugeSample sample_gauges() override
    {
        const auto entry = enter();
        return m_diagnostics.sample_gauges();
    }
    DomainAccess& domain() override { return *this; }

    // ---- DomainAccess: the pieces of a step ---------------------------------------------------------------
    bool begin_step() override
    {
        const auto entry = enter();
        return m_pipeline.begin_step();
    }
    void pass() override
    {
        const auto entry = enter();
        m_pipeline.pass();
    }
    double local_dt() override
    {
        const auto entry = enter();
        return m_pipeline.local_dt();
    }
    int local_dt_criterion() const override { return m_core.dt_criterion; }
    void record_dt(double dt, int criterion) override { m_pipeline.record_dt(dt, criterion); }
    void update_stage(int stage, double dt) override
    {
        const auto entry = enter();
        m_pipeline.update_stage(stage, dt);
    }
    void shift(double dt) override
    {
        const auto entry = enter();
        m_pipeline.shift(dt);
    }
    FilterMoments density_filter_moments() override
    {
        const auto entry = enter();
        return m_pipeline.density_filter_moments();
    }
    void apply_density_filter(const FilterMoments& m) override
    {
        const auto entry = enter();
        m_pipeline.apply_density_filter(m);
    }
    void advance_clock(double dt) override { m_pipeline.advance_clock(dt); }
    bool filters_density() const override { return m_core.config.density_filter != DensityFilter::none; }

    // ---- DomainAccess: the exchange -----------------------------------------------------------------------
    void clear_particles() override
    {
        m_core.store.truncate(0);
        m_core.store_changed();
    }
    void add_particles_with_ids(Index n, const double* pos, const double* vel, const double* rho,
                                const std::uint8_t* kind, const ParticleId* ids) override
    {
        const auto entry = enter();
        const Index first = m_core.store.size();
        const ParticleId next = m_core.store.next_id();
        add_particles(n, pos, vel, rho, kind);
        m_core.store.id().copy_from_host(ids, static_cast<std::size_t>(n), static_cast<std::size_t>(first));
        m_core.store.set_next_id(next); // the given ids are the driver's; this store's counter is not used up
    }
    Index mobile_count() override
    {
        const auto entry = enter();
        return m_exchange.mobile_count();
    }
    void copy_mobile_field(const std::string& name, void* out) override
    {
        const auto entry = enter();
        const auto m = static_cast<std::size_t>(m_exchange.mobile_count());
        Core& c = m_core;
        const int k = c.store.scalar_index(name);
        auto* d = static_cast<double*>(out);
        if (k >= 0 || name == "rho")
        {
            std::vector<Real> tmp(m);
            m_exchange.copy_mobile(k >= 0 ? c.store.scalar_fields()[static_cast<std::size_t>(k)].value : c.store.rho(),
                                   tmp.data());
            std::copy(tmp.begin(), tmp.end(), d);
        }
        else if (name == "pos" || name == "vel")
        {
            std::vector<VecT> tmp(m);
            m_exchange.copy_mobile(name == "pos" ? c.store.pos() : c.store.vel(), tmp.data());
            for (std::size_t i = 0; i < m; ++i)
                for (int a = 0; a < Dim; ++a)
                    d[i * Dim + a] = double(tmp[i][a]);
        }
        else if (name == "id")
            m_exchange.copy_mobile(c.store.id(), static_cast<ParticleId*>(out));
        else if (name == "kind")
            m_exchange.copy_mobile(c.store.kind(), static_cast<Kind*>(out));
        else
            throw InputError("mobile field '" + name + "': use pos, vel, rho, id, kind or an effect's field");
    }
    std::vector<std::pair<std::string, int>> packed_fields() const override { return m_exchange.packed_fields(); }
    int packed_width() const override { return m_exchange.packed_width(); }
    void pack_mobile(Index k, const Index* at, double* out) override
    {
        const auto entry = enter();
        m_exchange.pack_mobile(k, at, out);
    }
    void unpack_mobile(Index k, const Index* at, const double* in) override
    {
        const auto entry = enter();
        m_exchange.unpack_mobile(k, at, in);
    }
    DomainRows take_migrants(const BoxArgs& b) override
    {
        const auto entry = enter();
        return m_exchange.take_migrants(b);
    }
    DomainRows halo_rows(const BoxArgs& b) override
    {
        const auto entry = enter();
        return m_exchange.halo_rows(b);
    }
    HaloPlanRows halo_plan(const BoxArgs& b) override
    {
        const auto entry = enter();
        return m_exchange.halo_plan(b);
    }
    DomainRows sample_fluid(std::uint64_t stride) override
    {
        const auto entry = enter();
        return m_exchange.sample_fluid(stride);
    }
    void add_mobile(Index k, const double* rows, const ParticleId* ids, Kind kind) override
    {
        const auto entry = enter();
        m_exchange.add_mobile(
            k, rows, ids, kind,
            [this](Index n, const double* pos, const double* vel, const double* rho, const std::uint8_t* kinds,
                   const ParticleId* given) { add_particles_with_ids(n, pos, vel, rho, kinds, given); });
    }

  private:
    /// Opened by every public call that launches or allocates: this solver's GPU becomes the current one (several
    /// solvers on several GPUs of one process each launch on their own) and every allocation, scratch included,
    /// is charged to this solver's memory counter.
    class Entry
    {
      public:
        explicit Entry(const SolverImpl& s) : m_scope(s.m_memory) { activate_device(Backend{}, s.m_device); }

      private:
        MemoryScope m_scope;
    };
    Entry enter() const { return Entry(*this); }

    static int bind_device(int device)
    {
        activate_device(Backend{}, device);
        return device >= 0 ? device : active_device(Backend{});
    }

    std::shared_ptr<MemoryCounter> m_memory; ///< what this solver's buffers are charged to (first: built first)
    int m_device;                            ///< the GPU it launches on (0 on the host)
    MemoryScope m_construction_scope;        ///< charges the members below while they are built
    std::string m_kernel_name;
    Core m_core;
    StepPipeline<Backend, Real, Dim> m_pipeline;
    Diagnostics<Backend, Real, Dim> m_diagnostics;
    DomainExchange<Backend, Real, Dim> m_exchange;
    FieldIO<Backend, Real, Dim> m_fields;
};

/// The pass of `config`'s effect set for this backend, dimension and precision; InputError naming the build
/// option and what was compiled when it is not there.
template <class Real, int Dim> const PassEntry<Real, Dim>& find_pass(const SolverConfig& c)
{
    std::string compiled;
    for (const PassEntry<Real, Dim>& e : pass_table<Real, Dim>())
    {
        if (e.backend != c.backend)
            continue;
        if (e.key == c.effects())
            return e;
        compiled += (compiled.empty() ? "" : ", ") + e.key.name();
    }
    throw InputError("the effect set " + c.effects().name() + " is not compiled for " + name_of(c.backend) + " " +
                     std::to_string(c.dim) + "D " + c.precision + " (compiled: " + compiled + "); add \"" +
                     c.effects().spec() +
                     "\" to the CMake option SPHCORE_EFFECT_SETS and reinstall (README, "
                     "'Compiled effect sets')");
}

/// The solver of the configured dimension and precision on Backend, with the compiled pass of its effect set.
template <class Backend> std::unique_ptr<Solver> make_solver_for(const SolverConfig& c)
{
    if (c.dim == 2 && c.precision == "float")
        return std::make_unique<SolverImpl<Backend, float, 2>>(c, find_pass<float, 2>(c));
    if (c.dim == 2 && c.precision == "double")
        return std::make_unique<SolverImpl<Backend, double, 2>>(c, find_pass<double, 2>(c));
    if (c.dim == 3 && c.precision == "float")
        return std::make_unique<SolverImpl<Backend, float, 3>>(c, find_pass<float, 3>(c));
    if (c.dim == 3 && c.precision == "double")
        return std::make_unique<SolverImpl<Backend, double, 3>>(c, find_pass<double, 3>(c));
    throw InputError("dim must be 2 or 3 and precision 'float' or 'double'");
}

/// SolverImpl::memory_plan of the configured dimension and precision on Backend, for its (compiled) effect set.
template <class Backend> std::vector<MemoryItem> memory_plan_for(const SolverConfig& c, Index capacity, Index walls)
{
    if (c.dim == 2 && c.precision == "float")
        return SolverImpl<Backend, float, 2>::memory_plan(c, find_pass<float, 2>(c).traits, capacity, walls);
    if (c.dim == 2 && c.precision == "double")
        return SolverImpl<Backend, double, 2>::memory_plan(c, find_pass<double, 2>(c).traits, capacity, walls);
    if (c.dim == 3 && c.precision == "float")
        return SolverImpl<Backend, float, 3>::memory_plan(c, find_pass<float, 3>(c).traits, capacity, walls);
    if (c.dim == 3 && c.precision == "double")
        return SolverImpl<Backend, double, 3>::memory_plan(c, find_pass<double, 3>(c).traits, capacity, walls);
    throw InputError("dim must be 2 or 3 and precision 'float' or 'double'");
}
} // namespace sphcore

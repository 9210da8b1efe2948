// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file solver_impl.hpp
/// \brief The solver for one backend, dimension and precision: binning, the third-order TVD Runge-Kutta
/// integrator with a variable time step, and the reductions it needs. Written once; the backend's
/// primitives are found by argument-dependent lookup on the tag.
///
/// One step:  bin and reorder -> save u0 -> three stages, each a fused derivative pass and an update
///   u1 = u0 + dt L(u0);  u2 = 3/4 u0 + 1/4 (u1 + dt L(u1));  u = 1/3 u0 + 2/3 (u2 + dt L(u2))
/// (Gottlieb & Shu 1998). dt is chosen after the first pass of the step from max |a| and max |v|.

#include "derivative_pass.hpp"
#include "domain_boxes.hpp"
#include "inflow_buffers.hpp"
#include "memory.hpp"
#include "neighbour_grid.hpp"
#include "physics/density_filter.hpp"
#include "physics/wall_band.hpp"
#include "solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace sphcore
{
/// Per-step maxima over fluid particles, reduced in one pass.
template <class Real> struct StepExtremes
{
    Real acc2 = 0, vel2 = 0;
    Index bad = -1;      ///< index of a particle with a non-finite acceleration, density or position, or -1
    Index acc_at = -1;   ///< index of the largest acceleration

    SPHCORE_INLINE StepExtremes combine(const StepExtremes& o) const
    {
        StepExtremes r;
        const bool other = o.acc2 > acc2 || (o.acc2 == acc2 && o.acc_at >= 0 && (acc_at < 0 || o.acc_at < acc_at));
        r.acc2 = other ? o.acc2 : acc2;
        r.acc_at = other ? o.acc_at : acc_at;
        r.vel2 = vel2 > o.vel2 ? vel2 : o.vel2;
        r.bad = bad >= 0 ? (o.bad >= 0 && o.bad < bad ? o.bad : bad) : o.bad;
        return r;
    }
};
template <class Real> struct StepExtremesOp
{
    SPHCORE_INLINE StepExtremes<Real> operator()(const StepExtremes<Real>& a, const StepExtremes<Real>& b) const
    {
        return a.combine(b);
    }
};

template <class Backend, class Real, int Dim> class SolverImpl final : public Solver
{
  public:
    using VecT = Vec<Real, Dim>;
    using Clock = std::chrono::steady_clock;

    SolverImpl(const SolverConfig& config, DerivativePassFn<Real, Dim> pass, std::string kernel_name)
        : m_memory(std::make_shared<MemoryCounter>()), m_device(bind_device(config.device)),
          m_construction_scope(m_memory), m_config(config), m_params(PhysicsParams<Real, Dim>::make(config)), m_pass(pass),
          m_kernel_name(std::move(kernel_name)),
          m_grid(make_grid_geometry<Real, Dim>(config.lo, config.hi, 2 * config.h / config.cells_per_support,
                                               config.periodic, config.cells_per_support),
                 Real(2 * config.h), config.cells_per_support)
    {
        m_grid.set_deterministic(config.deterministic);
        m_dt.min = std::numeric_limits<double>::infinity();
        if (m_config.dt_force_length <= 0)
            m_config.dt_force_length = m_config.h;
        require(config.density_filter == "none" || config.density_filter == "global" ||
                    config.density_filter == "hydrostatic",
                "density_filter must be none, global or hydrostatic (got '" + config.density_filter + "')");
        m_vorticity_alpha = config.viscosity == "vorticity";
        m_uses_wall_band = uses_wall_band(config);
        require(config.outlet_count >= 0 && config.outlet_count <= max_outlets,
                "at most " + std::to_string(max_outlets) + " outlet planes");
        m_outlets.count = config.outlet_count;
        for (int k = 0; k < config.outlet_count; ++k)
            for (int d = 0; d < Dim; ++d)
            {
                m_outlets.point[k][d] = Real(config.outlet_point[k][d]);
                m_outlets.normal[k][d] = Real(config.outlet_normal[k][d]);
            }
        m_construction_scope.end();
    }

    ~SolverImpl() override { activate_device(Backend{}, m_device); } // the members free on this solver's GPU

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

    MemoryStats memory() const override { return m_memory->stats(); }
    Index capacity() const override { return m_store.capacity(); }
    int device() const override { return m_device; }

    /// The buffers this solver holds for `capacity` particles of which `walls` are wall particles, as the code
    /// allocates them (the same sizes, not a model): what `sphcore info CASE` reports before anything is
    /// allocated. The test compares it with the counted high-water mark of a run.
    static std::vector<MemoryItem> memory_plan(const SolverConfig& c, Index capacity, Index walls)
    {
        const auto n = static_cast<std::size_t>(std::max<Index>(capacity, 16));
        const auto geometry = make_grid_geometry<Real, Dim>(c.lo, c.hi, 2 * c.h / c.cells_per_support, c.periodic,
                                                            c.cells_per_support);
        const auto cells = static_cast<std::size_t>(geometry.total_cells);
        const std::size_t grid_scratch = n + n / 4 + 16; // NeighbourGrid::ensure_scratch
        std::vector<MemoryItem> items = {
            {"store", "state: pos, vel, rho", n * (2 * sizeof(VecT) + sizeof(Real))},
            {"store", "stage start: pos0, vel0, rho0", n * (2 * sizeof(VecT) + sizeof(Real))},
            {"store", "id, kind", n * (sizeof(ParticleId) + sizeof(Kind))},
            {"grid", "cell key, rank, permutation", 3 * sizeof(Index) * grid_scratch},
            {"grid", "cell starts", sizeof(Index) * (cells + 2)},
            {"solver", "derivatives: dv/dt, drho/dt", n * (sizeof(VecT) + sizeof(Real))},
        };
        if (c.viscosity == "vorticity")
            items.push_back({"effects", "alpha (vorticity viscosity), two copies", 2 * n * sizeof(Real)});
        if (uses_wall_band(c))
            items.push_back({"effects", "wall band flags", n});
        if (walls > 0)
            items.push_back({"monitors", "wall normals", static_cast<std::size_t>(walls) * sizeof(VecT)});
        const std::size_t sort = sort_scratch_bytes(Backend{}, n, static_cast<Index>(cells) + 1);
        if (sort > 0)
            items.push_back({"scratch", "binning (histograms or CUB)", sort});
        const std::size_t reduce = reduce_scratch_bytes(Backend{}, sizeof(ParticleSums) > sizeof(WallSums)
                                                                       ? sizeof(ParticleSums)
                                                                       : sizeof(WallSums));
        if (reduce > 0)
            items.push_back({"scratch", "reduction partials", reduce});
        return items;
    }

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
            r[i] = rho ? Real(rho[i]) : Real(m_config.rho0);
            require(kind[i] <= 2, "particle kind must be 0 (fluid), 1 (wall) or 2 (halo)");
            k[i] = static_cast<Kind>(kind[i]);
        }
        const Index first = m_store.size();
        m_store.append(n, p.data(), v.data(), r.data(), k.data());
        ensure_work(m_store.capacity());
        if (m_vorticity_alpha && n > 0) // new particles start at the base alpha, not at what a removed one left
        {
            std::vector<Real> base(static_cast<std::size_t>(n), Real(m_config.alpha));
            m_alpha.copy_from_host(base.data(), base.size(), static_cast<std::size_t>(first));
        }
        m_binned = false;
        m_mobile_count = -1;
    }

    void evaluate_derivatives() override
    {
        const auto entry = enter();
        if (!ensure_binned())
            return;
        derivatives(m_store.view());
        synchronize(Backend{});
    }

    std::int64_t advance(double t_target, std::int64_t max_steps) override
    {
        const auto entry = enter();
        std::int64_t done = 0;
        while (m_time < t_target && done < max_steps && !m_divergence.diverged)
        {
            step();
            ++done;
        }
        synchronize(Backend{});
        return done;
    }

    Index size() const override { return m_store.size(); }
    double time() const override { return m_time; }
    std::int64_t steps() const override { return m_steps; }
    std::int64_t force_passes() const override { return m_force_passes; }
    const DtStats& dt_stats() const override { return m_dt; }
    const PhaseTimes& phase_times() const override { return m_phase; }
    const Divergence& divergence() const override { return m_divergence; }
    Index particles_lost() const override { return m_lost; }
    Index particles_out() const override { return m_out; }
    std::string kernel_name() const override { return m_kernel_name; }
    void set_profiling(bool on) override { m_profiling = on; }
    RunCounters counters() const override
    {
        RunCounters c;
        c.time = m_time;
        c.steps = m_steps;
        c.force_passes = m_force_passes;
        c.next_id = m_store.next_id();
        c.lost = m_lost;
        c.out = m_out;
        c.dt = m_dt;
        return c;
    }
    void restore_counters(const RunCounters& c) override
    {
        m_time = c.time;
        m_steps = c.steps;
        m_force_passes = c.force_passes;
        m_store.set_next_id(c.next_id);
        m_lost = c.lost;
        m_out = c.out;
        m_dt = c.dt;
    }
    void set_field(const std::string& name, const void* in) override
    {
        const auto entry = enter();
        const auto n = static_cast<std::size_t>(m_store.size());
        if (name == "id")
            m_store.id().copy_from_host(static_cast<const ParticleId*>(in), n);
        else if (name == "alpha")
        {
            if (!m_vorticity_alpha)
                return;
            const auto* d = static_cast<const double*>(in);
            std::vector<Real> tmp(d, d + n);
            m_alpha.copy_from_host(tmp.data(), n);
        }
        else if (name == "pos" || name == "vel")
        {
            const std::vector<VecT> tmp = doubles_to_vectors(static_cast<const double*>(in), n);
            (name == "pos" ? m_store.pos() : m_store.vel()).copy_from_host(tmp.data(), n);
        }
        else if (name == "rho")
        {
            const auto* d = static_cast<const double*>(in);
            std::vector<Real> tmp(d, d + n);
            m_store.rho().copy_from_host(tmp.data(), n);
        }
        else
            throw InputError("set_field: field '" + name + "' cannot be set (use id, alpha, pos, vel or rho)");
    }

    void clear_particles() override
    {
        const auto entry = enter();
        m_store.truncate(0);
        m_binned = false;
        m_mobile_count = -1;
    }

    void add_particles_with_ids(Index n, const double* pos, const double* vel, const double* rho,
                                const std::uint8_t* kind, const ParticleId* ids) override
    {
        const Index first = m_store.size();
        const ParticleId next = m_store.next_id();
        add_particles(n, pos, vel, rho, kind);
        m_store.id().copy_from_host(ids, static_cast<std::size_t>(n), static_cast<std::size_t>(first));
        m_store.set_next_id(next); // the given ids are the driver's; this store's counter is not used up
    }

    /// The rows of the fluid and halo particles, in store order, in m_mobile_rows; returns their count. Found
    /// once after each change of the store's order or content (binning, adding, removing: they reset
    /// m_mobile_count) and reused by every mobile-field call until the next.
    Index mobile_rows()
    {
        if (m_mobile_count >= 0)
            return m_mobile_count;
        const Index n = m_store.size();
        const auto need = static_cast<std::size_t>(std::max<Index>(n, 1));
        if (m_mobile_rows.size() < need) // grow only: the count changes every step
        {
            m_mobile_rows.resize(need + need / 2);
            m_mobile_slot.resize(need + need / 2);
        }
        Index* s = m_mobile_slot.data();
        Index* rows = m_mobile_rows.data();
        const Kind* kind = m_store.view().kind;
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) { s[i] = kind[i] != Kind::Wall ? 1 : 0; });
        const Index count = exclusive_scan(Backend{}, s, s, n);
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) {
            if (kind[i] != Kind::Wall)
                rows[s[i]] = i;
        });
        m_mobile_count = count;
        return count;
    }

    Index mobile_count() override
    {
        const auto entry = enter();
        return mobile_rows();
    }
    int dimension() const override { return Dim; }

    /// src[rows[j]] for the mobile rows, in a backend buffer.
    template <class T> Buffer<T, Backend> gather_mobile(const Buffer<T, Backend>& src)
    {
        const Index m = mobile_rows();
        Buffer<T, Backend> out_buffer(static_cast<std::size_t>(std::max<Index>(m, 1)));
        T* out = out_buffer.data();
        const T* in = src.data();
        const Index* rows = m_mobile_rows.data();
        parallel_for(Backend{}, m, SPHCORE_LAMBDA(Index j) { out[j] = in[rows[j]]; });
        return out_buffer;
    }

    void copy_mobile_field(const std::string& name, void* out) override
    {
        const auto entry = enter();
        const auto m = static_cast<std::size_t>(mobile_rows());
        auto* d = static_cast<double*>(out);
        const auto same = [](Real r) { return r; };
        if (name == "pos" || name == "vel")
            vectors_to_doubles(gather_mobile(name == "pos" ? m_store.pos() : m_store.vel()), m, d);
        else if (name == "rho")
            scalars_to_doubles(gather_mobile(m_store.rho()), m, d, same);
        else if (name == "alpha" && m_vorticity_alpha)
            scalars_to_doubles(gather_mobile(m_alpha), m, d, same);
        else if (name == "id")
            gather_mobile(m_store.id()).copy_to_host(static_cast<ParticleId*>(out), m);
        else if (name == "kind")
            gather_mobile(m_store.kind()).copy_to_host(static_cast<Kind*>(out), m);
        else
            throw InputError("mobile field '" + name + "': use pos, vel, rho, id or kind (alpha with the vorticity "
                             "viscosity)");
    }

    int packed_width() const override { return 2 * Dim + 1 + (m_vorticity_alpha ? 1 : 0); }

    /// The mobile rows at[0..k) (positions in the mobile order; every mobile row when at is null) packed on the
    /// backend, pos, vel, rho (and alpha) per row as doubles, then copied out in one transfer: a halo refresh
    /// moves only the halo rows, in one copy each way.
    void pack_mobile(Index k, const Index* at, double* out) override
    {
        const auto entry = enter();
        const Index count = at != nullptr ? k : mobile_rows();
        const Buffer<Index, Backend> picked = mobile_picks(count, at, "pack_mobile");
        Buffer<Index, Backend> rows_buffer(static_cast<std::size_t>(std::max<Index>(count, 1)));
        Index* rows = rows_buffer.data();
        const Index* mobile = m_mobile_rows.data();
        const Index* pick = at != nullptr ? picked.data() : nullptr;
        parallel_for(Backend{}, count, SPHCORE_LAMBDA(Index j) { rows[j] = mobile[pick != nullptr ? pick[j] : j]; });
        pack_rows(rows, count).copy_to_host(out, static_cast<std::size_t>(count) * packed_width());
    }

    /// Store rows rows[0..k) packed on the backend: pos, vel, rho (and alpha) per row, as doubles.
    Buffer<double, Backend> pack_rows(const Index* rows, Index k)
    {
        const int w = packed_width();
        Buffer<double, Backend> packed(std::max<std::size_t>(static_cast<std::size_t>(k) * w, 1));
        double* p = packed.data();
        const auto view = m_store.view();
        const Real* alpha = m_vorticity_alpha ? m_alpha.data() : nullptr;
        parallel_for(Backend{}, k, SPHCORE_LAMBDA(Index j) {
            const Index i = rows[j];
            double* o = p + static_cast<std::size_t>(j) * w;
            for (int c = 0; c < Dim; ++c)
            {
                o[c] = static_cast<double>(view.pos[i][c]);
                o[Dim + c] = static_cast<double>(view.vel[i][c]);
            }
            o[2 * Dim] = static_cast<double>(view.rho[i]);
            if (alpha != nullptr)
                o[2 * Dim + 1] = static_cast<double>(alpha[i]);
        });
        return packed;
    }

    /// Writes rows packed as pack_mobile gives them into the mobile rows at[0..k), in one transfer.
    void unpack_mobile(Index k, const Index* at, const double* in) override
    {
        const auto entry = enter();
        const Buffer<Index, Backend> picked = mobile_picks(k, at, "unpack_mobile");
        const int w = packed_width();
        const std::size_t values = static_cast<std::size_t>(k) * static_cast<std::size_t>(w);
        Buffer<double, Backend> packed(std::max<std::size_t>(values, 1));
        packed.copy_from_host(in, values);
        const double* p = packed.data();
        const Index* rows = m_mobile_rows.data();
        const Index* pick = picked.data();
        const auto view = m_store.view();
        Real* alpha = m_vorticity_alpha ? m_alpha.data() : nullptr;
        parallel_for(Backend{}, k, SPHCORE_LAMBDA(Index j) {
            const Index i = rows[pick[j]];
            const double* o = p + static_cast<std::size_t>(j) * w;
            for (int c = 0; c < Dim; ++c)
            {
                view.pos[i][c] = static_cast<Real>(o[c]);
                view.vel[i][c] = static_cast<Real>(o[Dim + c]);
            }
            view.rho[i] = static_cast<Real>(o[2 * Dim]);
            if (alpha != nullptr)
                alpha[i] = static_cast<Real>(o[2 * Dim + 1]);
        });
    }

    /// The boxes on the backend (their corners copied into lo and hi), with this solver's periodic axes.
    DomainBoxes<Dim> device_boxes(const BoxArgs& b, Buffer<double, Backend>& lo, Buffer<double, Backend>& hi) const
    {
        require(b.count >= 1 && b.self >= 0 && b.self < b.count && b.lo != nullptr && b.hi != nullptr,
                "domain boxes: give the corners of at least one box and this domain's index among them");
        const auto corners = static_cast<std::size_t>(b.count) * Dim;
        lo.resize(corners);
        hi.resize(corners);
        lo.copy_from_host(b.lo, corners);
        hi.copy_from_host(b.hi, corners);
        DomainBoxes<Dim> g;
        g.lo = lo.data();
        g.hi = hi.data();
        g.count = b.count;
        g.width = b.width;
        for (int a = 0; a < Dim; ++a)
        {
            g.periodic[a] = m_config.periodic[a];
            g.period_lo[a] = m_config.lo[a];
            g.period_hi[a] = m_config.hi[a];
        }
        return g;
    }

    /// The rows i < n with flag[i] != 0, in order, on the backend (flag is overwritten); k is how many.
    Buffer<Index, Backend> flagged_rows(Index* flag, Index n, Index& k)
    {
        k = exclusive_scan(Backend{}, flag, flag, n);
        Buffer<Index, Backend> rows_buffer(static_cast<std::size_t>(std::max<Index>(k, 1)));
        Index* rows = rows_buffer.data();
        const Index* slot = flag;
        const Index count = k;
        // the scan leaves the flags as slots: row i is selected when its slot differs from the next one's
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) {
            const Index next = i + 1 < n ? slot[i + 1] : count;
            if (next != slot[i])
                rows[slot[i]] = i;
        });
        return rows_buffer;
    }

    /// Host copy of ids[rows[j]] for j < k, appended to `out`.
    void append_ids(const Index* rows, Index k, std::vector<ParticleId>& out)
    {
        Buffer<ParticleId, Backend> ids_buffer(static_cast<std::size_t>(std::max<Index>(k, 1)));
        ParticleId* ids = ids_buffer.data();
        const ParticleId* id = m_store.view().id;
        parallel_for(Backend{}, k, SPHCORE_LAMBDA(Index j) { ids[j] = id[rows[j]]; });
        const std::size_t first = out.size();
        out.resize(first + static_cast<std::size_t>(k));
        ids_buffer.copy_to_host(out.data() + first, static_cast<std::size_t>(k));
    }

    /// Appends to `out` the rows i with flag[i] != 0 (flag: n entries, overwritten), packed, and their ids.
    void append_flagged(Index* flag, Index n, DomainRows& out)
    {
        Index k = 0;
        const Buffer<Index, Backend> rows = flagged_rows(flag, n, k);
        out.counts.push_back(k);
        if (k == 0)
            return;
        const std::size_t values = static_cast<std::size_t>(k) * packed_width(), first = out.rows.size();
        out.rows.resize(first + values);
        pack_rows(rows.data(), k).copy_to_host(out.rows.data() + first, values);
        append_ids(rows.data(), k, out.ids);
    }

    DomainRows take_migrants(const BoxArgs& b) override
    {
        const auto entry = enter();
        DomainRows out;
        const Index n = m_store.size();
        Buffer<double, Backend> lo, hi;
        const DomainBoxes<Dim> g = device_boxes(b, lo, hi);
        Buffer<Index, Backend> dest_buffer(static_cast<std::size_t>(std::max<Index>(n, 1)));
        Buffer<Index, Backend> flag_buffer(static_cast<std::size_t>(std::max<Index>(n, 1)));
        Index* dest = dest_buffer.data();
        Index* flag = flag_buffer.data();
        const auto view = m_store.view();
        const int self = b.self;
        // -1 stays (walls, own fluid), -2 goes without being sent (halos), d goes to domain d
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) {
            if (view.kind[i] == Kind::Wall)
                dest[i] = -1;
            else if (view.kind[i] == Kind::Halo)
                dest[i] = -2;
            else
            {
                double x[Dim];
                for (int a = 0; a < Dim; ++a)
                    x[a] = static_cast<double>(view.pos[i][a]);
                const int o = g.owner(x);
                dest[i] = o == self ? -1 : o;
            }
        });
        for (int d = 0; d < b.count; ++d)
        {
            if (d == self)
            {
                out.counts.push_back(0);
                continue;
            }
            parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) { flag[i] = dest[i] == d ? 1 : 0; });
            append_flagged(flag, n, out);
        }
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) { flag[i] = dest[i] != -1 ? 1 : 0; });
        remove_flagged_rows(flag);
        return out;
    }

    DomainRows halo_rows(const BoxArgs& b) override
    {
        const auto entry = enter();
        DomainRows out;
        const Index n = m_store.size();
        Buffer<double, Backend> lo, hi;
        const DomainBoxes<Dim> g = device_boxes(b, lo, hi);
        Buffer<Index, Backend> flag_buffer(static_cast<std::size_t>(std::max<Index>(n, 1)));
        Index* flag = flag_buffer.data();
        for (int d = 0; d < b.count; ++d)
        {
            if (d == b.self)
            {
                out.counts.push_back(0);
                continue;
            }
            flag_fluid_near(flag, g, d);
            append_flagged(flag, n, out);
        }
        return out;
    }

    /// flag[i] = 1 for the fluid rows within the halo width of box d, else 0.
    void flag_fluid_near(Index* flag, const DomainBoxes<Dim>& g, int d)
    {
        const auto view = m_store.view();
        parallel_for(Backend{}, view.n, SPHCORE_LAMBDA(Index i) {
            double x[Dim];
            for (int a = 0; a < Dim; ++a)
                x[a] = static_cast<double>(view.pos[i][a]);
            flag[i] = view.kind[i] == Kind::Fluid && g.near(d, x) ? 1 : 0;
        });
    }

    HaloPlanRows halo_plan(const BoxArgs& b) override
    {
        const auto entry = enter();
        HaloPlanRows out;
        const Index n = m_store.size();
        mobile_rows(); // fills m_mobile_slot: a mobile row's position in the mobile order
        Buffer<double, Backend> lo, hi;
        const DomainBoxes<Dim> g = device_boxes(b, lo, hi);
        Buffer<Index, Backend> flag_buffer(static_cast<std::size_t>(std::max<Index>(n, 1)));
        Index* flag = flag_buffer.data();
        const auto view = m_store.view();
        for (int d = 0; d < b.count; ++d)
        {
            if (d == b.self)
            {
                out.counts.push_back(0);
                continue;
            }
            flag_fluid_near(flag, g, d);
            out.counts.push_back(append_mobile_selection(flag, n, out.at, out.ids));
        }
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) { flag[i] = view.kind[i] == Kind::Halo ? 1 : 0; });
        append_mobile_selection(flag, n, out.halo_at, out.halo_ids);
        return out;
    }

    /// Appends the mobile positions and ids of the rows i with flag[i] != 0 (flag: n entries, overwritten);
    /// returns how many. Needs mobile_rows() current.
    Index append_mobile_selection(Index* flag, Index n, std::vector<Index>& at, std::vector<ParticleId>& ids)
    {
        Index k = 0;
        const Buffer<Index, Backend> rows_buffer = flagged_rows(flag, n, k);
        if (k == 0)
            return 0;
        Buffer<Index, Backend> at_buffer(static_cast<std::size_t>(k));
        Index* where = at_buffer.data();
        const Index* rows = rows_buffer.data();
        const Index* mobile_slot = m_mobile_slot.data();
        parallel_for(Backend{}, k, SPHCORE_LAMBDA(Index j) { where[j] = mobile_slot[rows[j]]; });
        const std::size_t first = at.size();
        at.resize(first + static_cast<std::size_t>(k));
        at_buffer.copy_to_host(at.data() + first, static_cast<std::size_t>(k));
        append_ids(rows, k, ids);
        return k;
    }

    DomainRows sample_fluid(std::uint64_t stride) override
    {
        const auto entry = enter();
        DomainRows out;
        const Index n = m_store.size();
        Buffer<Index, Backend> flag_buffer(static_cast<std::size_t>(std::max<Index>(n, 1)));
        Index* flag = flag_buffer.data();
        const auto view = m_store.view();
        const std::uint64_t every = stride > 0 ? stride : 1;
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) {
            // splitmix64's finaliser: ids on a lattice map to well-spread values, so no row or column is favoured
            std::uint64_t z = static_cast<std::uint64_t>(view.id[i]) + 0x9e3779b97f4a7c15ull;
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
            z ^= z >> 31;
            flag[i] = view.kind[i] == Kind::Fluid && z % every == 0 ? 1 : 0;
        });
        append_flagged(flag, n, out);
        return out;
    }

    void add_mobile(Index k, const double* rows, const ParticleId* ids, Kind kind) override
    {
        const auto entry = enter();
        require(kind != Kind::Wall, "add_mobile: fluid or halo rows only (walls stay resident)");
        const int w = packed_width();
        std::vector<double> pos(static_cast<std::size_t>(k) * Dim), vel(pos.size()), rho(static_cast<std::size_t>(k));
        std::vector<Real> alpha(m_vorticity_alpha ? static_cast<std::size_t>(k) : 0);
        for (Index j = 0; j < k; ++j)
        {
            const double* o = rows + static_cast<std::size_t>(j) * w;
            for (int c = 0; c < Dim; ++c)
            {
                pos[static_cast<std::size_t>(j) * Dim + c] = o[c];
                vel[static_cast<std::size_t>(j) * Dim + c] = o[Dim + c];
            }
            rho[static_cast<std::size_t>(j)] = o[2 * Dim];
            if (m_vorticity_alpha)
                alpha[static_cast<std::size_t>(j)] = static_cast<Real>(o[2 * Dim + 1]);
        }
        const Index first = m_store.size();
        const std::vector<std::uint8_t> kinds(static_cast<std::size_t>(k), static_cast<std::uint8_t>(kind));
        add_particles_with_ids(k, pos.data(), vel.data(), rho.data(), kinds.data(), ids);
        if (m_vorticity_alpha && k > 0)
            m_alpha.copy_from_host(alpha.data(), alpha.size(), static_cast<std::size_t>(first));
    }

    /// Removes the rows with flag[i] != 0, alpha with them; the walls and the rest keep their order.
    void remove_flagged_rows(const Index* flag)
    {
        const Buffer<Index, Backend> source_buffer = m_store.remove_flagged(flag);
        if (m_vorticity_alpha && m_store.size() > 0)
        {
            const Index* source = source_buffer.data();
            const Real* from = m_alpha.data();
            Real* to = m_alpha_next.data();
            parallel_for(Backend{}, m_store.size(), SPHCORE_LAMBDA(Index j) { to[j] = from[source[j]]; });
            m_alpha.swap(m_alpha_next);
        }
        m_binned = false;
        m_mobile_count = -1;
    }

    /// The positions at[0..k) in the mobile order on the backend, each checked to be one (null: none needed).
    Buffer<Index, Backend> mobile_picks(Index k, const Index* at, const char* who)
    {
        const Index m = mobile_rows();
        Buffer<Index, Backend> picked(static_cast<std::size_t>(std::max<Index>(at != nullptr ? k : 0, 1)));
        if (at == nullptr)
            return picked;
        for (Index j = 0; j < k; ++j)
            require(at[j] >= 0 && at[j] < m, std::string(who) + ": row " + std::to_string(at[j]) +
                                                 " is not one of the " + std::to_string(m) + " fluid and halo rows");
        picked.copy_from_host(at, static_cast<std::size_t>(k));
        return picked;
    }

    ParticleId next_id() const override { return m_store.next_id(); }

    void copy_field(const std::string& name, void* out) const override
    {
        const auto entry = enter();
        auto& store = const_cast<ParticleStore<Backend, Real, Dim>&>(m_store);
        const auto n = static_cast<std::size_t>(store.size());
        auto* d = static_cast<double*>(out);
        if (name == "pos")
            vectors_to_doubles(store.pos(), n, d);
        else if (name == "vel")
            vectors_to_doubles(store.vel(), n, d);
        else if (name == "acc")
            vectors_to_doubles(m_acc, n, d);
        else if (name == "rho")
            scalars_to_doubles(store.rho(), n, d, [](Real r) { return r; });
        else if (name == "pressure")
            scalars_to_doubles(store.rho(), n, d, [this](Real r) { return m_params.eos.pressure(r); });
        else if (name == "drho")
            scalars_to_doubles(m_drho, n, d, [](Real r) { return r; });
        else if (name == "alpha" && m_vorticity_alpha)
            scalars_to_doubles(m_alpha, n, d, [](Real a) { return a; });
        else if (name == "alpha")
            std::fill(d, d + n, m_config.alpha);
        else if (name == "id")
            store.id().copy_to_host(static_cast<ParticleId*>(out), n);
        else if (name == "kind")
            store.kind().copy_to_host(static_cast<Kind*>(out), n);
        else
            throw InputError("unknown field '" + name + "': use pos, vel, rho, pressure, id, kind, acc, drho or alpha");
    }

    /// Host copy of the first n vectors of a backend buffer, as n x Dim doubles.
    static void vectors_to_doubles(const Buffer<VecT, Backend>& buffer, std::size_t n, double* out)
    {
        std::vector<VecT> tmp(n);
        buffer.copy_to_host(tmp.data(), n);
        for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < Dim; ++k)
                out[i * Dim + k] = double(tmp[i][k]);
    }

    /// n x Dim doubles as n vectors of this precision.
    static std::vector<VecT> doubles_to_vectors(const double* d, std::size_t n)
    {
        std::vector<VecT> v(n);
        for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < Dim; ++k)
                v[i][k] = Real(d[i * Dim + k]);
        return v;
    }

    /// Host copy of the first n values of a backend buffer, each mapped through f, as doubles.
    template <class F> static void scalars_to_doubles(const Buffer<Real, Backend>& buffer, std::size_t n, double* out, F f)
    {
        std::vector<Real> tmp(n);
        buffer.copy_to_host(tmp.data(), n);
        for (std::size_t i = 0; i < n; ++i)
            out[i] = double(f(tmp[i]));
    }

    // --- the step, public because CUDA extended lambdas cannot live in private member functions ---

    /// Sorts the particles into cell order and reorders every field (and alpha) with them; drops those that
    /// left the grid. False when a position is not finite (the divergence is reported).
    bool bin(Clock::time_point& t0)
    {
        m_mobile_count = -1; // the order changes and what left the grid is dropped
        const BinningStats stats = m_grid.sort(m_store, m_outlets);
        mark(m_phase.binning, t0);
        m_grid.reorder(m_store);
        if (m_vorticity_alpha)
        {
            const Index* perm = m_grid.permutation();
            const Real* from = m_alpha.data();
            Real* to = m_alpha_next.data();
            parallel_for(Backend{}, m_store.size(), SPHCORE_LAMBDA(Index j) { to[j] = from[perm[j]]; });
            m_alpha.swap(m_alpha_next);
        }
        mark(m_phase.reorder, t0);
        m_binned = true;
        if (stats.nan > 0 || stats.outside > 0)
        {
            if (stats.nan > 0)
            {
                report_nonfinite_position();
                return false;
            }
            // Particles that left the grid or crossed an outlet were moved to the end by the binning: drop them.
            // Halo copies among them are dropped uncounted: their owners count the originals.
            const ParticleView<Real, Dim> p = m_store.view();
            const Index first = stats.inside;
            const Index halos = reduce(Backend{}, stats.outside, Index(0), SumOp<Index>{}, SPHCORE_LAMBDA(Index j)->Index {
                return p.kind[first + j] == Kind::Halo ? 1 : 0;
            });
            m_out += stats.out;
            m_lost += stats.outside - stats.out - halos;
            m_store.truncate(stats.inside);
        }
        return true;
    }

    // One RK3 step: begin_step(), then [pass(), dt from local_dt(), update_stage(0)], [pass(), update_stage(1)],
    // [pass(), update_stage(2)], end_step(). A driver of several domains calls the same pieces, refreshing the
    // halos before each pass and taking the smallest local_dt() of all domains (docs/decomposition.md).
    void step()
    {
        if (!begin_step())
            return;
        pass();
        const double dt = local_dt();
        if (m_divergence.diverged)
            return;
        record_dt(dt, local_dt_criterion());
        update_stage(0, dt);
        pass();
        update_stage(1, dt);
        pass();
        update_stage(2, dt);
        end_step(dt);
    }

    bool begin_step() override
    {
        const auto entry = enter();
        auto t0 = now();
        if (!bin(t0))
            return false;

        ParticleView<Real, Dim> p = m_store.view();
        const Index n = p.n;
        if (m_uses_wall_band)
        {
            const double width = m_config.wall_band_over_dx * m_config.dx;
            parallel_for(Backend{}, n, WallBandMarker<Real, Dim>{p, m_grid.view(m_store), m_wall_band.data(),
                                                                 Real(width * width)});
            mark(m_phase.binning, t0);
        }
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) {
            p.pos0[i] = p.pos[i];
            p.vel0[i] = p.vel[i];
            p.rho0[i] = p.rho[i];
        });
        mark(m_phase.integrate, t0);
        return true;
    }

    void pass() override
    {
        const auto entry = enter();
        auto t0 = now();
        derivatives(m_store.view());
        mark(m_phase.derivatives, t0);
    }

    double local_dt() override
    {
        const auto entry = enter();
        auto t0 = now();
        const double dt = choose_dt(m_store.view());
        mark(m_phase.reductions, t0);
        return dt;
    }

    void update_stage(int stage, double dt) override
    {
        const auto entry = enter();
        // u = a u0 + b (u + dt L(u)): the three stages of the third-order TVD Runge-Kutta scheme
        static constexpr Real a[3] = {Real(0), Real(0.75), Real(1.0 / 3.0)};
        static constexpr Real b[3] = {Real(1), Real(0.25), Real(2.0 / 3.0)};
        require(stage >= 0 && stage < 3, "update_stage: the stage must be 0, 1 or 2");
        auto t0 = now();
        stage_update(m_store.view(), a[stage], b[stage], Real(dt));
        mark(m_phase.integrate, t0);
    }

    void end_step(double dt) override
    {
        const auto entry = enter();
        if (m_config.density_filter != "none")
            apply_density_filter(density_filter_moments());
        advance_clock(dt);
    }

    void advance_clock(double dt) override
    {
        m_time += dt;
        ++m_steps;
    }

    FilterMoments density_filter_moments() override
    {
        const auto entry = enter();
        auto t0 = now();
        const FilterMoments m = m_config.density_filter == "none" ? FilterMoments{} : filter_moments(m_store.view());
        mark(m_phase.reductions, t0);
        return m;
    }

    void apply_density_filter(const FilterMoments& m) override
    {
        const auto entry = enter();
        if (m_config.density_filter == "none")
            return;
        auto t0 = now();
        clip_densities(m_store.view(), m);
        mark(m_phase.reductions, t0);
    }

    void set_wall_normals(ParticleId first_id, Index n, const double* normals) override
    {
        const auto entry = enter();
        std::vector<VecT> tmp(static_cast<std::size_t>(n));
        for (Index i = 0; i < n; ++i)
            for (int d = 0; d < Dim; ++d)
                tmp[i][d] = Real(normals[i * Dim + d]);
        m_wall_normals.resize(static_cast<std::size_t>(n));
        m_wall_normals.copy_from_host(tmp.data(), tmp.size());
        m_wall_id_base = first_id;
        m_wall_count = n;
    }

    /// The grid is built by each step; before the first one (or after a restart) the queries build it here. A
    /// stable sort of the same keys gives the next step the same order it would have had, so runs do not change.
    /// False when a position is not finite.
    bool ensure_binned()
    {
        if (m_binned)
            return true;
        auto t0 = now();
        return bin(t0);
    }

    MonitorSample monitor() override
    {
        const auto entry = enter();
        if (!ensure_binned())
            return MonitorSample{};
        const ParticleView<Real, Dim> p = m_store.view();
        const double mass = double(m_params.mass);
        const TaitEos<Real> eos = m_params.eos;
        const VecT g = m_params.gravity;
        const ParticleSums sums =
            reduce(Backend{}, p.n, ParticleSums{}, CombineOp<ParticleSums>{}, SPHCORE_LAMBDA(Index i) {
                ParticleSums e;
                if (p.kind[i] != Kind::Fluid)
                    return e;
                const double rho = double(p.rho[i]);
                const double v2 = double(norm2(p.vel[i]));
                const double height = -double(dot(g, p.pos[i]));
                const double check = rho + v2 + height;
                if (!(check - check == 0.0) || !(rho > 0.0))
                {
                    e.nonfinite = 1;
                    return e;
                }
                e.fluid = 1;
                e.speed2_max = v2;
                e.speed_at = i;
                e.kinetic = 0.5 * mass * v2;
                e.potential = mass * height;
                e.internal = mass * eos.internal_energy(rho);
                e.volume = mass / rho;
                e.rho_min = e.rho_max = rho;
                e.rho_min_at = e.rho_max_at = i;
                return e;
            });
        // Walls matter within r0 (the potential) and about dx (a particle through a wall): one ring of cells, of
        // side >= h, is enough, a fifth of the cells of the full support in 3D.
        GridView<Real, Dim> grid = m_grid.view(m_store);
        Real side = Real(1) / grid.geometry.inv_cell[0];
        for (int d = 1; d < Dim; ++d)
            side = std::min(side, Real(1) / grid.geometry.inv_cell[d]);
        if (Real(m_config.lj_r0) <= side)
        {
            grid.reach = 1;
            grid.support2 = std::min(grid.support2, side * side);
        }
        const LennardJonesWall<Real> lj = m_params.wall;
        const VecT* normals = m_wall_count > 0 ? m_wall_normals.data() : nullptr;
        const ParticleId base = m_wall_id_base;
        const ParticleId count = static_cast<ParticleId>(m_wall_count);
        // A particle through a wall of spacing s has a wall particle within s/2 across in 2D, s/sqrt(2) in 3D.
        const double spacing = m_config.wall_spacing > 0 ? m_config.wall_spacing : m_config.dx;
        const double lateral2 = 1.1 * 0.25 * spacing * spacing * (Dim - 1);
        const WallSums walls = reduce(Backend{}, p.n, WallSums{}, CombineOp<WallSums>{}, SPHCORE_LAMBDA(Index a) {
            WallSums e;
            if (p.kind[a] != Kind::Fluid)
                return e;
            double phi = 0, nearest2 = 1e300;
            Index nearest = -1;
            VecT r_nearest = VecT::zero();
            grid.for_each_neighbour(p.pos[a], [&](Index b, const VecT& r_ab, Real r2) {
                if (p.kind[b] != Kind::Wall)
                    return;
                phi += lj.potential(double(r2));
                if (double(r2) < nearest2)
                {
                    nearest2 = double(r2);
                    nearest = b;
                    r_nearest = r_ab;
                }
            });
            e.wall = mass * phi;
            if (nearest >= 0)
            {
                e.near = 1;
                const ParticleId k = p.id[nearest] - base;
                if (normals != nullptr && p.id[nearest] >= base && k < count)
                {
                    // Behind the wall only within the layer's extent: a particle past an open end (water falling
                    // off a floor's edge) is beside the last wall particle, not through it.
                    const double normal_part = double(dot(r_nearest, normals[k]));
                    if (nearest2 - normal_part * normal_part <= lateral2 || normal_part >= 0)
                    {
                        e.distance = normal_part;
                        e.at = a;
                    }
                }
            }
            return e;
        });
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
            m_store.id().copy_to_host(&out.rho_min_id, 1, static_cast<std::size_t>(sums.rho_min_at));
            m_store.id().copy_to_host(&out.rho_max_id, 1, static_cast<std::size_t>(sums.rho_max_at));
        }
        out.fluid_count = sums.fluid;
        if (sums.speed_at >= 0)
        {
            out.speed_max = std::sqrt(sums.speed2_max);
            m_store.id().copy_to_host(&out.speed_max_id, 1, static_cast<std::size_t>(sums.speed_at));
            VecT x;
            m_store.pos().copy_to_host(&x, 1, static_cast<std::size_t>(sums.speed_at));
            for (int d = 0; d < Dim; ++d)
                out.speed_max_position[d] = double(x[d]);
        }
        if (walls.at >= 0)
        {
            out.wall_distance_min = walls.distance;
            m_store.id().copy_to_host(&out.wall_distance_id, 1, static_cast<std::size_t>(walls.at));
            VecT x;
            m_store.pos().copy_to_host(&x, 1, static_cast<std::size_t>(walls.at));
            for (int d = 0; d < Dim; ++d)
                out.wall_distance_position[d] = double(x[d]);
        }
        return out;
    }

    void set_gauges(const GaugeSpec& spec) override
    {
        const auto entry = enter();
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

    GaugeSample sample_gauges() override
    {
        const auto entry = enter();
        GaugeSample out;
        if (!ensure_binned())
            return out;
        const ParticleView<Real, Dim> p = m_store.view();
        const GridView<Real, Dim> grid = m_grid.view(m_store);
        const Index n_probes = static_cast<Index>(m_probes.size());
        if (n_probes > 0)
        {
            sample_probes<Backend>(p, grid, WendlandC2<Real, Dim>::make(m_params.h), m_params.mass, m_params.eos,
                                   m_probes.data(), n_probes, m_probe_values.data());
            out.probes.resize(m_probe_values.size());
            m_probe_values.copy_to_host(out.probes.data(), out.probes.size());
        }
        for (const auto& s : m_sections)
            out.discharge.push_back(sample_section<Backend>(p, s, m_params.mass));
        for (const auto& box : m_patches)
        {
            const Vec<double, Dim> f = sample_patch<Backend>(p, grid, m_params.wall, m_params.mass, box.first, box.second);
            for (int d = 0; d < Dim; ++d)
                out.force.push_back(f[d]);
        }
        return out;
    }

    /// The method's statistical density filter: fluid densities (or, for "hydrostatic", their deviations from
    /// the hydrostatic density rho_h(z) under the still-water level) are clipped to mean +- 2 std, every step.
    /// In two halves so that a driver of domains can sum the moments of all domains before clipping.
    FilterReference<Real, Dim> filter_reference() const
    {
        return {m_config.density_filter == "hydrostatic", Real(m_config.filter_level), m_params.eos.rho0,
                Real(m_params.eos.rho0 * std::sqrt(double(norm2(m_params.gravity))) / double(m_params.eos.B))};
    }

    /// Which particles the filter reads and clips: fluid, and for "hydrostatic" only outside the wall band
    /// (physics/wall_band.hpp); the global filter is the paper's and takes all fluid.
    struct FilterSelection
    {
        const Kind* kind;
        const std::uint8_t* band; ///< null: no band
        SPHCORE_INLINE bool operator()(Index i) const
        {
            return kind[i] == Kind::Fluid && (band == nullptr || band[i] == 0);
        }
    };

    FilterSelection filter_selection(const ParticleView<Real, Dim>& p) const
    {
        return {p.kind, m_config.density_filter == "hydrostatic" && m_uses_wall_band ? m_wall_band.data() : nullptr};
    }

    FilterMoments filter_moments(const ParticleView<Real, Dim>& p)
    {
        const FilterReference<Real, Dim> reference = filter_reference();
        const FilterSelection filtered = filter_selection(p);
        using Moments = Vec<double, 3>;
        const Moments m = reduce(Backend{}, p.n, Moments::zero(), SumOp<Moments>{}, SPHCORE_LAMBDA(Index i) {
            Moments s = Moments::zero();
            if (filtered(i))
            {
                const double d = double(p.rho[i] - reference(p.pos[i]));
                s[0] = 1;
                s[1] = d;
                s[2] = d * d;
            }
            return s;
        });
        return FilterMoments{m[0], m[1], m[2]};
    }

    void clip_densities(const ParticleView<Real, Dim>& p, const FilterMoments& m)
    {
        if (m.count < 2)
            return;
        const FilterReference<Real, Dim> reference = filter_reference();
        const FilterSelection filtered = filter_selection(p);
        const double mean = m.sum / m.count;
        const double stdev = std::sqrt(std::max(0.0, m.sum2 / m.count - mean * mean));
        const Real lo = Real(mean - 2 * stdev), hi = Real(mean + 2 * stdev);
        parallel_for(Backend{}, p.n, SPHCORE_LAMBDA(Index i) {
            if (!filtered(i))
                return;
            const Real ref = reference(p.pos[i]);
            const Real d = p.rho[i] - ref;
            p.rho[i] = ref + (d < lo ? lo : (d > hi ? hi : d));
        });
    }

    void derivatives(const ParticleView<Real, Dim>& p)
    {
        Derivatives<Real, Dim> out{m_acc.data(), m_drho.data()};
        if (m_vorticity_alpha)
        {
            out.alpha_in = m_alpha.data();
            out.alpha_out = m_alpha_next.data();
        }
        if (m_uses_wall_band)
            out.wall_band = m_wall_band.data();
        m_pass(p, m_grid.view(m_store), m_params, out);
        if (m_vorticity_alpha)
            m_alpha.swap(m_alpha_next);
        ++m_force_passes;
    }

    /// u = a u0 + b (u + dt L(u)) for fluid particles; walls stay where they are; fluid in an inlet's buffer zone
    /// moves at the inlet's velocity.
    void stage_update(const ParticleView<Real, Dim>& p, Real a, Real b, Real dt)
    {
        const InflowBuffers<Real, Dim> buffers = m_buffers;
        const VecT* acc = m_acc.data();
        const Real* drho = m_drho.data();
        parallel_for(Backend{}, p.n, SPHCORE_LAMBDA(Index i) {
            const VecT v = p.vel[i];
            if (p.kind[i] == Kind::Halo)
                return; // its owner integrates it; the halo exchange brings the new state
            if (p.kind[i] != Kind::Fluid)
            {
                // Walls keep their velocity; a moving wall (e.g. Couette's lid) is carried along exactly.
                if (norm2(v) > Real(0))
                    p.pos[i] = p.pos0[i] * a + (p.pos[i] + v * dt) * b;
                return;
            }
            const int k = buffers.count > 0 ? buffers.find(p.pos[i]) : -1;
            if (k >= 0)
            {
                // in an inlet's buffer zone: carried at the inlet's velocity (inflow_buffers.hpp)
                const VecT u = buffers.velocity[k];
                p.pos[i] = p.pos0[i] * a + (p.pos[i] + u * dt) * b;
                p.vel[i] = u;
                p.rho[i] = p.rho0[i] * a + (p.rho[i] + drho[i] * dt) * b;
                return;
            }
            p.pos[i] = p.pos0[i] * a + (p.pos[i] + v * dt) * b;
            p.vel[i] = p.vel0[i] * a + (v + acc[i] * dt) * b;
            p.rho[i] = p.rho0[i] * a + (p.rho[i] + drho[i] * dt) * b;
        });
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
        m_buffers = b;
    }

    double choose_dt(const ParticleView<Real, Dim>& p)
    {
        const VecT* acc = m_acc.data();
        const Real* drho = m_drho.data();
        const Real rho_lo = Real(m_config.rho0 * (1 - m_config.density_band));
        const Real rho_hi = Real(m_config.rho0 * (1 + m_config.density_band));
        const StepExtremes<Real> ext =
            reduce(Backend{}, p.n, StepExtremes<Real>{}, StepExtremesOp<Real>{}, SPHCORE_LAMBDA(Index i) {
                StepExtremes<Real> e;
                if (p.kind[i] != Kind::Fluid)
                    return e;
                e.acc2 = norm2(acc[i]);
                e.acc_at = i;
                e.vel2 = norm2(p.vel[i]);
                const Real check = e.acc2 + e.vel2 + drho[i] + p.rho[i] + norm2(p.pos[i]);
                if (!(check == check) || fabs(check) > Real(1e30) || !(p.rho[i] >= rho_lo && p.rho[i] <= rho_hi))
                    e.bad = i;
                return e;
            });
        if (ext.bad >= 0)
        {
            report_divergence(ext.bad);
            return 0;
        }
        const SolverConfig& c = m_config;
        double dt;
        int criterion;
        if (c.dt_fixed > 0)
        {
            dt = c.dt_fixed;
            criterion = int(DtCriterion::Fixed);
        }
        else
        {
            const double vmax = std::sqrt(double(ext.vel2));
            const double amax = std::sqrt(double(ext.acc2));
            // The largest alpha any particle can have: alpha_max where alpha follows the vorticity.
            const double alpha = m_vorticity_alpha ? std::max(c.alpha, c.alpha_max) : c.alpha;
            const double dt_acoustic = c.dt_acoustic_coef * c.h / (c.c0 * (1 + 0.6 * alpha) + vmax);
            const double dt_force = amax > 0 ? c.dt_force_coef * std::sqrt(c.dt_force_length / amax) : 1e30;
            dt = std::min(dt_acoustic, dt_force);
            criterion = dt_acoustic <= dt_force ? int(DtCriterion::Acoustic) : int(DtCriterion::Force);
            if (c.dt_max < dt)
            {
                dt = c.dt_max;
                criterion = int(DtCriterion::Maximum);
            }
            if (dt < c.dt_floor && ext.acc_at >= 0)
            {
                // The force criterion collapses when accelerations blow up: stop before the run crawls.
                m_dt.last = dt;
                m_dt.last_criterion = m_dt_criterion = criterion;
                report_divergence(ext.acc_at);
                m_divergence.field = "time step";
                m_divergence.value = dt;
                return 0;
            }
        }
        m_dt_criterion = criterion;
        return dt;
    }

    int local_dt_criterion() const override { return m_dt_criterion; }

    void record_dt(double dt, int criterion) override
    {
        require(criterion >= 0 && criterion < dt_criterion_count, "record_dt: no such time-step criterion");
        m_dt.min = std::min(m_dt.min, dt);
        m_dt.max = std::max(m_dt.max, dt);
        m_dt.sum += dt;
        ++m_dt.count;
        ++m_dt.limited_by[criterion];
        m_dt.last = dt;
        m_dt.last_criterion = criterion;
    }

  private:
    static int bind_device(int device)
    {
        activate_device(Backend{}, device);
        return device >= 0 ? device : active_device(Backend{});
    }
    static bool uses_wall_band(const SolverConfig& c)
    {
        return c.wall_band && (c.density_filter == "hydrostatic" || c.diffusion == "delta");
    }

    void ensure_work(Index capacity)
    {
        if (m_acc.size() < static_cast<std::size_t>(capacity))
        {
            m_acc.resize(static_cast<std::size_t>(capacity));
            m_drho.resize(static_cast<std::size_t>(capacity));
        }
        if (m_uses_wall_band && m_wall_band.size() < static_cast<std::size_t>(capacity))
            m_wall_band.resize(static_cast<std::size_t>(capacity));
        if (m_vorticity_alpha && m_alpha.size() < static_cast<std::size_t>(capacity))
        {
            const std::size_t old = m_alpha.size();
            m_alpha.resize(static_cast<std::size_t>(capacity));
            m_alpha_next.resize(static_cast<std::size_t>(capacity));
            std::vector<Real> base(static_cast<std::size_t>(capacity) - old, Real(m_config.alpha));
            m_alpha.copy_from_host(base.data(), base.size(), old);
        }
    }

    void report_divergence(Index i)
    {
        const auto one = [&](auto& buffer, auto& value) { buffer.copy_to_host(&value, 1, static_cast<std::size_t>(i)); };
        VecT acc, pos, vel;
        Real rho, drho;
        ParticleId id;
        one(m_acc, acc);
        one(m_store.pos(), pos);
        one(m_store.vel(), vel);
        one(m_store.rho(), rho);
        one(m_drho, drho);
        one(m_store.id(), id);
        m_divergence.diverged = true;
        m_divergence.id = id;
        for (int d = 0; d < Dim; ++d)
            m_divergence.position[d] = double(pos[d]);
        auto finite = [](double x) { return std::isfinite(x) && std::fabs(x) <= 1e30; };
        if (!finite(norm2(pos)))
            m_divergence.field = "position", m_divergence.value = double(norm2(pos));
        else if (!finite(rho))
            m_divergence.field = "density", m_divergence.value = double(rho);
        else if (!finite(norm2(vel)))
            m_divergence.field = "velocity", m_divergence.value = double(norm2(vel));
        else if (!finite(drho))
            m_divergence.field = "density rate", m_divergence.value = double(drho);
        else if (std::fabs(double(rho) / m_config.rho0 - 1) > m_config.density_band)
            m_divergence.field = "density", m_divergence.value = double(rho); // outside rho0 (1 +- density_band)
        else
            m_divergence.field = "acceleration", m_divergence.value = double(norm2(acc));
        m_divergence.step = m_steps;
        m_divergence.time = m_time;
    }

    void report_nonfinite_position()
    {
        // The binning put non-finite positions last; find the first of them on the host.
        const auto n = static_cast<std::size_t>(m_store.size());
        std::vector<VecT> pos(n);
        m_store.pos().copy_to_host(pos.data(), n);
        for (std::size_t i = n; i-- > 0;)
        {
            const double s = double(norm2(pos[i]));
            if (!std::isfinite(s) || s > 1e60)
            {
                report_divergence(static_cast<Index>(i));
                m_divergence.field = "position";
                return;
            }
        }
    }

    Clock::time_point now() const { return Clock::now(); }
    /// Adds the time since t0 to a phase and restarts t0 (synchronising first when profiling).
    void mark(double& phase, Clock::time_point& t0)
    {
        if (m_profiling)
            synchronize(Backend{});
        const auto t1 = Clock::now();
        phase += std::chrono::duration<double>(t1 - t0).count();
        t0 = t1;
    }

    std::shared_ptr<MemoryCounter> m_memory; ///< what this solver's buffers are charged to (first: built first)
    int m_device;                            ///< the GPU it launches on (0 on the host)
    MemoryScope m_construction_scope;        ///< charges the members below while they are built
    SolverConfig m_config;
    PhysicsParams<Real, Dim> m_params;
    DerivativePassFn<Real, Dim> m_pass;
    std::string m_kernel_name;
    ParticleStore<Backend, Real, Dim> m_store;
    NeighbourGrid<Backend, Real, Dim> m_grid;
    Buffer<VecT, Backend> m_acc;
    Buffer<Real, Backend> m_drho;
    double m_time = 0;
    std::int64_t m_steps = 0, m_force_passes = 0;
    DtStats m_dt;
    PhaseTimes m_phase;
    Divergence m_divergence;
    Index m_lost = 0, m_out = 0;
    Buffer<VecT, Backend> m_probes;             // gauge probe points
    Buffer<double, Backend> m_probe_values;     // (Dim + 2) per probe
    std::vector<SectionView<Real, Dim>> m_sections;
    std::vector<std::pair<VecT, VecT>> m_patches;
    OutletPlanes<Real, Dim> m_outlets;
    InflowBuffers<Real, Dim> m_buffers;
    bool m_profiling = false;
    bool m_vorticity_alpha = false;
    Buffer<Real, Backend> m_alpha, m_alpha_next; ///< per-particle alpha (vorticity viscosity only)
    bool m_uses_wall_band = false;
    int m_dt_criterion = 0; ///< what set the last local_dt()
    Buffer<Index, Backend> m_mobile_rows, m_mobile_slot; ///< the fluid and halo rows (mobile_rows) and scratch
    Index m_mobile_count = -1;                           ///< their count; -1: the store changed since they were found
    Buffer<std::uint8_t, Backend> m_wall_band;   ///< 1: fluid with a wall in its support (set after each binning)
    bool m_binned = false;                       ///< the grid describes the store (a step or monitor() built it)
    Buffer<VecT, Backend> m_wall_normals;        ///< by wall id - m_wall_id_base (monitors only)
    ParticleId m_wall_id_base = 0;
    Index m_wall_count = 0;
};
/// SolverImpl::memory_plan of the configured dimension and precision on Backend.
template <class Backend> std::vector<MemoryItem> memory_plan_for(const SolverConfig& c, Index capacity, Index walls)
{
    if (c.dim == 2 && c.precision == "float")
        return SolverImpl<Backend, float, 2>::memory_plan(c, capacity, walls);
    if (c.dim == 2 && c.precision == "double")
        return SolverImpl<Backend, double, 2>::memory_plan(c, capacity, walls);
    if (c.dim == 3 && c.precision == "float")
        return SolverImpl<Backend, float, 3>::memory_plan(c, capacity, walls);
    if (c.dim == 3 && c.precision == "double")
        return SolverImpl<Backend, double, 3>::memory_plan(c, capacity, walls);
    throw InputError("dim must be 2 or 3 and precision 'float' or 'double'");
}

/// The solver of the configured dimension and precision on Backend, running the given compiled pass.
template <class Backend>
std::unique_ptr<Solver> make_solver_for(const SolverConfig& c, void* pass, const std::string& name)
{
    if (c.dim == 2 && c.precision == "float")
        return std::make_unique<SolverImpl<Backend, float, 2>>(c, reinterpret_cast<DerivativePassFn<float, 2>>(pass), name);
    if (c.dim == 2 && c.precision == "double")
        return std::make_unique<SolverImpl<Backend, double, 2>>(c, reinterpret_cast<DerivativePassFn<double, 2>>(pass), name);
    if (c.dim == 3 && c.precision == "float")
        return std::make_unique<SolverImpl<Backend, float, 3>>(c, reinterpret_cast<DerivativePassFn<float, 3>>(pass), name);
    if (c.dim == 3 && c.precision == "double")
        return std::make_unique<SolverImpl<Backend, double, 3>>(c, reinterpret_cast<DerivativePassFn<double, 3>>(pass), name);
    throw InputError("dim must be 2 or 3 and precision 'float' or 'double'");
}

} // namespace sphcore

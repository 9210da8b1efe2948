// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file solver.hpp
/// \brief The solver interface the bindings see: plain types only, no CUDA, no templates. One
/// implementation per (backend, dimension, precision) is instantiated in cpp/src/solver_host.cpp and
/// cuda/solver_cuda.cu; make_solver() picks it and the compiled pair loop for the configured effect set.

#include "config.hpp"
#include "fields.hpp"
#include "gauges.hpp"
#include "memory.hpp"
#include "monitors.hpp"
#include "physics_params.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sphcore {
/// Why the time step had the value it had.
enum class DtCriterion : int
{
    Acoustic = 0,
    Force = 1,
    Fixed = 2,
    Maximum = 3,
};
constexpr int dt_criterion_count = 4;
inline const char* dt_criterion_name(int c)
{
    static const char* names[] = {"acoustic", "force", "fixed", "maximum"};
    return names[c];
}

/// Time-step history of a run.
struct DtStats
{
    double min = 0, max = 0, sum = 0;
    std::int64_t count = 0;
    std::int64_t limited_by[dt_criterion_count] = {0, 0, 0, 0};
    double last = 0;
    int last_criterion = 0;
};

/// Wall-clock seconds spent per phase (synchronised at phase boundaries only when profiling is on).
struct PhaseTimes
{
    double binning = 0, reorder = 0, derivatives = 0, integrate = 0, reductions = 0, shifting = 0;
};

/// The counters of a run besides the particle fields: what a restart restores to continue exactly.
struct RunCounters
{
    double time = 0;
    std::int64_t steps = 0, force_passes = 0;
    ParticleId next_id = 0;
    Index lost = 0, out = 0;
    double energy_removed = 0, energy_fed = 0; ///< J (J/m in 2D): the open system's energy budget (monitors)
    DtStats dt;
};

/// The density filter's moments over the fluid it filters: count, sum and sum of squares of the deviations.
struct FilterMoments
{
    double count = 0, sum = 0, sum2 = 0;
};

/// Where and why a run stopped early.
struct Divergence
{
    bool diverged = false;
    std::string field; ///< e.g. "acceleration", "density", "position"
    ParticleId id = 0;
    double position[3] = {0, 0, 0};
    double value = 0;
    std::int64_t step = 0;
    double time = 0;
};

/// The boxes of every domain (count x dim corners, layout.py) and the halo width, as a driver of domains gives
/// them to the solver of domain `self`.
struct BoxArgs
{
    int count = 1;
    const double* lo = nullptr;
    const double* hi = nullptr;
    double width = 0;
    int self = 0;
};

/// Packed rows (Solver::packed_width() doubles each) with their ids, counts[d] of them for domain d in turn.
struct DomainRows
{
    std::vector<Index> counts;
    std::vector<double> rows;
    std::vector<ParticleId> ids;
};

/// Rows of the mobile order with their ids: counts[d] for domain d in turn, then every halo (halo_at, halo_ids).
struct HaloPlanRows
{
    std::vector<Index> counts, at, halo_at;
    std::vector<ParticleId> ids, halo_ids;
};

class DomainAccess;

/// A running simulation on one backend: its particles, the steps, its fields and counters, and what it watches.
/// What a driver of several domains needs besides is behind domain().
class Solver
{
  public:
    virtual ~Solver() = default;

    // ---- particles and steps ------------------------------------------------------------------------------
    /// Adds particles from host arrays: positions n x dim, velocities n x dim (or null), densities n (or null:
    /// rho0), kinds n (0 fluid, 1 wall). New particles get new ids; effect fields start at their initial value.
    virtual void add_particles(Index n, const double* pos, const double* vel, const double* rho,
                               const std::uint8_t* kind) = 0;
    /// Runs whole steps until time() >= t_target or max_steps steps have run; stops at a divergence. Returns the
    /// number of steps run (a step that diverged counts).
    virtual std::int64_t advance(double t_target, std::int64_t max_steps) = 0;
    /// One derivative pass on the current state (fields "acc" and "drho"), nothing integrated: for tests.
    virtual void evaluate_derivatives() = 0;
    /// Inlet buffer zones (inflow_buffers.hpp), replacing the previous ones: per buffer centre, normal, tangent,
    /// bitangent, velocity (dim values each), length, half width, half height, radius (0: a rectangle).
    virtual void set_inflow_buffers(const std::vector<double>& rows) = 0;
    /// Outlets held at a level (outlets.hpp), replacing the previous ones; per outlet: point, normal (dim values
    /// each), zone length, slab width, bed, width (3D; 0 in 2D), gain, then the level's table t0, eta0, t1, ...
    virtual void set_level_outlets(const std::vector<std::vector<double>>& rows) = 0;
    /// Per level outlet, at the last step: the measured level, the imposed level (m) and the gate velocity (m/s).
    virtual std::vector<std::vector<double>> level_outlet_state() const = 0;

    // ---- fields (fields.hpp) ------------------------------------------------------------------------------
    /// Every field this solver holds: the built-in ones, then those its effects added.
    virtual std::vector<FieldInfo> fields() const = 0;
    /// Copies a field to host memory in store (cell) order: vectors n x dim and scalars as doubles, "id" as
    /// uint64, "kind" as uint8.
    virtual void copy_field(const std::string& name, void* out) const = 0;
    /// Overwrites a checkpointed field after add_particles (restart): "id" (uint64, unique) or doubles; a field
    /// this solver's effects do not keep is ignored.
    virtual void set_field(const std::string& name, const void* in) = 0;
    virtual int dimension() const = 0;

    // ---- counters -----------------------------------------------------------------------------------------
    virtual Index size() const = 0;
    virtual double time() const = 0;
    virtual std::int64_t steps() const = 0;
    virtual std::int64_t force_passes() const = 0;
    virtual const DtStats& dt_stats() const = 0;
    virtual const PhaseTimes& phase_times() const = 0;
    virtual const Divergence& divergence() const = 0;
    /// Fluid particles that left the domain box other than through an outlet (removed).
    virtual Index particles_lost() const = 0;
    /// Fluid particles that crossed an outlet plane (removed).
    virtual Index particles_out() const = 0;
    /// The energy (J; J/m in 2D) of fluid particles at these positions, velocities and densities (as the monitors
    /// count it, without the wall potential): what an inlet's new layer brings into the energy budget.
    virtual double fluid_energy(Index n, const double* pos, const double* vel, const double* rho) const = 0;
    virtual ParticleId next_id() const = 0;
    virtual RunCounters counters() const = 0;
    /// Restores time, step and pass counts, the id counter, the lost and out counts and the dt history (restart).
    virtual void restore_counters(const RunCounters& counters) = 0;
    /// Name of the compiled effect set that runs.
    virtual std::string kernel_name() const = 0;
    /// The backend memory this solver allocated, counted (memory.hpp): every buffer of the store, the grid, the
    /// effects and the scratch; the high-water mark is what the run needed at most.
    virtual MemoryStats memory() const = 0;
    /// Particles the store holds room for (what the buffers are sized to).
    virtual Index capacity() const = 0;
    /// The GPU the solver lives on (0 on the host); every call runs there whatever GPU was current before.
    virtual int device() const = 0;
    /// Synchronise at every phase boundary so phase_times() are exact (slower on the GPU).
    virtual void set_profiling(bool on) = 0;

    // ---- what a run watches (diagnostics.hpp) ----------------------------------------------------------------
    /// Outward normals (into the fluid) of the n wall particles with ids first_id .. first_id + n - 1, n x dim
    /// doubles: the wall surface the penetration monitor measures against.
    virtual void set_wall_normals(ParticleId first_id, Index n, const double* normals) = 0;
    /// Evaluates the monitors on the backend (monitors.hpp): two reductions, one of them over wall neighbours.
    virtual MonitorSample monitor() = 0;
    /// The gauges to sample (gauges.hpp): probe points, discharge sections, force patches.
    virtual void set_gauges(const GaugeSpec& spec) = 0;
    /// Samples every gauge on the backend over the current particles; only the values come back to the host.
    virtual GaugeSample sample_gauges() = 0;

    /// What a driver of several domains needs (docs/decomposition.md).
    virtual DomainAccess& domain() = 0;
};

/// The time step a domain (or all domains) chose, and what set it (DtCriterion).
struct DtChoice
{
    double dt = 0;
    int criterion = 0;
};

/// What a driver of several domains does between the pieces of a step (step_solvers() calls it): nothing, for
/// one solver alone; for domains, plan and refresh the halos and take the smallest dt and the summed filter
/// moments of all domains (MPI ranks among them).
class StepHooks
{
  public:
    virtual ~StepHooks() = default;
    /// After every local domain binned (`begun`: none found a non-finite position): false stops the step (a
    /// domain anywhere failed). A driver plans its halo refreshes here, the store now in cell order.
    virtual bool after_binning(bool begun) { return begun; }
    /// Before the pass of stage 1 and 2: the halo copies take their owners' state.
    virtual void before_pass(int stage) { (void)stage; }
    /// The step's dt from the smallest of this process's domains: the smallest of all.
    virtual DtChoice combine_dt(const DtChoice& local) { return local; }
    /// The density filter's moments of this process's domains: the sum over all.
    virtual FilterMoments combine_filter(const FilterMoments& local) { return local; }
};

/// One step of every solver in lockstep, the order of the third-order TVD Runge-Kutta step written once (for one
/// solver and for the domains of a decomposition alike):
///   begin_step (bin, wall band, u0) on each -> hooks.after_binning
///   3 x [hooks.before_pass (stages 1, 2) -> pass on each -> (stage 0) dt = hooks.combine_dt(the smallest local
///        dt), recorded on each -> update_stage on each]
///   the density filter (moments summed by hooks.combine_filter) and the clock on each.
/// False when the step could not finish (a non-finite position, a divergence, a dt that is not positive); `dt`
/// is the step's dt (0 then).
bool step_solvers(const std::vector<Solver*>& solvers, StepHooks& hooks, DtChoice& dt);

/// The pieces of a step and the domain exchange, for a driver of several domains (SolverImpl implements both).
class DomainAccess
{
  public:
    virtual ~DomainAccess() = default;
    // the pieces of a step, in the order step_solvers() calls them
    /// Bins and keeps the stage-start state; false when a position is not finite.
    virtual bool begin_step() = 0;
    virtual void pass() = 0;
    /// This domain's time step after the first pass (0 if it diverged); local_dt_criterion() is what set it.
    virtual double local_dt() = 0;
    virtual int local_dt_criterion() const = 0;
    /// Adds the step's dt (all domains': their smallest) to the history dt_stats() reports.
    virtual void record_dt(double dt, int criterion) = 0;
    virtual void update_stage(int stage, double dt) = 0;
    /// Particle shifting after the last stage (nothing unless the configuration asks for it).
    virtual void shift(double dt) = 0;
    virtual FilterMoments density_filter_moments() = 0;
    virtual void apply_density_filter(const FilterMoments& moments) = 0;
    virtual void advance_clock(double dt) = 0;
    virtual bool filters_density() const = 0;

    // the particles a domain holds: walls resident, the mobile ones (fluid and halos) exchanged
    /// Removes every particle (ids keep counting).
    virtual void clear_particles() = 0;
    /// Appends particles with the given ids (ids unique over all domains).
    virtual void add_particles_with_ids(Index n, const double* pos, const double* vel, const double* rho,
                                        const std::uint8_t* kind, const ParticleId* ids) = 0;
    virtual Index mobile_count() = 0;
    /// pos, vel, rho, id, kind or an effect field of the mobile rows only, in store order (valid until the next
    /// binning or change of particles).
    virtual void copy_mobile_field(const std::string& name, void* out) = 0;
    /// The columns of a packed row: pos, vel, rho, then every exchanged effect field, as (name, width).
    virtual std::vector<std::pair<std::string, int>> packed_fields() const = 0;
    virtual int packed_width() const = 0;
    /// A halo refresh in one transfer each way: the mobile rows at[0..k) (positions in the mobile order; every
    /// mobile row when at is null) as packed rows; unpack_mobile() writes such rows back.
    virtual void pack_mobile(Index k, const Index* at, double* out) = 0;
    virtual void unpack_mobile(Index k, const Index* at, const double* in) = 0;
    /// The migration and the halos of a decomposition, selected on the device (cpp/sphcore/domain_boxes.hpp):
    /// take_migrants() removes every halo and every fluid particle another domain's box now holds and returns
    /// those, grouped by their new owner; halo_rows() returns the fluid within the halo width of every other box,
    /// grouped by that box's domain; add_mobile() appends packed rows with their ids as fluid or halos.
    virtual DomainRows take_migrants(const BoxArgs& boxes) = 0;
    virtual DomainRows halo_rows(const BoxArgs& boxes) = 0;
    virtual void add_mobile(Index k, const double* rows, const ParticleId* ids, Kind kind) = 0;
    /// After binning, for the halo refreshes: where (positions in the mobile order) and which (ids) are the fluid
    /// particles within the halo width of each other box (counts per domain, as halo_rows() chose them), and
    /// every halo this domain holds. Only these rows cross to the host, not the whole store.
    virtual HaloPlanRows halo_plan(const BoxArgs& boxes) = 0;
    /// About one in `stride` of the fluid particles, packed, chosen by a hash of the id (so the same particles
    /// whatever the decomposition): the sample whose quantiles place the boxes when the whole would be too much.
    virtual DomainRows sample_fluid(std::uint64_t stride) = 0;
};

/// One buffer (or group of buffers) of a solver and its size.
struct MemoryItem
{
    std::string part; ///< store, grid, solver, effects, monitors or scratch
    std::string what;
    std::size_t bytes = 0;
};

/// Makes the solver for the configuration; InputError naming the build option when its effect set was not compiled.
std::unique_ptr<Solver> make_solver(const SolverConfig& config);

/// The buffers the solver of `config` holds for `capacity` particles, `walls` of them wall particles, as the
/// code allocates them: the memory a run will need, known before anything is allocated.
std::vector<MemoryItem> memory_plan(const SolverConfig& config, Index capacity, Index walls);

/// The solver of a configuration on the CUDA backend (cuda/solver_cuda.cu), and its memory plan.
#ifdef SPHCORE_HAVE_CUDA
std::unique_ptr<Solver> make_cuda_solver(const SolverConfig& config);
std::vector<MemoryItem> cuda_memory_plan(const SolverConfig& config, Index capacity, Index walls);
#endif
} // namespace sphcore

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bench_solver.hpp
/// \brief Whole-step throughput of a 3D dam break (the Lobovsky et al. 2014 tank: 1.61 x 0.15 x 0.6 m,
/// column 0.6 x 0.3 m): particle-steps per second, neighbour interactions per second, bytes of device
/// memory per particle, and the time per step split by phase. One source for every backend.
#include "bench_common.hpp"
#include "sphcore/device_memory.hpp"
#include "sphcore/effect_registry.hpp"
#include "sphcore/solver.hpp"

#include <cmath>
#include <memory>
#include <vector>

namespace sphcore::bench {
struct DamBreak3D
{
    std::vector<double> pos;
    std::vector<std::uint8_t> kind;
    Index n_fluid = 0, n_wall = 0;
};

/// Fluid lattice and wall particles (spacing dx/2 on the floor and the four side walls) of the tank.
inline DamBreak3D dam_break_3d(double dx)
{
    DamBreak3D s;
    const double Lx = 1.61, Ly = 0.15, Lz = 0.6, cx = 0.6, cz = 0.3;
    for (int i = 0; (i + 0.5) * dx < cx; ++i)
        for (int j = 0; (j + 0.5) * dx < Ly; ++j)
            for (int k = 0; (k + 0.5) * dx < cz; ++k)
            {
                s.pos.insert(s.pos.end(), {(i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx});
                s.kind.push_back(0);
            }
    s.n_fluid = static_cast<Index>(s.kind.size());
    const double w = 0.5 * dx;
    const int nx = static_cast<int>(std::ceil(Lx / w)), ny = static_cast<int>(std::ceil(Ly / w)),
              nz = static_cast<int>(std::ceil(Lz / w));
    auto wall = [&](double x, double y, double z) {
        s.pos.insert(s.pos.end(), {x, y, z});
        s.kind.push_back(1);
    };
    for (int i = 0; i <= nx; ++i)
        for (int j = 0; j <= ny; ++j)
            wall(i * Lx / nx, j * Ly / ny, 0.0);
    for (int i = 0; i <= nx; ++i)
        for (int k = 1; k <= nz; ++k)
        {
            wall(i * Lx / nx, 0.0, k * Lz / nz);
            wall(i * Lx / nx, Ly, k * Lz / nz);
        }
    for (int j = 1; j < ny; ++j)
        for (int k = 1; k <= nz; ++k)
        {
            wall(0.0, j * Ly / ny, k * Lz / nz);
            wall(Lx, j * Ly / ny, k * Lz / nz);
        }
    s.n_wall = static_cast<Index>(s.kind.size()) - s.n_fluid;
    return s;
}

/// Neighbours within 2h of an interior lattice particle (self excluded), for interactions per second.
inline int lattice_neighbours(double h_over_dx)
{
    const double r = 2 * h_over_dx;
    const int m = static_cast<int>(r) + 1;
    int count = 0;
    for (int i = -m; i <= m; ++i)
        for (int j = -m; j <= m; ++j)
            for (int k = -m; k <= m; ++k)
                count += (i * i + j * j + k * k < r * r) && (i || j || k);
    return count;
}

/// The 3D dam-break configuration for n fluid particles.
inline SolverConfig dam_break_config(const std::string& backend, double dx)
{
    SolverConfig c;
    c.dim = 3;
    c.backend = backend == "cuda" ? BackendId::cuda : BackendId::omp;
    c.lo[0] = c.lo[1] = c.lo[2] = -4 * dx;
    c.hi[0] = 1.61 + 4 * dx;
    c.hi[1] = 0.15 + 4 * dx;
    c.hi[2] = 0.6 + 4 * dx;
    c.dx = dx;
    c.h = 1.5 * dx;
    c.c0 = 10 * std::sqrt(2 * 9.81 * 0.3);
    c.fluid_mass = 1000 * dx * dx * dx;
    c.gravity[2] = -9.81;
    c.lj_d0 = 5 * 9.81 * 0.3;
    c.lj_r0 = 0.5 * dx;
    c.c_rough = 0.005;
    c.nu = 1e-6;
    c.filter_level = 0.3;
    return c;
}

/// The price of each effect: every compiled effect set (3D, float), and the density filters, on one case.
/// A pass that is off is not launched: its phase shows no time.
inline int run_effect_benchmark(const std::string& backend, long long n, int steps)
{
    std::printf(
        "| backend | effect set | density filter | N fluid | fluid particle-steps/s | ms/step | relative to minimal | "
        "binning | reorder | derivatives | integrate | reductions (+ filter) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    const double dx = std::cbrt(0.6 * 0.15 * 0.3 / double(n));
    DamBreak3D scene = dam_break_3d(dx);
    double minimal_ms = 0;
    struct Variant
    {
        EffectKey key;
        DensityFilter filter;
    };
    std::vector<Variant> variants;
    const BackendId id = backend == "cuda" ? BackendId::cuda : BackendId::omp;
    for (const PassEntry<float, 3>& e : pass_table<float, 3>())
        if (e.backend == id)
            variants.push_back({e.key, DensityFilter::none});
    variants.push_back({EffectKey{}, DensityFilter::global});
    variants.push_back({EffectKey{}, DensityFilter::hydrostatic});
    for (const Variant& v : variants)
    {
        SolverConfig c = dam_break_config(backend, dx);
        c.precision = "float";
        c.kernel = v.key.kernel;
        c.viscosity = v.key.viscosity;
        c.wall = v.key.wall;
        c.diffusion = v.key.diffusion;
        c.density_filter = v.filter;
        auto solver = make_solver(c);
        solver->add_particles(static_cast<Index>(scene.kind.size()), scene.pos.data(), nullptr, nullptr,
                              scene.kind.data());
        solver->advance(1e30, 3);
        const PhaseTimes before = solver->phase_times();
        solver->set_profiling(true);
        const auto t0 = std::chrono::steady_clock::now();
        solver->advance(1e30, steps);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const PhaseTimes after = solver->phase_times();
        const double ms = 1e3 * wall / steps;
        if (minimal_ms == 0)
            minimal_ms = ms; // the first registry entry is the minimal set (wendland-artificial-lj)
        auto per = [&](double a, double b) { return 1e3 * (b - a) / steps; };
        std::printf("| %s | %s | %s | %d | %.3g | %.3f | %.2f | %.3f | %.3f | %.3f | %.3f | %.3f |\n", backend.c_str(),
                    solver->kernel_name().c_str(), name_of(v.filter), scene.n_fluid,
                    double(scene.n_fluid) * steps / wall, ms, ms / minimal_ms, per(before.binning, after.binning),
                    per(before.reorder, after.reorder), per(before.derivatives, after.derivatives),
                    per(before.integrate, after.integrate), per(before.reductions, after.reductions));
        std::fflush(stdout);
    }
    return 0;
}

inline int run_solver_benchmark(const std::string& backend, int argc, char** argv, std::vector<long long> defaults)
{
    const auto sizes = sizes_from_args(argc, argv, defaults);
    const int steps = has_flag(argc, argv, "--quick") ? 5 : 20;
    std::printf("| backend | precision | kernel | cells/support | N fluid | N total | particle-steps/s | fluid "
                "particle-steps/s | interactions/s | "
                "bytes/particle | ms/step | binning | reorder | derivatives | integrate | reductions |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (long long n : sizes)
        for (const char* precision : {"float", "double"})
            for (Kernel kernel : {Kernel::wendland, Kernel::cubic})
                for (int cps : {1, 2, 3})
                {
                    if (cps != 2 && kernel == Kernel::cubic)
                        continue;
                    const double dx = std::cbrt(0.6 * 0.15 * 0.3 / double(n));
                    DamBreak3D scene = dam_break_3d(dx);
                    SolverConfig c = dam_break_config(backend, dx);
                    c.precision = precision;
                    c.kernel = kernel;
                    c.cells_per_support = cps;
                    c.clip_rows = !has_flag(argc, argv, "--no-clip"); // the whole block of cells (the same pairs)
                    std::unique_ptr<Solver> solver;
                    try
                    {
                        solver = make_solver(c);
                    }
                    catch (const InputError&) // an effect set this build lacks (a lean build): say so, go on
                    {
                        std::printf("| %s | %s | %s | %d | not in this build |\n", backend.c_str(), precision,
                                    name_of(kernel), cps);
                        continue;
                    }
                    solver->add_particles(static_cast<Index>(scene.kind.size()), scene.pos.data(), nullptr, nullptr,
                                          scene.kind.data());
                    solver->advance(1e30, 3); // warm up: allocations, first (random-order) binning
                    // counted: every buffer the solver allocated (store, grid, effects, scratch), at its high-water
                    // mark
                    const double bytes = double(solver->memory().peak_bytes) / double(scene.kind.size());
                    const auto t0 = std::chrono::steady_clock::now();
                    solver->advance(1e30, steps);
                    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    const double n_total = double(scene.kind.size());
                    const double rate = n_total * steps / wall;
                    const double interactions = double(scene.n_fluid) * lattice_neighbours(1.5) * 3 * steps / wall;
                    // Phase split from a separate, synchronised run.
                    const PhaseTimes before = solver->phase_times();
                    solver->set_profiling(true);
                    solver->advance(1e30, steps);
                    const PhaseTimes after = solver->phase_times();
                    auto ms = [&](double a, double b) { return 1e3 * (b - a) / steps; };
                    std::printf("| %s | %s | %s | %d | %d | %.0f | %.3g | %.3g | %.3g | %.1f | %.3f | %.3f | %.3f | "
                                "%.3f | %.3f | %.3f |\n",
                                backend.c_str(), precision, name_of(kernel), cps, scene.n_fluid, n_total, rate,
                                double(scene.n_fluid) * steps / wall, interactions, bytes, 1e3 * wall / steps,
                                ms(before.binning, after.binning), ms(before.reorder, after.reorder),
                                ms(before.derivatives, after.derivatives), ms(before.integrate, after.integrate),
                                ms(before.reductions, after.reductions));
                    std::fflush(stdout);
                }
    return 0;
}
} // namespace sphcore::bench

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_devices.hpp
/// \brief Several solvers in one process, stepped in turn: each gives bitwise the result it gives alone, and
/// each is charged only its own memory. With CUDA and two or more visible GPUs the solvers live on different
/// GPUs: every call must run on its solver's GPU whatever was current before (a solver used to set its device
/// only when built), and the scratch of scans and reductions must be per device (it used to be one buffer for
/// all). On the host, or with one GPU, the same interleaving runs on one device.
#include "check.hpp"
#include "sphcore/solver.hpp"

#include <cstdio>
#include <type_traits>
#include <vector>

namespace sphcore::test {
/// A 2D water column (dx = 0.01 m) on a floor in a 0.4 x 0.3 m box, in deterministic mode.
struct Column
{
    SolverConfig config;
    std::vector<double> pos;
    std::vector<std::uint8_t> kind;
};

inline Column column(BackendId backend, int device)
{
    Column c;
    const double dx = 0.01;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 20; ++j)
        {
            c.pos.insert(c.pos.end(), {(i + 0.5) * dx, (j + 0.5) * dx});
            c.kind.push_back(0);
        }
    for (int i = 0; i < 80; ++i) // the floor, every dx/2
    {
        c.pos.insert(c.pos.end(), {(i + 0.25) * 0.5 * dx, -0.25 * dx});
        c.kind.push_back(1);
    }
    SolverConfig& s = c.config;
    s.backend = backend;
    s.device = device;
    s.dim = 2;
    s.dx = dx;
    s.h = 1.5 * dx;
    s.c0 = 20;
    s.fluid_mass = 1000 * dx * dx;
    s.lo[0] = -0.05;
    s.lo[1] = -0.05;
    s.hi[0] = 0.4;
    s.hi[1] = 0.3;
    s.gravity[1] = -9.81;
    s.lj_r0 = 0.5 * dx;
    s.lj_d0 = 5 * 9.81 * 0.2;
    s.deterministic = true;
    return c;
}

/// Positions of a solver's particles by id.
inline std::vector<double> positions_by_id(const Solver& s)
{
    const auto n = static_cast<std::size_t>(s.size());
    std::vector<double> pos(2 * n), by_id(2 * n);
    std::vector<ParticleId> id(n);
    s.copy_field("pos", pos.data());
    s.copy_field("id", id.data());
    for (std::size_t i = 0; i < n; ++i)
    {
        by_id[2 * id[i]] = pos[2 * i];
        by_id[2 * id[i] + 1] = pos[2 * i + 1];
    }
    return by_id;
}

template <class B> int device_count()
{
    if constexpr (std::is_same_v<B, Host>)
        return 1;
    else
        return static_cast<int>(cuda::visible_devices().size());
}

template <class B> void solvers_in_turn()
{
    const int gpus = device_count<B>();
    const int other = gpus > 1 ? 1 : 0;
    if (gpus < 2)
        std::printf("  (one device: the solvers share it; the per-GPU binding needs 2 GPUs to be tested)\n");
    auto make = [&](int device) {
        Column c = column(B::backend, device);
        auto s = make_solver(c.config);
        s->add_particles(static_cast<Index>(c.kind.size()), c.pos.data(), nullptr, nullptr, c.kind.data());
        return s;
    };
    // alone
    auto solo = make(other);
    solo->advance(1e30, 40);
    const std::vector<double> expected = positions_by_id(*solo);
    const MemoryStats solo_memory = solo->memory();
    solo.reset();
    // in turn with another solver made after it, on device 0 (the current device after that is 0)
    auto a = make(other);
    auto b = make(0);
    for (int k = 0; k < 8; ++k)
    {
        a->advance(1e30, 5);
        if (gpus > 1)
            SPHCORE_CHECK(active_device(B{}) == other);
        b->advance(1e30, 5);
    }
    SPHCORE_CHECK(a->device() == other && b->device() == 0);
    SPHCORE_CHECK(positions_by_id(*a) == expected);
    SPHCORE_CHECK(positions_by_id(*b) == expected); // the same case on device 0, deterministic: the same bits
    // each solver is charged its own buffers only: at most what the lone run was charged (which may have grown a
    // device's kept scratch first)
    SPHCORE_CHECK(a->memory().peak_bytes <= solo_memory.peak_bytes);
    SPHCORE_CHECK(a->memory().current_bytes > 0);
    if (gpus == 1)
        SPHCORE_CHECK(a->memory().current_bytes == b->memory().current_bytes);
}

SPHCORE_TEST("solvers stepped in turn (on different GPUs where there are two) give their lone results",
             solvers_in_turn<TestBackend>);
} // namespace sphcore::test

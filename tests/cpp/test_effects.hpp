// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_effects.hpp
/// \brief The optional effects of the pair loop against what they must do, on a 2D lattice:
/// vorticity alpha (base alpha in irrotational flow, higher in rotation), Morris laminar viscosity
/// (grad^2 u of a parabola), wall friction (opposes the tangential velocity by C_rough v^2 / r0),
/// delta-SPH (a density bump diffuses; a hydrostatic column does not).
#include "check.hpp"
#include "sphcore/derivative_pass.hpp"
#include "sphcore/neighbour_grid.hpp"

#include <functional>

namespace sphcore::test {
using Real = double;
constexpr int D = 2;
using V2 = Vec<Real, D>;

/// A lattice of fluid (spacing dx) with velocities and densities from functions; optional wall row below.
struct LatticeCase
{
    SolverConfig config;
    std::vector<V2> pos, vel;
    std::vector<Real> rho;
    std::vector<Kind> kind;
};

inline LatticeCase lattice(int n, double dx, const std::function<V2(V2)>& velocity,
                           const std::function<double(V2)>& density, bool wall_row)
{
    LatticeCase c;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
        {
            V2 x{{(i + 0.5) * dx, (j + 0.5) * dx}};
            c.pos.push_back(x);
            c.vel.push_back(velocity(x));
            c.rho.push_back(density(x));
            c.kind.push_back(Kind::Fluid);
        }
    if (wall_row)
        for (int i = 0; i < 2 * n; ++i)
        {
            c.pos.push_back(V2{{(0.5 * i + 0.25) * dx, 0.1 * dx}});
            c.vel.push_back(V2::zero());
            c.rho.push_back(1000);
            c.kind.push_back(Kind::Wall);
        }
    c.config.dim = 2;
    c.config.dx = dx;
    c.config.h = 1.5 * dx;
    c.config.c0 = 10;
    c.config.fluid_mass = 1000 * dx * dx;
    c.config.lo[0] = c.config.lo[1] = -dx;
    c.config.hi[0] = c.config.hi[1] = (n + 1) * dx;
    c.config.lj_r0 = 0.5 * dx;
    c.config.lj_d0 = 1.0;
    return c;
}

/// Runs one pass of effect set E; returns (acc, drho, alpha_out) indexed by the original particle order.
template <class B, class E>
void one_pass(const LatticeCase& c, std::vector<V2>& acc, std::vector<Real>& drho, std::vector<Real>& alpha_out,
              Real alpha_in_value = Real(0.01))
{
    const Index n = static_cast<Index>(c.pos.size());
    const auto prm = PhysicsParams<Real, D>::make(c.config);
    const auto g = make_grid_geometry<Real, D>(c.config.lo, c.config.hi, 2 * c.config.h, c.config.periodic);
    NeighbourGrid<B, Real, D> grid(g, 2 * c.config.h);
    grid.set_deterministic(true);
    ParticleStore<B, Real, D> store;
    store.append(n, c.pos.data(), c.vel.data(), c.rho.data(), c.kind.data());
    grid.bin(store);
    Buffer<V2, B> a(n);
    Buffer<Real, B> d(n), ain(n), aout(n);
    std::vector<Real> alpha0(n, alpha_in_value);
    ain.copy_from_host(alpha0.data(), n);
    Derivatives<Real, D> out{a.data(), d.data(), ain.data(), aout.data()};
    run_derivative_pass<B, Real, D, E>(store.view(), grid.view(store, 0.0), prm, out);
    std::vector<ParticleId> ids(n);
    store.id().copy_to_host(ids.data(), n);
    std::vector<V2> ha(n);
    std::vector<Real> hd(n), hal(n);
    a.copy_to_host(ha.data(), n);
    d.copy_to_host(hd.data(), n);
    aout.copy_to_host(hal.data(), n);
    acc.assign(n, V2::zero());
    drho.assign(n, 0);
    alpha_out.assign(n, 0);
    for (Index j = 0; j < n; ++j)
    {
        acc[ids[j]] = ha[j];
        drho[ids[j]] = hd[j];
        alpha_out[ids[j]] = hal[j];
    }
}

inline bool interior(const V2& x, double lo, double hi)
{
    return x[0] > lo && x[0] < hi && x[1] > lo && x[1] < hi;
}

template <class B> void vorticity_alpha_law()
{
    using E = EffectSet<KernelWendland, ViscosityVorticity, WallLennardJones>;
    const int n = 20;
    const double dx = 0.01, L = n * dx;
    std::vector<V2> acc;
    std::vector<Real> drho, alpha;
    // Uniform translation: no vorticity, alpha stays at the base value.
    auto uniform = lattice(n, dx, [](V2) { return V2{{0.3, -0.2}}; }, [](V2) { return 1000.0; }, false);
    uniform.config.alpha = 0.01;
    one_pass<B, E>(uniform, acc, drho, alpha);
    double worst = 0;
    for (std::size_t i = 0; i < uniform.pos.size(); ++i)
        worst = std::max(worst, std::fabs(alpha[i] - 0.01));
    SPHCORE_CHECK(worst < 1e-9);
    // Irrotational strain u = (x, -y): curl 0 in the interior.
    auto strain = lattice(n, dx, [](V2 x) { return V2{{x[0], -x[1]}}; }, [](V2) { return 1000.0; }, false);
    strain.config.alpha = 0.01;
    one_pass<B, E>(strain, acc, drho, alpha);
    worst = 0;
    for (std::size_t i = 0; i < strain.pos.size(); ++i)
        if (interior(strain.pos[i], 3 * dx, L - 3 * dx))
            worst = std::max(worst, std::fabs(alpha[i] - 0.01));
    SPHCORE_CHECK(worst < 1e-6);
    // Rigid rotation with angular speed W: |curl| = 2 W; alpha = alpha0 + 8 C^2 h 2W / c0 in 2D.
    const double W = 50.0;
    auto spin = lattice(
        n, dx, [&](V2 x) { return V2{{-W * (x[1] - L / 2), W * (x[0] - L / 2)}}; }, [](V2) { return 1000.0; }, false);
    spin.config.alpha = 0.01;
    spin.config.c_vorticity = 0.15;
    spin.config.alpha_max = 10;
    one_pass<B, E>(spin, acc, drho, alpha);
    const double expect = 0.01 + 8 * 0.15 * 0.15 * spin.config.h * 2 * W / spin.config.c0;
    double lowest = 1e9, highest = 0;
    for (std::size_t i = 0; i < spin.pos.size(); ++i)
        if (interior(spin.pos[i], 3 * dx, L - 3 * dx))
        {
            lowest = std::min(lowest, alpha[i]);
            highest = std::max(highest, alpha[i]);
        }
    SPHCORE_CHECK(lowest > 0.01 + 0.9 * (expect - 0.01) && highest < 0.01 + 1.1 * (expect - 0.01));
    // The cap.
    spin.config.alpha_max = 0.02;
    one_pass<B, E>(spin, acc, drho, alpha);
    bool capped = true;
    for (Real a : alpha)
        capped = capped && a <= 0.02 + 1e-12;
    SPHCORE_CHECK(capped);
}

template <class B> void laminar_viscosity_laplacian()
{
    using E = EffectSet<KernelWendland, ViscosityLaminar, WallLennardJones>;
    const int n = 20;
    const double dx = 0.01, L = n * dx;
    std::vector<V2> acc;
    std::vector<Real> drho, alpha;
    // u = (U y^2 / L^2, 0): grad^2 u = 2 U / L^2, so dv/dt = nu 2 U / L^2 in the interior (no gravity).
    const double U = 1.0, nu = 1e-3;
    auto c =
        lattice(n, dx, [&](V2 x) { return V2{{U * x[1] * x[1] / (L * L), 0.0}}; }, [](V2) { return 1000.0; }, false);
    c.config.nu = nu;
    one_pass<B, E>(c, acc, drho, alpha);
    const double expect = nu * 2 * U / (L * L);
    double worst = 0;
    for (std::size_t i = 0; i < c.pos.size(); ++i)
        if (interior(c.pos[i], 3 * dx, L - 3 * dx))
            worst = std::max(worst, std::fabs(acc[i][0] - expect) / expect);
    if (!(worst < 0.05))
        std::printf("  laminar: worst relative error of grad^2 u = %.4f\n", worst);
    SPHCORE_CHECK(worst < 0.05);
}

template <class B> void wall_friction_term()
{
    using Plain = EffectSet<KernelWendland, ViscosityArtificial, WallLennardJones>;
    using Friction = EffectSet<KernelWendland, ViscosityArtificial, WallLennardJonesFriction>;
    const int n = 8;
    const double dx = 0.01;
    // Fluid sliding along +x over a wall row; the lowest fluid row (y = dx/2) is within r0 = 0.6 dx of the wall
    // row (y = 0.1 dx) but does not touch it otherwise.
    auto c = lattice(n, dx, [](V2) { return V2{{2.0, 0.0}}; }, [](V2) { return 1000.0; }, true);
    c.config.lj_r0 = 0.6 * dx;
    c.config.alpha = 0;
    std::vector<V2> acc0, acc1;
    std::vector<Real> drho, alpha;
    one_pass<B, Plain>(c, acc0, drho, alpha);
    c.config.c_rough = 0.0;
    one_pass<B, Friction>(c, acc1, drho, alpha);
    bool same = true;
    for (std::size_t i = 0; i < acc0.size(); ++i)
        same = same && acc0[i][0] == acc1[i][0] && acc0[i][1] == acc1[i][1];
    SPHCORE_CHECK(same); // C_rough = 0 is exactly the frictionless set
    c.config.c_rough = 0.005;
    one_pass<B, Friction>(c, acc1, drho, alpha);
    const double expect = -0.005 * 2.0 * 2.0 / (0.6 * dx);
    int near_wall = 0;
    bool right = true;
    for (int i = 0; i < n * n; ++i)
    {
        const double diff = acc1[i][0] - acc0[i][0];
        if (c.pos[i][1] < dx)
        {
            ++near_wall;
            right = right && std::fabs(diff - expect) < 1e-9 * std::fabs(expect);
            if (!(std::fabs(diff - expect) < 1e-9 * std::fabs(expect)))
                std::printf("  near-wall particle %d: friction %.12g, expected %.12g (y: %.6g)\n", i, diff, expect,
                            acc1[i][1] - acc0[i][1]);
        }
        else
        {
            right = right && diff == 0.0;
            if (diff != 0.0)
                std::printf("  particle %d (y = %.3g dx): friction %.3g, expected none\n", i, c.pos[i][1] / dx, diff);
        }
    }
    SPHCORE_CHECK(near_wall == n);
    SPHCORE_CHECK(right);
}

template <class B> void delta_sph_diffusion()
{
    using E = EffectSet<KernelWendland, ViscosityArtificial, WallLennardJones, DiffusionDelta>;
    const int n = 20;
    const double dx = 0.01, L = n * dx;
    std::vector<V2> acc;
    std::vector<Real> drho, alpha;
    // A density bump at the centre diffuses: its centre loses density, no particle gains more than it loses.
    auto bump = lattice(
        n, dx, [](V2) { return V2::zero(); },
        [&](V2 x) {
            const double r2 = (x[0] - L / 2) * (x[0] - L / 2) + (x[1] - L / 2) * (x[1] - L / 2);
            return 1000.0 + 5.0 * std::exp(-r2 / (4 * dx * dx));
        },
        false);
    bump.config.delta = 0.1;
    one_pass<B, E>(bump, acc, drho, alpha);
    double centre = 0;
    for (std::size_t i = 0; i < bump.pos.size(); ++i)
        if (std::fabs(bump.pos[i][0] - L / 2) < dx && std::fabs(bump.pos[i][1] - L / 2) < dx)
            centre = std::min(centre, drho[i]);
    SPHCORE_CHECK(centre < 0);
    // A hydrostatic column (linear density in z, consistent with gravity) gives no diffusion in the interior.
    auto column = lattice(
        n, dx, [](V2) { return V2::zero(); }, [&](V2 x) { return 1000.0 * (1 + 9.81 * (L - x[1]) / 100.0); }, false);
    column.config.gravity[1] = -9.81;
    one_pass<B, E>(column, acc, drho, alpha);
    double worst = 0;
    for (std::size_t i = 0; i < column.pos.size(); ++i)
        if (interior(column.pos[i], 3 * dx, L - 3 * dx))
            worst = std::max(worst, std::fabs(drho[i]));
    // The same column without the hydrostatic correction would diffuse at a rate of order delta h c0 grad rho / h.
    SPHCORE_CHECK(worst < 1e-6 * 1000.0);
}

/// The design decision of ARCHITECTURE.md "Walls": wall particles do not enter the SPH sums. Walls within the
/// kernel support but beyond r0 change nothing; closer than r0 they only add the Lennard-Jones push.
template <class B> void walls_not_in_sph_sums()
{
    using E = EffectSet<KernelWendland, ViscosityArtificial, WallLennardJones>;
    const int n = 8;
    const double dx = 0.01;
    auto with_walls = lattice(n, dx, [](V2 x) { return V2{{x[1], -x[0]}}; }, [](V2 x) { return 1000.0 + x[0]; }, true);
    LatticeCase without = with_walls;
    without.pos.resize(n * n);
    without.vel.resize(n * n);
    without.rho.resize(n * n);
    without.kind.resize(n * n);
    std::vector<V2> acc_w, acc_0;
    std::vector<Real> drho_w, drho_0, alpha;
    // Wall row at y = 0.1 dx, fluid rows from 0.5 dx: r0 = 0.3 dx is shorter than every fluid-wall distance.
    with_walls.config.lj_r0 = without.config.lj_r0 = 0.3 * dx;
    one_pass<B, E>(with_walls, acc_w, drho_w, alpha);
    one_pass<B, E>(without, acc_0, drho_0, alpha);
    bool same = true;
    for (int i = 0; i < n * n; ++i)
        same = same && acc_w[i][0] == acc_0[i][0] && acc_w[i][1] == acc_0[i][1] && drho_w[i] == drho_0[i];
    SPHCORE_CHECK(same);
    // With r0 = 0.6 dx the first row gets a push away from the wall (+y) and nothing else changes.
    with_walls.config.lj_r0 = without.config.lj_r0 = 0.6 * dx;
    one_pass<B, E>(with_walls, acc_w, drho_w, alpha);
    one_pass<B, E>(without, acc_0, drho_0, alpha);
    bool pushed = true, rest_same = true;
    for (int i = 0; i < n * n; ++i)
    {
        if (with_walls.pos[i][1] < dx)
            pushed = pushed && acc_w[i][1] > acc_0[i][1] && drho_w[i] == drho_0[i];
        else
            rest_same = rest_same && acc_w[i][1] == acc_0[i][1] && drho_w[i] == drho_0[i];
    }
    SPHCORE_CHECK(pushed);
    SPHCORE_CHECK(rest_same);
}

SPHCORE_TEST("walls are not in the SPH sums: only the Lennard-Jones push within r0",
             walls_not_in_sph_sums<TestBackend>);
SPHCORE_TEST("vorticity alpha: base value without vorticity, the law under rotation, the cap",
             vorticity_alpha_law<TestBackend>);
SPHCORE_TEST("laminar viscosity: Morris operator gives grad^2 u of a parabola",
             laminar_viscosity_laplacian<TestBackend>);
SPHCORE_TEST("wall friction: C_rough = 0 is bitwise frictionless; C v^2/r0 once per near-wall particle",
             wall_friction_term<TestBackend>);
SPHCORE_TEST("delta-SPH: a bump diffuses, a hydrostatic column does not", delta_sph_diffusion<TestBackend>);
} // namespace sphcore::test

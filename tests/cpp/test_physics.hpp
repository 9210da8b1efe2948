// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_physics.hpp
/// \brief Kernels against their analytic properties (sum W V = 1, sum grad W V = 0 on a lattice, compact
/// support, gradient = dW/dr), and the fused pass conserves momentum on random particle sets.
#include "check.hpp"
#include "sphcore/derivative_pass.hpp"
#include "sphcore/neighbour_grid.hpp"

#include <random>

namespace sphcore::test {
template <class K, int Dim> void kernel_properties(const char* name)
{
    const double dx = 0.01;
    // Lattice consistency holds to a few per cent from h/dx = 1.5 (the default); below that the Wendland
    // gradient sum grows (6 % at h/dx = 1.2 in 2D), which is why h_over_dx < 1.5 gets a warning.
    for (double h_over_dx : {1.5, 2.0})
    {
        const double h = h_over_dx * dx;
        const K k = K::make(h);
        // Lattice sums around a point off the lattice nodes.
        const int m = static_cast<int>(2 * h / dx) + 2;
        double sum_w = 0, sum_g[3] = {0, 0, 0};
        const double x0[3] = {0.3 * dx, 0.1 * dx, 0.2 * dx};
        for (int i = -m; i <= m; ++i)
            for (int j = -m; j <= m; ++j)
                for (int l = (Dim == 3 ? -m : 0); l <= (Dim == 3 ? m : 0); ++l)
                {
                    const double r[3] = {x0[0] - i * dx, x0[1] - j * dx, Dim == 3 ? x0[2] - l * dx : 0.0};
                    const double rr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
                    const double vol = Dim == 2 ? dx * dx : dx * dx * dx;
                    sum_w += k.W(rr) * vol;
                    for (int d = 0; d < 3; ++d)
                        sum_g[d] += k.grad_factor(rr) * r[d] * vol;
                }
        if (!(std::fabs(sum_w - 1) < 0.02))
            std::printf("  %s %dD h/dx=%.1f: sum W V = %.6f\n", name, Dim, h_over_dx, sum_w);
        SPHCORE_CHECK(std::fabs(sum_w - 1) < 0.02);
        for (int d = 0; d < 3; ++d)
        {
            if (!(std::fabs(sum_g[d]) * h < 0.025))
                std::printf("  %s %dD h/dx=%.1f: h sum grad W V [%d] = %.6f\n", name, Dim, h_over_dx, d, sum_g[d] * h);
            SPHCORE_CHECK(std::fabs(sum_g[d]) * h < 0.025);
        }
        // Compact support, positivity, and the gradient equals the derivative of W.
        SPHCORE_CHECK(k.W(2 * h) == 0 && k.W(2.5 * h) == 0 && k.grad_factor(2 * h) == 0);
        bool positive = true, derivative = true;
        for (double q = 0.05; q < 2; q += 0.05)
        {
            const double r = q * h, e = 1e-7 * h;
            positive = positive && k.W(r) > 0;
            const double dWdr = (k.W(r + e) - k.W(r - e)) / (2 * e);
            derivative = derivative && std::fabs(dWdr - k.grad_factor(r) * r) < 1e-5 * std::fabs(k.W(0)) / h;
        }
        SPHCORE_CHECK(positive);
        SPHCORE_CHECK(derivative);
    }
}

void kernels_analytic()
{
    kernel_properties<WendlandC2<double, 2>, 2>("wendland");
    kernel_properties<WendlandC2<double, 3>, 3>("wendland");
    kernel_properties<CubicSpline<double, 2>, 2>("cubic");
    kernel_properties<CubicSpline<double, 3>, 3>("cubic");
}

template <class B, int Dim, class Effects> void momentum_conserved()
{
    using Real = double;
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0, 1), uv(-1, 1), ur(990, 1010);
    const Index n = 600;
    std::vector<Vec<Real, Dim>> x(n), v(n);
    std::vector<Real> rho(n);
    std::vector<Kind> kind(n, Kind::Fluid);
    for (Index i = 0; i < n; ++i)
    {
        for (int d = 0; d < Dim; ++d)
        {
            x[i][d] = u(rng);
            v[i][d] = uv(rng);
        }
        rho[i] = ur(rng);
    }
    SolverConfig c;
    c.dim = Dim;
    c.h = 0.06;
    c.c0 = 20;
    c.alpha = 0.1;
    c.beta = 0.2;
    c.fluid_mass = 0.7;
    for (int d = 0; d < Dim; ++d)
        c.hi[d] = 1;
    const auto prm = PhysicsParams<Real, Dim>::make(c);
    const auto g = make_grid_geometry<Real, Dim>(c.lo, c.hi, 2 * c.h, c.periodic);
    NeighbourGrid<B, Real, Dim> grid(g, 2 * c.h);
    ParticleStore<B, Real, Dim> store;
    store.append(n, x.data(), v.data(), rho.data(), kind.data());
    grid.bin(store);
    Buffer<Vec<Real, Dim>, B> acc(n);
    Buffer<Real, B> drho(n);
    run_derivative_pass<B, Real, Dim, Effects>(store.view(), grid.view(store, 0.0), prm, {acc.data(), drho.data()});
    std::vector<Vec<Real, Dim>> a(n);
    acc.copy_to_host(a.data(), n);
    double total[3] = {0, 0, 0}, scale = 0;
    for (Index i = 0; i < n; ++i)
        for (int d = 0; d < Dim; ++d)
        {
            total[d] += c.fluid_mass * a[i][d];
            scale += std::fabs(c.fluid_mass * a[i][d]);
        }
    SPHCORE_CHECK(scale > 0);
    for (int d = 0; d < Dim; ++d)
        SPHCORE_CHECK(std::fabs(total[d]) < 1e-10 * scale);
}

void pass_conserves_momentum()
{
    using Wendland = EffectSet<KernelWendland, ViscosityArtificial, WallLennardJones>;
    using Cubic = EffectSet<KernelCubic, ViscosityArtificial, WallLennardJones>;
    momentum_conserved<TestBackend, 2, Wendland>();
    momentum_conserved<TestBackend, 3, Wendland>();
    momentum_conserved<TestBackend, 2, Cubic>();
    momentum_conserved<TestBackend, 3, Cubic>();
}

SPHCORE_TEST("kernels: partition of unity, zero gradient sum, support, derivative", kernels_analytic);
SPHCORE_TEST("fused pass conserves momentum (random fluid, 2D/3D, both kernels)", pass_conserves_momentum);
} // namespace sphcore::test

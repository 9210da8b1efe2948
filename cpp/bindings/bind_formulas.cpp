// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bind_formulas.cpp
/// \brief The formulas the Python layer needs, from their one home in C++ (vectorised over numpy arrays): the
/// kernels' values and gradient factors, the hydrostatic density of the Tait equation, the Lennard-Jones wall
/// potential. (The acoustic time step is in bind_solver.cpp, beside SolverConfig.)
#include "bindings.hpp"
#include "sphcore/effect_vocabulary.hpp"
#include "sphcore/effects.hpp"
#include "sphcore/error.hpp"
#include "sphcore/outlets.hpp"
#include "sphcore/physics/tait_eos.hpp"
#include "sphcore/physics/wall_lennard_jones.hpp"

#include <pybind11/numpy.h>

#include <cmath>
#include <string>

namespace py = pybind11;

namespace sphcore::bindings {
namespace {
/// f(kernel, r) for the kernel and dimension named, in double.
template <class F>
py::array_t<double> with_kernel(const std::string& kernel, int dim, double h, py::array_t<double> r, F f)
{
    require(dim == 2 || dim == 3, "dim must be 2 or 3");
    require(h > 0 && std::isfinite(h), "h must be a positive length");
    Kernel k{};
    require(parse_choice(kernel, k), "unknown kernel '" + kernel + "': choose " + choices_of<Kernel>());
    auto apply = [&](auto w) { return py::vectorize([w, f](double x) { return f(w, x); })(r); };
    if (k == Kernel::wendland)
        return dim == 2 ? apply(WendlandC2<double, 2>::make(h)) : apply(WendlandC2<double, 3>::make(h));
    return dim == 2 ? apply(CubicSpline<double, 2>::make(h)) : apply(CubicSpline<double, 3>::make(h));
}
} // namespace

void bind_formulas(py::module_& m)
{
    m.def(
        "kernel_value",
        [](const std::string& kernel, int dim, double h, py::array_t<double> r) {
            return with_kernel(kernel, dim, h, r, [](const auto& w, double x) { return w.W(x); });
        },
        py::arg("kernel"), py::arg("dim"), py::arg("h"), py::arg("r"),
        "W(r) of a smoothing kernel (kernels.hpp), normalised, support 2h; r an array of distances.");
    m.def(
        "kernel_grad_factor",
        [](const std::string& kernel, int dim, double h, py::array_t<double> r) {
            return with_kernel(kernel, dim, h, r, [](const auto& w, double x) { return w.grad_factor(x); });
        },
        py::arg("kernel"), py::arg("dim"), py::arg("h"), py::arg("r"),
        "(dW/dr) / r of a smoothing kernel, so that grad_a W_ab = factor r_ab.");
    m.def(
        "level_outlet_defaults",
        [](double h, double dx) {
            require(h > 0 && dx > 0, "h and dx must be positive lengths");
            py::dict d;
            d["zone"] = LevelControl::default_zone(h, dx);
            d["slab"] = LevelControl::default_slab(h, dx);
            d["gain"] = LevelControl::default_gain;
            return d;
        },
        py::arg("h"), py::arg("dx"),
        "A level outlet's default zone length and slab width (m) and gain (outlets.hpp, docs/inflow.md).");
    m.def(
        "hydrostatic_density",
        [](py::array_t<double> depth, double rho0, double c0, double g) {
            require(rho0 > 0 && c0 > 0, "rho0 and c0 must be positive");
            return py::vectorize([rho0, c0, g](double d) { return hydrostatic_density(d, rho0, c0, g); })(depth);
        },
        py::arg("depth"), py::arg("rho0"), py::arg("c0"), py::arg("g"),
        "The density at rest at a depth under a free surface, the Tait equation inverted (tait_eos.hpp): "
        "rho0 (1 + rho0 g depth / B)^(1/7), B = rho0 c0^2 / 7; rho0 above the surface.");
    m.def(
        "lj_potential",
        [](py::array_t<double> r, double d0, double r0, int p1, int p2) {
            require(r0 > 0 && p1 > p2 && p2 >= 0, "the Lennard-Jones wall needs r0 > 0 and p1 > p2 >= 0");
            const LennardJonesWall<double> lj{d0, r0, r0 * r0, p1, p2};
            return py::vectorize([lj](double x) { return lj.potential(x * x); })(r);
        },
        py::arg("r"), py::arg("d0"), py::arg("r0"), py::arg("p1"), py::arg("p2"),
        "The Lennard-Jones wall potential per unit fluid mass at distance r (wall_lennard_jones.hpp), zero at "
        "r0 and beyond: d0 ((s^p1 - 1) / p1 - (s^p2 - 1) / p2), s = r0 / r.");
}
} // namespace sphcore::bindings

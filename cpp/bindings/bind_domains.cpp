// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bind_domains.cpp
/// \brief The domain boxes' geometry on the host (cpp/sphcore/domain_boxes.hpp, the same code the solvers run on
/// their devices), for python/sphcore/engine/layout.py: which domain owns each position, which positions are near a
/// box.
#include "bindings.hpp"
#include "sphcore/domain_boxes.hpp"
#include "sphcore/error.hpp"

#include <pybind11/numpy.h>

#include <string>

namespace py = pybind11;

namespace sphcore::bindings {
namespace {
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Flags = py::array_t<bool, py::array::c_style | py::array::forcecast>;

/// The boxes of lo and hi (count x dim each) over the period (dim each, with its periodic flags).
template <int Dim>
DomainBoxes<Dim> boxes_of(const Doubles& pos, const Doubles& lo, const Doubles& hi, double width,
                          const Doubles& period_lo, const Doubles& period_hi, const Flags& periodic)
{
    require(pos.ndim() == 2 && pos.shape(1) == Dim && lo.ndim() == 2 && hi.ndim() == 2 && lo.shape(1) == Dim &&
                hi.shape(1) == Dim && lo.shape(0) == hi.shape(0) && lo.shape(0) >= 1,
            "domain boxes: positions (n x dim) and box corners lo, hi (count x dim) of the same dim");
    require(period_lo.size() == Dim && period_hi.size() == Dim && periodic.size() == Dim,
            "domain boxes: the period's lo, hi and periodic flags need one entry per axis");
    DomainBoxes<Dim> g;
    g.lo = lo.data();
    g.hi = hi.data();
    g.count = static_cast<int>(lo.shape(0));
    g.width = width;
    for (int a = 0; a < Dim; ++a)
    {
        g.period_lo[a] = period_lo.data()[a];
        g.period_hi[a] = period_hi.data()[a];
        g.periodic[a] = periodic.data()[a];
    }
    return g;
}

template <int Dim, class F> py::array_t<std::int64_t> per_position(const Doubles& pos, F f)
{
    const auto n = pos.shape(0);
    py::array_t<std::int64_t> out(n);
    auto* o = out.mutable_data();
    const double* x = pos.data();
    for (py::ssize_t i = 0; i < n; ++i)
        o[i] = f(x + i * Dim);
    return out;
}

py::array_t<std::int64_t> owners(const Doubles& pos, const Doubles& lo, const Doubles& hi, const Doubles& period_lo,
                                 const Doubles& period_hi, const Flags& periodic)
{
    if (pos.ndim() == 2 && pos.shape(1) == 3)
    {
        const auto g = boxes_of<3>(pos, lo, hi, 0.0, period_lo, period_hi, periodic);
        return per_position<3>(pos, [&](const double* x) { return g.owner(x); });
    }
    const auto g = boxes_of<2>(pos, lo, hi, 0.0, period_lo, period_hi, periodic);
    return per_position<2>(pos, [&](const double* x) { return g.owner(x); });
}

py::array_t<std::int64_t> near(const Doubles& pos, const Doubles& lo, const Doubles& hi, int domain, double width,
                               const Doubles& period_lo, const Doubles& period_hi, const Flags& periodic)
{
    require(domain >= 0 && domain < lo.shape(0), "domain_near: domain " + std::to_string(domain) +
                                                     " is not one of the " + std::to_string(lo.shape(0)) + " boxes");
    if (pos.ndim() == 2 && pos.shape(1) == 3)
    {
        const auto g = boxes_of<3>(pos, lo, hi, width, period_lo, period_hi, periodic);
        return per_position<3>(pos, [&](const double* x) { return g.near(domain, x) ? 1 : 0; });
    }
    const auto g = boxes_of<2>(pos, lo, hi, width, period_lo, period_hi, periodic);
    return per_position<2>(pos, [&](const double* x) { return g.near(domain, x) ? 1 : 0; });
}
} // namespace

void bind_domains(py::module_& m)
{
    m.def("domain_owners", &owners, py::arg("pos"), py::arg("lo"), py::arg("hi"), py::arg("period_lo"),
          py::arg("period_hi"), py::arg("periodic"),
          "The domain whose box (lo <= x < hi on every axis) holds each position (n x dim; 2 or 3 dims).");
    m.def("domain_near", &near, py::arg("pos"), py::arg("lo"), py::arg("hi"), py::arg("domain"), py::arg("width"),
          py::arg("period_lo"), py::arg("period_hi"), py::arg("periodic"),
          "1 for each position within `width` of the domain's box (round the period on periodic axes), else 0.");
}
} // namespace sphcore::bindings

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bind_solver.cpp
/// \brief The Solver as a Python class: made from a dict of plain values (validated in Python first),
/// stepped with the GIL released, fields copied out as numpy arrays.
#include "bindings.hpp"
#include "sphcore/error.hpp"
#include "sphcore/solver.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <functional>
#include <map>
#include <optional>

namespace py = pybind11;

namespace sphcore::bindings
{
namespace
{
template <class T> void read_array(const py::dict& d, const char* key, T* out, int n)
{
    auto v = d[key].cast<std::vector<T>>();
    require(static_cast<int>(v.size()) >= n, std::string("config '") + key + "' needs " + std::to_string(n) + " entries");
    for (int i = 0; i < n; ++i)
        out[i] = v[i];
}

/// The boxes of a decomposition as the solver takes them, checked against its dimension.
BoxArgs box_args(const Solver& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& lo,
                 const py::array_t<double, py::array::c_style | py::array::forcecast>& hi, double width, int self)
{
    require(lo.ndim() == 2 && hi.ndim() == 2 && lo.shape(0) == hi.shape(0) && lo.shape(0) >= 1 &&
                lo.shape(1) == s.dimension() && hi.shape(1) == s.dimension(),
            "domain boxes: lo and hi need one row of " + std::to_string(s.dimension()) + " corners per domain");
    require(self >= 0 && self < lo.shape(0), "domain boxes: domain " + std::to_string(self) + " is not one of the " +
                                                 std::to_string(lo.shape(0)) + " boxes");
    BoxArgs b;
    b.count = static_cast<int>(lo.shape(0));
    b.lo = lo.data();
    b.hi = hi.data();
    b.width = width;
    b.self = self;
    return b;
}

template <class T> py::array_t<T> as_array(const std::vector<T>& v)
{
    py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

/// (counts per domain, k x packed_width rows, k ids) as numpy arrays.
py::tuple domain_rows(const Solver& s, const DomainRows& rows)
{
    const auto k = static_cast<py::ssize_t>(rows.ids.size());
    py::array_t<double> packed({k, static_cast<py::ssize_t>(s.packed_width())});
    std::copy(rows.rows.begin(), rows.rows.end(), packed.mutable_data());
    return py::make_tuple(as_array(rows.counts), packed, as_array(rows.ids));
}

/// A host array for the field `name` of n particles, filled by fill(data): ids as uint64, kinds as uint8, pos,
/// vel and acc as n x dim doubles, the rest as n doubles.
template <class Fill> py::array field_array(const std::string& name, py::ssize_t n, int dim, Fill fill)
{
    if (name == "id")
    {
        py::array_t<std::uint64_t> a(n);
        fill(a.mutable_data());
        return a;
    }
    if (name == "kind")
    {
        py::array_t<std::uint8_t> a(n);
        fill(a.mutable_data());
        return a;
    }
    const bool vector = name == "pos" || name == "vel" || name == "acc";
    py::array_t<double> a(vector ? std::vector<py::ssize_t>{n, dim} : std::vector<py::ssize_t>{n});
    fill(a.mutable_data());
    return a;
}

SolverConfig config_from_dict(const py::dict& d)
{
    SolverConfig c;
    using Setter = std::function<void(const py::handle&)>;
    const std::map<std::string, Setter> setters = {
        {"dim", [&](const py::handle& v) { c.dim = v.cast<int>(); }},
        {"precision", [&](const py::handle& v) { c.precision = v.cast<std::string>(); }},
        {"backend", [&](const py::handle& v) { c.backend = v.cast<std::string>(); }},
        {"kernel", [&](const py::handle& v) { c.kernel = v.cast<std::string>(); }},
        {"viscosity", [&](const py::handle& v) { c.viscosity = v.cast<std::string>(); }},
        {"wall", [&](const py::handle& v) { c.wall = v.cast<std::string>(); }},
        {"diffusion", [&](const py::handle& v) { c.diffusion = v.cast<std::string>(); }},
        {"c_rough", [&](const py::handle& v) { c.c_rough = v.cast<double>(); }},
        {"nu", [&](const py::handle& v) { c.nu = v.cast<double>(); }},
        {"delta", [&](const py::handle& v) { c.delta = v.cast<double>(); }},
        {"alpha_max", [&](const py::handle& v) { c.alpha_max = v.cast<double>(); }},
        {"c_vorticity", [&](const py::handle& v) { c.c_vorticity = v.cast<double>(); }},
        {"density_filter", [&](const py::handle& v) { c.density_filter = v.cast<std::string>(); }},
        {"device", [&](const py::handle& v) { c.device = v.cast<int>(); }},
        {"wall_band_over_dx", [&](const py::handle& v) { c.wall_band_over_dx = v.cast<double>(); }},
        {"wall_band", [&](const py::handle& v) { c.wall_band = v.cast<bool>(); }},
        {"filter_level", [&](const py::handle& v) { c.filter_level = v.cast<double>(); }},
        {"lo", [&](const py::handle&) { read_array(d, "lo", c.lo, c.dim); }},
        {"hi", [&](const py::handle&) { read_array(d, "hi", c.hi, c.dim); }},
        {"periodic", [&](const py::handle&) { read_array(d, "periodic", c.periodic, c.dim); }},
        {"gravity", [&](const py::handle&) { read_array(d, "gravity", c.gravity, c.dim); }},
        {"dx", [&](const py::handle& v) { c.dx = v.cast<double>(); }},
        {"h", [&](const py::handle& v) { c.h = v.cast<double>(); }},
        {"rho0", [&](const py::handle& v) { c.rho0 = v.cast<double>(); }},
        {"c0", [&](const py::handle& v) { c.c0 = v.cast<double>(); }},
        {"fluid_mass", [&](const py::handle& v) { c.fluid_mass = v.cast<double>(); }},
        {"alpha", [&](const py::handle& v) { c.alpha = v.cast<double>(); }},
        {"beta", [&](const py::handle& v) { c.beta = v.cast<double>(); }},
        {"eta2_over_h2", [&](const py::handle& v) { c.eta2_over_h2 = v.cast<double>(); }},
        {"lj_d0", [&](const py::handle& v) { c.lj_d0 = v.cast<double>(); }},
        {"wall_spacing", [&](const py::handle& v) { c.wall_spacing = v.cast<double>(); }},
        {"lj_r0", [&](const py::handle& v) { c.lj_r0 = v.cast<double>(); }},
        {"lj_p1", [&](const py::handle& v) { c.lj_p1 = v.cast<int>(); }},
        {"lj_p2", [&](const py::handle& v) { c.lj_p2 = v.cast<int>(); }},
        {"dt_acoustic_coef", [&](const py::handle& v) { c.dt_acoustic_coef = v.cast<double>(); }},
        {"dt_force_coef", [&](const py::handle& v) { c.dt_force_coef = v.cast<double>(); }},
        {"dt_fixed", [&](const py::handle& v) { c.dt_fixed = v.cast<double>(); }},
        {"dt_max", [&](const py::handle& v) { c.dt_max = v.cast<double>(); }},
        {"dt_floor", [&](const py::handle& v) { c.dt_floor = v.cast<double>(); }},
        {"dt_force_length", [&](const py::handle& v) { c.dt_force_length = v.cast<double>(); }},
        {"outlets", [&](const py::handle& v) {
             // [[px, py(, pz), nx, ny(, nz)], ...]: a point of each outlet plane and its outward unit normal
             auto rows = v.cast<std::vector<std::vector<double>>>();
             require(rows.size() <= static_cast<std::size_t>(max_outlets),
                     "at most " + std::to_string(max_outlets) + " outlet planes");
             c.outlet_count = static_cast<int>(rows.size());
             for (std::size_t k = 0; k < rows.size(); ++k)
             {
                 require(static_cast<int>(rows[k].size()) == 2 * c.dim, "an outlet is a point and a normal, 2 x dim values");
                 for (int d = 0; d < c.dim; ++d)
                 {
                     c.outlet_point[k][d] = rows[k][d];
                     c.outlet_normal[k][d] = rows[k][c.dim + d];
                 }
             }
         }},
        {"deterministic", [&](const py::handle& v) { c.deterministic = v.cast<bool>(); }},
        {"cells_per_support", [&](const py::handle& v) { c.cells_per_support = v.cast<int>(); }},
        {"density_band", [&](const py::handle& v) { c.density_band = v.cast<double>(); }},
    };
    // dim first: the array readers need it.
    if (d.contains("dim"))
        setters.at("dim")(d["dim"]);
    for (auto item : d)
    {
        const auto key = item.first.cast<std::string>();
        auto it = setters.find(key);
        if (it == setters.end())
        {
            std::string known;
            for (const auto& s : setters)
                known += (known.empty() ? "" : ", ") + s.first;
            throw InputError("unknown solver setting '" + key + "' (known: " + known + ")");
        }
        it->second(item.second);
    }
    return c;
}
} // namespace

void bind_solver(py::module_& m)
{
    py::class_<Solver>(m, "Solver", "A running simulation on one backend (made by make_solver).")
        .def(
            "add_particles",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> pos, py::object vel,
               py::object rho, py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> kind) {
                require(pos.ndim() == 2, "positions must be an (n, dim) array");
                const Index n = static_cast<Index>(pos.shape(0));
                require(kind.ndim() == 1 && kind.shape(0) == n, "kinds must have one entry per particle");
                py::array_t<double, py::array::c_style | py::array::forcecast> v, r;
                if (!vel.is_none())
                {
                    v = vel.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
                    require(v.ndim() == 2 && v.shape(0) == n && v.shape(1) == pos.shape(1),
                            "velocities must have the positions' shape");
                }
                if (!rho.is_none())
                {
                    r = rho.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
                    require(r.ndim() == 1 && r.shape(0) == n, "densities must have one entry per particle");
                }
                s.add_particles(n, pos.data(), vel.is_none() ? nullptr : v.data(), rho.is_none() ? nullptr : r.data(),
                                kind.data());
            },
            py::arg("pos"), py::arg("vel"), py::arg("rho"), py::arg("kind"))
        .def(
            "evaluate_derivatives",
            [](Solver& s) {
                py::gil_scoped_release release;
                s.evaluate_derivatives();
            },
            "One derivative pass on the current state: fields 'acc' and 'drho' (zero for walls and halos); "
            "nothing moves.")
        .def(
            "advance",
            [](Solver& s, double t_target, std::int64_t max_steps) {
                py::gil_scoped_release release;
                return s.advance(t_target, max_steps);
            },
            py::arg("t_target"), py::arg("max_steps") = std::int64_t(1) << 62,
            "Runs whole steps until time >= t_target (or max_steps, or a divergence). Returns steps run.")
        .def_property_readonly("size", &Solver::size)
        .def_property_readonly("time", &Solver::time)
        .def_property_readonly("steps", &Solver::steps)
        .def_property_readonly("force_passes", &Solver::force_passes)
        .def_property_readonly("particles_lost", &Solver::particles_lost,
                               "fluid particles that left the domain box other than through an outlet")
        .def_property_readonly("particles_out", &Solver::particles_out, "fluid particles that crossed an outlet")
        .def_property_readonly("kernel_name", &Solver::kernel_name)
        .def(
            "memory",
            [](const Solver& s) {
                const MemoryStats m = s.memory();
                py::dict out;
                out["current_bytes"] = m.current_bytes;
                out["peak_bytes"] = m.peak_bytes;
                out["allocations"] = m.allocations;
                out["capacity"] = s.capacity();
                return out;
            },
            "The backend memory this solver allocated, counted buffer by buffer (store, grid, effects, scratch): "
            "current_bytes, peak_bytes (the high-water mark), allocations, and the particle capacity.")
        .def_property_readonly("device", &Solver::device, "The GPU the solver runs on (0 on the host).")
        .def_property_readonly("next_id", &Solver::next_id)
        .def("set_profiling", &Solver::set_profiling)
        .def(
            "set_field",
            [](Solver& s, const std::string& name, py::array values) {
                const auto n = static_cast<py::ssize_t>(s.size());
                const bool vector = name == "pos" || name == "vel";
                require(values.shape(0) == n && values.ndim() == (vector ? 2 : 1),
                        "set_field: " + name + " needs one " + (vector ? "row" : "value") + " per particle (" +
                            std::to_string(n) + ")");
                if (name == "id")
                {
                    auto ids = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(values);
                    s.set_field(name, ids.data());
                }
                else
                {
                    auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
                    s.set_field(name, d.data());
                }
            },
            py::arg("name"), py::arg("values"),
            "Overwrites id or alpha after add_particles (restart), or pos, vel, rho in the current (binned) order.")
        .def("clear_particles", &Solver::clear_particles, "Removes every particle (ids keep counting).")
        .def(
            "add_particles_with_ids",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> pos,
               py::array_t<double, py::array::c_style | py::array::forcecast> vel,
               py::array_t<double, py::array::c_style | py::array::forcecast> rho,
               py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> kind,
               py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast> ids) {
                const auto n = static_cast<Index>(rho.size());
                require(pos.ndim() == 2 && vel.ndim() == 2 && pos.shape(0) == n && vel.shape(0) == n &&
                            kind.size() == n && ids.size() == n,
                        "add_particles_with_ids: pos and vel (n x dim), rho, kind and ids (n) for the same n");
                py::gil_scoped_release release;
                s.add_particles_with_ids(n, pos.data(), vel.data(), rho.data(), kind.data(), ids.data());
            },
            py::arg("pos"), py::arg("vel"), py::arg("rho"), py::arg("kind"), py::arg("ids"),
            "Appends particles with the given ids (a driver of domains; ids unique over all domains).")
        .def(
            "mobile_field",
            [](Solver& s, const std::string& name, int dim) {
                return field_array(name, static_cast<py::ssize_t>(s.mobile_count()), dim,
                                   [&](void* out) { s.copy_mobile_field(name, out); });
            },
            py::arg("name"), py::arg("dim"),
            "pos, vel, rho, id or kind of the fluid and halo particles only, in store order.")
        .def_property_readonly("packed_width", &Solver::packed_width,
                               "Doubles per packed mobile row: pos, vel, rho (and alpha with the vorticity viscosity).")
        .def(
            "pack_mobile",
            [](Solver& s, std::optional<py::array_t<Index, py::array::c_style | py::array::forcecast>> at) {
                const Index k = at ? static_cast<Index>(at->size()) : s.mobile_count();
                py::array_t<double> out({static_cast<py::ssize_t>(k), static_cast<py::ssize_t>(s.packed_width())});
                const Index* rows = at ? at->data() : nullptr;
                double* data = out.mutable_data();
                {
                    py::gil_scoped_release release;
                    s.pack_mobile(k, rows, data);
                }
                return out;
            },
            py::arg("at") = py::none(),
            "The fluid and halo rows `at` (positions in mobile_field's order; all when None) as one k x "
            "packed_width array: pos, vel, rho (and alpha), copied from the device in one transfer.")
        .def(
            "unpack_mobile",
            [](Solver& s, py::array_t<Index, py::array::c_style | py::array::forcecast> at,
               py::array_t<double, py::array::c_style | py::array::forcecast> values) {
                const auto k = static_cast<Index>(at.size());
                require(values.ndim() == 2 && values.shape(0) == static_cast<py::ssize_t>(k) &&
                            values.shape(1) == static_cast<py::ssize_t>(s.packed_width()),
                        "unpack_mobile: values need one row of " + std::to_string(s.packed_width()) +
                            " doubles (pos, vel, rho, alpha as pack_mobile gives them) per entry of at (" +
                            std::to_string(k) + ")");
                py::gil_scoped_release release;
                s.unpack_mobile(k, at.data(), values.data());
            },
            py::arg("at"), py::arg("values"),
            "Writes rows packed as pack_mobile gives them into the fluid and halo rows `at`, in one transfer.")
        .def(
            "take_migrants",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> lo,
               py::array_t<double, py::array::c_style | py::array::forcecast> hi, int self) {
                const BoxArgs b = box_args(s, lo, hi, 0.0, self);
                DomainRows rows;
                {
                    py::gil_scoped_release release;
                    rows = s.take_migrants(b);
                }
                return domain_rows(s, rows);
            },
            py::arg("lo"), py::arg("hi"), py::arg("domain"),
            "Removes every halo and every fluid particle that another domain's box (lo, hi: count x dim corners) "
            "now holds; returns those (counts per domain, packed rows, ids), grouped by their new owner.")
        .def(
            "halo_rows",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> lo,
               py::array_t<double, py::array::c_style | py::array::forcecast> hi, double width, int self) {
                const BoxArgs b = box_args(s, lo, hi, width, self);
                DomainRows rows;
                {
                    py::gil_scoped_release release;
                    rows = s.halo_rows(b);
                }
                return domain_rows(s, rows);
            },
            py::arg("lo"), py::arg("hi"), py::arg("width"), py::arg("domain"),
            "The fluid within `width` of every other domain's box (counts per domain, packed rows, ids), grouped "
            "by that domain; nothing is removed.")
        .def(
            "halo_plan",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> lo,
               py::array_t<double, py::array::c_style | py::array::forcecast> hi, double width, int self) {
                const BoxArgs b = box_args(s, lo, hi, width, self);
                HaloPlanRows plan;
                {
                    py::gil_scoped_release release;
                    plan = s.halo_plan(b);
                }
                return py::make_tuple(as_array(plan.counts), as_array(plan.at), as_array(plan.ids),
                                      as_array(plan.halo_at), as_array(plan.halo_ids));
            },
            py::arg("lo"), py::arg("hi"), py::arg("width"), py::arg("domain"),
            "After binning: (counts per domain, mobile positions, ids) of the fluid within `width` of every other "
            "box, then (mobile positions, ids) of every halo: what the halo refreshes move.")
        .def(
            "sample_fluid",
            [](Solver& s, std::uint64_t stride) {
                DomainRows rows;
                {
                    py::gil_scoped_release release;
                    rows = s.sample_fluid(stride);
                }
                py::tuple t = domain_rows(s, rows);
                return py::make_tuple(t[1], t[2]);
            },
            py::arg("stride"),
            "About one in `stride` of the fluid particles (packed rows, ids), chosen by a hash of the id.")
        .def(
            "add_mobile",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> rows,
               py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast> ids, int kind) {
                const auto k = static_cast<Index>(ids.size());
                require(rows.ndim() == 2 && rows.shape(0) == static_cast<py::ssize_t>(k) &&
                            rows.shape(1) == static_cast<py::ssize_t>(s.packed_width()),
                        "add_mobile: one packed row of " + std::to_string(s.packed_width()) + " doubles per id (" +
                            std::to_string(k) + ")");
                require(kind == 0 || kind == 2, "add_mobile: kind 0 (fluid) or 2 (halo)");
                py::gil_scoped_release release;
                s.add_mobile(k, rows.data(), ids.data(), static_cast<Kind>(kind));
            },
            py::arg("rows"), py::arg("ids"), py::arg("kind"),
            "Appends packed rows (as pack_mobile gives them) with their ids as fluid (kind 0) or halos (kind 2).")
        .def("begin_step", &Solver::begin_step, py::call_guard<py::gil_scoped_release>(),
             "A step in pieces (docs/decomposition.md): bin and keep the stage-start state; false if a position "
             "is not finite.")
        .def("derivative_pass", &Solver::pass, py::call_guard<py::gil_scoped_release>(),
             "One derivative pass on the current state.")
        .def("local_dt", &Solver::local_dt, py::call_guard<py::gil_scoped_release>(),
             "This domain's time step after the first pass (0 when it diverged: see divergence()).")
        .def_property_readonly(
            "local_dt_criterion", [](const Solver& s) { return std::string(dt_criterion_name(s.local_dt_criterion())); },
            "What set the last local_dt(): acoustic, force, fixed or maximum.")
        .def(
            "record_dt",
            [](Solver& s, double dt, const std::string& criterion) {
                for (int c = 0; c < dt_criterion_count; ++c)
                    if (criterion == dt_criterion_name(c))
                        return s.record_dt(dt, c);
                throw InputError("record_dt: criterion '" + criterion + "' is not acoustic, force, fixed or maximum");
            },
            py::arg("dt"), py::arg("criterion"),
            "Adds the step's dt (over domains: the smallest of all) and what set it to the history dt_stats() gives.")
        .def("update_stage", &Solver::update_stage, py::arg("stage"), py::arg("dt"),
             py::call_guard<py::gil_scoped_release>(), "Runge-Kutta stage 0, 1 or 2 with the step dt.")
        .def("end_step", &Solver::end_step, py::arg("dt"), py::call_guard<py::gil_scoped_release>(),
             "Density filter if on; the clock and the step count advance by dt and 1.")
        .def("advance_clock", &Solver::advance_clock, py::arg("dt"),
             "The clock and the step count advance by dt and 1 (end_step without the density filter).")
        .def(
            "density_filter_moments",
            [](Solver& s) {
                FilterMoments m;
                {
                    py::gil_scoped_release release;
                    m = s.density_filter_moments();
                }
                return std::vector<double>{m.count, m.sum, m.sum2};
            },
            "The density filter's (count, sum, sum of squares) over this domain's filtered fluid (zeros when off).")
        .def(
            "apply_density_filter",
            [](Solver& s, const std::vector<double>& m) {
                require(m.size() == 3, "apply_density_filter takes (count, sum, sum of squares)");
                py::gil_scoped_release release;
                s.apply_density_filter(FilterMoments{m[0], m[1], m[2]});
            },
            py::arg("moments"), "Clips the filtered densities to mean +- 2 std of the given (summed) moments.")
        .def(
            "set_wall_normals",
            [](Solver& s, ParticleId first_id, py::array_t<double, py::array::c_style | py::array::forcecast> normals) {
                require(normals.ndim() == 2, "wall normals must be an (n, dim) array");
                py::gil_scoped_release release;
                s.set_wall_normals(first_id, static_cast<Index>(normals.shape(0)), normals.data());
            },
            py::arg("first_id"), py::arg("normals"),
            "Normals (into the fluid) of the wall particles with ids first_id, first_id + 1, ... (monitors).")
        .def(
            "monitor",
            [](Solver& s) {
                MonitorSample m;
                {
                    py::gil_scoped_release release;
                    m = s.monitor();
                }
                py::dict out;
                out["kinetic_J"] = m.kinetic;
                out["potential_J"] = m.potential;
                out["internal_J"] = m.internal;
                out["wall_J"] = m.wall;
                out["energy_J"] = m.total();
                out["volume_m3"] = m.volume;
                out["density_min"] = m.rho_min;
                out["density_max"] = m.rho_max;
                out["density_min_id"] = m.rho_min_id;
                out["density_max_id"] = m.rho_max_id;
                out["nonfinite"] = m.nonfinite;
                out["near_wall"] = m.near_wall;
                out["wall_distance_min_m"] = m.wall_distance_min;
                out["wall_distance_id"] = m.wall_distance_id;
                out["wall_distance_position_m"] =
                    std::vector<double>(m.wall_distance_position, m.wall_distance_position + 3);
                out["fluid_count"] = m.fluid_count;
                out["speed_max_m_s"] = m.speed_max;
                out["speed_max_id"] = m.speed_max_id;
                out["speed_max_position_m"] = std::vector<double>(m.speed_max_position, m.speed_max_position + 3);
                return out;
            },
            "The monitors (monitors.hpp), evaluated on the backend: energies (J; J/m in 2D), fluid volume, density "
            "range, non-finite count, the most negative signed distance of a fluid particle to a wall surface, the fluid "
            "count and the fastest fluid particle (speed, id, position).")
        .def("set_inflow_buffers", &Solver::set_inflow_buffers, py::arg("rows"),
             "Inlet buffer zones: a flat list, per buffer centre, normal, tangent, bitangent, velocity (dim values "
             "each), length, half width, half height, radius (0: a rectangle).")
        .def(
            "set_gauges",
            [](Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> probes, py::list sections,
               py::list patches) {
                GaugeSpec spec;
                spec.probes.assign(probes.data(), probes.data() + probes.size());
                for (auto item : sections)
                {
                    const auto d = item.cast<py::dict>();
                    SectionSpec sec;
                    read_array(d, "centre", sec.centre, 3);
                    read_array(d, "normal", sec.normal, 3);
                    read_array(d, "u", sec.u, 3);
                    read_array(d, "v", sec.v, 3);
                    sec.thickness = d["thickness"].cast<double>();
                    const auto vertices = d["vertices"].cast<std::vector<std::vector<double>>>();
                    require(!vertices.empty() && vertices.size() <= static_cast<std::size_t>(max_section_vertices),
                            "a section polygon has 1 to " + std::to_string(max_section_vertices) + " vertices");
                    require(sec.thickness > 0, "a section's thickness must be positive");
                    sec.vertex_count = static_cast<int>(vertices.size());
                    for (std::size_t k = 0; k < vertices.size(); ++k)
                    {
                        require(vertices[k].size() == 2, "section vertices are (a, b) pairs in the plane");
                        sec.vertices[k][0] = vertices[k][0];
                        sec.vertices[k][1] = vertices[k][1];
                    }
                    spec.sections.push_back(sec);
                }
                for (auto item : patches)
                {
                    const auto d = item.cast<py::dict>();
                    PatchSpec patch;
                    read_array(d, "lo", patch.lo, 3);
                    read_array(d, "hi", patch.hi, 3);
                    spec.patches.push_back(patch);
                }
                s.set_gauges(spec);
            },
            py::arg("probes"), py::arg("sections"), py::arg("patches"),
            "Probe points (n x dim), discharge sections (dicts: centre, normal, u, v (3 values each), thickness, "
            "vertices [(a, b), ...] in the plane) and force patches (dicts: lo, hi (3 values each)).")
        .def(
            "sample_gauges",
            [](Solver& s) {
                GaugeSample g;
                {
                    py::gil_scoped_release release;
                    g = s.sample_gauges();
                }
                py::dict out;
                out["probes"] = py::array_t<double>(g.probes.size(), g.probes.data());
                out["discharge"] = py::array_t<double>(g.discharge.size(), g.discharge.data());
                out["force"] = py::array_t<double>(g.force.size(), g.force.data());
                return out;
            },
            "One sample of every gauge: probes (dim velocity components, pressure, fill fraction per probe, flat), "
            "discharge (one per section), force (dim per patch, flat).")
        .def("counters",
             [](const Solver& s) {
                 const RunCounters c = s.counters();
                 py::dict out;
                 out["time"] = c.time;
                 out["steps"] = c.steps;
                 out["force_passes"] = c.force_passes;
                 out["next_id"] = c.next_id;
                 out["lost"] = c.lost;
                 out["out"] = c.out;
                 out["dt_min"] = c.dt.min;
                 out["dt_max"] = c.dt.max;
                 out["dt_sum"] = c.dt.sum;
                 out["dt_count"] = c.dt.count;
                 out["dt_last"] = c.dt.last;
                 out["dt_last_criterion"] = c.dt.last_criterion;
                 out["dt_limited_by"] = std::vector<std::int64_t>(c.dt.limited_by, c.dt.limited_by + dt_criterion_count);
                 return out;
             },
             "Time, step and pass counts, id counter, lost count and dt history: what a restart restores.")
        .def(
            "restore_counters",
            [](Solver& s, const py::dict& d) {
                RunCounters c;
                c.time = d["time"].cast<double>();
                c.steps = d["steps"].cast<std::int64_t>();
                c.force_passes = d["force_passes"].cast<std::int64_t>();
                c.next_id = d["next_id"].cast<ParticleId>();
                c.lost = d["lost"].cast<Index>();
                c.out = d.contains("out") ? d["out"].cast<Index>() : 0; // checkpoints from before outlets
                c.dt.min = d["dt_min"].cast<double>();
                c.dt.max = d["dt_max"].cast<double>();
                c.dt.sum = d["dt_sum"].cast<double>();
                c.dt.count = d["dt_count"].cast<std::int64_t>();
                c.dt.last = d["dt_last"].cast<double>();
                c.dt.last_criterion = d["dt_last_criterion"].cast<int>();
                const auto limited = d["dt_limited_by"].cast<std::vector<std::int64_t>>();
                require(limited.size() == dt_criterion_count, "restore_counters: dt_limited_by needs " +
                                                                  std::to_string(dt_criterion_count) + " counts");
                std::copy(limited.begin(), limited.end(), c.dt.limited_by);
                require(c.dt.last_criterion >= 0 && c.dt.last_criterion < dt_criterion_count,
                        "restore_counters: dt_last_criterion out of range");
                s.restore_counters(c);
            },
            py::arg("counters"), "Restores what counters() returned (restart).")
        .def(
            "field",
            [](const Solver& s, const std::string& name, int dim) {
                return field_array(name, static_cast<py::ssize_t>(s.size()), dim,
                                   [&](void* out) { s.copy_field(name, out); });
            },
            py::arg("name"), py::arg("dim"), "A copy of a field in store order (see field names in solver.hpp).")
        .def("dt_stats",
             [](const Solver& s) {
                 const DtStats& d = s.dt_stats();
                 py::dict out, limited;
                 for (int c = 0; c < dt_criterion_count; ++c)
                     if (d.limited_by[c])
                         limited[dt_criterion_name(c)] = d.limited_by[c];
                 out["min_s"] = d.count ? d.min : 0.0;
                 out["max_s"] = d.max;
                 out["mean_s"] = d.count ? d.sum / double(d.count) : 0.0;
                 out["count"] = d.count;
                 out["limited_by"] = limited;
                 out["last_s"] = d.last;
                 out["last_criterion"] = dt_criterion_name(d.last_criterion);
                 return out;
             })
        .def("phase_times",
             [](const Solver& s) {
                 const PhaseTimes& p = s.phase_times();
                 py::dict out;
                 out["binning"] = p.binning;
                 out["reorder"] = p.reorder;
                 out["derivatives"] = p.derivatives;
                 out["integrate"] = p.integrate;
                 out["reductions"] = p.reductions;
                 return out;
             })
        .def("divergence", [](const Solver& s) -> py::object {
            const Divergence& d = s.divergence();
            if (!d.diverged)
                return py::none();
            py::dict out;
            out["field"] = d.field;
            out["particle_id"] = d.id;
            out["position_m"] = std::vector<double>(d.position, d.position + 3);
            out["value"] = d.value;
            out["step"] = d.step;
            out["time_s"] = d.time;
            return out;
        });

    m.def(
        "dt_criteria",
        [] {
            std::vector<std::string> names;
            for (int c = 0; c < dt_criterion_count; ++c)
                names.push_back(dt_criterion_name(c));
            return names;
        },
        "The time-step criteria in the order of counters()' dt_limited_by and dt_last_criterion.");
    m.def(
        "memory_plan",
        [](const py::dict& config, Index capacity, Index walls) {
            py::list out;
            for (const MemoryItem& item : memory_plan(config_from_dict(config), capacity, walls))
            {
                py::dict d;
                d["part"] = item.part;
                d["what"] = item.what;
                d["bytes"] = item.bytes;
                out.append(d);
            }
            return out;
        },
        py::arg("config"), py::arg("capacity"), py::arg("walls"),
        "The buffers the solver of `config` holds for `capacity` particles (`walls` of them wall particles), as "
        "it allocates them: a list of dicts (part, what, bytes). Nothing is allocated.");
    m.def(
        "make_solver", [](const py::dict& config) { return make_solver(config_from_dict(config)); }, py::arg("config"),
        "Makes a solver from a dict of settings (see SolverConfig in physics_params.hpp).");
}
} // namespace sphcore::bindings

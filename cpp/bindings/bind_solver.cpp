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
#include <sstream>

namespace py = pybind11;

namespace sphcore::bindings {
namespace {
template <class T> void read_array(const py::dict& d, const char* key, T* out, int n)
{
    auto v = d[key].cast<std::vector<T>>();
    require(static_cast<int>(v.size()) >= n,
            std::string("config '") + key + "' needs " + std::to_string(n) + " entries");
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
py::tuple domain_rows(Solver& s, const DomainRows& rows)
{
    const auto k = static_cast<py::ssize_t>(rows.ids.size());
    py::array_t<double> packed({k, static_cast<py::ssize_t>(s.domain().packed_width())});
    std::copy(rows.rows.begin(), rows.rows.end(), packed.mutable_data());
    return py::make_tuple(as_array(rows.counts), packed, as_array(rows.ids));
}

/// A host array for the field `name` of n particles, filled by fill(data), shaped by the field's registry entry
/// (fields.hpp): ids as uint64, kinds as uint8, vectors as n x dim doubles, scalars as n doubles.
template <class Fill> py::array field_array(const Solver& s, const std::string& name, py::ssize_t n, int dim, Fill fill)
{
    FieldShape shape = FieldShape::Scalar;
    for (const FieldInfo& f : s.fields())
        if (name == f.name)
            shape = f.shape;
    if (shape == FieldShape::Id)
    {
        py::array_t<std::uint64_t> a(n);
        fill(a.mutable_data());
        return a;
    }
    if (shape == FieldShape::Kind)
    {
        py::array_t<std::uint8_t> a(n);
        fill(a.mutable_data());
        return a;
    }
    py::array_t<double> a(shape == FieldShape::Vector ? std::vector<py::ssize_t>{n, dim} : std::vector<py::ssize_t>{n});
    fill(a.mutable_data());
    return a;
}

/// An enum of the vocabulary (or BackendId, DensityFilter, Shifting) from its name or its Python enum value.
template <class E> E choice_from(const py::handle& v, const char* what)
{
    if (py::isinstance<E>(v))
        return v.cast<E>();
    const auto name = v.cast<std::string>();
    E out{};
    if (parse_choice(name, out))
        return out;
    throw InputError(std::string("unknown ") + what + " '" + name + "': choose " + choices_of<E>());
}
template <> BackendId choice_from<BackendId>(const py::handle& v, const char*)
{
    if (py::isinstance<BackendId>(v))
        return v.cast<BackendId>();
    const auto name = v.cast<std::string>();
    require(name == "omp" || name == "cuda", "backend must be 'omp' or 'cuda' (got '" + name + "')");
    return name == "omp" ? BackendId::omp : BackendId::cuda;
}
/// A step's choice (outside the vocabulary: name_of(E) names its `count` values) from its name or enum value;
/// `expected` is the message's "must be ..." part.
template <class E> E step_choice_from(const py::handle& v, int count, const char* expected)
{
    if (py::isinstance<E>(v))
        return v.cast<E>();
    const auto name = v.cast<std::string>();
    for (int k = 0; k < count; ++k)
        if (name == name_of(static_cast<E>(k)))
            return static_cast<E>(k);
    throw InputError(std::string(expected) + " (got '" + name + "')");
}
template <> DensityFilter choice_from<DensityFilter>(const py::handle& v, const char*)
{
    return step_choice_from<DensityFilter>(v, 3, "density_filter must be none, global or hydrostatic");
}
template <> Shifting choice_from<Shifting>(const py::handle& v, const char*)
{
    return step_choice_from<Shifting>(v, 2, "shifting must be none or fickian");
}

/// One field of SolverConfig as Python sees it: read as a plain value, written from one.
struct ConfigField
{
    const char* name;
    const char* doc;
    std::function<py::object(const SolverConfig&)> get;
    std::function<void(SolverConfig&, const py::handle&)> set;
};

template <class T> ConfigField scalar_field(const char* name, T SolverConfig::* member, const char* doc)
{
    return {name, doc, [member](const SolverConfig& c) { return py::cast(c.*member); },
            [member](SolverConfig& c, const py::handle& v) { c.*member = v.cast<T>(); }};
}
template <class E> ConfigField choice_field(const char* name, E SolverConfig::* member, const char* doc)
{
    return {name, doc, [member](const SolverConfig& c) { return py::cast(std::string(name_of(c.*member))); },
            [member, name](SolverConfig& c, const py::handle& v) { c.*member = choice_from<E>(v, name); }};
}
template <class T, std::size_t N>
ConfigField array_field(const char* name, T (SolverConfig::*member)[N], const char* doc)
{
    return {name, doc,
            [member](const SolverConfig& c) {
                std::vector<T> v(c.*member, c.*member + c.dim);
                return py::cast(v);
            },
            [member, name](SolverConfig& c, const py::handle& h) {
                const auto v = h.cast<std::vector<T>>();
                require(v.size() >= static_cast<std::size_t>(c.dim) && v.size() <= N,
                        std::string("config '") + name + "' needs " + std::to_string(c.dim) +
                            " entries (set dim first)");
                for (std::size_t i = 0; i < N; ++i)
                    (c.*member)[i] = i < v.size() ? v[i] : T{};
            }};
}

/// Every field of SolverConfig, in one table: the properties, the keyword constructor, to_dict and repr use it.
/// The defaults are SolverConfig's own (physics_params.hpp).
std::vector<ConfigField> make_config_fields();

const std::vector<ConfigField>& config_fields()
{
    static const std::vector<ConfigField> fields = make_config_fields();
    return fields;
}

std::vector<ConfigField> make_config_fields()
{
    std::vector<ConfigField> fields = {
        scalar_field("dim", &SolverConfig::dim, "2 or 3 (set it first: the vectors have dim entries)"),
        scalar_field("precision", &SolverConfig::precision, "float or double"),
        choice_field("backend", &SolverConfig::backend, "omp or cuda"),
        choice_field("kernel", &SolverConfig::kernel, "smoothing kernel (effects.json)"),
        choice_field("viscosity", &SolverConfig::viscosity, "viscosity model (effects.json)"),
        choice_field("wall", &SolverConfig::wall, "wall model (effects.json)"),
        choice_field("diffusion", &SolverConfig::diffusion, "density diffusion (effects.json)"),
        array_field("lo", &SolverConfig::lo, "domain box, lower corner (m)"),
        array_field("hi", &SolverConfig::hi, "domain box, upper corner (m)"),
        array_field("periodic", &SolverConfig::periodic, "periodic axes"),
        array_field("gravity", &SolverConfig::gravity, "gravity (m/s^2)"),
        scalar_field("dx", &SolverConfig::dx, "initial particle spacing (m)"),
        scalar_field("h", &SolverConfig::h, "smoothing length (m)"),
        scalar_field("rho0", &SolverConfig::rho0, "reference density (kg/m^3)"),
        scalar_field("c0", &SolverConfig::c0, "reference sound speed (m/s)"),
        scalar_field("fluid_mass", &SolverConfig::fluid_mass, "mass of every fluid particle (kg; kg/m in 2D)"),
        scalar_field("alpha", &SolverConfig::alpha, "artificial viscosity alpha"),
        scalar_field("beta", &SolverConfig::beta, "artificial viscosity beta"),
        scalar_field("eta2_over_h2", &SolverConfig::eta2_over_h2, "eta^2 / h^2 of the viscous terms"),
        scalar_field("lj_d0", &SolverConfig::lj_d0, "Lennard-Jones strength D0 (m^2/s^2)"),
        scalar_field("lj_r0", &SolverConfig::lj_r0, "Lennard-Jones range r0 (m)"),
        scalar_field("lj_p1", &SolverConfig::lj_p1, "Lennard-Jones repulsive exponent"),
        scalar_field("lj_p2", &SolverConfig::lj_p2, "Lennard-Jones attractive exponent"),
        scalar_field("wall_spacing", &SolverConfig::wall_spacing, "wall particle spacing (m; 0: dx), for the monitors"),
        choice_field("density_filter", &SolverConfig::density_filter, "none, global or hydrostatic"),
        scalar_field("device", &SolverConfig::device, "CUDA: the GPU this solver runs on (-1: the current one)"),
        scalar_field("wall_band_over_dx", &SolverConfig::wall_band_over_dx, "width of the wall band over dx"),
        scalar_field("wall_band", &SolverConfig::wall_band,
                     "the hydrostatic filter and delta-SPH leave the band alone"),
        scalar_field("filter_level", &SolverConfig::filter_level, "still-water level of the hydrostatic filter (m)"),
        choice_field("shifting", &SolverConfig::shifting, "particle shifting after each step: none or fickian"),
        scalar_field("shift_coef", &SolverConfig::shift_coef, "A of the shift's D = A h max(|u|, floor c0) dt"),
        scalar_field("shift_speed_floor_over_c0", &SolverConfig::shift_speed_floor_over_c0,
                     "the floor of the speed in the shift's D, over c0 (0: D = A h |u| dt)"),
        scalar_field("shift_surface_band", &SolverConfig::shift_surface_band,
                     "div r below dim - this: near the free surface, shifted along it only"),
        scalar_field("shift_max_over_dx", &SolverConfig::shift_max_over_dx, "the largest shift of one step over dx"),
        scalar_field("dt_acoustic_coef", &SolverConfig::dt_acoustic_coef,
                     "C_a of dt <= C_a h / (c0 (1 + 0.6 alpha) + |v|max)"),
        scalar_field("dt_force_coef", &SolverConfig::dt_force_coef, "C_f of dt <= C_f sqrt(L / |a|max)"),
        scalar_field("dt_fixed", &SolverConfig::dt_fixed, "> 0: this dt, ignoring the criteria (s)"),
        scalar_field("dt_max", &SolverConfig::dt_max, "never exceed this dt (s)"),
        scalar_field("dt_force_length", &SolverConfig::dt_force_length, "L of the force criterion (m; 0: h)"),
        scalar_field("dt_floor", &SolverConfig::dt_floor, "a variable dt below this stops the run (s)"),
        {"outlets", "outlet planes: [[point..., normal...], ...], 2 x dim values each",
         [](const SolverConfig& c) {
             py::list rows;
             for (int k = 0; k < c.outlet_count; ++k)
             {
                 std::vector<double> row(c.outlet_point[k], c.outlet_point[k] + c.dim);
                 row.insert(row.end(), c.outlet_normal[k], c.outlet_normal[k] + c.dim);
                 rows.append(py::cast(row));
             }
             return py::object(rows);
         },
         [](SolverConfig& c, const py::handle& v) {
             auto rows = v.cast<std::vector<std::vector<double>>>();
             require(rows.size() <= static_cast<std::size_t>(max_outlets),
                     "at most " + std::to_string(max_outlets) + " outlet planes");
             c.outlet_count = static_cast<int>(rows.size());
             for (std::size_t k = 0; k < rows.size(); ++k)
             {
                 require(static_cast<int>(rows[k].size()) == 2 * c.dim,
                         "an outlet is a point and a normal, 2 x dim values");
                 for (int d = 0; d < c.dim; ++d)
                 {
                     c.outlet_point[k][d] = rows[k][d];
                     c.outlet_normal[k][d] = rows[k][c.dim + d];
                 }
             }
         }},
        scalar_field("deterministic", &SolverConfig::deterministic,
                     "order each cell by id (bitwise-reproducible runs)"),
        scalar_field("cells_per_support", &SolverConfig::cells_per_support,
                     "grid cells of side 2h (1), h (2) or 2h/3 (3)"),
        scalar_field("clip_rows", &SolverConfig::clip_rows,
                     "skip the rows of cells beyond the support (the same neighbours; false for timings)"),
        scalar_field("density_band", &SolverConfig::density_band, "a density outside rho0 (1 +- band) is a divergence"),
    };
    for (const EffectParameterInfo& info : effect_parameters()) // effects.json's parameters of the choices
    {
        double EffectParameters::* member = info.member;
        fields.push_back({info.name, info.doc, [member](const SolverConfig& c) { return py::cast(c.*member); },
                          [member](SolverConfig& c, const py::handle& v) { c.*member = v.cast<double>(); }});
    }
    return fields;
}

const ConfigField& config_field(const std::string& key)
{
    for (const ConfigField& f : config_fields())
        if (key == f.name)
            return f;
    std::string known;
    for (const ConfigField& f : config_fields())
        known += (known.empty() ? "" : ", ") + std::string(f.name);
    throw InputError("unknown solver setting '" + key + "' (known: " + known + ")");
}

/// Sets the given keys on c, dim first (the vectors need it).
void apply_settings(SolverConfig& c, const py::dict& d)
{
    if (d.contains("dim"))
        config_field("dim").set(c, d["dim"]);
    for (auto item : d)
    {
        const auto key = item.first.cast<std::string>();
        if (key != "dim")
            config_field(key).set(c, item.second);
    }
}

SolverConfig config_from(const py::handle& h)
{
    if (py::isinstance<SolverConfig>(h))
        return h.cast<SolverConfig>();
    SolverConfig c;
    apply_settings(c, h.cast<py::dict>());
    return c;
}

py::dict config_to_dict(const SolverConfig& c)
{
    py::dict d;
    for (const ConfigField& f : config_fields())
        d[f.name] = f.get(c);
    return d;
}

template <class E> void bind_choice_enum(py::module_& m, const char* name, const char* doc)
{
    py::enum_<E> e(m, name, doc);
    const EffectAxis& axis = effect_vocabulary()[EffectAxisOf<E>::index];
    for (std::size_t k = 0; k < axis.choices.size(); ++k)
        e.value(axis.choices[k].name, static_cast<E>(k), axis.choices[k].doc);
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
        .def_property_readonly(
            "energy_removed", [](const Solver& s) { return s.counters().energy_removed; },
            "J (J/m in 2D): the kinetic, gravitational and internal energy of the fluid that left (outlets, lost)")
        .def_property_readonly(
            "energy_fed", [](const Solver& s) { return s.counters().energy_fed; },
            "J (J/m in 2D): the work of the inlets' buffer zones on the fluid (a submerged inlet's flow work)")
        .def(
            "fluid_energy",
            [](const Solver& s, py::array_t<double, py::array::c_style | py::array::forcecast> pos,
               py::array_t<double, py::array::c_style | py::array::forcecast> vel,
               py::array_t<double, py::array::c_style | py::array::forcecast> rho) {
                require(pos.ndim() == 2 && pos.shape(1) == s.dimension(), "positions must be an (n, dim) array");
                const Index n = static_cast<Index>(pos.shape(0));
                require(vel.ndim() == 2 && vel.shape(0) == n && vel.shape(1) == pos.shape(1),
                        "velocities must have the positions' shape");
                require(rho.ndim() == 1 && rho.shape(0) == n, "densities must have one entry per particle");
                return s.fluid_energy(n, pos.data(), vel.data(), rho.data());
            },
            py::arg("pos"), py::arg("vel"), py::arg("rho"),
            "The energy (J; J/m in 2D) of fluid particles with these positions, velocities and densities, as the "
            "monitors count it (kinetic, gravitational, internal; no wall potential): what an inlet brings in.")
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
        .def(
            "fields",
            [](const Solver& s) {
                static const char* shapes[] = {"vector", "scalar", "id", "kind"};
                py::list out;
                const std::size_t builtin = builtin_fields().size();
                for (const FieldInfo& f : s.fields())
                {
                    py::dict d;
                    d["name"] = f.name;
                    d["effect"] = out.size() >= builtin; // added by an effect of this solver's set
                    d["shape"] = shapes[static_cast<int>(f.shape)];
                    d["stored"] = f.stored;
                    d["checkpointed"] = f.checkpointed;
                    d["exchanged"] = f.exchanged;
                    d["unit"] = f.unit;
                    d["doc"] = f.doc;
                    d["initial"] = f.initial;
                    out.append(d);
                }
                return out;
            },
            "Every field this solver holds (fields.hpp): dicts of name, shape (vector, scalar, id, kind), stored, "
            "checkpointed, exchanged, unit, doc, initial (what a new particle starts at) and effect (added by an "
            "effect); the built-in ones, then its effects'.")
        .def_property_readonly("next_id", &Solver::next_id)
        .def("set_profiling", &Solver::set_profiling)
        .def(
            "set_field",
            [](Solver& s, const std::string& name, py::array values) {
                const auto n = static_cast<py::ssize_t>(s.size());
                bool vector = false;
                for (const FieldInfo& f : s.fields())
                    vector = vector || (name == f.name && f.shape == FieldShape::Vector);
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
        .def("clear_particles", [](Solver& s) { s.domain().clear_particles(); }, "Removes every particle (ids keep counting).")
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
                s.domain().add_particles_with_ids(n, pos.data(), vel.data(), rho.data(), kind.data(), ids.data());
            },
            py::arg("pos"), py::arg("vel"), py::arg("rho"), py::arg("kind"), py::arg("ids"),
            "Appends particles with the given ids (a driver of domains; ids unique over all domains).")
        .def(
            "mobile_field",
            [](Solver& s, const std::string& name, int dim) {
                return field_array(s, name, static_cast<py::ssize_t>(s.domain().mobile_count()), dim,
                                   [&](void* out) { s.domain().copy_mobile_field(name, out); });
            },
            py::arg("name"), py::arg("dim"),
            "pos, vel, rho, id or kind of the fluid and halo particles only, in store order.")
        .def_property_readonly("packed_fields", [](Solver& s) { return s.domain().packed_fields(); },
                               "The columns of a packed row: (name, width), pos, vel, rho, then every exchanged "
                               "effect field.")
        .def_property_readonly("packed_width", [](Solver& s) { return s.domain().packed_width(); },
                               "Doubles per packed mobile row: pos, vel, rho (and alpha with the vorticity viscosity).")
        .def(
            "pack_mobile",
            [](Solver& s, std::optional<py::array_t<Index, py::array::c_style | py::array::forcecast>> at) {
                const Index k = at ? static_cast<Index>(at->size()) : s.domain().mobile_count();
                py::array_t<double> out({static_cast<py::ssize_t>(k), static_cast<py::ssize_t>(s.domain().packed_width())});
                const Index* rows = at ? at->data() : nullptr;
                double* data = out.mutable_data();
                {
                    py::gil_scoped_release release;
                    s.domain().pack_mobile(k, rows, data);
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
                            values.shape(1) == static_cast<py::ssize_t>(s.domain().packed_width()),
                        "unpack_mobile: values need one row of " + std::to_string(s.domain().packed_width()) +
                            " doubles (pos, vel, rho, alpha as pack_mobile gives them) per entry of at (" +
                            std::to_string(k) + ")");
                py::gil_scoped_release release;
                s.domain().unpack_mobile(k, at.data(), values.data());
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
                    rows = s.domain().take_migrants(b);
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
                    rows = s.domain().halo_rows(b);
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
                    plan = s.domain().halo_plan(b);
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
                    rows = s.domain().sample_fluid(stride);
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
                            rows.shape(1) == static_cast<py::ssize_t>(s.domain().packed_width()),
                        "add_mobile: one packed row of " + std::to_string(s.domain().packed_width()) + " doubles per id (" +
                            std::to_string(k) + ")");
                require(kind == 0 || kind == 2, "add_mobile: kind 0 (fluid) or 2 (halo)");
                py::gil_scoped_release release;
                s.domain().add_mobile(k, rows.data(), ids.data(), static_cast<Kind>(kind));
            },
            py::arg("rows"), py::arg("ids"), py::arg("kind"),
            "Appends packed rows (as pack_mobile gives them) with their ids as fluid (kind 0) or halos (kind 2).")
        .def("begin_step", [](Solver& s) { return s.domain().begin_step(); }, py::call_guard<py::gil_scoped_release>(),
             "A step in pieces (docs/decomposition.md): bin and keep the stage-start state; false if a position "
             "is not finite.")
        .def("derivative_pass", [](Solver& s) { s.domain().pass(); }, py::call_guard<py::gil_scoped_release>(),
             "One derivative pass on the current state.")
        .def("local_dt", [](Solver& s) { return s.domain().local_dt(); }, py::call_guard<py::gil_scoped_release>(),
             "This domain's time step after the first pass (0 when it diverged: see divergence()).")
        .def_property_readonly(
            "local_dt_criterion", [](Solver& s) { return std::string(dt_criterion_name(s.domain().local_dt_criterion())); },
            "What set the last local_dt(): acoustic, force, fixed or maximum.")
        .def(
            "record_dt",
            [](Solver& s, double dt, const std::string& criterion) {
                for (int c = 0; c < dt_criterion_count; ++c)
                    if (criterion == dt_criterion_name(c))
                        return s.domain().record_dt(dt, c);
                throw InputError("record_dt: criterion '" + criterion + "' is not acoustic, force, fixed or maximum");
            },
            py::arg("dt"), py::arg("criterion"),
            "Adds the step's dt (over domains: the smallest of all) and what set it to the history dt_stats() gives.")
        .def("update_stage", [](Solver& s, int stage, double dt) { s.domain().update_stage(stage, dt); }, py::arg("stage"), py::arg("dt"),
             py::call_guard<py::gil_scoped_release>(), "Runge-Kutta stage 0, 1 or 2 with the step dt.")
        .def("advance_clock", [](Solver& s, double dt) { s.domain().advance_clock(dt); }, py::arg("dt"),
             "The clock and the step count advance by dt and 1 (end_step without the density filter).")
        .def(
            "density_filter_moments",
            [](Solver& s) {
                FilterMoments m;
                {
                    py::gil_scoped_release release;
                    m = s.domain().density_filter_moments();
                }
                return std::vector<double>{m.count, m.sum, m.sum2};
            },
            "The density filter's (count, sum, sum of squares) over this domain's filtered fluid (zeros when off).")
        .def(
            "apply_density_filter",
            [](Solver& s, const std::vector<double>& m) {
                require(m.size() == 3, "apply_density_filter takes (count, sum, sum of squares)");
                py::gil_scoped_release release;
                s.domain().apply_density_filter(FilterMoments{m[0], m[1], m[2]});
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
        .def("set_level_outlets", &Solver::set_level_outlets, py::arg("rows"),
             "Outlets held at a level, replacing the previous ones: per outlet [point..., normal..., zone length, "
             "slab, bed, width (3D; 0 in 2D), gain, t0, level0, t1, level1, ...] (m, s)")
        .def("level_outlet_state", &Solver::level_outlet_state,
             "Per level outlet at the last step: [measured level (m), imposed level (m), gate velocity (m/s)]")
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
                 out["energy_removed_J"] = c.energy_removed;
                 out["energy_fed_J"] = c.energy_fed;
                 out["dt_min"] = c.dt.min;
                 out["dt_max"] = c.dt.max;
                 out["dt_sum"] = c.dt.sum;
                 out["dt_count"] = c.dt.count;
                 out["dt_last"] = c.dt.last;
                 out["dt_last_criterion"] = c.dt.last_criterion;
                 out["dt_limited_by"] = std::vector<std::int64_t>(c.dt.limited_by, c.dt.limited_by + dt_criterion_count);
                 return out;
             },
             "Time, step and pass counts, id counter, lost and out counts, the energy budget's removed and fed energies (J) and dt history: what a restart restores.")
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
                // checkpoints from before the open energy budget
                c.energy_removed = d.contains("energy_removed_J") ? d["energy_removed_J"].cast<double>() : 0.0;
                c.energy_fed = d.contains("energy_fed_J") ? d["energy_fed_J"].cast<double>() : 0.0;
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
                return field_array(s, name, static_cast<py::ssize_t>(s.size()), dim,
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
                 out["shifting"] = p.shifting;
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
        [](const py::object& config, Index capacity, Index walls) {
            py::list out;
            for (const MemoryItem& item : memory_plan(config_from(config), capacity, walls))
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
        "The buffers the solver of `config` (a SolverConfig, or a dict of its fields) holds for `capacity` "
        "particles (`walls` of them wall particles), as it allocates them: a list of dicts (part, what, bytes). "
        "Nothing is allocated.");
    m.def(
        "make_solver", [](const py::object& config) { return make_solver(config_from(config)); }, py::arg("config"),
        "Makes a solver from a SolverConfig (or a dict of its fields).");

    py::class_<DtChoice>(m, "DtChoice", "A step's dt and the criterion that set it.")
        .def(py::init([](double dt, const std::string& criterion) {
                 for (int c = 0; c < dt_criterion_count; ++c)
                     if (criterion == dt_criterion_name(c))
                         return DtChoice{dt, c};
                 throw InputError("DtChoice: criterion '" + criterion + "' is not acoustic, force, fixed or maximum");
             }),
             py::arg("dt"), py::arg("criterion"))
        .def_readwrite("dt", &DtChoice::dt)
        .def_property_readonly("criterion",
                               [](const DtChoice& d) { return std::string(dt_criterion_name(d.criterion)); })
        .def("__repr__", [](const DtChoice& d) {
            return "DtChoice(dt=" + std::to_string(d.dt) + ", criterion='" + dt_criterion_name(d.criterion) + "')";
        });
    py::class_<FilterMoments>(m, "FilterMoments", "The density filter's count, sum and sum of squares.")
        .def(py::init([](double count, double sum, double sum2) { return FilterMoments{count, sum, sum2}; }),
             py::arg("count"), py::arg("sum"), py::arg("sum2"))
        .def_readwrite("count", &FilterMoments::count)
        .def_readwrite("sum", &FilterMoments::sum)
        .def_readwrite("sum2", &FilterMoments::sum2);

    /// Python subclasses override what their driver does between the pieces of a step.
    class PyStepHooks : public StepHooks
    {
      public:
        bool after_binning(bool begun) override { PYBIND11_OVERRIDE(bool, StepHooks, after_binning, begun); }
        void before_pass(int stage) override { PYBIND11_OVERRIDE(void, StepHooks, before_pass, stage); }
        DtChoice combine_dt(const DtChoice& local) override
        {
            PYBIND11_OVERRIDE(DtChoice, StepHooks, combine_dt, local);
        }
        FilterMoments combine_filter(const FilterMoments& local) override
        {
            PYBIND11_OVERRIDE(FilterMoments, StepHooks, combine_filter, local);
        }
    };
    py::class_<StepHooks, PyStepHooks>(m, "StepHooks",
                                       "What a driver of several domains does between the pieces of a step "
                                       "(step_solvers): after_binning(begun) -> bool, before_pass(stage), "
                                       "combine_dt(DtChoice) -> DtChoice, combine_filter(FilterMoments) -> "
                                       "FilterMoments. The defaults are one solver's: nothing to do.")
        .def(py::init<>())
        .def("after_binning", &StepHooks::after_binning, py::arg("begun"))
        .def("before_pass", &StepHooks::before_pass, py::arg("stage"))
        .def("combine_dt", &StepHooks::combine_dt, py::arg("local"))
        .def("combine_filter", &StepHooks::combine_filter, py::arg("local"));
    m.def(
        "step_solvers",
        [](const std::vector<Solver*>& solvers, StepHooks& hooks) {
            DtChoice dt;
            bool ok;
            {
                py::gil_scoped_release release; // the hooks take it back when they call Python
                ok = step_solvers(solvers, hooks, dt);
            }
            return py::make_tuple(ok, dt.dt, std::string(dt_criterion_name(dt.criterion)));
        },
        py::arg("solvers"), py::arg("hooks"),
        "One step of every solver in lockstep, the third-order Runge-Kutta order written once in C++ "
        "(solver.hpp, step_solvers); returns (finished, dt, criterion).");

    bind_choice_enum<Kernel>(m, "Kernel", "Smoothing kernels (effects.json).");
    bind_choice_enum<Viscosity>(m, "Viscosity", "Viscosity models (effects.json).");
    bind_choice_enum<Wall>(m, "Wall", "Wall models (effects.json).");
    bind_choice_enum<Diffusion>(m, "Diffusion", "Density diffusion (effects.json).");
    py::enum_<DensityFilter>(m, "DensityFilter", "The statistical density filter after each step.")
        .value("none", DensityFilter::none)
        .value("global", DensityFilter::global)
        .value("hydrostatic", DensityFilter::hydrostatic);
    py::enum_<Shifting>(m, "Shifting", "The particle shifting after each step.")
        .value("none", Shifting::none)
        .value("fickian", Shifting::fickian);
    py::enum_<BackendId>(m, "Backend", "Where a solver runs.")
        .value("omp", BackendId::omp)
        .value("cuda", BackendId::cuda);
    m.def(
        "effect_vocabulary",
        [] {
            py::list axes;
            for (const EffectAxis& a : effect_vocabulary())
            {
                py::dict d;
                d["axis"] = a.axis;
                d["doc"] = a.doc;
                d["default"] = a.choices[static_cast<std::size_t>(a.default_choice)].name;
                py::list choices;
                for (const EffectChoice& c : a.choices)
                {
                    py::dict e;
                    e["name"] = c.name;
                    e["doc"] = c.doc;
                    py::list parameters;
                    for (const EffectParameterInfo& p : effect_parameters())
                        if (std::string(p.axis) == a.axis && std::string(p.choice) == c.name)
                        {
                            py::dict q;
                            q["name"] = p.name;
                            q["doc"] = p.doc;
                            q["default"] = p.value;
                            q["min"] = p.min;
                            q["max"] = p.max;
                            q["positive"] = p.positive;
                            parameters.append(q);
                        }
                    e["parameters"] = parameters;
                    choices.append(e);
                }
                d["choices"] = choices;
                axes.append(d);
            }
            return axes;
        },
        "The effect axes in the order of an effect set's name (cpp/sphcore/effects.json): dicts of axis, doc, "
        "default and choices (name, doc, parameters: name, doc, default, min, max, positive).");

    py::class_<SolverConfig> config(m, "SolverConfig",
                                    "What a solver needs, in SI units; the defaults are C++'s (physics_params.hpp). "
                                    "SolverConfig(**fields), to_dict(), replace(**fields), fields().");
    config
        .def(py::init([](const py::kwargs& kwargs) {
            SolverConfig c;
            apply_settings(c, kwargs);
            return c;
        }))
        .def("to_dict", &config_to_dict, "Every field and its value.")
        .def(
            "replace",
            [](const SolverConfig& c, const py::kwargs& kwargs) {
                SolverConfig copy = c;
                apply_settings(copy, kwargs);
                return copy;
            },
            "A copy with the given fields changed.")
        .def_static(
            "fields",
            [] {
                py::list out;
                for (const ConfigField& f : config_fields())
                    out.append(py::make_tuple(f.name, f.doc));
                return out;
            },
            "(name, doc) of every field, in order.")
        .def("__getitem__", [](const SolverConfig& c, const std::string& key) { return config_field(key).get(c); })
        .def("__setitem__",
             [](SolverConfig& c, const std::string& key, const py::object& v) { config_field(key).set(c, v); })
        .def("__eq__",
             [](const SolverConfig& a, const SolverConfig& b) { return config_to_dict(a).equal(config_to_dict(b)); })
        .def("__repr__", [](const SolverConfig& c) {
            SolverConfig defaults;
            defaults.dim = c.dim; // the vectors compare at the same length
            std::string s = "SolverConfig(";
            bool first = true;
            for (const ConfigField& f : config_fields())
            {
                const py::object value = f.get(c);
                if (value.equal(f.get(defaults)))
                    continue;
                s += (first ? "" : ", ") + std::string(f.name) + "=" + py::repr(value).cast<std::string>();
                first = false;
            }
            return s + ")";
        });
    for (const ConfigField& f : config_fields())
    {
        const ConfigField* field = &f;
        config.def_property(
            f.name, [field](const SolverConfig& c) { return field->get(c); },
            [field](SolverConfig& c, const py::object& v) { field->set(c, v); }, f.doc);
    }
    // after SolverConfig, so that its signature names the Python class
    m.def("acoustic_dt", &acoustic_dt, py::arg("config"), py::arg("v_max"),
          "The acoustic time step C_a h / (c0 (1 + 0.6 alpha) + v_max) the solver takes (alpha: the largest any "
          "particle can have, alpha_max with the vorticity viscosity).");
}
} // namespace sphcore::bindings

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bind_particles.cpp
/// \brief The host particle store as a Python class, its fields as zero-copy numpy arrays.
#include "bindings.hpp"
#include "sphcore/backend_host.hpp"
#include "sphcore/particle_store.hpp"

#include <pybind11/numpy.h>

#include <string>

namespace py = pybind11;

namespace sphcore::bindings {
namespace {
/// A numpy array over buffer memory that keeps that memory alive (not the store) through a capsule.
template <class T> py::array view_of(T* data, std::shared_ptr<void> owner, std::vector<py::ssize_t> shape)
{
    auto* keep = new std::shared_ptr<void>(std::move(owner));
    py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<void>*>(p); });
    return py::array(py::dtype::of<T>(), shape, {}, data, base);
}

template <class Real, int Dim> void bind_store(py::module_& m, const char* name)
{
    using Store = ParticleStore<Host, Real, Dim>;
    using VecT = Vec<Real, Dim>;
    py::class_<Store>(m, name, "Host particle store (structure of arrays, spare capacity, stable ids).")
        .def(py::init<Index>(), py::arg("capacity") = 0)
        .def_property_readonly("size", &Store::size)
        .def_property_readonly("capacity", &Store::capacity)
        .def_property_readonly("next_id", &Store::next_id)
        .def_property_readonly("reallocations", &Store::reallocations)
        .def_property_readonly_static("dim", [](py::object) { return Dim; })
        .def("reserve", &Store::reserve, py::arg("capacity"))
        .def(
            "append",
            [](Store& s, py::array_t<Real, py::array::c_style | py::array::forcecast> pos, py::object vel,
               py::object rho, py::object kind) {
                require(pos.ndim() == 2 && pos.shape(1) == Dim,
                        "positions must have shape (n, " + std::to_string(Dim) + ")");
                const Index n = static_cast<Index>(pos.shape(0));
                py::array_t<Real, py::array::c_style | py::array::forcecast> v, r;
                py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> k;
                if (!vel.is_none())
                {
                    v = vel.cast<py::array_t<Real, py::array::c_style | py::array::forcecast>>();
                    require(v.ndim() == 2 && v.shape(0) == n && v.shape(1) == Dim,
                            "velocities must match positions' shape");
                }
                if (!rho.is_none())
                {
                    r = rho.cast<py::array_t<Real, py::array::c_style | py::array::forcecast>>();
                    require(r.ndim() == 1 && r.shape(0) == n, "densities must have shape (n,)");
                }
                std::vector<Kind> kinds(static_cast<std::size_t>(n), Kind::Fluid);
                if (!kind.is_none())
                {
                    k = kind.cast<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>();
                    require(k.ndim() == 1 && k.shape(0) == n, "kinds must have shape (n,)");
                    for (Index i = 0; i < n; ++i)
                    {
                        require(k.data()[i] <= 2, "kind must be 0 (fluid), 1 (wall) or 2 (halo)");
                        kinds[i] = static_cast<Kind>(k.data()[i]);
                    }
                }
                s.append(n, reinterpret_cast<const VecT*>(pos.data()),
                         vel.is_none() ? nullptr : reinterpret_cast<const VecT*>(v.data()),
                         rho.is_none() ? nullptr : r.data(), kinds.data(), Real(1000));
            },
            py::arg("pos"), py::arg("vel") = py::none(), py::arg("rho") = py::none(), py::arg("kind") = py::none(),
            "Appends particles; they get new consecutive ids. Grows capacity by >= 1.5x when full.")
        .def(
            "remove",
            [](Store& s, py::array_t<bool, py::array::c_style | py::array::forcecast> mask) {
                require(mask.ndim() == 1 && mask.shape(0) == s.size(), "the mask must have one entry per particle");
                std::vector<Index> flag(static_cast<std::size_t>(s.size()));
                for (Index i = 0; i < s.size(); ++i)
                    flag[i] = mask.data()[i] ? 1 : 0;
                s.remove_flagged(flag.data());
            },
            py::arg("mask"), "Removes the particles where mask is true; the others keep their order and ids.")
        .def(
            "field",
            [](Store& s, const std::string& field) -> py::array {
                const auto n = static_cast<py::ssize_t>(s.size());
                if (field == "pos")
                    return view_of(reinterpret_cast<Real*>(s.pos().data()), s.pos().owner(), {n, Dim});
                if (field == "vel")
                    return view_of(reinterpret_cast<Real*>(s.vel().data()), s.vel().owner(), {n, Dim});
                if (field == "rho")
                    return view_of(s.rho().data(), s.rho().owner(), {n});
                if (field == "id")
                    return view_of(s.id().data(), s.id().owner(), {n});
                if (field == "kind")
                    return view_of(reinterpret_cast<std::uint8_t*>(s.kind().data()), s.kind().owner(), {n});
                throw InputError("unknown field '" + field + "': use pos, vel, rho, id or kind");
            },
            py::arg("name"),
            "A numpy view (no copy) of a field. It stays valid memory after a reallocation or reorder, but then "
            "shows the old contents: take a new view after changing the store.");
}
} // namespace

void bind_particles(py::module_& m)
{
    bind_store<float, 2>(m, "ParticleStore2f");
    bind_store<double, 2>(m, "ParticleStore2d");
    bind_store<float, 3>(m, "ParticleStore3f");
    bind_store<double, 3>(m, "ParticleStore3d");
}
} // namespace sphcore::bindings

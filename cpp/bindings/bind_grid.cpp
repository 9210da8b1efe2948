// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file bind_grid.cpp
/// \brief neighbour_pairs(): the grid's neighbour search exposed for tests against brute force.
#include "bindings.hpp"
#include "sphcore/neighbour_query.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>

namespace py = pybind11;

namespace sphcore::bindings {
void bind_grid(py::module_& m)
{
    m.def(
        "neighbour_pairs",
        [](py::array_t<double, py::array::c_style | py::array::forcecast> pos, std::vector<double> lo,
           std::vector<double> hi, double radius, std::vector<bool> periodic, const std::string& backend,
           bool deterministic, bool radix, int cells_per_support,
           std::optional<py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>> ids,
           std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> moved, bool clip_rows,
           std::optional<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>> walls,
           double wall_radius) {
            require(pos.ndim() == 2 && (pos.shape(1) == 2 || pos.shape(1) == 3),
                    "positions must have shape (n, 2) or (n, 3)");
            const int dim = static_cast<int>(pos.shape(1));
            require(static_cast<int>(lo.size()) == dim && static_cast<int>(hi.size()) == dim &&
                        static_cast<int>(periodic.size()) == dim,
                    "lo, hi and periodic need one entry per dimension");
            NeighbourQueryInput in;
            in.dim = dim;
            in.pos = pos.data();
            in.n = static_cast<Index>(pos.shape(0));
            for (int d = 0; d < dim; ++d)
            {
                in.lo[d] = lo[d];
                in.hi[d] = hi[d];
                in.periodic[d] = periodic[d];
            }
            in.radius = radius;
            in.deterministic = deterministic;
            in.radix = radix;
            in.cells_per_support = cells_per_support;
            if (ids)
            {
                require(ids->ndim() == 1 && ids->shape(0) == pos.shape(0), "ids: one per position");
                in.ids = ids->data();
            }
            if (moved)
            {
                require(moved->ndim() == 2 && moved->shape(0) == pos.shape(0) && moved->shape(1) == dim,
                        "moved: one position per row of pos");
                in.moved = moved->data();
            }
            in.clip_rows = clip_rows;
            if (walls)
            {
                require(walls->ndim() == 1 && walls->shape(0) == pos.shape(0), "walls: one flag per position");
                in.walls = walls->data();
            }
            require(wall_radius >= 0, "wall_radius must be >= 0 (0: the radius)");
            in.wall_radius = wall_radius;
            NeighbourQueryResult r;
            {
                py::gil_scoped_release release;
                if (backend == "omp")
                    r = neighbour_query_host(in);
#ifdef SPHCORE_HAVE_CUDA
                else if (backend == "cuda")
                    r = neighbour_query_cuda(in);
#endif
                else
                    throw InputError("backend '" + backend + "' is not built (built: " +
#ifdef SPHCORE_HAVE_CUDA
                                     std::string("omp, cuda") +
#else
                                     std::string("omp") +
#endif
                                     ")");
            }
            py::dict d;
            d["first"] = py::array_t<std::uint64_t>(static_cast<py::ssize_t>(r.first.size()), r.first.data());
            d["second"] = py::array_t<std::uint64_t>(static_cast<py::ssize_t>(r.second.size()), r.second.data());
            d["order"] = py::array_t<std::uint64_t>(static_cast<py::ssize_t>(r.order.size()), r.order.data());
            d["cell_start"] =
                py::array_t<std::int32_t>(static_cast<py::ssize_t>(r.cell_start.size()), r.cell_start.data());
            d["inside"] = r.stats.inside;
            d["outside"] = r.stats.outside;
            d["nan"] = r.stats.nan;
            return d;
        },
        py::arg("pos"), py::arg("lo"), py::arg("hi"), py::arg("radius"), py::arg("periodic"),
        py::arg("backend") = "omp", py::arg("deterministic") = false, py::arg("radix") = false,
        py::arg("cells_per_support") = 1, py::arg("ids") = py::none(), py::arg("moved") = py::none(),
        py::arg("clip_rows") = true, py::arg("walls") = py::none(), py::arg("wall_radius") = 0.0,
        "All id pairs (i, j), i != j, closer than radius, found through the cell grid. Particle ids are the "
        "row numbers of pos, or `ids` (one per row, unique). With `moved` (positions after the binning, one per "
        "row) the pairs are searched at those positions through the grid of pos, as a step's later stages are; "
        "clip_rows=False visits the whole block of cells instead of the rows within reach. `walls` (one flag per "
        "row) makes those particles walls: binned after the fluid in a block of cells of their own and searched "
        "within wall_radius (0: radius), as the derivative pass searches walls within r0. Returns a dict with "
        "first, second, order (ids in binned order: the fluid, then the walls, each in cell order), cell_start "
        "(2 total_cells + 2 entries: the fluid's cells, the walls', the outside bin), inside, outside, nan.");
}
} // namespace sphcore::bindings

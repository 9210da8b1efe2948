// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file module.cpp
/// \brief The extension module sphcore._core. C++ InputError (std::invalid_argument) arrives in Python as
/// ValueError, other std::runtime_error as RuntimeError; sphcore/errors.py documents both.
#include "bindings.hpp"

PYBIND11_MODULE(_core, m)
{
    m.doc() = "sphcore C++ core: particle store, neighbour grid, solvers";
    sphcore::bindings::bind_build_info(m);
    sphcore::bindings::bind_particles(m);
    sphcore::bindings::bind_grid(m);
    sphcore::bindings::bind_solver(m);
    sphcore::bindings::bind_domains(m);
}

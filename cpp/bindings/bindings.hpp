// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file bindings.hpp
/// \brief One bind_* function per subsystem, all called from module.cpp. Host compiler only.

#include <pybind11/pybind11.h>

namespace sphcore::bindings {
void bind_build_info(pybind11::module_& m);
void bind_particles(pybind11::module_& m);
void bind_grid(pybind11::module_& m);
void bind_solver(pybind11::module_& m);
void bind_domains(pybind11::module_& m);
void bind_formulas(pybind11::module_& m);
} // namespace sphcore::bindings

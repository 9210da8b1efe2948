// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file effect_registry.hpp
/// \brief The compiled pair loops, one typed table per (precision, dimension): each entry names its backend and
/// effect set (one choice per axis of effects.json), carries the set's traits (what the step must hold and do
/// for it) and the pass itself. Filled by generated code (cmake/SphcoreEffectSets.cmake); make_solver looks the
/// configured set up; nothing in the step compares a string.

#include "derivative_pass.hpp"
#include "sphcore/effect_vocabulary.hpp"

#include <vector>

namespace sphcore {
template <class Real, int Dim> struct PassEntry
{
    BackendId backend;
    EffectKey key;
    EffectTraits traits;
    DerivativePassFn<Real, Dim> pass;
};

/// Every compiled entry of this precision and dimension (host entries always; CUDA entries when built).
template <class Real, int Dim> const std::vector<PassEntry<Real, Dim>>& pass_table();
template <> const std::vector<PassEntry<float, 2>>& pass_table<float, 2>();
template <> const std::vector<PassEntry<double, 2>>& pass_table<double, 2>();
template <> const std::vector<PassEntry<float, 3>>& pass_table<float, 3>();
template <> const std::vector<PassEntry<double, 3>>& pass_table<double, 3>();

/// One compiled set as build_info and the messages list it.
struct CompiledSet
{
    BackendId backend;
    int dim;
    const char* precision;
    EffectKey key;
};

/// Every compiled entry of every table.
inline std::vector<CompiledSet> compiled_sets()
{
    std::vector<CompiledSet> out;
    const auto add = [&](const auto& table, int dim, const char* precision) {
        for (const auto& e : table)
            out.push_back({e.backend, dim, precision, e.key});
    };
    add(pass_table<float, 2>(), 2, "float");
    add(pass_table<double, 2>(), 2, "double");
    add(pass_table<float, 3>(), 3, "float");
    add(pass_table<double, 3>(), 3, "double");
    return out;
}
} // namespace sphcore

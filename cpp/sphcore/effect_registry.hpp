// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file effect_registry.hpp
/// \brief The compiled pair loops, one typed table per (precision, dimension): each entry names its backend and
/// effect set (one choice per axis of effects.json), carries the set's traits (what the step must hold and do
/// for it), the pass itself and the particle shifting step with its kernel. Filled by generated code
/// (cmake/SphcoreEffectSets.cmake); make_solver looks the configured set up; nothing in the step compares a string.

#include "derivative_pass.hpp"
#include "physics/particle_shifting.hpp"
#include "sphcore/effect_vocabulary.hpp"

#include <string>
#include <vector>

namespace sphcore {
template <class Real, int Dim> struct PassEntry
{
    BackendId backend;
    EffectKey key;
    EffectTraits traits;
    DerivativePassFn<Real, Dim> pass;
    ShiftStepFn<Real, Dim> shift; ///< the particle shifting step with the set's kernel (run when a scene asks)
};

/// Every compiled entry of this precision and dimension (host entries always; CUDA entries when built).
template <class Real, int Dim> const std::vector<PassEntry<Real, Dim>>& pass_table();
template <> const std::vector<PassEntry<float, 2>>& pass_table<float, 2>();
template <> const std::vector<PassEntry<double, 2>>& pass_table<double, 2>();
template <> const std::vector<PassEntry<float, 3>>& pass_table<float, 3>();
template <> const std::vector<PassEntry<double, 3>>& pass_table<double, 3>();

/// Adds an entry to its table (an effect set built on demand and loaded from a plugin; sphcore/plugin.hpp); an
/// entry of the same backend and key already there stays. Not thread-safe: called before solvers are made.
template <class Real, int Dim> void add_pass(const PassEntry<Real, Dim>& entry);
template <> void add_pass<float, 2>(const PassEntry<float, 2>&);
template <> void add_pass<double, 2>(const PassEntry<double, 2>&);
template <> void add_pass<float, 3>(const PassEntry<float, 3>&);
template <> void add_pass<double, 3>(const PassEntry<double, 3>&);

/// The four host entries (dimension x precision) of one effect set, as a plugin hands them over.
struct PluginEntries
{
    PassEntry<float, 2> f2;
    PassEntry<double, 2> d2;
    PassEntry<float, 3> f3;
    PassEntry<double, 3> d3;
};

/// What must agree between the module and a plugin for its entries to be used as they are: the version, the
/// compiler and the sizes of what crosses (a plugin built by another build of sphcore refuses to load).
#define SPHCORE_PLUGIN_ABI_SIZES                                                                                       \
    (std::to_string(sizeof(PluginEntries)) + "." + std::to_string(sizeof(ParticleView<double, 3>)) + "." +             \
     std::to_string(sizeof(GridView<double, 3>)) + "." + std::to_string(sizeof(PhysicsParams<double, 3>)) + "." +      \
     std::to_string(sizeof(Derivatives<double, 3>)) + "." + std::to_string(sizeof(EffectTraits)))

/// The whole string both sides compare, written once: SPHCORE_VERSION and SPHCORE_CXX_COMPILER are the including
/// translation unit's (the module's build_info.cpp, a plugin's entry point), each defined by its own build.
#define SPHCORE_PLUGIN_ABI (std::string(SPHCORE_VERSION) + "|" + SPHCORE_CXX_COMPILER + "|" + SPHCORE_PLUGIN_ABI_SIZES)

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

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file config.hpp
/// \brief Macros that let one source compile for the host and for CUDA devices.

#include <cmath>
#include <cstdint>

#if defined(__CUDACC__)
#define SPHCORE_HD __host__ __device__
#define SPHCORE_INLINE __host__ __device__ __forceinline__
/// A lambda that can be passed to sphcore::parallel_for on any backend.
#define SPHCORE_LAMBDA [=] __host__ __device__
#else
#define SPHCORE_HD
#define SPHCORE_INLINE inline
#define SPHCORE_LAMBDA [=]
#endif

namespace sphcore {
// Unqualified math calls inside sphcore pick the overload of the argument's type (float stays float on the
// host too; nvcc provides the same overloads on the device).
using std::fabs;
using std::floor;
using std::log;
using std::pow;
using std::sqrt;

/// Index of a particle or a cell. 32 bits: 2^31 particles per device is far beyond one GPU's memory.
using Index = std::int32_t;
/// Stable particle identity, unique over the whole run (inflow keeps counting).
using ParticleId = std::uint64_t;

/// What a particle is. Stored as one byte per particle.
enum class Kind : std::uint8_t
{
    Fluid = 0,
    Wall = 1,
    /// A copy of another domain's fluid particle (domain decomposition, docs/decomposition.md): it enters the
    /// neighbour sums as fluid but is not integrated, counted, filtered or gauged; its owner does all that.
    Halo = 2,
};
} // namespace sphcore

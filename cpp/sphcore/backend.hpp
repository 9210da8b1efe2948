// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file backend.hpp
/// \brief Backend tag types. Algorithms take a tag as their first argument and call the backend
/// primitives (parallel_for, parallel_for_uneven, reduce, exclusive_scan, counting_sort, radix_sort_pairs, copies) by
/// argument-dependent lookup, so physics code never writes a per-backend loop or an #ifdef.
///
/// The OpenMP primitives live in backend_host.hpp; the CUDA ones in cuda/backend_cuda.cuh, which only
/// nvcc translation units include.

#include "config.hpp"

namespace sphcore {
/// Which backend: what configurations and registry entries say.
enum class BackendId : int
{
    omp = 0,
    cuda = 1,
};
inline const char* name_of(BackendId b)
{
    return b == BackendId::omp ? "omp" : "cuda";
}

/// Runs on the CPU, threads from OpenMP.
struct Host
{
    static constexpr const char* name = "omp";
    static constexpr BackendId backend = BackendId::omp;
};

/// Runs on an NVIDIA GPU through CUDA.
struct Cuda
{
    static constexpr const char* name = "cuda";
    static constexpr BackendId backend = BackendId::cuda;
};

/// Reduction operators: value type T, identity and combine, usable on host and device.
template <class T> struct SumOp
{
    SPHCORE_INLINE T operator()(const T& a, const T& b) const { return a + b; }
};
template <class T> struct MaxOp
{
    SPHCORE_INLINE T operator()(const T& a, const T& b) const { return a < b ? b : a; }
};
template <class T> struct MinOp
{
    SPHCORE_INLINE T operator()(const T& a, const T& b) const { return b < a ? b : a; }
};

/// Atomic increment that returns the old value, on host threads and on the device.
SPHCORE_INLINE Index atomic_fetch_add(Index* address, Index value)
{
#if defined(__CUDA_ARCH__)
    return atomicAdd(address, value);
#else
    return __atomic_fetch_add(address, value, __ATOMIC_RELAXED);
#endif
}
} // namespace sphcore

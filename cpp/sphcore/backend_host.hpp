// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file backend_host.hpp
/// \brief The OpenMP backend: loops, deterministic reductions, scans and a stable counting sort.
///
/// Reductions and scans work on fixed-size chunks whose partial results are combined in chunk order,
/// so their results do not depend on the number of threads: CPU runs are bitwise reproducible.

#include "backend.hpp"
#include "buffer.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif
#include <parallel/algorithm>

namespace sphcore {
namespace detail {
/// Chunk length of deterministic reductions and scans; independent of the thread count on purpose.
constexpr Index host_chunk = 4096;

inline int host_threads()
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/// The threads counting_sort() histograms with: one per 1024 keys up to the threads there are, and where at least
/// one histogram of nkeys fits in the caller's scratch, no more than fit there (no allocation; the serial scan over
/// bins x threads shrinks too). The order found is the same for any count (the sort is stable).
inline int sort_threads(Index n, Index nkeys, std::size_t scratch_bytes)
{
    int threads = std::max(1, std::min(host_threads(), static_cast<int>((n + 1023) / 1024)));
    const std::size_t one = sizeof(Index) * static_cast<std::size_t>(nkeys);
    if (one > 0 && scratch_bytes >= one)
        threads = std::min<int>(threads, static_cast<int>(std::min<std::size_t>(scratch_bytes / one, 1 << 20)));
    return threads;
}
} // namespace detail

/// Calls f(i) for i in [0, n).
template <class F> void parallel_for(Host, Index n, const F& f)
{
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i)
        f(i);
}

/// Calls f(i) for i in [0, n) where f's cost varies along i, as in the pair loop (a wall returns at once, a fluid
/// particle sums its neighbours; in cell order the fluid is not spread evenly over the index range): chunks of
/// 256 go to the threads as they come free. Each f(i) is computed alone, so the results are parallel_for's.
template <class F> void parallel_for_uneven(Host, Index n, const F& f)
{
#pragma omp parallel for schedule(dynamic, 256)
    for (Index i = 0; i < n; ++i)
        f(i);
}

/// Combines f(i) for i in [0, n) with op, starting from identity. Deterministic for any thread count.
template <class T, class Op, class F> T reduce(Host, Index n, T identity, Op op, const F& f)
{
    const Index chunks = (n + detail::host_chunk - 1) / detail::host_chunk;
    std::vector<T> partial(static_cast<size_t>(chunks), identity);
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c)
    {
        T acc = identity;
        const Index end = std::min(n, (c + 1) * detail::host_chunk);
        for (Index i = c * detail::host_chunk; i < end; ++i)
            acc = op(acc, f(i));
        partial[c] = acc;
    }
    T result = identity;
    for (const T& p : partial)
        result = op(result, p);
    return result;
}

/// out[i] = sum of in[0..i); returns the total. in and out may be the same array.
inline Index exclusive_scan(Host, const Index* in, Index* out, Index n)
{
    const Index chunks = (n + detail::host_chunk - 1) / detail::host_chunk;
    std::vector<Index> chunk_sum(static_cast<size_t>(chunks) + 1, 0);
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c)
    {
        Index s = 0;
        const Index end = std::min(n, (c + 1) * detail::host_chunk);
        for (Index i = c * detail::host_chunk; i < end; ++i)
            s += in[i];
        chunk_sum[c + 1] = s;
    }
    for (Index c = 0; c < chunks; ++c)
        chunk_sum[c + 1] += chunk_sum[c];
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c)
    {
        Index s = chunk_sum[c];
        const Index end = std::min(n, (c + 1) * detail::host_chunk);
        for (Index i = c * detail::host_chunk; i < end; ++i)
        {
            const Index v = in[i];
            out[i] = s;
            s += v;
        }
    }
    return chunk_sum[chunks];
}

/// Stable counting sort of the indices 0..n-1 by key (keys in [0, nkeys)).
/// Writes perm (sorted position -> original index) and bin_start (nkeys + 1 entries).
/// Per-thread histograms over contiguous chunks keep the order within a bin equal to the input order,
/// whatever the thread count. `rank` is scratch of n entries (unused here, used by the CUDA backend).
inline void counting_sort(Host, const Index* key, Index n, Index nkeys, Index* bin_start, Index* /*rank*/, Index* perm,
                          void* scratch = nullptr, std::size_t scratch_bytes = 0)
{
    const int threads = detail::sort_threads(n, nkeys, scratch_bytes);
    const size_t stride = static_cast<size_t>(nkeys);
    const size_t count = stride * static_cast<size_t>(threads);
    // the histograms in the caller's scratch when they fit (the store's free stage-start velocities), else their own
    Buffer<Index, Host> hist_buffer(count * sizeof(Index) <= scratch_bytes ? 0 : count); // zeroed; counted as scratch
    Index* const hist_data = hist_buffer.size() ? hist_buffer.data() : static_cast<Index*>(scratch);
    if (!hist_buffer.size())
        std::fill(hist_data, hist_data + count, Index(0));
    auto chunk_begin = [&](int t) { return static_cast<Index>((static_cast<long long>(n) * t) / threads); };
#pragma omp parallel for schedule(static, 1) num_threads(threads)
    for (int t = 0; t < threads; ++t)
    {
        Index* h = hist_data + stride * t;
        for (Index i = chunk_begin(t); i < chunk_begin(t + 1); ++i)
            ++h[key[i]];
    }
    // Offsets ordered by (bin, thread): bins first, then threads in chunk order, which keeps stability.
    Index running = 0;
    for (Index k = 0; k < nkeys; ++k)
    {
        bin_start[k] = running;
        for (int t = 0; t < threads; ++t)
        {
            Index& h = hist_data[stride * t + k];
            const Index count = h;
            h = running;
            running += count;
        }
    }
    bin_start[nkeys] = running;
#pragma omp parallel for schedule(static, 1) num_threads(threads)
    for (int t = 0; t < threads; ++t)
    {
        Index* h = hist_data + stride * t;
        for (Index i = chunk_begin(t); i < chunk_begin(t + 1); ++i)
            perm[h[key[i]]++] = i;
    }
}

/// Sorts (key, value) pairs by key, stably, in parallel (GNU parallel mode over OpenMP).
inline void radix_sort_pairs(Host, Index* key, Index* value, Index n, int /*key_bits*/)
{
    std::vector<std::pair<Index, Index>> pairs(static_cast<size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i)
        pairs[i] = {key[i], value[i]};
    __gnu_parallel::stable_sort(pairs.begin(), pairs.end(),
                                [](const auto& a, const auto& b) { return a.first < b.first; });
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i)
    {
        key[i] = pairs[i].first;
        value[i] = pairs[i].second;
    }
}

/// Waits for outstanding work (nothing to wait for on the host).
inline void synchronize(Host) {}

/// Scratch bytes counting_sort() allocates for n keys in [0, nkeys), given `scratch_bytes` of the caller's: one
/// histogram per thread that works, none when they fit in the caller's.
inline std::size_t sort_scratch_bytes(Host, std::size_t n, Index nkeys, std::size_t scratch_bytes = 0)
{
    const auto threads = static_cast<std::size_t>(detail::sort_threads(static_cast<Index>(n), nkeys, scratch_bytes));
    const std::size_t bytes = sizeof(Index) * static_cast<std::size_t>(nkeys) * threads;
    return bytes <= scratch_bytes ? 0 : bytes;
}
/// Scratch bytes reduce() keeps between calls (none on the host: its chunk partials are a few kB per call).
inline std::size_t reduce_scratch_bytes(Host, std::size_t)
{
    return 0;
}

/// Profile ranges (NVTX on CUDA) cost nothing on the host. The empty destructor makes a range held in a local
/// variable count as used, as the CUDA backend's ProfileRange is (no unused-variable warning).
struct NoProfileRange
{
    ~NoProfileRange() {}
};
inline NoProfileRange profile_range(Host, const char*)
{
    return {};
}

/// The host is one device: nothing to select.
inline void activate_device(Host, int) {}
inline int active_device(Host)
{
    return 0;
}
} // namespace sphcore

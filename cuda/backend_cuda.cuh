// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file backend_cuda.cuh
/// \brief The CUDA backend: the same primitives as backend_host.hpp, for the Cuda tag.
/// Included only by .cu translation units. Everything runs on the default stream.
///
/// Reductions use a fixed grid and cub::BlockReduce, so their results are deterministic for a given n.

#include "cuda_check.cuh"
#include "sphcore/backend.hpp"
#include "sphcore/buffer.hpp"

#include <cub/block/block_reduce.cuh>
#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_scan.cuh>
#include <nvtx3/nvToolsExt.h>

#include <cxxabi.h>
#include <cstdlib>
#include <map>
#include <string>
#include <typeinfo>
#include <mutex>
#include <utility>

namespace sphcore {
/// An NVTX range (Nsight Systems shows it on the timeline) for as long as it lives: a profile reads by phase
/// (the step's pieces open one each) and by kernel (every launch is named after its functor).
class ProfileRange
{
  public:
    explicit ProfileRange(const char* name) { nvtxRangePushA(name); }
    ~ProfileRange() { nvtxRangePop(); }
    ProfileRange(const ProfileRange&) = delete;
    ProfileRange& operator=(const ProfileRange&) = delete;
};
inline ProfileRange profile_range(Cuda, const char* name)
{
    return ProfileRange(name);
}

namespace detail {
/// The readable name of a loop body's type (e.g. "sphcore::StageUpdate<float, 3>"), found once per type.
template <class F> const char* kernel_label()
{
    static const std::string label = [] {
        int status = 0;
        char* name = abi::__cxa_demangle(typeid(F).name(), nullptr, nullptr, &status);
        std::string out = status == 0 && name != nullptr ? name : typeid(F).name();
        std::free(name);
        return out;
    }();
    return label.c_str();
}

constexpr int cuda_block = 256;
constexpr int cuda_reduce_blocks = 1024;

template <class F> __global__ void for_each_kernel(Index n, F f)
{
    const Index i = static_cast<Index>(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n)
        f(i);
}

template <class T, class Op, class F> __global__ void reduce_kernel(Index n, T identity, Op op, F f, T* partial)
{
    using BlockReduce = cub::BlockReduce<T, cuda_block>;
    __shared__ typename BlockReduce::TempStorage temp;
    T acc = identity;
    for (Index i = static_cast<Index>(blockIdx.x) * cuda_block + threadIdx.x; i < n;
         i += static_cast<Index>(gridDim.x) * cuda_block)
        acc = op(acc, f(i));
    const T block_total = BlockReduce(temp).Reduce(acc, op);
    if (threadIdx.x == 0)
        partial[blockIdx.x] = block_total;
}

template <class T, class Op> __global__ void reduce_partials_kernel(Index n, T identity, Op op, T* partial)
{
    using BlockReduce = cub::BlockReduce<T, cuda_block>;
    __shared__ typename BlockReduce::TempStorage temp;
    T acc = identity;
    for (Index i = threadIdx.x; i < n; i += cuda_block)
        acc = op(acc, partial[i]);
    const T total = BlockReduce(temp).Reduce(acc, op);
    if (threadIdx.x == 0)
        partial[0] = total;
}

/// What a per-device scratch buffer is for.
enum class Scratch : int
{
    Cub = 0,    ///< temporary storage of CUB's device-wide scans and sorts
    Reduce = 1, ///< the per-block partial results of reduce()
};

/// The GPU this thread launches on now.
inline int current_device()
{
    int device = 0;
    SPHCORE_CUDA_CHECK(cudaGetDevice(&device));
    return device;
}

/// Scratch memory of the current device, at least `bytes`, grown on demand and kept between calls: one buffer
/// per device and use, so solvers on different GPUs of one process never share memory (a launch on one device
/// may not read another's). Charged to the memory counter of whoever grows it.
inline Buffer<unsigned char, Cuda>& device_scratch(Scratch use, std::size_t bytes)
{
    static std::mutex lock;
    static std::map<std::pair<int, int>, Buffer<unsigned char, Cuda>> scratch;
    const std::lock_guard<std::mutex> guard(lock);
    Buffer<unsigned char, Cuda>& b = scratch[{current_device(), static_cast<int>(use)}];
    if (b.size() < bytes)
        b.resize(bytes + bytes / 2);
    return b;
}

inline Buffer<unsigned char, Cuda>& cub_scratch(std::size_t bytes)
{
    return device_scratch(Scratch::Cub, bytes);
}

__global__ inline void rank_in_bin_kernel(const Index* key, Index n, Index* count, Index* rank)
{
    const Index i = static_cast<Index>(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n)
        rank[i] = atomicAdd(&count[key[i]], 1);
}

__global__ inline void scatter_by_rank_kernel(const Index* key, const Index* rank, Index n, const Index* bin_start,
                                              Index* perm)
{
    const Index i = static_cast<Index>(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n)
        perm[bin_start[key[i]] + rank[i]] = i;
}

inline unsigned blocks_for(Index n)
{
    return static_cast<unsigned>((n + cuda_block - 1) / cuda_block);
}
} // namespace detail

template <class F> void parallel_for(Cuda, Index n, const F& f)
{
    if (n <= 0)
        return;
    const ProfileRange range(detail::kernel_label<F>());
    detail::for_each_kernel<<<detail::blocks_for(n), detail::cuda_block>>>(n, f);
    SPHCORE_CUDA_CHECK_LAUNCH("parallel_for");
}

/// The GPU's blocks already go to the multiprocessors as they come free.
template <class F> void parallel_for_uneven(Cuda, Index n, const F& f)
{
    parallel_for(Cuda{}, n, f);
}

template <class T, class Op, class F> T reduce(Cuda, Index n, T identity, Op op, const F& f)
{
    if (n <= 0)
        return identity;
    const ProfileRange range(detail::kernel_label<F>());
    const int blocks = static_cast<int>(
        std::min<Index>(detail::cuda_reduce_blocks, (n + detail::cuda_block - 1) / detail::cuda_block));
    // the partials live in this device's kept scratch (cudaMalloc aligns it for any T): no allocation per call
    T* partial =
        reinterpret_cast<T*>(detail::device_scratch(detail::Scratch::Reduce,
                                                    sizeof(T) * static_cast<std::size_t>(detail::cuda_reduce_blocks))
                                 .data());
    detail::reduce_kernel<<<blocks, detail::cuda_block>>>(n, identity, op, f, partial);
    SPHCORE_CUDA_CHECK_LAUNCH("reduce");
    detail::reduce_partials_kernel<<<1, detail::cuda_block>>>(blocks, identity, op, partial);
    SPHCORE_CUDA_CHECK_LAUNCH("reduce partials");
    T result;
    SPHCORE_CUDA_CHECK(cudaMemcpy(&result, partial, sizeof(T), cudaMemcpyDeviceToHost));
    return result;
}

inline Index exclusive_scan(Cuda, const Index* in, Index* out, Index n)
{
    if (n <= 0)
        return 0;
    Index last_in = 0;
    SPHCORE_CUDA_CHECK(cudaMemcpy(&last_in, in + (n - 1), sizeof(Index), cudaMemcpyDeviceToHost));
    std::size_t bytes = 0;
    SPHCORE_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(nullptr, bytes, in, out, n));
    auto& scratch = detail::cub_scratch(bytes);
    SPHCORE_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(scratch.data(), bytes, in, out, n));
    Index last_out = 0;
    SPHCORE_CUDA_CHECK(cudaMemcpy(&last_out, out + (n - 1), sizeof(Index), cudaMemcpyDeviceToHost));
    return last_out + last_in;
}

/// Counting sort with atomics: count per bin (the atomic's old value is the rank in the bin),
/// exclusive scan, scatter. The order within a bin is not deterministic; see deterministic mode.
inline void counting_sort(Cuda, const Index* key, Index n, Index nkeys, Index* bin_start, Index* rank, Index* perm,
                          void* /*scratch*/ = nullptr, std::size_t /*scratch_bytes*/ = 0)
{
    SPHCORE_CUDA_CHECK(cudaMemset(bin_start, 0, sizeof(Index) * (static_cast<std::size_t>(nkeys) + 1)));
    if (n > 0)
    {
        detail::rank_in_bin_kernel<<<detail::blocks_for(n), detail::cuda_block>>>(key, n, bin_start, rank);
        SPHCORE_CUDA_CHECK_LAUNCH("counting_sort count");
    }
    // Scan nkeys + 1 entries in place: the last one (zero) becomes the total.
    std::size_t bytes = 0;
    SPHCORE_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(nullptr, bytes, bin_start, bin_start, nkeys + 1));
    auto& scratch = detail::cub_scratch(bytes);
    SPHCORE_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(scratch.data(), bytes, bin_start, bin_start, nkeys + 1));
    if (n > 0)
    {
        detail::scatter_by_rank_kernel<<<detail::blocks_for(n), detail::cuda_block>>>(key, rank, n, bin_start, perm);
        SPHCORE_CUDA_CHECK_LAUNCH("counting_sort scatter");
    }
}

/// Sorts (key, value) pairs by key with CUB's radix sort, in place through a double buffer.
inline void radix_sort_pairs(Cuda, Index* key, Index* value, Index n, int key_bits)
{
    if (n <= 0)
        return;
    Buffer<Index, Cuda> key_alt(static_cast<std::size_t>(n)), value_alt(static_cast<std::size_t>(n));
    cub::DoubleBuffer<Index> keys(key, key_alt.data()), values(value, value_alt.data());
    std::size_t bytes = 0;
    SPHCORE_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, bytes, keys, values, n, 0, key_bits));
    auto& scratch = detail::cub_scratch(bytes);
    SPHCORE_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(scratch.data(), bytes, keys, values, n, 0, key_bits));
    if (keys.Current() != key)
    {
        SPHCORE_CUDA_CHECK(cudaMemcpy(key, keys.Current(), sizeof(Index) * n, cudaMemcpyDeviceToDevice));
        SPHCORE_CUDA_CHECK(cudaMemcpy(value, values.Current(), sizeof(Index) * n, cudaMemcpyDeviceToDevice));
    }
}

inline void synchronize(Cuda)
{
    SPHCORE_CUDA_CHECK(cudaDeviceSynchronize());
}

/// Scratch bytes counting_sort() keeps for nkeys bins (CUB's scan storage, grown by half as device_scratch does).
inline std::size_t sort_scratch_bytes(Cuda, std::size_t, Index nkeys, std::size_t /*scratch_bytes*/ = 0)
{
    std::size_t bytes = 0;
    SPHCORE_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(nullptr, bytes, static_cast<Index*>(nullptr),
                                                     static_cast<Index*>(nullptr), nkeys + 1));
    return bytes + bytes / 2;
}
/// Scratch bytes reduce() keeps for partial results of `value_bytes` each.
inline std::size_t reduce_scratch_bytes(Cuda, std::size_t value_bytes)
{
    const std::size_t bytes = value_bytes * static_cast<std::size_t>(detail::cuda_reduce_blocks);
    return bytes + bytes / 2;
}

/// Makes `device` the GPU of this thread's next launches and allocations (a solver calls it on every entry,
/// so several solvers on several GPUs of one process each launch on their own).
inline void activate_device(Cuda, int device)
{
    if (device >= 0 && detail::current_device() != device)
        SPHCORE_CUDA_CHECK(cudaSetDevice(device));
}
/// The GPU this thread launches on now.
inline int active_device(Cuda)
{
    return detail::current_device();
}
} // namespace sphcore

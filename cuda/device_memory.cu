// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file device_memory.cu
/// \brief Definitions of the plain device-memory functions declared in sphcore/device_memory.hpp.

#include "cuda_check.cuh"
#include "sphcore/device_memory.hpp"

namespace sphcore::cuda {
void* allocate(std::size_t bytes)
{
    void* p = nullptr;
    const cudaError_t status = cudaMalloc(&p, bytes);
    if (status != cudaSuccess)
    {
        std::size_t free_bytes = 0, total = 0;
        cudaGetLastError();
        cudaMemGetInfo(&free_bytes, &total);
        throw RuntimeError("cannot allocate " + std::to_string(bytes >> 20) + " MiB on the GPU (" +
                           std::to_string(free_bytes >> 20) + " MiB free of " + std::to_string(total >> 20) +
                           "): use fewer particles (a larger dx) or a GPU with more memory");
    }
    return p;
}
void release(void* pointer) noexcept
{
    if (pointer)
        cudaFree(pointer);
}
void copy_to_device(void* dst, const void* src, std::size_t bytes)
{
    SPHCORE_CUDA_CHECK(cudaMemcpy(dst, src, bytes, cudaMemcpyHostToDevice));
}
void copy_to_host(void* dst, const void* src, std::size_t bytes)
{
    SPHCORE_CUDA_CHECK(cudaMemcpy(dst, src, bytes, cudaMemcpyDeviceToHost));
}
void copy_on_device(void* dst, const void* src, std::size_t bytes)
{
    SPHCORE_CUDA_CHECK(cudaMemcpy(dst, src, bytes, cudaMemcpyDeviceToDevice));
}
void fill_zero(void* dst, std::size_t bytes)
{
    SPHCORE_CUDA_CHECK(cudaMemset(dst, 0, bytes));
}
void synchronize()
{
    SPHCORE_CUDA_CHECK(cudaDeviceSynchronize());
}
void memory_info(std::size_t& free_bytes, std::size_t& total_bytes)
{
    SPHCORE_CUDA_CHECK(cudaMemGetInfo(&free_bytes, &total_bytes));
}
std::vector<std::string> visible_devices()
{
    std::vector<std::string> names;
    int count = 0;
    if (cudaGetDeviceCount(&count) != cudaSuccess)
    {
        cudaGetLastError();
        return names;
    }
    for (int d = 0; d < count; ++d)
    {
        cudaDeviceProp prop{};
        if (cudaGetDeviceProperties(&prop, d) == cudaSuccess)
            names.push_back(std::string(prop.name) + " (sm_" + std::to_string(prop.major) + std::to_string(prop.minor) +
                            ", " + std::to_string(prop.totalGlobalMem >> 20) + " MiB)");
    }
    return names;
}
void select_device(int device)
{
    int count = 0;
    if (cudaGetDeviceCount(&count) != cudaSuccess)
        cudaGetLastError();
    if (device < 0 || device >= count)
        throw InputError("GPU " + std::to_string(device) + " does not exist (" + std::to_string(count) +
                         " visible): give a device between 0 and " + std::to_string(count - 1) +
                         ", or check CUDA_VISIBLE_DEVICES");
    SPHCORE_CUDA_CHECK(cudaSetDevice(device));
}
std::string runtime_version()
{
    return std::to_string(CUDART_VERSION / 1000) + "." + std::to_string((CUDART_VERSION % 1000) / 10);
}
} // namespace sphcore::cuda

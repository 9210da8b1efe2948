// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file device_memory.hpp
/// \brief Plain functions over CUDA memory, defined in cuda/device_memory.cu. Host-compiled code
/// (the solver classes, the bindings) uses them through Buffer<T, Cuda> without including CUDA headers.

#include <cstddef>
#include <string>
#include <vector>

namespace sphcore::cuda {
void* allocate(std::size_t bytes);
void release(void* pointer) noexcept;
void copy_to_device(void* device_dst, const void* host_src, std::size_t bytes);
void copy_to_host(void* host_dst, const void* device_src, std::size_t bytes);
void copy_on_device(void* device_dst, const void* device_src, std::size_t bytes);
void fill_zero(void* device_dst, std::size_t bytes);
void synchronize();
/// Free and total bytes of device memory (cudaMemGetInfo).
void memory_info(std::size_t& free_bytes, std::size_t& total_bytes);
/// Names of the visible GPUs; empty (never an exception) when there is no driver or no device.
std::vector<std::string> visible_devices();
/// Makes GPU `device` this thread's current one (one GPU per MPI rank); a clear error when it does not exist.
void select_device(int device);
/// Version of the CUDA runtime the library was built with, e.g. "13.0".
std::string runtime_version();
} // namespace sphcore::cuda

// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file cuda_check.cuh
/// \brief Every CUDA call and launch is checked; a failure throws sphcore::RuntimeError naming the call.

#include "sphcore/error.hpp"

#include <cuda_runtime.h>

#include <string>

namespace sphcore::cuda {
inline void check(cudaError_t status, const char* what, const char* file, int line)
{
    if (status != cudaSuccess)
        throw RuntimeError(std::string("CUDA error in ") + what + " (" + file + ":" + std::to_string(line) +
                           "): " + cudaGetErrorName(status) + ": " + cudaGetErrorString(status));
}
} // namespace sphcore::cuda

#define SPHCORE_CUDA_CHECK(call) ::sphcore::cuda::check((call), #call, __FILE__, __LINE__)
/// After a kernel launch: launch-configuration errors now, asynchronous faults at the next checked call.
#define SPHCORE_CUDA_CHECK_LAUNCH(label) ::sphcore::cuda::check(cudaGetLastError(), label, __FILE__, __LINE__)

# SPDX-License-Identifier: BSD-3-Clause
# The CUDA backend: only included when SPHCORE_ENABLE_CUDA is on.
if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
  set(CMAKE_CUDA_ARCHITECTURES ${SPHCORE_CUDA_ARCHITECTURES})
endif()
enable_language(CUDA)
find_package(CUDAToolkit REQUIRED)
set(CMAKE_CUDA_STANDARD 17)
set(CMAKE_CUDA_STANDARD_REQUIRED ON)

add_library(sphcore_cuda STATIC
  cuda/device_memory.cu
  cuda/grid_cuda.cu
  cuda/solver_cuda.cu
  ${SPHCORE_CUDA_EFFECT_SOURCES})
target_link_libraries(sphcore_cuda PUBLIC sphcore_headers CUDA::cudart_static)
target_compile_definitions(sphcore_cuda PUBLIC SPHCORE_HAVE_CUDA=1)
target_compile_options(sphcore_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -lineinfo>)
set_source_files_properties(${SPHCORE_CUDA_EFFECT_SOURCES} PROPERTIES COMPILE_OPTIONS "${SPHCORE_CUDA_PASS_OPTIONS}")
set_target_properties(sphcore_cuda PROPERTIES CUDA_SEPARABLE_COMPILATION OFF CUDA_ARCHITECTURES "${CMAKE_CUDA_ARCHITECTURES}")

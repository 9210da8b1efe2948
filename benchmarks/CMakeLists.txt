# SPDX-License-Identifier: BSD-3-Clause
# Benchmark executables (off by default; -DSPHCORE_BUILD_BENCHMARKS=ON). They print Markdown tables.
add_executable(bench_grid_omp bench_grid_omp.cpp)
target_link_libraries(bench_grid_omp PRIVATE sphcore_host)
add_executable(bench_solver bench_solver.cpp)
target_link_libraries(bench_solver PRIVATE sphcore_host)
if(SPHCORE_ENABLE_CUDA)
  add_executable(bench_grid_cuda bench_grid_cuda.cu)
  target_link_libraries(bench_grid_cuda PRIVATE sphcore_cuda sphcore_host)
  target_compile_options(bench_grid_cuda PRIVATE --extended-lambda --expt-relaxed-constexpr)
  add_dependencies(sphcore_cuda_check bench_grid_cuda)
endif()

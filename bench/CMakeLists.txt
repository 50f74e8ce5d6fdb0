# Google Benchmark executables (see BENCHMARKS.md at the repository root).
#   bench_solver: full-resolution solves (FullRes/*), one real-time iteration on
#   coarse meshes (CoarseIteration/*) and solver memory (Memory/*).

# Real third-party meshes live beside the project (../shared/data), never in it;
# a benchmark whose data is absent is skipped with an error saying so.
set(SHELLIK_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared test meshes and pose sets (see ../shared/data/MANIFEST.md)")

add_executable(bench_solver
  scenarios.cpp
  bench_full_res.cpp
  bench_coarse.cpp
)
target_link_libraries(bench_solver PRIVATE
  shellik::runtime shellik::content benchmark::benchmark benchmark::benchmark_main
  shellik_warnings)
target_compile_definitions(bench_solver PRIVATE
  SHELLIK_SHARED_DATA_DIR="${SHELLIK_SHARED_DATA_DIR}")
if(TARGET shellik::baker)
  target_link_libraries(bench_solver PRIVATE shellik::baker)
  target_compile_definitions(bench_solver PRIVATE SHELLIK_BENCH_HAVE_BAKER=1)
else()
  target_compile_definitions(bench_solver PRIVATE SHELLIK_BENCH_HAVE_BAKER=0)
endif()

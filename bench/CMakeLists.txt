# Google Benchmark executables (see BENCHMARKS.md at the repository root).
#   bench_solver: full-resolution solves (FullRes/*), one real-time iteration on
#   coarse meshes (CoarseIteration/*) and solver memory (Memory/*).

# Real third-party meshes live beside the project (SHELLIK_TEST_DATA_DIR, set in
# the top-level CMakeLists.txt; ../shared/data by default), never in it;
# a benchmark whose data is absent is skipped with an error saying so.

add_executable(bench_solver
  scenarios.cpp
  bench_full_res.cpp
  bench_coarse.cpp
)
target_link_libraries(bench_solver PRIVATE
  shellik::runtime shellik::content benchmark::benchmark benchmark::benchmark_main
  shellik_warnings)
target_compile_definitions(bench_solver PRIVATE
  SHELLIK_SHARED_DATA_DIR="${SHELLIK_TEST_DATA_DIR}")
if(TARGET shellik::baker)
  target_link_libraries(bench_solver PRIVATE shellik::baker)
  target_compile_definitions(bench_solver PRIVATE SHELLIK_BENCH_HAVE_BAKER=1)
else()
  target_compile_definitions(bench_solver PRIVATE SHELLIK_BENCH_HAVE_BAKER=0)
endif()

# bench_upsample: the CPU reference upsampler and, where shellik::gpu is
# built, the Vulkan pass, on the lion, the elephant and igea with a synthetic
# binding (the tests' builder in tests/gpu). Needs the baker's importer.
if(TARGET shellik::baker)
  set(gpu_support_dir ${PROJECT_SOURCE_DIR}/tests/gpu)
  add_executable(bench_upsample bench_upsample.cpp lbs_baseline.cpp ${gpu_support_dir}/synthetic_binding.cpp)
  target_include_directories(bench_upsample PRIVATE ${gpu_support_dir})
  target_link_libraries(bench_upsample PRIVATE shellik::runtime shellik::baker benchmark::benchmark
                        shellik_warnings)
  target_compile_definitions(bench_upsample PRIVATE SHELLIK_SHARED_DATA_DIR="${SHELLIK_TEST_DATA_DIR}")
  if(TARGET shellik::gpu)
    # The GPU yardstick (Baseline/lbs_gpu): a plain skinning shader of its own.
    include(${PROJECT_SOURCE_DIR}/shaders/compile_shaders.cmake)
    set(bench_shader_headers "")
    shellik_compile_shaders(bench_shader_headers
      OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/include/shellik/gpu/spirv"
      SOURCES bench_lbs_skin.comp)
    add_custom_target(bench_shaders_compile DEPENDS ${bench_shader_headers})
    add_dependencies(bench_upsample bench_shaders_compile)
    target_include_directories(bench_upsample PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/include")
    target_sources(bench_upsample PRIVATE ${gpu_support_dir}/vk_test_device.cpp lbs_gpu_baseline.cpp bench_gpu_context.cpp)
    target_link_libraries(bench_upsample PRIVATE shellik::gpu shellik_vk_support)
    target_compile_definitions(bench_upsample PRIVATE SHELLIK_BENCH_HAVE_GPU=1)
  else()
    target_compile_definitions(bench_upsample PRIVATE SHELLIK_BENCH_HAVE_GPU=0)
  endif()
endif()

# bench_frame (a character's whole frame through a baked lion) and bench_bake
# (bake times and asset sizes): both need the baker.
if(TARGET shellik::baker)
  foreach(name bench_frame bench_bake)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE shellik::runtime shellik::baker shellik::content benchmark::benchmark
                          benchmark::benchmark_main shellik_warnings)
    target_compile_definitions(${name} PRIVATE SHELLIK_SHARED_DATA_DIR="${SHELLIK_TEST_DATA_DIR}")
  endforeach()
endif()

# bench_paper_tables: the seed talk's two timing tables (highres and
# hierarchical optimisation) on this machine, the paper's numbers beside ours
# (issue 32). A table CLI; scenarios.cpp's scenarios are bench_solver's.
if(TARGET shellik::baker)
  add_executable(bench_paper_tables bench_paper_tables.cpp scenarios.cpp)
  target_link_libraries(bench_paper_tables PRIVATE shellik::runtime shellik::baker shellik::content
                        benchmark::benchmark shellik_warnings)
  target_compile_definitions(bench_paper_tables PRIVATE SHELLIK_SHARED_DATA_DIR="${SHELLIK_TEST_DATA_DIR}"
                             SHELLIK_BENCH_HAVE_BAKER=1)
endif()

# bench_import_isolation: what importing in a child process costs on
# Debian's assimp-testmodels (import_assimp.h, "Isolation").
if(TARGET shellik::baker AND SHELLIK_BAKER_ASSIMP)
  add_executable(bench_import_isolation bench_import_isolation.cpp)
  target_link_libraries(bench_import_isolation PRIVATE shellik::baker shellik_warnings)
endif()

# bench_fidelity: quality against ground truth on the in-house truth sets
# (issue 12). A table CLI, not a timing benchmark.
if(TARGET shellik::baker)
  add_executable(bench_fidelity bench_fidelity.cpp truth_sets.cpp)
  target_link_libraries(bench_fidelity PRIVATE shellik::baker shellik::content shellik_warnings)
  target_compile_definitions(bench_fidelity PRIVATE SHELLIK_SHARED_DATA_DIR="${SHELLIK_TEST_DATA_DIR}")
endif()

# bench_frame_rate: the dynamic mode's ear and tail tips at 30/60/120 Hz
# against 240 Hz on the build's painted creature (issue 25). A table CLI.
if(TARGET shellik_content_assets)
  add_executable(bench_frame_rate bench_frame_rate.cpp)
  target_link_libraries(bench_frame_rate PRIVATE shellik::runtime shellik::content shellik_warnings)
  add_dependencies(bench_frame_rate shellik_content_assets)
endif()

# bench_crowd: N characters on one asset, on two threads through a tiny job
# system of its own (crowd_jobs.h); the creature from the build's content,
# the lion from the shared data; the GPU rows where shellik::gpu is built.
if(TARGET shellik::baker AND TARGET shellik_content_assets)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(bench_crowd bench_crowd.cpp)
  target_link_libraries(bench_crowd PRIVATE shellik::runtime shellik::baker shellik::content benchmark::benchmark
                        nlohmann_json::nlohmann_json shellik_warnings)
  target_compile_definitions(bench_crowd PRIVATE SHELLIK_SHARED_DATA_DIR="${SHELLIK_TEST_DATA_DIR}")
  add_dependencies(bench_crowd shellik_content_assets)
  if(TARGET shellik::gpu)
    target_sources(bench_crowd PRIVATE ${PROJECT_SOURCE_DIR}/tests/gpu/vk_test_device.cpp bench_gpu_context.cpp)
    target_include_directories(bench_crowd PRIVATE ${PROJECT_SOURCE_DIR}/tests/gpu)
    target_link_libraries(bench_crowd PRIVATE shellik::gpu shellik_vk_support)
    target_compile_definitions(bench_crowd PRIVATE SHELLIK_BENCH_HAVE_GPU=1)
  else()
    target_compile_definitions(bench_crowd PRIVATE SHELLIK_BENCH_HAVE_GPU=0)
  endif()
endif()

# bench_assembly: one assembly and one energy evaluation of the creature's
# coarse level per kernel set (issue 32). White-box, like bench_lockstep.
if(TARGET shellik_content_assets)
  add_executable(bench_assembly bench_assembly.cpp)
  target_include_directories(bench_assembly PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
  target_link_libraries(bench_assembly PRIVATE shellik::runtime shellik::content benchmark::benchmark
                        benchmark::benchmark_main shellik_warnings)
  add_dependencies(bench_assembly shellik_content_assets)
endif()

# bench_lockstep: the block factorisation of four instances in SIMD lanes
# against four of the runtime's (issue 24: is a lockstep solve worth it?).
# White-box: it includes the runtime's private headers. x86-64 only (its
# lanes are AVX2 registers).
if(TARGET shellik_content_assets AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(bench_lockstep bench_lockstep.cpp)
  target_include_directories(bench_lockstep PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
  target_link_libraries(bench_lockstep PRIVATE shellik::runtime shellik::content benchmark::benchmark
                        benchmark::benchmark_main shellik_warnings)
  target_compile_options(bench_lockstep PRIVATE -mavx2 -mfma)
  add_dependencies(bench_lockstep shellik_content_assets)
endif()

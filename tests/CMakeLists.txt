include(GoogleTest)

# The test programs' own code (assertions, fixtures, reference loops) is
# most of a fresh build's compile time and little of the tests' run time: the
# libraries under test keep the build type's flags (-O3 in Release), the test
# units take -O1 (SHELLIK_FAST_TEST_BUILD; BENCHMARKS.md, "The test command").
# Precompiled headers were tried first: with one, GCC 12 reports its
# std::string false positives (stringop-overflow, array-bounds) from inside
# char_traits.h under -Werror.
function(shellik_test_fast_build target)
  if(SHELLIK_FAST_TEST_BUILD AND NOT SHELLIK_SANITIZE)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  endif()
endfunction()

# Real third-party data lives beside the project, never in it
# (SHELLIK_TEST_DATA_DIR, the top-level CMakeLists.txt); tests that need it
# skip (saying why) when it is absent.

add_library(shellik_test_support STATIC support/test_meshes.cpp support/alignment.cpp
            support/shell_checks.cpp support/baselines.cpp support/test_files.cpp support/simple_skin.cpp
            support/skinned_bar.cpp support/bar_and_helix.cpp support/reproduce.cpp
            support/nonmanifold_meshes.cpp)
target_include_directories(shellik_test_support PUBLIC support)
target_link_libraries(shellik_test_support PUBLIC shellik::runtime shellik::content GTest::gtest
                      PRIVATE shellik_warnings)
target_compile_definitions(shellik_test_support PUBLIC
                           SHELLIK_TEST_DATA_DIR="${SHELLIK_TEST_DATA_DIR}")

add_executable(runtime_tests
  test_features.cpp
  test_fast_atan2.cpp
  test_frame_fit.cpp
  test_dynamics.cpp
  test_hinge_kernels.cpp
  test_gather_kernels.cpp
  test_topology.cpp
  test_energy.cpp
  test_regions.cpp
  test_block_cholesky.cpp
  test_solver_modes.cpp
  test_robustness.cpp
  test_interpolation.cpp
  test_content.cpp
  support/allocation_counter.cpp
)
# White-box tests of the linear algebra include the runtime's private headers.
target_include_directories(runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_compile_definitions(runtime_tests PRIVATE SHELLIK_COMPAT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/compat")
target_link_libraries(runtime_tests PRIVATE shellik_test_support GTest::gtest_main shellik_warnings)
gtest_discover_tests(runtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Every relative link and image in the Markdown resolves, and the README
# stays a front door (at most 220 lines, no issue numbers). Label docs.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Docs.links COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check-doc-links.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(Docs.links PROPERTIES LABELS docs TIMEOUT 60)
endif()

# Assets of earlier builds (tests/data/compat/) open and play bit for bit,
# and the format's rules (asset_schema.h, "Compatibility"). Label compat.
add_executable(compat_tests test_asset_compat.cpp)
target_include_directories(compat_tests PRIVATE support)
target_compile_definitions(compat_tests PRIVATE SHELLIK_COMPAT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/compat")
target_link_libraries(compat_tests PRIVATE shellik::runtime GTest::gtest_main shellik_warnings)
gtest_discover_tests(compat_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS compat)

if(SHELLIK_BUILD_BAKER)
  add_executable(baker_tests test_import.cpp test_import_skinned.cpp test_example_driven.cpp
                 test_decimate.cpp test_asset_container.cpp test_bake.cpp test_bake_pipeline.cpp test_refine.cpp
                 test_bake_quality.cpp test_bake_cli.cpp test_creature.cpp test_creature_gallop.cpp test_many_rhs_cholesky.cpp test_threads.cpp
                 test_large_mesh_convergence.cpp test_frame_tracking.cpp test_embedding.cpp test_import_selection.cpp
                 test_elimination_order.cpp test_render_parts.cpp test_nonmanifold.cpp test_painted_inertia.cpp
                 test_flag.cpp test_dynamic_playback.cpp test_bake_regions.cpp
                 support/allocation_counter.cpp)
  if(SHELLIK_BAKER_ASSIMP)
    target_sources(baker_tests PRIVATE test_import_assimp.cpp)  # the Assimp corpus (assimp-testmodels)
  endif()
  target_include_directories(baker_tests PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
  target_link_libraries(baker_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main
                        shellik_warnings)
  add_dependencies(baker_tests shellik-bake)
  target_compile_definitions(baker_tests PRIVATE SHELLIK_BAKE_EXE="$<TARGET_FILE:shellik-bake>")
  gtest_discover_tests(baker_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

  # LinearSolver::kCholmod against the block path (issue 32; skips in a
  # build without CHOLMOD, where it tests the refusal).
  add_executable(cholmod_tests test_cholmod.cpp)
  target_include_directories(cholmod_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
  target_link_libraries(cholmod_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main shellik_warnings)
  shellik_test_fast_build(cholmod_tests)
  gtest_discover_tests(cholmod_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # The importer's isolation: Assimp in a child process with limits, the
  # hostile files of tests/data/hostile/, the scene's checked wire.
  if(SHELLIK_BAKER_ASSIMP)
    add_executable(isolation_tests test_isolation.cpp)
    target_include_directories(isolation_tests PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
    target_link_libraries(isolation_tests PRIVATE shellik::baker GTest::gtest_main shellik_warnings)
    add_dependencies(isolation_tests shellik-bake)
    target_compile_definitions(isolation_tests PRIVATE SHELLIK_BAKE_EXE="$<TARGET_FILE:shellik-bake>"
                               SHELLIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(isolation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS isolation)
  endif()

  # The engine's allocator (issue 13): its own executable, since counting the
  # C heap means defining malloc for the whole program (malloc_counter.h).
  add_executable(allocator_tests test_allocator.cpp support/allocation_counter.cpp support/malloc_counter.cpp)
  target_link_libraries(allocator_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main
                        shellik_warnings)
  gtest_discover_tests(allocator_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

  # Soak (issue 14): the build's creature under 10k frames of adversarial
  # targets, refusals leave the state bit-identical, recovery without reset().
  add_executable(soak_tests test_soak.cpp)
  target_link_libraries(soak_tests PRIVATE shellik::runtime shellik::content GTest::gtest_main shellik_warnings)
  if(TARGET shellik_content_assets)
    add_dependencies(soak_tests shellik_content_assets)
  endif()
  gtest_discover_tests(soak_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

  # Playback that recovers (issue 22): stuck warm solves, the quality flag,
  # soaks of sane and cut targets, on the build's content and the lion.
  add_executable(playback_tests test_playback_recovery.cpp test_soft_targets.cpp test_crowd_job.cpp
                 support/allocation_counter.cpp)
  target_link_libraries(playback_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main shellik_warnings)
  if(TARGET shellik_content_assets)
    add_dependencies(playback_tests shellik_content_assets)
  endif()
  gtest_discover_tests(playback_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

  # Fidelity against ground truth (issue 12): the truth sets are shared with
  # bench_fidelity (bench/truth_sets.*).
  add_executable(fidelity_tests test_fidelity.cpp ${PROJECT_SOURCE_DIR}/bench/truth_sets.cpp)
  target_include_directories(fidelity_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(fidelity_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main shellik_warnings)
  gtest_discover_tests(fidelity_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

  # The C interface, called from a C file (so the header must be C).
  enable_language(C)
  add_executable(c_api_tests c_api/test_c_api.cpp c_api/c_api_scenario.c c_api/c_api_refusals.c c_api/c_api_dynamics.c
               c_api/c_api_regions.c)
  set_source_files_properties(c_api/c_api_scenario.c c_api/c_api_refusals.c c_api/c_api_dynamics.c c_api/c_api_regions.c PROPERTIES
                              COMPILE_OPTIONS "-std=c11;-Wall;-Wextra;-Werror")
  target_link_libraries(c_api_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main m)
  gtest_discover_tests(c_api_tests DISCOVERY_TIMEOUT 60)
endif()

# The fast CPU upsampler (issue 15) against the CPU reference; with the
# baker, also the normals' error bound on real bakes.
add_executable(upsample_tests test_fast_upsample.cpp test_write_only.cpp gpu/synthetic_binding.cpp support/allocation_counter.cpp)
target_include_directories(upsample_tests PRIVATE gpu)
target_link_libraries(upsample_tests PRIVATE shellik_test_support GTest::gtest_main shellik_warnings)
if(SHELLIK_BUILD_BAKER)
  target_sources(upsample_tests PRIVATE test_fast_upsample_baked.cpp test_instance_upsample.cpp)
  target_link_libraries(upsample_tests PRIVATE shellik::baker)
endif()
gtest_discover_tests(upsample_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The Vulkan upsampler (tests/gpu): on lavapipe here and in CI, with the
# Khronos validation layer. The loader is pointed at lavapipe so that results
# do not depend on the machine's GPU; empty the cache variable to test on the
# machine's own driver.
if(TARGET shellik::gpu)
  set(SHELLIK_VULKAN_TEST_ICD "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json" CACHE STRING
      "Vulkan ICD manifest the GPU tests run on (VK_DRIVER_FILES); empty: the loader's default")
  add_executable(gpu_tests gpu/test_upsample_pass.cpp gpu/vk_test_device.cpp gpu/synthetic_binding.cpp)
  target_include_directories(gpu_tests PRIVATE gpu)
  target_link_libraries(gpu_tests PRIVATE shellik::gpu shellik_vk_support shellik_test_support GTest::gtest_main
                        shellik_warnings)
  if(TARGET shellik::baker)
    target_link_libraries(gpu_tests PRIVATE shellik::baker)
    target_compile_definitions(gpu_tests PRIVATE SHELLIK_GPU_TESTS_HAVE_BAKER=1)
  else()
    target_compile_definitions(gpu_tests PRIVATE SHELLIK_GPU_TESTS_HAVE_BAKER=0)
  endif()
  # Two variables in two properties: gtest_discover_tests splits a ';' list
  # value into separate property arguments.
  set(gpu_test_environment "")
  if(SHELLIK_VULKAN_TEST_ICD)
    set(gpu_test_environment ENVIRONMENT "VK_DRIVER_FILES=${SHELLIK_VULKAN_TEST_ICD}"
        ENVIRONMENT_MODIFICATION "VK_ICD_FILENAMES=set:${SHELLIK_VULKAN_TEST_ICD}")
  endif()
  gtest_discover_tests(gpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${gpu_test_environment})
endif()

# The demo player (tests/demo): shellik-demo run headless, under Xvfb and with
# bad input, on lavapipe; its tracks and glTF export in-process. Plays the
# project's creature where the build baked it, else the lion (shared data).
if(TARGET shellik-demo AND TARGET shellik_demo_core AND TARGET shellik-bake AND TARGET shellik::gpu)
  if(NOT DEFINED SHELLIK_CONTENT_DIR)
    set(demo_test_content_dir "${PROJECT_BINARY_DIR}/content")
  else()
    set(demo_test_content_dir "${SHELLIK_CONTENT_DIR}")
  endif()
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(demo_tests demo/test_demo_run.cpp demo/test_demo_track_export.cpp demo/demo_test_support.cpp)
  target_include_directories(demo_tests PRIVATE demo)
  target_link_libraries(demo_tests PRIVATE shellik_demo_core shellik_test_support TinyGLTF::TinyGLTF
                        nlohmann_json::nlohmann_json GTest::gtest_main shellik_warnings)
  target_compile_definitions(demo_tests PRIVATE
    SHELLIK_DEMO_EXE="$<TARGET_FILE:shellik-demo>" SHELLIK_BAKE_EXE="$<TARGET_FILE:shellik-bake>"
    SHELLIK_DEMO_CONTENT_DIR="${demo_test_content_dir}"
    SHELLIK_DEMO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(demo_tests shellik-demo shellik-bake)
  set(demo_test_environment "")
  if(SHELLIK_VULKAN_TEST_ICD)
    set(demo_test_environment ENVIRONMENT "VK_DRIVER_FILES=${SHELLIK_VULKAN_TEST_ICD}"
        ENVIRONMENT_MODIFICATION "VK_ICD_FILENAMES=set:${SHELLIK_VULKAN_TEST_ICD}")
  endif()
  gtest_discover_tests(demo_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${demo_test_environment})
  # Every animated character of Assimp's own corpus bakes and plays, or is
  # refused with the reason (issue 23; skipped without assimp-testmodels).
  if(SHELLIK_BAKER_ASSIMP)
    add_test(NAME AssimpModels.BakeAndPlay COMMAND "${PROJECT_SOURCE_DIR}/tools/play-assimp-models.sh" "${PROJECT_BINARY_DIR}")
    set_tests_properties(AssimpModels.BakeAndPlay PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIPPED: "
                         LABELS assimp ${demo_test_environment})
  endif()
endif()

# Engine embedding (issue 13, tests/embedding/consumers.cmake): a shared
# runtime-only build installed to a fresh prefix (its files, SONAME and
# exported symbols, find_package and pkg-config consumers in C++ and C11),
# and examples/ taking shellik in with add_subdirectory. Each builds the
# runtime once at -O0 in its own folder (about 1.5 min on two cores); the
# consumers run on the project's baked content.
enable_language(C)
set(embedding_assets "")
if(TARGET shellik_content_assets)
  foreach(asset bar helix creature)
    list(APPEND embedding_assets "${SHELLIK_CONTENT_DIR}/${asset}.shk")
  endforeach()
endif()
list(JOIN embedding_assets "|" embedding_assets)
get_target_property(embedding_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(embedding_modes installed subdirectory)
if(TARGET shellik_content_assets)
  list(APPEND embedding_modes fetchcontent)  # bakes the bar's glb through shellik_bake_asset()
endif()
foreach(mode IN LISTS embedding_modes)
  add_test(NAME Embedding.${mode}
           COMMAND ${CMAKE_COMMAND} -DMODE=${mode} "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                   "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/embedding" "-DGENERATOR=${CMAKE_GENERATOR}"
                   "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DC_COMPILER=${CMAKE_C_COMPILER}"
                   "-DASSETS=${embedding_assets}" "-DEIGEN_INCLUDE_DIR=${embedding_eigen_include}"
                   "-DBAKE_INPUT=${SHELLIK_CONTENT_DIR}/bar.glb" "-DBAKE_DESCRIPTION=${SHELLIK_CONTENT_DIR}/bar.bake.json"
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/embedding/consumers.cmake")
  # COST: start them first, beside the long GoogleTest runs.
  set_tests_properties(Embedding.${mode} PROPERTIES TIMEOUT 900 COST 1000 LABELS embedding)
endforeach()

# The OGRE 1.12 sample (issue 23, tests/ogre/ogre_sample.cmake): examples/ogre
# built against a fresh runtime-only install, 60 frames of the creature's herd
# under xvfb-run with --check. Skipped (saying why) without OGRE or xvfb-run.
if(TARGET shellik_content_assets)
  block()
    find_package(OGRE 1.12 QUIET CONFIG)  # only to hand its folder to the nested build
    set(ogre_dir "")
    if(OGRE_FOUND)
      set(ogre_dir "${OGRE_DIR}")
    endif()
    add_test(NAME Embedding.ogre_sample
             COMMAND ${CMAKE_COMMAND} "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                     "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/ogre" "-DCONTENT_DIR=${SHELLIK_CONTENT_DIR}"
                     "-DGENERATOR=${CMAKE_GENERATOR}" "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
                     "-DC_COMPILER=${CMAKE_C_COMPILER}" "-DOGRE_DIR=${ogre_dir}"
                     -P "${CMAKE_CURRENT_SOURCE_DIR}/ogre/ogre_sample.cmake")
    set_tests_properties(Embedding.ogre_sample PROPERTIES TIMEOUT 900 COST 1000 LABELS "embedding;ogre"
                         SKIP_REGULAR_EXPRESSION "SKIPPED: ")
  endblock()
endif()

# The public structs' layout under an engine's AVX2 flags (tests/abi): a
# compile-time test, built with everything else.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_library(shellik_abi_avx2 OBJECT abi/public_headers_avx2.cpp)
  target_compile_options(shellik_abi_avx2 PRIVATE -mavx2 -mfma)
  target_link_libraries(shellik_abi_avx2 PRIVATE shellik::runtime shellik_warnings)
endif()

foreach(target IN ITEMS shellik_test_support runtime_tests baker_tests allocator_tests soak_tests playback_tests
                        fidelity_tests c_api_tests upsample_tests gpu_tests demo_tests)
  if(TARGET ${target})
    shellik_test_fast_build(${target})
  endif()
endforeach()

include(GoogleTest)

# Real third-party data lives beside the project, never in it; tests that need
# it skip (saying why) when it is absent.
set(SHELLIK_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared test meshes and pose sets (see ../shared/data/MANIFEST.md)")

add_library(shellik_test_support STATIC support/test_meshes.cpp support/alignment.cpp
            support/shell_checks.cpp)
target_include_directories(shellik_test_support PUBLIC support)
target_link_libraries(shellik_test_support PUBLIC shellik::runtime shellik::content GTest::gtest
                      PRIVATE shellik_warnings)
target_compile_definitions(shellik_test_support PUBLIC
                           SHELLIK_SHARED_DATA_DIR="${SHELLIK_SHARED_DATA_DIR}")

add_executable(runtime_tests
  test_features.cpp
  test_topology.cpp
  test_energy.cpp
  test_block_cholesky.cpp
  test_solver_modes.cpp
  test_robustness.cpp
  test_interpolation.cpp
  test_content.cpp
  support/allocation_counter.cpp
)
# White-box tests of the linear algebra include the runtime's private headers.
target_include_directories(runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_link_libraries(runtime_tests PRIVATE shellik_test_support GTest::gtest_main shellik_warnings)
gtest_discover_tests(runtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(SHELLIK_BUILD_BAKER)
  add_executable(baker_tests test_import.cpp test_example_driven.cpp test_decimate.cpp
                 test_asset_container.cpp test_bake.cpp)
  target_link_libraries(baker_tests PRIVATE shellik::baker shellik_test_support GTest::gtest_main
                        shellik_warnings)
  gtest_discover_tests(baker_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

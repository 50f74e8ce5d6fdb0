# The runtime: what a game links. Eigen only.
add_library(shellik_runtime
  src/allocator.cpp
  src/status.cpp
  src/version.cpp
  src/topology.cpp
  src/features.cpp
  src/shell_model.cpp
  src/rigid_fit.cpp
  src/asset_container.cpp
  src/energy.cpp
  src/block_kernels.cpp
  src/hinge_kernels.cpp
  src/block_ordering.cpp
  src/block_cholesky.cpp
  src/normal_equations.cpp
  src/solver.cpp
  src/upsample.cpp
  src/upsample_layout.cpp
  src/upsample_kernels.cpp
  src/fast_upsample.cpp
  src/frames.cpp
  src/asset.cpp
  src/instance.cpp
  src/shellik_c.cpp
)
add_library(shellik::runtime ALIAS shellik_runtime)

# shellik/version.h (SHELLIK_VERSION_MAJOR/MINOR/PATCH) from project(VERSION).
set(shellik_generated_include "${PROJECT_BINARY_DIR}/include")
configure_file("${PROJECT_SOURCE_DIR}/cmake/version.h.in" "${shellik_generated_include}/shellik/version.h" @ONLY)

target_include_directories(shellik_runtime
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${shellik_generated_include}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE src)
target_compile_features(shellik_runtime PUBLIC cxx_std_20)
target_link_libraries(shellik_runtime PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:shellik_warnings>)

# Exports (shellik/export.h): only what SHELLIK_API marks, the C interface and
# the public C++ API, leaves a shared runtime; on ELF a version script also
# keeps the std:: and Eigen template instances the library uses out of its
# dynamic symbol table (docs/DECISIONS.md, "Embedding").
set_target_properties(shellik_runtime PROPERTIES
  EXPORT_NAME runtime
  OUTPUT_NAME shellik
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_compile_definitions(shellik_runtime PRIVATE SHELLIK_BUILDING_RUNTIME)
get_target_property(shellik_runtime_type shellik_runtime TYPE)
if(shellik_runtime_type STREQUAL "STATIC_LIBRARY")
  target_compile_definitions(shellik_runtime PUBLIC SHELLIK_STATIC)
elseif(CMAKE_SYSTEM_NAME STREQUAL "Linux" OR CMAKE_SYSTEM_NAME MATCHES "BSD")
  set(shellik_exports_map "${CMAKE_CURRENT_SOURCE_DIR}/shellik.map")
  target_link_options(shellik_runtime PRIVATE "LINKER:--version-script=${shellik_exports_map}")
  set_property(TARGET shellik_runtime APPEND PROPERTY LINK_DEPENDS "${shellik_exports_map}")
endif()

# The runtime: what a game links. Eigen only.
# Sources by job (runtime/src/): solve/ (the shell model, the normal
# equations, the block Cholesky and the Gauss–Newton solver), asset/ (the
# validated blob), upsample/ (frames, the reference and the fast CPU
# upsampler), playback/ (Instance and FrameJob, which tie the three into a
# frame), c_api/ (the C interface) and common/ (status, allocator, version).
add_library(shellik_runtime
  src/common/allocator.cpp
  src/common/status.cpp
  src/common/version.cpp
  src/solve/topology.cpp
  src/solve/features.cpp
  src/solve/shell_model.cpp
  src/solve/shell_regions.cpp
  src/solve/rigid_fit.cpp
  src/solve/energy.cpp
  src/solve/block_kernels.cpp
  src/solve/gather_kernels.cpp
  src/solve/hinge_kernels.cpp
  src/solve/block_ordering.cpp
  src/solve/block_cholesky.cpp
  src/solve/cholmod_solver.cpp
  src/solve/normal_equations.cpp
  src/solve/normal_equations_gathered.cpp
  src/solve/normal_equations_regions.cpp
  src/solve/solver.cpp
  src/solve/solver_start.cpp
  src/solve/solver_step.cpp
  src/solve/solver_shadow.cpp
  src/solve/solver_dynamics.cpp
  src/asset/asset_container.cpp
  src/asset/asset.cpp
  src/asset/asset_regions.cpp
  src/upsample/frames.cpp
  src/upsample/rotation_lanes.cpp
  src/upsample/upsample.cpp
  src/upsample/upsample_layout.cpp
  src/upsample/upsample_kernels.cpp
  src/upsample/fast_upsample.cpp
  src/playback/instance.cpp
  src/playback/crowd_job.cpp
  src/c_api/shellik_c.cpp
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
# LinearSolver::kCholmod (SHELLIK_WITH_CHOLMOD, top-level CMakeLists.txt):
# src/solve/cholmod_solver.cpp has it only where CHOLMOD was found, and
# refuses it otherwise; a static runtime carries the library to the
# consumer's link (shellikConfig.cmake finds it again).
if(SHELLIK_HAVE_CHOLMOD)
  target_link_libraries(shellik_runtime PRIVATE ShellikCHOLMOD::CHOLMOD)
  target_compile_definitions(shellik_runtime PRIVATE SHELLIK_HAVE_CHOLMOD=1)
endif()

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

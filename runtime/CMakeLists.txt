# The runtime: what a game links. Eigen only.
add_library(shellik_runtime
  src/status.cpp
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
  src/frames.cpp
  src/asset.cpp
  src/instance.cpp
  src/shellik_c.cpp
)
add_library(shellik::runtime ALIAS shellik_runtime)
target_include_directories(shellik_runtime PUBLIC include PRIVATE src)
target_link_libraries(shellik_runtime PUBLIC Eigen3::Eigen PRIVATE shellik_warnings)

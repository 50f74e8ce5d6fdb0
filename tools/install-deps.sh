#!/usr/bin/env bash
# Installs the Debian 12 packages shellik needs that are missing, saying which.
# Usage: tools/install-deps.sh [runtime|all|blender]   (default: all)
set -euo pipefail

# runtime: the core runtime alone (configure with -DSHELLIK_BUILD_VULKAN=OFF).
# all: everything, the optional Vulkan upsampler (loader, shader compiler) and
# what its tests run on (lavapipe, the Khronos validation layer) included, and
# the demo's window (GLFW; Xvfb for its test), and the Python module's
# build and tests (pybind11, the system Python's headers and NumPy).
# blender: all, and Blender (Debian's 3.4, ~50 s to install) for the add-on's
# tests (label blender, which tools/run-tests.sh --all runs).
runtime_packages=(build-essential cmake libeigen3-dev)
all_packages=("${runtime_packages[@]}" libgtest-dev libbenchmark-dev libtinygltf-dev
              nlohmann-json3-dev libstb-dev libcli11-dev
              libvulkan-dev glslang-tools mesa-vulkan-drivers vulkan-validationlayers
              libglfw3-dev xvfb xauth
              libassimp-dev assimp-utils assimp-testmodels  # the Assimp importer, its CLI and its test corpus
              python3  # tools/play-*.sh read the baker's and the demo's JSON reports
              libogre-1.12-dev libgl1-mesa-dri  # examples/ogre, the engine sample, and the GL it renders on (llvmpipe)
              clang libclang-rt-14-dev  # the fuzzers (fuzz/: libFuzzer, ASan, UBSan)
              libsuitesparse-dev libopenblas0-serial  # LinearSolver::kCholmod (SHELLIK_WITH_CHOLMOD) and its BLAS
              pybind11-dev python3-dev python3-numpy)  # the Python module (python/) and its tests
blender_packages=("${all_packages[@]}" blender)  # the Blender add-on's tests (blender/)
case "${1:-all}" in
  runtime) wanted=("${runtime_packages[@]}") ;;
  all) wanted=("${all_packages[@]}") ;;
  blender) wanted=("${blender_packages[@]}") ;;
  *) echo "usage: $0 [runtime|all|blender]" >&2; exit 2 ;;
esac

missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "shellik: all ${#wanted[@]} Debian packages already installed"
  exit 0
fi
echo "shellik: installing missing Debian packages: ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"

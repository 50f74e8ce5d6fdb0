#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (missing packages only), builds everything
# with warnings as errors, and runs the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
"$root/tools/install-deps.sh" all
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHELLIK_WARNINGS_AS_ERRORS=ON
cmake --build "$build" -j"$(nproc)"
# The GPU tests run on lavapipe (Mesa's CPU Vulkan driver), with no window and
# no surface; the tests' own ENVIRONMENT property says the same.
lavapipe=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-$lavapipe} VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-$lavapipe}
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"

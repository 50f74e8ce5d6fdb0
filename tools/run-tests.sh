#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (missing packages only), builds everything
# with warnings as errors, and runs the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
"$root/tools/install-deps.sh" all
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHELLIK_WARNINGS_AS_ERRORS=ON
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"

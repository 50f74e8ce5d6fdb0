#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (missing packages only), builds the demo
# and plays it on the project's own content.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
"$root/tools/install-deps.sh" all
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)" --target shellik-demo
"$build/demo/shellik-demo" "$@"

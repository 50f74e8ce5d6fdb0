#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (missing packages only), builds the demo
# and plays it. With a display it opens the window; without one (CI, ssh) it
# renders headless and writes PNG frames (default: build/demo-frames/).
# Arguments go to shellik-demo, e.g.  tools/run-demo.sh my.shk --track my.track.json
# SHELLIK_LAVAPIPE=1 runs it on Mesa's software Vulkan driver.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
"$root/tools/install-deps.sh" all
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
# The demo (its target depends on the baked content it plays by default).
cmake --build "$build" -j"$(nproc)" --target shellik-demo
if [ "${SHELLIK_LAVAPIPE:-0}" = 1 ]; then
  export VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
fi
demo="$build/demo/shellik-demo"
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  exec "$demo" "$@"
fi
out=${SHELLIK_DEMO_OUT:-$build/demo-frames}
echo "shellik: no display: rendering headless into $out (set DISPLAY for the window)"
# Pass-through arguments come first so that they may name the asset.
exec "$demo" "$@" --headless --out "$out" --frames "${SHELLIK_DEMO_FRAMES:-120}"

#!/usr/bin/env bash
# Bakes every glTF character of the shared data (../shared/data/{morph,
# poses,skinned}) and plays it headless in the demo's preview (the handles
# walk through the examples; shellik-demo without a track): one line per
# file with the bake's exit code, the repair the baker made, the frames
# played and the worst handle error. For a technical artist's "does all of
# it bake and play": issue 16's goal.
# Usage: tools/play-shared-data.sh BUILD_DIR [DATA_DIR] (needs a Vulkan driver,
# e.g. VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json)
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: $0 BUILD_DIR [DATA_DIR]}
data=${2:-$root/../shared/data}
bake="$build/baker/shellik-bake"
demo="$build/demo/shellik-demo"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=0
# shellcheck source=lib/play_one.sh
source "$root/tools/lib/play_one.sh"
for file in "$data"/morph/*.gl* "$data"/poses/*.gl* "$data"/skinned/*.gl*; do
  [ -f "$file" ] || continue
  case "$file" in *.bin) continue ;; esac
  play_one "$(basename "$file")" "$file" || failed=1
done
exit $failed

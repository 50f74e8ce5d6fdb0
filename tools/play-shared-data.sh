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
for file in "$data"/morph/*.gl* "$data"/poses/*.gl* "$data"/skinned/*.gl*; do
  [ -f "$file" ] || continue
  case "$file" in *.bin) continue ;; esac
  name=$(basename "$file")
  # Two handles: the first render vertex and the middle one (any vertices do
  # for a preview: the solve takes them through their example positions).
  "$bake" "$file" -o "$work/probe.shk" --report "$work/probe.json" -q >/dev/null 2>&1
  n=$(python3 -c "import json;print(json.load(open('$work/probe.json'))['render']['vertices'])" 2>/dev/null || echo 0)
  if [ "$n" -lt 2 ]; then
    echo "$name: bake FAILED"; failed=1; continue
  fi
  "$bake" "$file" -o "$work/a.shk" --report "$work/a.json" -q --handle a=0 --handle b=$((n / 2)) 2>"$work/bake.err"
  rc=$?
  if [ $rc -ne 0 ]; then
    echo "$name: bake exit $rc: $(head -c 300 "$work/bake.err")"; failed=1; continue
  fi
  repair=$(python3 -c "import json;print(json.load(open('$work/a.json'))['shell_repair']['path'])")
  "$demo" "$work/a.shk" --headless --fps 4 --no-text --quiet --out "$work/frames" --report "$work/play.json" \
    --width 160 --height 120 >"$work/demo.out" 2>&1
  rc=$?
  if [ $rc -ne 0 ]; then
    echo "$name: demo exit $rc: $(tail -c 300 "$work/demo.out")"; failed=1; continue
  fi
  python3 - "$name" "$n" "$repair" "$work/play.json" <<'PY' || failed=1
import json, sys
name, n, repair, path = sys.argv[1:]
r = json.load(open(path))
worst = max(f["foot_error"] for f in r["frames"]) / r["asset_bbox_diagonal"]
ok = r["all_finite"] and worst <= 1e-3
print(f"{name}: {n} render vertices, shell {repair}, {len(r['frames'])} frames played, "
      f"all finite {r['all_finite']}, worst handle error {100 * worst:.2e}% of the diagonal{'' if ok else ' FAILED'}")
sys.exit(0 if ok else 1)
PY
done
exit $failed

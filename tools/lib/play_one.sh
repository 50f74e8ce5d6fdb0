# Sourced by tools/play-shared-data.sh and tools/play-assimp-models.sh: bake
# one file and play it headless in the demo's preview (the handles walk
# through the examples; shellik-demo without a track), or check that the baker
# refuses it with the reason. Needs: $bake, $demo, $work (a scratch folder).

# play_one NAME FILE [BAKE FLAGS...]: prints one line (the bake's repair, the
# frames played, the worst handle error); returns 1 on any failure.
play_one() {
  local name=$1 file=$2
  shift 2
  # Two handles: the first render vertex and the middle one (any vertices do
  # for a preview: the solve takes them through their example positions).
  "$bake" "$file" "$@" -o "$work/probe.shk" --report "$work/probe.json" -q >/dev/null 2>"$work/bake.err"
  local n
  n=$(python3 -c "import json;print(json.load(open('$work/probe.json'))['render']['vertices'])" 2>/dev/null || echo 0)
  if [ "$n" -lt 2 ]; then
    echo "$name: bake FAILED: $(head -c 300 "$work/bake.err")"
    return 1
  fi
  "$bake" "$file" "$@" -o "$work/a.shk" --report "$work/a.json" -q --handle a=0 --handle b=$((n / 2)) 2>"$work/bake.err"
  local rc=$?
  if [ $rc -ne 0 ]; then
    echo "$name: bake exit $rc: $(head -c 300 "$work/bake.err")"
    return 1
  fi
  local repair
  repair=$(python3 -c "import json;print(json.load(open('$work/a.json'))['shell_repair']['path'])")
  "$demo" "$work/a.shk" --headless --fps 4 --no-text --quiet --out "$work/frames" --report "$work/play.json" \
    --width 160 --height 120 >"$work/demo.out" 2>&1
  rc=$?
  if [ $rc -ne 0 ]; then
    echo "$name: demo exit $rc: $(tail -c 300 "$work/demo.out")"
    return 1
  fi
  python3 - "$name" "$n" "$repair" "$work/play.json" <<'PY'
import json, sys
name, n, repair, path = sys.argv[1:]
r = json.load(open(path))
worst = max(f["foot_error"] for f in r["frames"]) / r["asset_bbox_diagonal"]
ok = r["all_finite"] and worst <= 1e-3
print(f"{name}: {n} render vertices, shell {repair}, {len(r['frames'])} frames played, "
      f"all finite {r['all_finite']}, worst handle error {100 * worst:.2e}% of the diagonal{'' if ok else ' FAILED'}")
sys.exit(0 if ok else 1)
PY
}

# refused_as NAME FILE REASON [BAKE FLAGS...]: the bake must exit 2, leave no
# output, and say REASON (a fixed string) in its message.
refused_as() {
  local name=$1 file=$2 reason=$3
  shift 3
  rm -f "$work/r.shk"
  "$bake" "$file" "$@" -o "$work/r.shk" -q 2>"$work/bake.err"
  local rc=$?
  if [ $rc -eq 2 ] && [ ! -e "$work/r.shk" ] && grep -qF -- "$reason" "$work/bake.err"; then
    echo "$name: refused as expected (exit 2): $(head -c 200 "$work/bake.err" | tr '\n' ' ')"
    return 0
  fi
  echo "$name: expected a refusal with exit 2 saying '$reason'; got exit $rc: $(head -c 300 "$work/bake.err") FAILED"
  return 1
}

#!/usr/bin/env bash
# Runs every fuzz target of a -DSHELLIK_BUILD_FUZZERS=ON build for a while
# and prints one line per target: executions, corpus size, crashes.
# Usage: tools/run-fuzzers.sh BUILD_DIR [SECONDS_PER_TARGET (60)] [TARGET...]
# Each target starts from its seed corpus (BUILD_DIR/fuzz/corpus/<target>,
# made by the build) and grows a working copy in BUILD_DIR/fuzz/work/<target>;
# a crash leaves its input in BUILD_DIR/fuzz/artifacts/ and fails the script.
# Inputs that once crashed (fuzz/regressions/<target>/) run first, every time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: $0 BUILD_DIR [SECONDS] [TARGET...]}
seconds=${2:-60}
shift $(( $# >= 2 ? 2 : 1 ))
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(fuzz_asset fuzz_asset_crc fuzz_gltf_poses fuzz_gltf_skinned fuzz_obj fuzz_bake_description fuzz_track)
  # The Assimp importer's target (built with SHELLIK_BAKER_ASSIMP): libassimp
  # runs in the importer's child process there, as in the baker, so that its
  # own failures (a 775-byte compressed X file that makes Assimp 5.2.5
  # allocate 1 GiB, its crashes on malformed files) end the child and are
  # suppressed by name (fuzz_assimp.cpp); the baker's code is fuzzed in process.
  if [ -x "$build/fuzz/fuzz_assimp" ]; then targets+=(fuzz_assimp); fi
fi
mkdir -p "$build/fuzz/artifacts" "$build/fuzz/logs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Leaks inside third-party libraries (Assimp's own error paths) are named and
# suppressed there, with the reason; shellik's own never are.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tools/sanitizers/lsan.supp}
failed=0
for t in "${targets[@]}"; do
  work="$build/fuzz/work/$t"
  mkdir -p "$work"
  cp -n "$build/fuzz/corpus/$t"/* "$work"/ 2>/dev/null || true
  log="$build/fuzz/logs/$t.log"
  status=0
  extra=()
  [ -d "$root/fuzz/regressions/$t" ] && extra=("$root/fuzz/regressions/$t")
  # -rss_limit_mb: ASan's shadow and the importers' worst cases stay well below it.
  "$build/fuzz/$t" "$work" "${extra[@]}" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2560 -timeout=25 \
    -artifact_prefix="$build/fuzz/artifacts/$t-" >"$log" 2>&1 || status=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  corpus=$(ls "$work" | wc -l)
  if [ "$status" -ne 0 ]; then
    failed=1
    echo "shellik fuzz: $t FAILED (exit $status) after $runs executions; see $log and $build/fuzz/artifacts/"
    grep -m5 -E 'ERROR|SUMMARY|runtime error|shellik fuzz' "$log" || true
  else
    echo "shellik fuzz: $t ${seconds}s: $runs executions, corpus $corpus inputs, 0 crashes"
  fi
done
exit $failed

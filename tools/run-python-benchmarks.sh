#!/usr/bin/env bash
# The Python module's overhead (BENCHMARKS.md, "Python and Blender"): the same
# lion frames as bench_frame's Frame/total/level:1 (C++ FrameJob), through
# shellik.FrameJob, alternated twice on one machine; then the Blender live
# posing test's times. Needs the real data (the Sumner lion) and a build with
# the benchmarks and the module: cmake -DSHELLIK_BUILD_BENCHMARKS=ON, then
# cmake --build build --target bench_frame shellik_python shellik_blender_addon shellik_content_assets
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
python=${SHELLIK_PYTHON:-/usr/bin/python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
asset=$work/lion.shk
for round in 1 2; do
  echo "== round $round: C++ (bench_frame Frame/total/level:1)"
  SHELLIK_BENCH_ASSET_OUT=$asset "$build/bench/bench_frame" --benchmark_filter='Frame/total/level:1$' \
    --benchmark_repetitions=5 --benchmark_report_aggregates_only=true | grep -E "_median"
  echo "== round $round: Python (shellik.FrameJob)"
  PYTHONPATH=$build/python "$python" "$root/bench/python/bench_frame_job.py" "$asset" --level 1
done
if command -v blender > /dev/null; then
  echo "== Blender live posing (tests/blender/test_live_posing.py)"
  SHELLIK_ADDON_ZIP=$build/blender/shellik_blender.zip SHELLIK_CONTENT_DIR=$build/content \
    "$root/tests/blender/run_blender_test.sh" "$root/tests/blender/test_live_posing.py" | grep BENCHMARK
fi

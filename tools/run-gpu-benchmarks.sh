#!/usr/bin/env bash
# Builds bench_upsample and runs its GPU rows (the Vulkan upsampling pass and
# its yardstick, a plain skinning shader) on whatever Vulkan device the loader
# finds first, then writes the markdown table for BENCHMARKS.md
# ("Fast GPU upsampling pass") to stdout and to $SHELLIK_BUILD_DIR/gpu-benchmarks.md.
#
#   tools/run-gpu-benchmarks.sh              the machine's own device (a real GPU if it has one)
#   tools/run-gpu-benchmarks.sh --lavapipe   Mesa's CPU driver, as in this project's VM
#
# SHELLIK_BENCH_REPETITIONS (default 5) repetitions, medians reported; the
# x_lbs_gpu ratios are each row's own, measured interleaved in the same run.
# The meshes come from the shared data (../shared/data); rows whose mesh is
# missing are skipped by the benchmark and left out of the table.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
repetitions=${SHELLIK_BENCH_REPETITIONS:-5}
if [ "${1:-}" = --lavapipe ]; then
  export VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
elif [ -n "${1:-}" ]; then
  echo "usage: $0 [--lavapipe]" >&2
  exit 2
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHELLIK_BUILD_VULKAN=ON -DSHELLIK_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target bench_upsample
json="$build/gpu-benchmarks.json"
"$build/bench/bench_upsample" --benchmark_filter='Upsample/gpu|Baseline/lbs_gpu' \
  --benchmark_repetitions="$repetitions" --benchmark_report_aggregates_only=true \
  --benchmark_out="$json" --benchmark_out_format=json

commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
cpu=$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ *//' || true)
python3 - "$json" "$commit" "$repetitions" "${cpu:-unknown CPU}" "$(nproc)" <<'PY' | tee "$build/gpu-benchmarks.md"
import datetime, json, sys
path, commit, reps, cpu, cores = sys.argv[1:6]
rows = {}
device = "?"
for b in json.load(open(path))["benchmarks"]:
    if b.get("aggregate_name", "median") != "median":  # one repetition: no aggregates, the row itself
        continue
    name = b["run_name"].removesuffix("/real_time")  # e.g. Upsample/gpu/134k
    kind, size = name.rsplit("/", 1)
    rows.setdefault(size, {})[kind] = b
    device = b.get("label", device) or device
def ms(b):
    return b["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
print(f"Device: {device}. Host: {cpu}, {cores} cores. Commit {commit}, "
      f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, medians of {reps}.\n")
print("| size | render vertices | Upsample/gpu | Baseline/lbs_gpu | x_lbs_gpu | Upsample/gpu_batch16 | Baseline/lbs_gpu_batch16 | x_lbs_gpu |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
def cell(r, k):
    return f"{ms(r[k]):.3g} ms" if k in r else "–"
def ratio(r, k):
    return f"{r[k]['x_lbs_gpu']:.2f}" if k in r and "x_lbs_gpu" in r[k] else "–"
# Synthetic sizes (5k, 42k, 134k) first, then the real meshes (real_5k, ...), each by vertex count.
def order(size):
    real = size.startswith("real_")
    return (real, float(size.removeprefix("real_").rstrip("k")))
for size in sorted(rows, key=order):
    r = rows[size]
    n = next((int(b["render_vertices"]) for b in r.values() if "render_vertices" in b), 0)
    print(f"| {size} | {n:,} | {cell(r, 'Upsample/gpu')} | {cell(r, 'Baseline/lbs_gpu')} | {ratio(r, 'Upsample/gpu')} "
          f"| {cell(r, 'Upsample/gpu_batch16')} | {cell(r, 'Baseline/lbs_gpu_batch16')} | {ratio(r, 'Upsample/gpu_batch16')} |")
PY

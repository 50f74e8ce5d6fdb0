#!/usr/bin/env bash
# Runs the solver's numbers that the docs quote and writes them there, so
# that they cannot go stale: the full-resolution solves
# (bench_solver FullRes/helix, FullRes/lion from the fitted blend and through
# the hierarchy), one frame of the baked lion (bench_frame Frame/solve with
# and without the shadow, Frame/total) and the fidelity table (bench_fidelity:
# clean playback, the stress rows and the linear blend, every truth set whose
# data is present).
#
#   tools/run-solver-benchmarks.sh            run, print the tables, rewrite the docs' sections
#   tools/run-solver-benchmarks.sh --no-readme  run and print only
#
# The tables go to stdout and $SHELLIK_BUILD_DIR/solver-benchmarks.md. The
# solver and playback rows replace docs/PERFORMANCE.md's section between
# "<!-- solver-benchmarks:begin -->" and "<!-- solver-benchmarks:end -->",
# the fidelity table (from its "Fidelity (" line on) docs/FIDELITY.md's
# between "<!-- fidelity-table:begin -->" and "<!-- fidelity-table:end -->". Medians of
# SHELLIK_BENCH_REPETITIONS (default 5). About 3 minutes on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
repetitions=${SHELLIK_BENCH_REPETITIONS:-5}
write_readme=1
case "${1:-}" in
  "") ;;
  --no-readme) write_readme=0 ;;
  *) echo "usage: $0 [--no-readme]" >&2; exit 2 ;;
esac

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHELLIK_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target bench_solver bench_frame bench_fidelity
solver_json="$build/solver-benchmarks-fullres.json"
frame_json="$build/solver-benchmarks-frame.json"
fidelity_txt="$build/solver-benchmarks-fidelity.txt"
"$build/bench/bench_solver" --benchmark_filter='FullRes/(helix/block|lion/block|lion/hierarchical)$' \
  --benchmark_repetitions="$repetitions" --benchmark_report_aggregates_only=true \
  --benchmark_out="$solver_json" --benchmark_out_format=json >/dev/null
"$build/bench/bench_frame" --benchmark_filter='Frame/(solve|solve_no_shadow|total)/' \
  --benchmark_repetitions="$repetitions" --benchmark_report_aggregates_only=true \
  --benchmark_out="$frame_json" --benchmark_out_format=json >/dev/null
"$build/bench/bench_fidelity" >"$fidelity_txt"

commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
cpu=$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ *//' || true)
python3 - "$solver_json" "$frame_json" "$fidelity_txt" "$commit" "$repetitions" "${cpu:-unknown CPU}" "$(nproc)" \
  <<'PY' | tee "$build/solver-benchmarks.md"
import datetime, json, sys
solver_json, frame_json, fidelity_txt, commit, reps, cpu, cores = sys.argv[1:8]

def medians(path):
    out = {}
    for b in json.load(open(path))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[b["run_name"]] = b
    return out

solver, frame = medians(solver_json), medians(frame_json)
def ms_of(b):
    unit = b["time_unit"]
    return b["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]

date = datetime.date.today().isoformat()
print(f"Made by `tools/run-solver-benchmarks.sh` on {date}, commit `{commit}`, {cpu}, {cores} cores; "
      f"medians of {reps}, one thread.\n")
print("| what | shellik | goal |")
print("|---|---:|---|")
def full(name, label, goal):
    b = solver.get(name)
    if b is None:
        return
    print(f"| {label} | {ms_of(b):.0f} ms ({b.get('gn_iterations', 0):.0f} iterations, end energy {b.get('energy', 0):.3g}) | {goal} |")
full("FullRes/helix/block", "full-res helix, 612 vertices, to convergence", "")
lion_goal = "≤ 200 ms or ≤ 10 iterations through the hierarchy"
full("FullRes/lion/block", "full-res lion, 5k vertices, four feet moved, from the fitted blend", lion_goal)
full("FullRes/lion/hierarchical", "same, through the hierarchy (150 → 500 → 5k)", lion_goal)
for level, label in (("1", "150"), ("0", "500")):
    with_shadow = frame.get(f"Frame/solve/level:{level}")
    without = frame.get(f"Frame/solve_no_shadow/level:{level}")
    total = frame.get(f"Frame/total/level:{level}")
    if with_shadow is None or without is None:
        continue
    goal = "≤ 0.3 ms of solve" if label == "150" else ""
    print(f"| one frame of the baked lion at {label} vertices, solve + frames, one iteration + the shadow's "
          f"/ without the shadow | {ms_of(with_shadow):.3f} / {ms_of(without):.3f} ms | {goal} |")
    if total is not None:
        print(f"| same, the whole FrameJob with the fast CPU upsampler (5k render vertices) | {ms_of(total):.3f} ms | |")

# Fidelity: per set and level, the linear blend, cold, clean warm playback
# and the worst stress row (held-out mean error, % of the diagonal).
rows, current = {}, None
for line in open(fidelity_txt):
    if " frames, " in line and ":" in line:
        current = line.split(":")[0]
        continue
    p = line.split()
    if len(p) < 14 or not p[0][0].isdigit() or current is None:
        continue
    if p[1] == "linear":
        key, start, handles, mean, mx = "blend", "-", p[4], float(p[6]), float(p[7])
    else:
        key, start, handles, mean, mx = p[1], p[2], p[3], float(p[5]), float(p[6])
    if p[1] != "linear" and p[4] != "1":
        continue
    rows.setdefault((current, p[0]), []).append((key, start, handles, mean, mx))
print("\nFidelity (`bench_fidelity`): held-out mean / max vertex error, % of the diagonal; stress: the worst of "
      "rest+jump, cuts, reverse, 0.5x, 2x and dropped frames, scored against each played frame's truth.\n")
print("| set (level) | linear blend | shellik cold | shellik warm | worst stress row: mean (row) / largest max |")
print("|---|---:|---:|---:|---:|")
for (name, level), r in rows.items():
    get = lambda key, start, handles="feet": next(((m, x) for k, s, h, m, x in r if k == key and s == start and h == handles), None)
    blend, cold, warm = get("blend", "-"), get("shellik", "cold"), get("shellik", "warm")
    stress = [(m, s) for k, s, h, m, x in r if k == "shellik" and s not in ("cold", "warm") and h == "feet"]
    stress_max = max([x for k, s, h, m, x in r if k == "shellik" and s not in ("cold", "warm") and h == "feet"], default=None)
    if not (blend and cold and warm):
        continue
    worst = max(stress) if stress else None
    worst_text = f"{worst[0]:.3f} ({worst[1]}) / {stress_max:.1f}" if worst else "-"
    print(f"| {name} ({level}) | {blend[0]:.3f} / {blend[1]:.1f} | {cold[0]:.3f} / {cold[1]:.1f} | "
          f"{warm[0]:.3f} / {warm[1]:.1f} | {worst_text} |")
PY

if [ "$write_readme" = 1 ]; then
  python3 - "$root/docs/PERFORMANCE.md" "$root/docs/FIDELITY.md" "$build/solver-benchmarks.md" <<'PY'
import sys
performance, fidelity, table = sys.argv[1:4]
text = open(table).read().strip()
at = text.find("\nFidelity (")
solver, fidelity_rows = (text[:at], text[at + 1:]) if at >= 0 else (text, "")
def replace(path, marker, rows):
    doc = open(path).read()
    begin, end = f"<!-- {marker}:begin -->", f"<!-- {marker}:end -->"
    if begin not in doc or end not in doc:
        sys.exit(f"{path}: no {begin} ... {end} section")
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    open(path, "w").write(head + begin + "\n" + rows.strip() + "\n" + end + tail)
replace(performance, "solver-benchmarks", solver)
if fidelity_rows:
    replace(fidelity, "fidelity-table", fidelity_rows)
PY
  echo "docs/PERFORMANCE.md and docs/FIDELITY.md: the generated sections rewritten" >&2
fi

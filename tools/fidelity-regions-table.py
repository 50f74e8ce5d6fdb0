#!/usr/bin/env python3
"""The regions table of BENCHMARKS.md from `bench_fidelity --regions ... --json FILE` (issue 31).

    tools/fidelity-regions-table.py FILE [FILE ...]

One row per set and level: the linear blend, then shellik cold / warm (feet,
clean playback, first loop) at every region count in the files, each also as
a ratio to the blend, and the oracles (global α, and the regional one at the
largest region count). Held-out mean vertex error, % of the diagonal.
"""
import json
import sys


def main(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            rows += json.load(f)
    index = {}
    for r in rows:
        key = (r["set"], r["level"], r["method"], r["start"], r["handles"], r["script"], r["loop"], r["regions"])
        index.setdefault(key, r)
    sets = []
    for r in rows:
        if r["set"] not in sets:
            sets.append(r["set"])
    counts = sorted({r["regions"] for r in rows if r["method"] == "shellik"})
    head = "| set, level/vertices | blend | " + " | ".join(f"R={c} cold / warm" for c in counts) + " | oracle / regional |"
    print(head)
    print("|" + "---|" * (3 + len(counts)))
    for s in sets:
        levels = sorted({(r["level"], r["level_vertices"]) for r in rows if r["set"] == s})
        for level, vertices in levels:
            def get(method, start, regions):
                for R in ([regions] if regions is not None else counts):
                    r = index.get((s, level, method, start, "feet", "clean", 1, R))
                    if r is not None:
                        return r
                return None
            blend = get("linear", "-", None)
            cells = []
            for c in counts:
                cold, warm = get("shellik", "cold", c), get("shellik", "warm", c)
                if cold is None or warm is None:
                    cells.append("-")
                    continue
                cells.append(f"{cold['mean']:.3f} / {warm['mean']:.3f} ({cold['mean'] / blend['mean']:.2f} / "
                             f"{warm['mean'] / blend['mean']:.2f})")
            oracle = get("oracle", "cold", counts[0])
            regional = None
            for c in reversed(counts):
                regional = index.get((s, level, "oracle_regional", "cold", "feet", "clean", 1, c))
                if regional is not None:
                    break
            o = f"{oracle['mean']:.3f}" if oracle else "-"
            o += f" / {regional['mean']:.3f}" if regional else ""
            print(f"| {s}, {level}/{vertices} | {blend['mean']:.3f} | " + " | ".join(cells) + f" | {o} |")


if __name__ == "__main__":
    main(sys.argv[1:])

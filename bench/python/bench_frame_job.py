#!/usr/bin/env python3
"""FrameJob through the Python module, the frames of bench_frame's Frame/total.

    SHELLIK_BENCH_ASSET_OUT=lion.shk build/bench/bench_frame --benchmark_filter='Frame/total/level:1$'
    PYTHONPATH=build/python python3 bench/python/bench_frame_job.py lion.shk [--level 1] [--frames 3000]

The asset is the lion bench_frame bakes (levels 500 and 150, one handle per
foot), written by SHELLIK_BENCH_ASSET_OUT. As there: the feet circle around
their rest positions (radius 2% of the diagonal, one turn per 120 frames),
past ten frames of cold start, one Gauss-Newton iteration a frame
(frame_settings()), the render mesh's positions and normals upsampled. Per
frame Python writes the four targets into the Targets view and calls
FrameJob.run(). tools/run-python-benchmarks.sh runs both and compares.
"""
import argparse
import statistics
import sys
import time

import numpy as np

import shellik

FEET = ["foot_fl", "foot_fr", "foot_bl", "foot_br"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("asset")
    p.add_argument("--level", type=int, default=1)
    p.add_argument("--frames", type=int, default=3000)
    p.add_argument("--repetitions", type=int, default=5)
    args = p.parse_args()
    asset = shellik.Asset.load(args.asset)
    n = asset.render_vertex_count
    inst = shellik.Instance(asset, level=args.level)
    targets = shellik.Targets(asset, FEET)
    # The feet's rest positions, as bench_frame takes them (the render mesh's
    # vertex, in double: the level's rest positions of the handle vertex).
    rest = np.array([asset.handle_rest_centroid(f, 0) for f in FEET])
    r = 0.02 * asset.bbox_diagonal
    path = np.empty((120, 4, 3))
    for frame in range(120):
        a = 2 * np.pi * frame / 120.0
        for f in range(4):
            phase = a + f * np.pi / 2
            path[frame, f] = rest[f] + [0.0, r * (1 + np.sin(phase)), r * np.cos(phase)]
    positions = np.zeros((n, 3), np.float32)
    normals = np.zeros((n, 3), np.float32)
    job = shellik.FrameJob(inst, targets=targets, settings=shellik.frame_settings(), positions=positions,
                           normals=normals)
    frame = 0
    for _ in range(10):  # past the cold start
        targets.points[:] = path[frame % 120]
        inst.set_targets(targets)
        inst.solve(shellik.frame_settings())
        frame += 1
    wall, cpu = [], []
    for _ in range(args.repetitions):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(args.frames):
            targets.points[:] = path[frame % 120]
            job.run()
            frame += 1
        wall.append(1e6 * (time.perf_counter() - t0) / args.frames)
        cpu.append(1e6 * (time.process_time() - c0) / args.frames)
    # Google Benchmark's columns: Time (wall) and CPU (the process's), medians of the repetitions.
    print("Python FrameJob level %d: median %.0f us wall, %.0f us CPU per frame (wall min %.0f, max %.0f; "
          "%d x %d frames, %d render vertices)" % (args.level, statistics.median(wall), statistics.median(cpu),
                                                   min(wall), max(wall), args.repetitions, args.frames, n))
    return 0


if __name__ == "__main__":
    sys.exit(main())

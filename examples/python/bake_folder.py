#!/usr/bin/env python3
"""Bakes every glTF file of a folder into a shellik asset, with a progress bar.

    python3 bake_folder.py IN_FOLDER OUT_FOLDER [--jobs 2] [--levels 500,150]

Each IN_FOLDER/X.glb (or .gltf) becomes OUT_FOLDER/X.shk, baked with the
description IN_FOLDER/X.bake.json where there is one (the format of
shellik-bake -d; --levels overrides its levels). The bytes are those of
`shellik-bake X.glb -d X.bake.json -o X.shk`. A file that cannot be baked is
reported with the library's code and message, and the others are baked all
the same; the exit code is 1 if any failed. Bakes run on --jobs threads (the
module releases the GIL while it bakes).
"""
import argparse
import concurrent.futures
import os
import sys
import threading
import time

import shellik

# A bake's steps per level (bake.h): decimate, shell tables, binding, detail;
# plus weld, write and done.
STEPS_PER_LEVEL = 4


class ProgressBar:
    """One line on stderr: files done, the running files' current step."""

    def __init__(self, total, stream=sys.stderr):
        self.total, self.done, self.failed = total, 0, 0
        self.current = {}
        self.lock = threading.Lock()
        self.stream = stream
        self.start = time.monotonic()

    def step(self, name, step):
        with self.lock:
            self.current[name] = step
            self._draw()

    def finish(self, name, ok):
        with self.lock:
            self.current.pop(name, None)
            self.done += 1
            self.failed += 0 if ok else 1
            self._draw()

    def _draw(self):
        width = 30
        filled = int(width * self.done / max(1, self.total))
        running = ", ".join("%s: %s" % kv for kv in sorted(self.current.items()))
        line = "\r[%s%s] %d/%d %5.1fs %s" % ("#" * filled, "." * (width - filled), self.done, self.total,
                                             time.monotonic() - self.start, running)
        self.stream.write(line[:160].ljust(160) if self.stream.isatty() else line + "\n")
        self.stream.flush()


def bake_one(path, out_folder, levels, bar):
    name = os.path.splitext(os.path.basename(path))[0]
    description = os.path.splitext(path)[0] + ".bake.json"
    options = {"description": description} if os.path.exists(description) else {}
    if levels:
        options["levels"] = levels
    output = os.path.join(out_folder, name + ".shk")
    try:
        result = shellik.bake_file(path, output, progress=lambda step, fraction: bar.step(name, step), **options)
    except shellik.Error as e:
        bar.finish(name, False)
        return name, None, "%s (%s)" % (e.message, e.code.name)
    bar.finish(name, True)
    r = result.report
    return name, output, "%d vertices, %d examples, levels %s, %d bytes" % (
        r["render"]["vertices"], len(r["examples"]), ",".join(str(l["vertices"]) for l in r["levels"]),
        len(result.data))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input", help="folder of .glb / .gltf files")
    parser.add_argument("output", help="folder for the .shk assets (made if missing)")
    parser.add_argument("--jobs", type=int, default=2, help="files baked at once (threads)")
    parser.add_argument("--levels", default="", help="coarse vertex counts, e.g. 500,150 (default: each file's)")
    args = parser.parse_args(argv)
    files = sorted(os.path.join(args.input, f) for f in os.listdir(args.input)
                   if f.lower().endswith((".glb", ".gltf")))
    if not files:
        print("bake_folder: no .glb or .gltf in %s" % args.input, file=sys.stderr)
        return 1
    os.makedirs(args.output, exist_ok=True)
    levels = [int(v) for v in args.levels.split(",") if v] if args.levels else None
    bar = ProgressBar(len(files))
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        results = list(pool.map(lambda p: bake_one(p, args.output, levels, bar), files))
    print(file=sys.stderr)
    for name, output, text in results:
        print("%s %s: %s" % ("ok    " if output else "FAILED", name, text))
    return 1 if any(output is None for _, output, _ in results) else 0


if __name__ == "__main__":
    sys.exit(main())

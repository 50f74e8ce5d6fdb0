# Live posing of the project's creature, headless: imported with its bake
# description (handles, frozen torso, painted inertia), baked, posed on the
# 150-vertex level by 100 moves of a foot's empty. Each move: the empty is
# moved, the depsgraph update solves (FrameJob: solve + render mesh) and
# writes the pose key, a second update evaluates the mesh. Checks that every
# move solved once and that the mesh is the runtime's for the same targets;
# prints the times per move (BENCHMARKS.md, "Python and Blender"). Timings
# are printed, never asserted. SHELLIK_LIVE_MOVES sets the move count.
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bpy  # noqa: E402
import numpy as np  # noqa: E402

from blender_support import (CONTENT, check, empty_scene, evaluated_positions, install_addon,  # noqa: E402
                             key_positions, replay, save_blend)

glb = os.path.join(CONTENT, "creature.glb")
if not os.path.exists(glb):
    print("SKIPPED: no creature.glb in SHELLIK_CONTENT_DIR=%r" % CONTENT)
    sys.exit(77)
moves = int(os.environ.get("SHELLIK_LIVE_MOVES", "100"))

empty_scene()
addon = install_addon()
check(bpy.ops.shellik.import_examples(filepath=glb) == {'FINISHED'}, "import the creature with its description")
obj = bpy.context.view_layer.objects.active
check(obj.shellik.frozen_group == "torso" and obj.shellik.inertia_group == "inertia", "frozen torso, painted inertia")
empties = addon.session.handle_empties(obj)
check([e.shellik_handle.name for e in empties] == ["foot_bl", "foot_br", "foot_fl", "foot_fr"], "four feet")
save_blend("creature")
t = time.perf_counter()
check(bpy.ops.shellik.bake() == {'FINISHED'}, obj.shellik.last_report)
bake_s = time.perf_counter() - t
check(bpy.ops.shellik.pose() == {'FINISHED'}, obj.shellik.last_report)
s = addon.session.get(obj)
check(s.instance.level == 1 and s.asset.level_vertex_count(1) == 150, "posing the 150-vertex level")

foot = next(e for e in empties if e.shellik_handle.name == "foot_fl")
start = np.array(foot.location)
diag = s.asset.bbox_diagonal
solves = len(s.history)
totals, first_update = [], []
for i in range(moves):
    a = 2 * np.pi * i / 50.0
    p = start + 0.04 * diag * np.array([0.0, 1.0 + np.sin(a), np.cos(a) - 1.0])
    t0 = time.perf_counter()
    foot.location = p.tolist()
    bpy.context.view_layer.update()  # the handler: targets, FrameJob, pose key
    t1 = time.perf_counter()
    bpy.context.view_layer.update()  # the mesh evaluated with the new pose
    t2 = time.perf_counter()
    first_update.append(1000 * (t1 - t0))
    totals.append(1000 * (t2 - t0))
check(len(s.history) == solves + moves, "every move solved once")
expected = replay(addon, s)
check(np.array_equal(key_positions(obj, "shellik_pose"), expected), "the pose key is the runtime's upsample")
check(np.array_equal(evaluated_positions(obj), expected), "the evaluated mesh shows it")
job = s.solve_ms[-moves:]


def summary(values):
    v = sorted(values)
    return "mean %.2f, median %.2f, p95 %.2f, max %.2f ms" % (
        statistics.mean(v), statistics.median(v), v[int(0.95 * (len(v) - 1))], v[-1])


print("BENCHMARK live posing, creature level 1 (150 vertices, %d render vertices), %d moves, %d iterations a move"
      % (s.asset.render_vertex_count, moves, obj.shellik.iterations))
print("BENCHMARK   moved -> mesh evaluated: " + summary(totals))
print("BENCHMARK   moved -> pose key written (depsgraph update with the solve): " + summary(first_update))
print("BENCHMARK   FrameJob + foreach_set alone: " + summary(job))
print("BENCHMARK   bake (levels %s): %.1f s" % (obj.shellik.levels, bake_s))
print("PASSED")

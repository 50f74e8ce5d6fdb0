# Refused bakes, headless: a mesh the shell cannot use (a loose vertex, which
# Blender's Select Non Manifold finds) and a missing vertex group are
# reported and change nothing: no file written, an old asset kept, the mesh
# and its shape keys as they were.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bpy  # noqa: E402
import numpy as np  # noqa: E402

from blender_support import check, empty_scene, install_addon, key_positions, save_blend, tube  # noqa: E402

empty_scene()
addon = install_addon()
ops = addon.operators


def snapshot(obj):
    keys = [kb.name for kb in obj.data.shape_keys.key_blocks]
    return keys, [key_positions(obj, k).tobytes() for k in keys], len(obj.data.vertices), len(obj.vertex_groups)


def run(op):
    """An operator's result; an ERROR report raises RuntimeError from bpy.ops in background mode."""
    try:
        return op()
    except RuntimeError as e:
        print("reported: %s" % e)
        return {'CANCELLED'}


def files():
    return sorted(f for f in os.listdir(os.path.dirname(bpy.data.filepath)) if not f.endswith(".blend"))


rest, tris, poses, names = tube()
# A loose vertex (no face uses it) far from the tube.
loose_rest = np.vstack([rest, [[3.0, 3.0, 3.0]]])
loose_poses = [np.vstack([p, [[3.0, 3.0, 3.0]]]) for p in poses]
bad = ops.build_mesh("Loose", loose_rest, tris, loose_poses, names)
good = ops.build_mesh("Good", rest, tris, poses, names)
for o in (bad, good):
    bpy.context.scene.collection.objects.link(o)
    o.shellik.levels = "100"
save_blend("refusals")

for o in (bad, good):
    bpy.context.view_layer.objects.active = o
    bpy.ops.shellik.add_handle(indices="%d" % (len(rest) - 1))

# 1. The loose vertex: the baker refuses the mesh.
bpy.context.view_layer.objects.active = bad
before = snapshot(bad)
result = run(bpy.ops.shellik.bake)
check(result == {'CANCELLED'}, "a mesh with a loose vertex is refused")
check("isolated vertex" in bad.shellik.last_report and str(len(rest)) in bad.shellik.last_report,
      "the report names the problem and the vertex: " + bad.shellik.last_report)
check(snapshot(bad) == before, "the mesh and its shape keys are unchanged")
check(files() == [], "no file written")

# 2. A missing group, after a good bake: the old asset stays.
bpy.context.view_layer.objects.active = good
check(bpy.ops.shellik.bake() == {'FINISHED'}, "the good mesh bakes")
written = files()
check(written == ["Good.bake.json", "Good.glb", "Good.shk"], "asset, glTF and description: %s" % written)
old = {f: open(os.path.join(os.path.dirname(bpy.data.filepath), f), "rb").read() for f in written}
for prop in ("frozen_group", "inertia_group", "stiffness_group"):
    setattr(good.shellik, prop, "missing")
    before = snapshot(good)
    check(run(bpy.ops.shellik.bake) == {'CANCELLED'}, "a missing %s is refused" % prop)
    check("no vertex group named 'missing'" in good.shellik.last_report, good.shellik.last_report)
    check(snapshot(good) == before, "the mesh is unchanged")
    check({f: open(os.path.join(os.path.dirname(bpy.data.filepath), f), "rb").read() for f in files()} == old,
          "the asset, glTF and description are the old ones")
    setattr(good.shellik, prop, "")

# 3. Posing an unbaked mesh is refused, saying why.
bpy.context.view_layer.objects.active = bad
check(run(bpy.ops.shellik.pose) == {'CANCELLED'} and "bake" in bad.shellik.last_report,
      "posing without an asset: " + bad.shellik.last_report)
check(addon.session.get(bad) is None, "no session left behind")
print("PASSED")

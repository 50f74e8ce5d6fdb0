# The add-on end to end, headless: a mesh with shape keys, a frozen group,
# handles added, baked (the bytes of shellik-bake for the .glb and
# .bake.json it leaves beside the asset), posed by moving the empties (the
# mesh equals the runtime's upsample for the same targets), played in the
# dynamic mode, baked to shape keys and exported as glTF.
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bpy  # noqa: E402
import numpy as np  # noqa: E402

from blender_support import (BAKE, TMP, check, empty_scene, evaluated_positions, install_addon,  # noqa: E402
                             key_positions, replay, save_blend, tube)

empty_scene()
addon = install_addon()
shellik = addon.lib.shellik
ops = addon.operators

rest, tris, poses, names = tube()
obj = ops.build_mesh("Tube", rest, tris, poses, names)
bpy.context.scene.collection.objects.link(obj)
bpy.context.view_layer.objects.active = obj
obj.select_set(True)
around = 12
bottom = list(range(around))
group = obj.vertex_groups.new(name="base")
group.add(bottom, 1.0, 'REPLACE')
obj.shellik.frozen_group = "base"
obj.shellik.levels = "120"
top = [len(rest) - around, len(rest) - around // 2]
check(bpy.ops.shellik.add_handle(indices="%d,%d" % tuple(top)) == {'FINISHED'}, "add handles")
empties = addon.session.handle_empties(obj)
check(len(empties) == 2 and np.allclose(empties[0].location, rest[top[0]], atol=1e-6), "an empty at each vertex")

blend = save_blend("tube")
check(bpy.ops.shellik.bake() == {'FINISHED'}, "bake: " + obj.shellik.last_report)
stem = os.path.join(os.path.dirname(blend), obj.name)  # beside the .blend, named after the object
for ext in (".shk", ".glb", ".bake.json"):
    check(os.path.exists(stem + ext), "the bake wrote " + os.path.basename(stem + ext))
with open(stem + ".shk", "rb") as f:
    baked = f.read()
cli = os.path.join(TMP, "cli.shk")
subprocess.run([BAKE, stem + ".glb", "-d", stem + ".bake.json", "-o", cli, "-q"], check=True)
with open(cli, "rb") as f:
    check(f.read() == baked, "Blender's asset has the bytes of shellik-bake for the same input")
asset = shellik.Asset(baked)
check(asset.example_names == names and asset.render_vertex_count == len(rest), "examples and vertices")
check(asset.handle_frozen("base"), "the frozen group is a frozen handle")

# Pose: move the empties in steps, as a drag does.
check(bpy.ops.shellik.pose() == {'FINISHED'}, "pose: " + obj.shellik.last_report)
s = addon.session.get(obj)
solves = len(s.history)
for step in range(1, 11):
    empties[0].location = (rest[top[0]] + [0.05 * step, 0.0, -0.02 * step]).tolist()
    if step % 2 == 0:
        empties[1].location = (rest[top[1]] + [0.04 * step, 0.01 * step, 0.0]).tolist()
    bpy.context.view_layer.update()
check(len(s.history) == solves + 10, "one solve per move (%d)" % (len(s.history) - solves))
bpy.context.view_layer.update()
posed = key_positions(obj, "shellik_pose")
expected = replay(addon, s)
check(np.array_equal(posed, expected), "the mesh's pose key is the runtime's upsample for the same targets")
check(np.array_equal(evaluated_positions(obj), expected), "the evaluated mesh shows it")
local = np.array(empties[0].matrix_world.translation)  # the mesh sits at the origin
check(np.abs(posed[top[0]] - local).max() < 1e-5, "the handle vertex is at its empty")
check(np.abs(posed - rest).max() > 0.1, "the mesh moved")
check(np.abs(posed[bottom] - rest[bottom]).max() < 1e-6, "the frozen group stayed")

# Key frames on the timeline drive the empties; the dynamic mode on playback.
scene = bpy.context.scene
scene.frame_start, scene.frame_end = 1, 12
e = empties[0]
for f, dx in ((1, 0.0), (6, 0.4), (12, 0.4)):
    e.location = (rest[top[0]] + [dx, 0.0, 0.0]).tolist()
    e.keyframe_insert("location", frame=f)
obj.shellik.dynamics = True
obj.shellik.mass = 1.0
obj.shellik.damping = 1.0
check(bpy.ops.shellik.bake_shape_keys() == {'FINISHED'}, "bake frames to shape keys: " + obj.shellik.last_report)
keys = [kb.name for kb in obj.data.shape_keys.key_blocks if kb.name.startswith("shellik_frame_")]
check(len(keys) == 12, "one shape key per frame (%d)" % len(keys))
f6, f8 = key_positions(obj, "shellik_frame_0006"), key_positions(obj, "shellik_frame_0008")
check(np.isfinite(f6).all() and np.abs(f8 - f6).max() > 1e-4,
      "after the handle stops (frame 6) the dynamic mode keeps moving the body")
frames_glb = os.path.join(TMP, "frames.glb")
check(bpy.ops.shellik.export_gltf(filepath=frames_glb) == {'FINISHED'}, "export played frames")
back = shellik.import_pose_set(frames_glb)
check(len(back["examples"]) == 12 and np.abs(back["examples"][7] - f8).max() < 1e-6,
      "the glTF holds the played frames as morph targets")

# The asset baked with the new keys present is the same asset (the add-on's keys are not examples).
check(bpy.ops.shellik.bake() == {'FINISHED'}, "bake again with the pose and frame keys present")
with open(stem + ".shk", "rb") as f:
    check(f.read() == baked, "the add-on's own shape keys are not examples")
bpy.ops.shellik.stop_pose()
print("PASSED")

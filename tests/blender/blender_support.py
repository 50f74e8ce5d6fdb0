# Shared by the headless Blender tests (run_blender_test.sh runs each one).
import os
import sys

import bpy
import numpy as np

TMP = os.environ.get("SHELLIK_TEST_TMP") or "/tmp"
CONTENT = os.environ.get("SHELLIK_CONTENT_DIR", "")
BAKE = os.environ.get("SHELLIK_BAKE", "")


def install_addon():
    """Installs the add-on from its zip into this run's own user folder, as a user would."""
    zip_path = os.environ["SHELLIK_ADDON_ZIP"]
    assert os.path.exists(zip_path), zip_path
    bpy.ops.preferences.addon_install(filepath=zip_path)
    bpy.ops.preferences.addon_enable(module="shellik_blender")
    import shellik_blender
    return shellik_blender


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def save_blend(name):
    folder = os.path.join(TMP, "work")  # TMP also holds the run's Blender user folders
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, name + ".blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return path


def tube(rings=24, around=12, length=2.0, radius=0.25):
    """An open tube along z: (rest, triangles, [bend, twist], names)."""
    z = np.linspace(0.0, length, rings)
    a = np.linspace(0.0, 2 * np.pi, around, endpoint=False)
    zz, aa = np.meshgrid(z, a, indexing="ij")
    rest = np.stack([radius * np.cos(aa), radius * np.sin(aa), zz], axis=-1).reshape(-1, 3)
    tris = []
    for r in range(rings - 1):
        for k in range(around):
            v0, v1 = r * around + k, r * around + (k + 1) % around
            v2, v3 = v0 + around, v1 + around
            tris += [(v0, v1, v3), (v0, v3, v2)]
    t = rest[:, 2] / length
    bend = rest.copy()
    bend[:, 0] += 0.6 * t ** 2  # the tip swings sideways
    bend[:, 2] -= 0.2 * t ** 3
    twist = rest.copy()
    phi = 1.2 * t
    twist[:, 0] = rest[:, 0] * np.cos(phi) - rest[:, 1] * np.sin(phi)
    twist[:, 1] = rest[:, 0] * np.sin(phi) + rest[:, 1] * np.cos(phi)
    return rest, np.array(tris, dtype=np.int32), [bend, twist], ["bend", "twist"]


def key_positions(obj, name):
    kb = obj.data.shape_keys.key_blocks[name]
    co = np.empty(3 * len(kb.data), dtype=np.float32)
    kb.data.foreach_get("co", co)
    return co.reshape(-1, 3)


def evaluated_positions(obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = obj.evaluated_get(depsgraph).data
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def replay(addon, session):
    """The session's solves again, on a fresh Instance of the asset file: the positions the runtime gives."""
    shellik = addon.lib.shellik
    inst = shellik.Instance(shellik.Asset.load(addon.session.asset_path_of(session.obj)), level=session.instance.level)
    targets = shellik.Targets(inst.asset, session.targets.handles)
    positions = np.zeros((inst.asset.render_vertex_count, 3), dtype=np.float32)
    job = shellik.FrameJob(inst, targets=targets, positions=positions)
    for points, settings in session.history:
        targets.points[:] = points
        job.settings = settings
        job.run()
    return positions


def check(condition, message):
    if not condition:
        print("FAILED: " + message)
        sys.exit(1)
    print("ok: " + message)

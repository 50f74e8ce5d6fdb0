# The add-on's operators: import examples, bake, add handles, pose, bake the
# played frames to shape keys, export them as glTF. Every operator checks
# everything before it changes anything; a refusal is reported in Blender's
# report area (and in obj.shellik.last_report) and leaves the scene and the
# files as they were.
import json
import os
import shutil
import tempfile

import bpy
import numpy as np
from bpy.props import StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import mesh_io, session
from .lib import shellik


def _mesh_object(context):
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        obj = next((o for o in context.selected_objects if o.type == 'MESH'), None)
    return obj


def _fail(op, obj, message):
    if obj is not None:
        obj.shellik.last_report = message
    op.report({'ERROR'}, message)
    return {'CANCELLED'}


def _parse_indices(text, count, what):
    try:
        values = [int(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise ValueError("%s: '%s' is not a list of vertex indices" % (what, text))
    bad = [v for v in values if v < 0 or v >= count]
    if bad:
        raise ValueError("%s: vertex %d is not in the mesh (%d vertices)" % (what, bad[0], count))
    return values


def _levels(text):
    try:
        return [int(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise ValueError("levels: '%s' is not a list of vertex counts such as 500,150" % text)


def collect_bake_input(context, obj):
    """Everything a bake reads from Blender, checked: (rest, triangles, names, poses, attributes, description)."""
    s = obj.shellik
    mesh = obj.data
    n = len(mesh.vertices)
    triangles = mesh_io.triangles_of(mesh)
    if n == 0 or len(triangles) == 0:
        raise ValueError("%s has no faces" % obj.name)
    rest = mesh_io.rest_of(obj)
    if s.source == 'SHAPE_KEYS':
        names, poses = mesh_io.shape_key_examples(obj)
        if not poses:
            raise ValueError("%s has no shape keys besides the Basis: they are the example poses" % obj.name)
    else:
        if s.action is None:
            raise ValueError("choose the action whose frames are the examples")
        frames = list(range(s.frame_start, s.frame_end + 1, s.frame_step))
        if not frames:
            raise ValueError("no frames between %d and %d" % (s.frame_start, s.frame_end))
        names, poses = mesh_io.action_examples(context, obj, s.action, frames)
    description = {"levels": _levels(s.levels), "handles": []}
    if s.regions > 1:
        description["regions"] = s.regions
    attributes = {}
    if s.stiffness_group:
        w = mesh_io.vertex_group_weights(obj, s.stiffness_group, 0.0)
        if w is None:
            raise ValueError("no vertex group named '%s' (the stiffness group)" % s.stiffness_group)
        attributes["_STIFFNESS"] = (1.0 + w * (s.stiffness_max - 1.0)).astype(np.float32)
        description["stiffness_attribute"] = "_STIFFNESS"
    if s.inertia_group:
        w = mesh_io.vertex_group_weights(obj, s.inertia_group, 0.0)
        if w is None:
            raise ValueError("no vertex group named '%s' (the inertia group)" % s.inertia_group)
        attributes["_INERTIA"] = np.clip(w, 0.0, 1.0).astype(np.float32)
        description["inertia_attribute"] = "_INERTIA"
    seen = set()
    for e in session.handle_empties(obj):
        h = e.shellik_handle
        if h.name in seen:
            continue
        seen.add(h.name)
        description["handles"].append({"name": h.name, "vertices": _parse_indices(h.vertices, n, "handle " + h.name)})
    if s.frozen_group:
        w = mesh_io.vertex_group_weights(obj, s.frozen_group, 0.0)
        if w is None:
            raise ValueError("no vertex group named '%s' (the frozen group)" % s.frozen_group)
        frozen = np.flatnonzero(w > 0.5).tolist()
        if not frozen:
            raise ValueError("the frozen group '%s' has no vertex of weight above 0.5" % s.frozen_group)
        description["handles"].append({"name": s.frozen_group, "frozen": True, "vertices": frozen})
    if not any(not h.get("frozen") for h in description["handles"]):
        raise ValueError("no handles: select vertices and Add handle first")
    return rest, triangles, names, poses, attributes, description


def bake_object(context, obj, progress=None):
    """Bakes obj into its asset (and the .glb and .bake.json beside it). Returns the BakeResult."""
    path = session.asset_path_of(obj)
    if not path:
        raise ValueError("save the .blend first (the asset is written beside it), or set the asset path")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError("no folder '%s' for the asset" % folder)
    rest, triangles, names, poses, attributes, description = collect_bake_input(context, obj)
    stem = os.path.splitext(os.path.abspath(path))[0]
    with tempfile.TemporaryDirectory(prefix="shellik-bake-") as tmp:
        glb = os.path.join(tmp, "examples.glb")
        desc = os.path.join(tmp, "examples.bake.json")
        # The examples as glTF and the description: exactly what
        # `shellik-bake X.glb -d X.bake.json -o X.shk` bakes, bit for bit.
        shellik.export_glb(glb, rest, triangles, poses, example_names=names, attributes=attributes)
        with open(desc, "w") as f:
            json.dump(description, f, indent=2)
            f.write("\n")
        result = shellik.bake_file(glb, description=desc, progress=progress)
        result.write(path)
        if obj.shellik.keep_sources:
            shutil.copyfile(glb, stem + ".glb")
            shutil.copyfile(desc, stem + ".bake.json")
    return result


class SHELLIK_OT_bake(bpy.types.Operator):
    """Bake the mesh's examples and handles into a shellik asset (.shk) beside the .blend"""
    bl_idname = "shellik.bake"
    bl_label = "Bake"
    bl_options = {'REGISTER'}

    def execute(self, context):
        obj = _mesh_object(context)
        if obj is None:
            return _fail(self, None, "select a mesh")
        if obj.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')
        was_posing = session.get(obj) is not None
        wm = context.window_manager
        wm.progress_begin(0, 1)
        steps = []

        def progress(step, fraction):
            steps.append(step)
            wm.progress_update(min(0.99, 0.05 * len(steps)) if fraction < 1 else 1.0)
            print("shellik: bake: %s" % step)
        try:
            result = bake_object(context, obj, progress)
        except Exception as e:  # shellik.Error (a ValueError) or a check above
            return _fail(self, obj, "bake refused: %s" % e)
        finally:
            wm.progress_end()
        r = result.report
        message = "baked %s: %d render vertices, %d examples, %d handles, levels %s (%d bytes)" % (
            session.asset_path_of(obj), r["render"]["vertices"], len(r["examples"]), r["handles"],
            ", ".join(str(l["vertices"]) for l in r["levels"]), len(result.data))
        obj.shellik.last_report = message
        self.report({'INFO'}, message)
        if was_posing:
            session.start(obj)
        return {'FINISHED'}


class SHELLIK_OT_add_handle(bpy.types.Operator):
    """Put a handle empty at each selected vertex (bake again to use new handles)"""
    bl_idname = "shellik.add_handle"
    bl_label = "Add handle"
    bl_options = {'REGISTER', 'UNDO'}

    indices: StringProperty(name="Vertices", default="",
                            description="V,V,...: these vertices instead of the selection (scripts)")

    def execute(self, context):
        obj = _mesh_object(context)
        if obj is None:
            return _fail(self, None, "select a mesh")
        back_to_edit = obj.mode == 'EDIT'
        if back_to_edit:
            bpy.ops.object.mode_set(mode='OBJECT')  # the selection reaches the mesh
        mesh = obj.data
        n = len(mesh.vertices)
        try:
            if self.indices:
                chosen = _parse_indices(self.indices, n, "vertices")
            else:
                selected = np.zeros(n, dtype=bool)
                mesh.vertices.foreach_get("select", selected)
                chosen = np.flatnonzero(selected).tolist()
        except ValueError as e:
            return _fail(self, obj, str(e))
        if not chosen:
            return _fail(self, obj, "no vertex selected: select the vertices to drive in Edit Mode")
        kb = mesh.shape_keys.key_blocks.get(mesh_io.POSE_KEY) if mesh.shape_keys else None
        co = mesh_io.positions_of(kb.data) if kb is not None and session.get(obj) else mesh_io.rest_of(obj)
        size = 0.03 * float(np.linalg.norm(co.max(axis=0) - co.min(axis=0)))
        existing = {e.shellik_handle.name for e in session.handle_empties(obj)}
        collection = obj.users_collection[0] if obj.users_collection else context.scene.collection
        added = []
        for v in chosen:
            name = "vertex_%d" % v
            if name in existing:
                continue
            e = bpy.data.objects.new("%s.%s" % (obj.name, name), None)
            e.empty_display_type = 'SPHERE'
            e.empty_display_size = size
            e.parent = obj
            e.location = co[v].tolist()
            e.shellik_handle.mesh = obj
            e.shellik_handle.name = name
            e.shellik_handle.vertices = str(v)
            collection.objects.link(e)
            added.append(e.name)
        if back_to_edit:
            bpy.ops.object.mode_set(mode='EDIT')
        message = "added %d handle(s)%s" % (len(added), "; bake again to pose them" if added else "")
        obj.shellik.last_report = message
        self.report({'INFO'}, message)
        return {'FINISHED'}


class SHELLIK_OT_pose(bpy.types.Operator):
    """Pose by example: moving the handle empties solves and updates the mesh live"""
    bl_idname = "shellik.pose"
    bl_label = "Pose by example"

    def execute(self, context):
        obj = _mesh_object(context)
        if obj is None:
            return _fail(self, None, "select a mesh")
        if obj.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')
        try:
            s = session.start(obj)
        except Exception as e:
            session.stop(obj)
            return _fail(self, obj, "pose: %s" % e)
        message = "posing %s with %d handles on level %d (%d vertices)" % (
            obj.name, len(s.empties), s.instance.level, s.asset.level_vertex_count(s.instance.level))
        if s.ignored:
            message += "; %d new handle(s) not in the asset: bake again" % len(s.ignored)
        obj.shellik.last_report = message
        self.report({'INFO'}, message)
        return {'FINISHED'}


class SHELLIK_OT_stop_pose(bpy.types.Operator):
    """Stop posing (the last pose stays in the shellik_pose shape key)"""
    bl_idname = "shellik.stop_pose"
    bl_label = "Stop posing"

    def execute(self, context):
        obj = _mesh_object(context)
        if obj is not None:
            session.stop(obj)
        return {'FINISHED'}


def _played_frames(context, obj):
    """Plays the scene's frame range through the session; (frame numbers, [positions])."""
    s = session.get(obj)
    if s is None:
        raise ValueError("start posing first")
    scene = context.scene
    frames, poses = [], []
    saved = scene.frame_current
    # From the start, as a playback: the same frames every time (the dynamic
    # mode's velocities begin at rest).
    s.instance.reset()
    s.last_frame = None
    for f in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(f)  # the frame handler solves
        frames.append(f)
        poses.append(s.positions.copy())
    scene.frame_set(saved)
    return frames, poses


class SHELLIK_OT_bake_shape_keys(bpy.types.Operator):
    """Play the scene's frame range and keep each frame's pose as a shape key, keyed on its frame"""
    bl_idname = "shellik.bake_shape_keys"
    bl_label = "Bake frames to shape keys"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        obj = _mesh_object(context)
        try:
            frames, poses = _played_frames(context, obj)
        except Exception as e:
            return _fail(self, obj, str(e))
        pose_index = obj.active_shape_key_index
        for f, p in zip(frames, poses):
            name = "%s%04d" % (mesh_io.FRAME_KEY_PREFIX, f)
            old = obj.data.shape_keys.key_blocks.get(name)
            if old is not None:
                obj.shape_key_remove(old)
            kb = obj.shape_key_add(name=name, from_mix=False)
            mesh_io.write_positions(kb, p)
            for frame, value in ((f - 1, 0.0), (f, 1.0), (f + 1, 0.0)):
                kb.value = value
                kb.keyframe_insert("value", frame=frame)
        obj.active_shape_key_index = pose_index
        message = "baked %d frames to shape keys %s%04d..%04d" % (len(frames), mesh_io.FRAME_KEY_PREFIX,
                                                                  frames[0], frames[-1])
        obj.shellik.last_report = message
        self.report({'INFO'}, message)
        return {'FINISHED'}


class SHELLIK_OT_export_gltf(bpy.types.Operator, ExportHelper):
    """Play the scene's frame range and write the frames as glTF morph targets (what shellik-bake reads)"""
    bl_idname = "shellik.export_gltf"
    bl_label = "Export played frames (.glb)"
    filename_ext = ".glb"
    filter_glob: StringProperty(default="*.glb", options={'HIDDEN'})

    def execute(self, context):
        obj = _mesh_object(context)
        try:
            frames, poses = _played_frames(context, obj)
            shellik.export_glb(self.filepath, mesh_io.rest_of(obj), mesh_io.triangles_of(obj.data), poses,
                               example_names=["frame_%04d" % f for f in frames])
        except Exception as e:
            return _fail(self, obj, "export: %s" % e)
        message = "wrote %d frames to %s" % (len(frames), self.filepath)
        obj.shellik.last_report = message
        self.report({'INFO'}, message)
        return {'FINISHED'}


def build_mesh(name, rest, triangles, examples, example_names):
    """A mesh object with shape keys, made through foreach_set."""
    mesh = bpy.data.meshes.new(name)
    n, m = len(rest), len(triangles)
    mesh.vertices.add(n)
    mesh.vertices.foreach_set("co", np.asarray(rest, dtype=np.float32).ravel())
    mesh.loops.add(3 * m)
    mesh.loops.foreach_set("vertex_index", np.asarray(triangles, dtype=np.int32).ravel())
    mesh.polygons.add(m)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * m, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(m, 3, dtype=np.int32))
    mesh.update(calc_edges=True)
    obj = bpy.data.objects.new(name, mesh)
    obj.shape_key_add(name="Basis", from_mix=False)
    for pose, pose_name in zip(examples, example_names):
        kb = obj.shape_key_add(name=pose_name, from_mix=False)
        mesh_io.write_positions(kb, np.asarray(pose, dtype=np.float32))
    return obj


def _add_group(obj, name, weights):
    """A vertex group with these per-vertex weights (vertices of weight 0 left out)."""
    group = obj.vertex_groups.new(name=name)
    w = np.asarray(weights, dtype=np.float32)
    for value in np.unique(w[w > 0]):
        group.add(np.flatnonzero(w == value).tolist(), float(value), 'REPLACE')
    return group


def import_examples(context, path):
    """A .glb pose set (shellik's importer: the vertex order shellik-bake sees) and, when a
    X.bake.json lies beside X.glb, its levels, handles (empties), frozen region and painted groups."""
    data = shellik.import_pose_set(path)
    name = os.path.splitext(os.path.basename(path))[0]
    obj = build_mesh(name, data["rest"], data["triangles"], data["examples"], data["names"])
    # glTF's up is +Y, Blender's +Z: the object is turned and its mesh kept as
    # the baker reads it (targets are taken in the mesh's own space).
    obj.rotation_euler = (np.pi / 2, 0.0, 0.0)
    context.scene.collection.objects.link(obj)
    desc_path = os.path.splitext(path)[0] + ".bake.json"
    handles = 0
    if os.path.exists(desc_path):
        with open(desc_path) as f:
            desc = json.load(f)
        if desc.get("levels"):
            obj.shellik.levels = ",".join(str(v) for v in desc["levels"])
        attributes = data["attributes"]
        if desc.get("inertia_attribute") in attributes:
            _add_group(obj, "inertia", attributes[desc["inertia_attribute"]])
            obj.shellik.inertia_group = "inertia"
        if desc.get("stiffness_attribute") in attributes:
            s = np.asarray(attributes[desc["stiffness_attribute"]], dtype=np.float64)
            top = max(float(s.max()), 1.0 + 1e-6)
            _add_group(obj, "stiffness", np.clip((s - 1.0) / (top - 1.0), 0.0, 1.0))
            obj.shellik.stiffness_group = "stiffness"
            obj.shellik.stiffness_max = top
        context.view_layer.objects.active = obj
        rest = np.asarray(data["rest"])
        size = 0.03 * float(np.linalg.norm(rest.max(axis=0) - rest.min(axis=0)))
        for h in desc.get("handles", []):
            vertices = h.get("vertices")
            if not vertices:
                continue  # node and attribute handles: add them by hand
            if h.get("frozen"):
                w = np.zeros(len(rest), dtype=np.float32)
                w[vertices] = 1.0
                _add_group(obj, h["name"], w)
                obj.shellik.frozen_group = h["name"]
                continue
            e = bpy.data.objects.new("%s.%s" % (obj.name, h["name"]), None)
            e.empty_display_type = 'SPHERE'
            e.empty_display_size = size
            e.parent = obj
            e.location = rest[vertices].mean(axis=0).tolist()
            e.shellik_handle.mesh = obj
            e.shellik_handle.name = h["name"]
            e.shellik_handle.vertices = ",".join(str(v) for v in vertices)
            context.scene.collection.objects.link(e)
            handles += 1
    context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj, handles


class SHELLIK_OT_import_examples(bpy.types.Operator, ImportHelper):
    """Import a pose set (.glb, morph targets as shape keys) as shellik's baker reads it, with the
    handles, frozen region and painted groups of a X.bake.json beside it"""
    bl_idname = "shellik.import_examples"
    bl_label = "Import shellik examples (.glb)"
    filename_ext = ".glb"
    filter_glob: StringProperty(default="*.glb;*.gltf", options={'HIDDEN'})

    def execute(self, context):
        try:
            obj, handles = import_examples(context, self.filepath)
        except Exception as e:
            return _fail(self, None, "import: %s" % e)
        message = "imported %s: %d vertices, %d shape keys, %d handles" % (
            obj.name, len(obj.data.vertices), len(obj.data.shape_keys.key_blocks) - 1, handles)
        obj.shellik.last_report = message
        self.report({'INFO'}, message)
        return {'FINISHED'}


classes = (SHELLIK_OT_bake, SHELLIK_OT_add_handle, SHELLIK_OT_pose, SHELLIK_OT_stop_pose,
           SHELLIK_OT_bake_shape_keys, SHELLIK_OT_export_gltf, SHELLIK_OT_import_examples)


def _menu_import(self, context):
    self.layout.operator(SHELLIK_OT_import_examples.bl_idname, text="shellik examples (.glb)")


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_import.append(_menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu_import)
    for c in reversed(classes):
        bpy.utils.unregister_class(c)

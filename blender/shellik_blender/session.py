# Posing by example: one Session per posed mesh. Moving a handle empty (in
# the viewport, or by its keyframes on the timeline) sets the targets, runs
# one FrameJob (solve + render mesh) and writes the mesh's shellik_pose shape
# key in one foreach_set.
import os
import time

import bpy
import numpy as np

from . import mesh_io
from .lib import shellik

_sessions = {}  # mesh object name -> Session


def handle_empties(obj):
    """The empties that drive `obj` (shellik_handle.mesh is obj), sorted by name."""
    return sorted((o for o in bpy.data.objects if o.type == 'EMPTY' and o.shellik_handle.mesh == obj),
                  key=lambda o: o.name)


def asset_path_of(obj):
    s = obj.shellik
    if s.asset_path:
        return bpy.path.abspath(s.asset_path)
    if not bpy.data.filepath:
        return ""
    return bpy.path.abspath("//%s.shk" % bpy.path.clean_name(obj.name))


class Session:
    """The runtime state of one posed mesh."""

    def __init__(self, obj):
        path = asset_path_of(obj)
        if not path or not os.path.exists(path):
            raise ValueError("no asset %s: bake first (or set the asset path)" % (path or "(save the .blend)"))
        self.obj_name = obj.name
        self.asset = shellik.Asset.load(path)
        if self.asset.render_vertex_count != len(obj.data.vertices):
            raise ValueError("%s has %d render vertices, the mesh %d: bake again" %
                             (path, self.asset.render_vertex_count, len(obj.data.vertices)))
        s = obj.shellik
        level = s.level if 0 <= s.level < self.asset.level_count else self.asset.level_count - 1
        self.instance = shellik.Instance(self.asset, level=level)
        names = set(self.asset.handle_names)
        self.empties, self.ignored = [], []
        for e in handle_empties(obj):
            (self.empties if e.shellik_handle.name in names else self.ignored).append(e.name)
        frozen = [h for h in names if self.asset.handle_frozen(h)]
        self.targets = shellik.Targets(self.asset, [bpy.data.objects[e].shellik_handle.name for e in self.empties])
        self.positions = np.zeros((self.asset.render_vertex_count, 3), dtype=np.float32)
        self.job = shellik.FrameJob(self.instance, targets=self.targets, positions=self.positions)
        self.frozen = frozen
        self.key = mesh_io.ensure_pose_key(obj)
        self.last_points = None
        self.last_frame = None
        self.solve_ms = []   # FrameJob + the write into the mesh, per solve
        self.history = []    # (target points, settings) per solve, for the tests' replay
        self.saved_modifiers = []
        for m in obj.modifiers:  # the armature made the examples; the pose replaces it while posing
            if m.type == 'ARMATURE' and m.show_viewport:
                m.show_viewport = False
                self.saved_modifiers.append(m.name)

    @property
    def obj(self):
        return bpy.data.objects.get(self.obj_name)

    def settings(self, dynamic=False, fps=24.0):
        s = shellik.frame_settings(self.obj.shellik.iterations)
        if dynamic:
            d = s.dynamics
            d.mass = self.obj.shellik.mass
            d.damping = self.obj.shellik.damping
            d.time_step = 1.0 / fps
            s.dynamics = d
        return s

    def read_targets(self, depsgraph):
        """The empties' positions in the mesh's space, written into the Targets' view."""
        obj = self.obj
        to_local = np.array(obj.evaluated_get(depsgraph).matrix_world.inverted(), dtype=np.float64)
        world = np.empty((len(self.empties), 4), dtype=np.float64)
        world[:, 3] = 1.0
        for i, name in enumerate(self.empties):
            world[i, :3] = bpy.data.objects[name].evaluated_get(depsgraph).matrix_world.translation
        self.targets.points[:] = (world @ to_local.T)[:, :3]

    def solve(self, settings):
        t0 = time.perf_counter()
        self.job.settings = settings
        self.job.run()
        mesh_io.write_positions(self.key, self.positions)
        self.obj.data.update()
        self.solve_ms.append(1000.0 * (time.perf_counter() - t0))
        self.history.append((self.targets.points.copy(), settings))
        self.last_points = self.targets.points.copy()

    def update(self, depsgraph, dynamic=False, fps=24.0):
        """Solves if the targets moved (or, in the dynamic mode, every frame)."""
        self.read_targets(depsgraph)
        if not dynamic and self.last_points is not None and np.array_equal(self.last_points, self.targets.points):
            return False
        self.solve(self.settings(dynamic, fps))
        return True

    def close(self):
        obj = self.obj
        if obj is not None:
            for name in self.saved_modifiers:
                m = obj.modifiers.get(name)
                if m is not None:
                    m.show_viewport = True


def get(obj):
    return _sessions.get(obj.name) if obj is not None else None


def start(obj):
    stop(obj)
    session = Session(obj)
    _sessions[obj.name] = session
    session.update(bpy.context.evaluated_depsgraph_get())
    return session


def stop(obj):
    session = _sessions.pop(obj.name, None)
    if session is not None:
        session.close()
        o = session.obj
        if o is not None:
            o.show_only_shape_key = False
    return session


def stop_all():
    for name in list(_sessions):
        obj = bpy.data.objects.get(name)
        if obj is not None:
            stop(obj)
    _sessions.clear()


def _playing():
    screen = getattr(bpy.context, "screen", None)
    return bool(screen and screen.is_animation_playing)


@bpy.app.handlers.persistent
def on_depsgraph_update(scene, depsgraph):
    if not _sessions:
        return
    moved = {u.id.original.name for u in depsgraph.updates
             if isinstance(u.id, bpy.types.Object) and u.is_updated_transform}
    if not moved:
        return
    for session in list(_sessions.values()):
        obj = session.obj
        if obj is None:
            continue
        if obj.shellik.dynamics and _playing():
            continue  # the frame handler steps the dynamic mode
        if moved.intersection(session.empties) or obj.name in moved:
            try:
                session.update(depsgraph)
            except Exception as e:  # a refused target: say so, keep the last pose
                obj.shellik.last_report = "pose: %s" % e


@bpy.app.handlers.persistent
def on_frame_change(scene, depsgraph):
    if not _sessions:
        return
    fps = scene.render.fps / scene.render.fps_base
    for session in list(_sessions.values()):
        obj = session.obj
        if obj is None:
            continue
        dynamic = obj.shellik.dynamics
        frame = scene.frame_current
        if dynamic and session.last_frame is not None and frame != session.last_frame + 1:
            session.instance.reset()  # a jump on the timeline is a cut, not motion
        session.last_frame = frame
        try:
            session.update(depsgraph, dynamic=dynamic, fps=fps)
        except Exception as e:
            obj.shellik.last_report = "pose: %s" % e


def register():
    bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)
    bpy.app.handlers.frame_change_post.append(on_frame_change)


def unregister():
    stop_all()
    for handlers, fn in ((bpy.app.handlers.depsgraph_update_post, on_depsgraph_update),
                         (bpy.app.handlers.frame_change_post, on_frame_change)):
        while fn in handlers:
            handlers.remove(fn)

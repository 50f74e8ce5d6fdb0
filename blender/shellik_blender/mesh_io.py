# Between Blender's meshes and shellik's arrays, always through
# foreach_get / foreach_set (never a Python loop over vertices).
import numpy as np

POSE_KEY = "shellik_pose"          # the shape key posing writes (shown pinned)
FRAME_KEY_PREFIX = "shellik_frame_"  # the keys "Bake frames to shape keys" adds


def is_own_key(name):
    return name == POSE_KEY or name.startswith(FRAME_KEY_PREFIX)


def positions_of(vertices_or_points):
    """(n, 3) float32 of mesh.vertices or key_block.data."""
    n = len(vertices_or_points)
    co = np.empty(n * 3, dtype=np.float32)
    vertices_or_points.foreach_get("co", co)
    return co.reshape(n, 3)


def triangles_of(mesh):
    mesh.calc_loop_triangles()
    n = len(mesh.loop_triangles)
    tris = np.empty(n * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    return tris.reshape(n, 3)


def loose_vertex_count(mesh, triangles):
    used = np.zeros(len(mesh.vertices), dtype=bool)
    used[triangles.ravel()] = True
    return int(len(used) - used.sum())


def rest_of(obj):
    """The rest pose: the shape keys' reference key, else the mesh's vertices."""
    keys = obj.data.shape_keys
    if keys is not None and keys.reference_key is not None:
        return positions_of(keys.reference_key.data)
    return positions_of(obj.data.vertices)


def shape_key_examples(obj):
    """(names, [positions]) of every shape key but the reference and the add-on's own."""
    keys = obj.data.shape_keys
    if keys is None:
        return [], []
    names, poses = [], []
    for kb in keys.key_blocks:
        if kb == keys.reference_key or is_own_key(kb.name):
            continue
        names.append(kb.name)
        poses.append(positions_of(kb.data))
    return names, poses


def action_examples(context, obj, action, frames):
    """The evaluated mesh (modifiers: the armature) at each frame, with `action` on the armature."""
    import bpy
    scene = context.scene
    rigs = [m.object for m in obj.modifiers if m.type == 'ARMATURE' and m.object is not None]
    targets = rigs or [obj]
    saved = [(t, t.animation_data.action if t.animation_data else None) for t in targets]
    saved_frame = scene.frame_current
    names, poses = [], []
    try:
        for t in targets:
            if t.animation_data is None:
                t.animation_data_create()
            t.animation_data.action = action
        for f in frames:
            scene.frame_set(f)
            depsgraph = context.evaluated_depsgraph_get()
            evaluated = obj.evaluated_get(depsgraph)
            mesh = evaluated.to_mesh()
            try:
                if len(mesh.vertices) != len(obj.data.vertices):
                    raise ValueError("frame %d: the evaluated mesh has %d vertices, the mesh %d (a modifier that "
                                     "adds or removes vertices)" % (f, len(mesh.vertices), len(obj.data.vertices)))
                poses.append(positions_of(mesh.vertices))
            finally:
                evaluated.to_mesh_clear()
            names.append("%s_%d" % (action.name, f))
    finally:
        for t, a in saved:
            t.animation_data.action = a
        scene.frame_set(saved_frame)
    del bpy
    return names, poses


def vertex_group_weights(obj, name, default=0.0):
    """Per-vertex weight of a vertex group (default where a vertex is not in it), or None if there is no group.

    Blender 3.4 has no bulk getter for vertex-group weights, so this reads
    each vertex's group list once; it runs at bake time only, never while posing.
    """
    group = obj.vertex_groups.get(name)
    if group is None:
        return None
    index = group.index
    weights = np.full(len(obj.data.vertices), default, dtype=np.float32)
    for v in obj.data.vertices:
        for g in v.groups:
            if g.group == index:
                weights[v.index] = g.weight
    return weights


def write_positions(key_block, positions):
    """Writes (n, 3) float32 positions into a shape key in one foreach_set."""
    key_block.data.foreach_set("co", positions.reshape(-1))


def ensure_pose_key(obj):
    """The shellik_pose shape key (a Basis first if the mesh has none), pinned so that it alone shows."""
    if obj.data.shape_keys is None:
        obj.shape_key_add(name="Basis", from_mix=False)
    keys = obj.data.shape_keys
    kb = keys.key_blocks.get(POSE_KEY)
    if kb is None:
        kb = obj.shape_key_add(name=POSE_KEY, from_mix=False)
    obj.active_shape_key_index = list(keys.key_blocks).index(kb)
    obj.show_only_shape_key = True
    return kb

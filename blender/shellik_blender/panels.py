# The sidebar panel (View3D > Sidebar > shellik): bake, pose, motion, output.
import bpy

from . import session


class VIEW3D_PT_shellik(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "shellik"
    bl_label = "shellik: pose by example"

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if obj is not None and obj.type == 'EMPTY' and obj.shellik_handle.mesh is not None:
            layout.label(text="Handle '%s' of %s" % (obj.shellik_handle.name, obj.shellik_handle.mesh.name),
                         icon='EMPTY_DATA')
            obj = obj.shellik_handle.mesh
        if obj is None or obj.type != 'MESH':
            layout.label(text="Select a mesh with shape keys")
            layout.operator("shellik.import_examples", icon='IMPORT')
            return
        s = obj.shellik
        posing = session.get(obj)

        box = layout.box()
        box.label(text="Bake", icon='MOD_MESHDEFORM')
        box.prop(s, "source")
        if s.source == 'ACTION':
            box.prop(s, "action")
            row = box.row(align=True)
            row.prop(s, "frame_start")
            row.prop(s, "frame_end")
            row.prop(s, "frame_step")
        box.prop(s, "levels")
        box.prop(s, "regions")
        box.prop_search(s, "frozen_group", obj, "vertex_groups")
        box.prop_search(s, "stiffness_group", obj, "vertex_groups")
        if s.stiffness_group:
            box.prop(s, "stiffness_max")
        box.prop_search(s, "inertia_group", obj, "vertex_groups")
        box.prop(s, "asset_path")
        box.prop(s, "keep_sources")
        row = box.row(align=True)
        row.operator("shellik.add_handle", icon='EMPTY_AXIS')
        row.operator("shellik.bake", icon='FILE_TICK')
        box.label(text="%d handle empties" % len(session.handle_empties(obj)))

        box = layout.box()
        box.label(text="Pose", icon='ARMATURE_DATA')
        box.prop(s, "level")
        box.prop(s, "iterations")
        if posing:
            box.operator("shellik.stop_pose", icon='PAUSE')
            if posing.solve_ms:
                box.label(text="last move: %.2f ms (level %d, %d vertices)" % (
                    posing.solve_ms[-1], posing.instance.level,
                    posing.asset.level_vertex_count(posing.instance.level)))
            alpha = posing.instance.alpha
            names = posing.asset.example_names
            col = box.column(align=True)
            for i in sorted(range(len(alpha)), key=lambda i: -abs(alpha[i]))[:4]:
                col.label(text="%s  %.2f" % (names[i], alpha[i]))
        else:
            box.operator("shellik.pose", icon='PLAY')

        box = layout.box()
        box.label(text="Secondary motion", icon='FORCE_WIND')
        box.prop(s, "dynamics")
        row = box.row(align=True)
        row.active = s.dynamics
        row.prop(s, "mass")
        row.prop(s, "damping")

        box = layout.box()
        box.label(text="Output", icon='EXPORT')
        box.operator("shellik.bake_shape_keys", icon='SHAPEKEY_DATA')
        box.operator("shellik.export_gltf", icon='EXPORT')
        if s.last_report:
            layout.label(text=s.last_report, icon='INFO')


classes = (VIEW3D_PT_shellik,)


def register():
    for c in classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(classes):
        bpy.utils.unregister_class(c)

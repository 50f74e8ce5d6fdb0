# The add-on's settings, per mesh object (obj.shellik) and per handle empty.
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty


class ShellikMeshSettings(bpy.types.PropertyGroup):
    # Bake
    source: EnumProperty(
        name="Examples",
        items=[('SHAPE_KEYS', "Shape keys", "Every shape key but the Basis is an example pose"),
               ('ACTION', "Action frames", "Frames of an action (on the mesh's armature) are the example poses")],
        default='SHAPE_KEYS')
    action: PointerProperty(name="Action", type=bpy.types.Action)
    frame_start: IntProperty(name="First frame", default=1)
    frame_end: IntProperty(name="Last frame", default=24)
    frame_step: IntProperty(name="Every", default=6, min=1)
    levels: StringProperty(name="Levels", default="500,150",
                           description="Coarse vertex counts, finest first (empty: by the mesh's size)")
    regions: IntProperty(name="Regions", default=1, min=1, max=64,
                         description="Mix the examples per region (1: one mix for the whole body)")
    stiffness_group: StringProperty(name="Stiffness group", default="",
                                    description="Vertex group painting the stiffness (empty: none)")
    stiffness_max: FloatProperty(name="Stiffness at weight 1", default=10.0, min=0.01, max=1000.0,
                                 description="Weight 0 (and unpainted) is 1x, weight 1 this many times stiffer")
    inertia_group: StringProperty(name="Inertia group", default="",
                                  description="Vertex group painting the dynamic mode's inertia (0 body, 1 ears, tails)")
    frozen_group: StringProperty(name="Frozen group", default="",
                                 description="Vertex group held at rest (weight > 0.5), e.g. a torso")
    asset_path: StringProperty(name="Asset", default="", subtype='FILE_PATH',
                               description="The .shk written by Bake (empty: beside the .blend, named after the object)")
    keep_sources: BoolProperty(name="Keep glTF and description", default=True,
                               description="Leave the examples (.glb) and the bake description (.bake.json) beside "
                                           "the asset: shellik-bake X.glb -d X.bake.json gives the same bytes")
    # Pose
    level: IntProperty(name="Level", default=-1, min=-1,
                       description="Level of detail to solve (-1: the coarsest)")
    iterations: IntProperty(name="Iterations per move", default=4, min=1, max=100)
    dynamics: BoolProperty(name="Secondary motion on playback", default=False,
                           description="The dynamic mode while the timeline plays: painted parts lag and swing")
    mass: FloatProperty(name="Mass", default=1.0, min=0.0, max=1e6)
    damping: FloatProperty(name="Damping", default=2.0, min=0.0, max=1e4, description="per second")
    # Status shown in the panel (and read by the tests)
    last_report: StringProperty(name="Last report", default="")


class ShellikHandleSettings(bpy.types.PropertyGroup):
    mesh: PointerProperty(name="Mesh", type=bpy.types.Object, description="The mesh this empty drives")
    name: StringProperty(name="Handle", default="", description="The asset's handle this empty drives")
    vertices: StringProperty(name="Vertices", default="", description="The mesh vertices of the handle (V,V,...)")


classes = (ShellikMeshSettings, ShellikHandleSettings)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Object.shellik = PointerProperty(type=ShellikMeshSettings)
    bpy.types.Object.shellik_handle = PointerProperty(type=ShellikHandleSettings)


def unregister():
    del bpy.types.Object.shellik_handle
    del bpy.types.Object.shellik
    for c in reversed(classes):
        bpy.utils.unregister_class(c)

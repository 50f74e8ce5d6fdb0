# shellik for Blender: bake a mesh's shape keys (or an action's frames) into
# a shellik asset, then pose it by example by moving handle empties.
# docs/python_and_blender.md. MIT licence (LICENSE).
bl_info = {
    "name": "shellik: pose by example",
    "author": "the shellik authors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > shellik; File > Import > shellik examples (.glb)",
    "description": "Example-driven deformation on discrete shells: bake shape keys, pose by dragging empties",
    "category": "Animation",
}

if "bpy" in locals():
    import importlib
    for _m in (properties, session, operators, panels):  # noqa: F821
        importlib.reload(_m)
import bpy  # noqa: E402,F401

from . import operators, panels, properties, session  # noqa: E402

_modules = (properties, session, operators, panels)


def register():
    for m in _modules:
        m.register()


def unregister():
    for m in reversed(_modules):
        m.unregister()

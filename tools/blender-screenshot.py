# The README's screenshot of the add-on posing the creature, in Blender's UI:
#   xvfb-run -a -s "-screen 0 1600x900x24" blender --factory-startup --enable-event-simulate \
#       --python tools/blender-screenshot.py -- \
#       build/blender/shellik_blender.zip build/content/creature.glb docs/blender_addon.png
# Installs the add-on from its zip (into a user folder of its own: set
# BLENDER_USER_CONFIG and BLENDER_USER_SCRIPTS to a temporary folder),
# imports the creature with its description, bakes, poses, lifts a front
# foot's empty, opens the sidebar's shellik tab (a simulated click: Blender
# 3.4 has no API for the active tab; --enable-event-simulate) and saves a
# screenshot.
import os
import sys
import tempfile

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
addon_zip, creature, out_png = (os.path.abspath(a) for a in args[:3])
work = tempfile.mkdtemp(prefix="shellik-shot-")


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                return window, area, next(r for r in area.regions if r.type == 'WINDOW')
    raise RuntimeError("no 3D view")


def setup():
    bpy.ops.preferences.addon_install(filepath=addon_zip)
    bpy.ops.preferences.addon_enable(module="shellik_blender")
    for o in list(bpy.data.objects):  # the factory cube, camera and light
        bpy.data.objects.remove(o)
    bpy.ops.shellik.import_examples(filepath=creature)
    obj = bpy.context.view_layer.objects.active
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(work, "creature.blend"))
    bpy.ops.shellik.bake()
    bpy.ops.shellik.pose()
    import shellik_blender
    foot = next(e for e in shellik_blender.session.handle_empties(obj) if e.shellik_handle.name == "foot_fl")
    for step in range(1, 21):  # a drag: up and forward, in 20 moves
        foot.location = (foot.location[0], foot.location[1] + 0.018, foot.location[2] + 0.010)
        bpy.context.view_layer.update()
    s = shellik_blender.session.get(obj)
    print("shellik: %d solves, foot at %s, last report: %s" % (len(s.history), tuple(foot.location), obj.shellik.last_report))
    window, area, region = view3d()
    window.event_simulate(type='ESC', value='PRESS')  # the first start's splash
    window.event_simulate(type='ESC', value='RELEASE')
    space = area.spaces.active
    space.show_region_ui = True
    space.shading.type = 'SOLID'
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_axis(type='RIGHT')
        bpy.ops.view3d.view_orbit(angle=0.35, type='ORBITRIGHT')
        bpy.ops.view3d.view_orbit(angle=0.12, type='ORBITUP')
        bpy.ops.view3d.view_selected()
        bpy.ops.view3d.zoom(delta=-1)
    obj.select_set(False)
    foot.select_set(True)
    bpy.context.view_layer.objects.active = foot
    return 1.0


def click_tab():
    """Clicks the sidebar's shellik tab (the last of Item, Tool, View, shellik)."""
    window, area, region = view3d()
    ui = next(r for r in area.regions if r.type == 'UI')
    scale = bpy.context.preferences.system.ui_scale
    x = ui.x + ui.width - int(10 * scale)
    # The tabs run down from the region's top: each about its text's length.
    y = ui.y + ui.height - int(int(os.environ.get("SHELLIK_SHOT_TAB_OFFSET", "170")) * scale)
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=ui.x - 300, y=y)
    return 1.0


def shoot():
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screenshot(filepath=out_png)
    print("shellik: wrote %s" % out_png)
    bpy.ops.wm.quit_blender()
    return None


def steps():
    yield setup
    yield click_tab
    yield shoot


_steps = steps()


def tick():
    try:
        return next(_steps)() or 0.5
    except StopIteration:
        return None


bpy.app.timers.register(tick, first_interval=1.0)

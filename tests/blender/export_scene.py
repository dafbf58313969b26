"""Run by Blender in background mode (tests/test_blender.py): builds a scene with a cube whose
four top edges are creased (crease 1) and Suzanne, in millimetres, enables the g1cc add-on,
exports both to STEP and the cube alone to glTF, previews the cube, and prints a JSON summary.
G1CC_PATHS (os.pathsep-separated) holds the folders g1cc and the add-on import from."""

import json
import os
import sys

sys.path[:0] = os.environ["G1CC_PATHS"].split(os.pathsep)

import bpy  # noqa: E402

import g1cc_blender  # noqa: E402

out = os.environ["G1CC_OUT"]
bpy.ops.wm.read_factory_settings(use_empty=True)
g1cc_blender.register()
scene = bpy.context.scene
scene.unit_settings.system = "METRIC"
scene.unit_settings.length_unit = "MILLIMETERS"
scene.unit_settings.scale_length = 0.001  # one Blender unit is one millimetre

bpy.ops.mesh.primitive_cube_add(size=20.0, location=(0.0, 0.0, 0.0))
cube = bpy.context.active_object
cube.name = "cube"
top = [e for e in cube.data.edges if all(cube.data.vertices[v].co.z > 0 for v in e.vertices)]
if "crease_edge" in cube.data.attributes or not hasattr(cube.data.edges[0], "crease"):
    layer = cube.data.attributes.get("crease_edge") or cube.data.attributes.new("crease_edge", "FLOAT", "EDGE")
    for e in top:
        layer.data[e.index].value = 1.0
else:
    for e in top:
        e.crease = 1.0
bpy.ops.mesh.primitive_monkey_add(size=20.0, location=(40.0, 0.0, 0.0))
suzanne = bpy.context.active_object
suzanne.name = "suzanne"
suzanne.rotation_euler = (0.0, 0.0, 0.5)
bpy.context.view_layer.update()

for obj in scene.objects:
    obj.select_set(True)
# The cage the export hands to g1cc, saved for the test to rebuild and compare.
import g1cc  # noqa: E402
import numpy as np  # noqa: E402

from g1cc_blender import cage  # noqa: E402

mesh, unit = cage.g1cc_mesh(g1cc, [cube, suzanne], scene, apply_transforms=True, use_creases=True)
pairs, sharpness = mesh.creases
np.savez(f"{out}/cage.npz", vertices=mesh.vertices, offsets=mesh.face_offsets, indices=mesh.face_indices,
         creases=pairs, sharpness=sharpness)
both = bpy.ops.export_scene.g1cc(filepath=f"{out}/scene.step", format="step", scheme="g1", strategy="cs-s")
for obj in scene.objects:
    obj.select_set(obj is cube)
cube_only = bpy.ops.export_scene.g1cc(filepath=f"{out}/cube.glb", format="glb", scheme="g1", samples=4)

bpy.context.view_layer.objects.active = cube
bpy.ops.object.g1cc_preview(samples=4)
preview = bpy.context.active_object
shown = {"name": preview.name, "vertices": len(preview.data.vertices), "cube_hidden": cube.hide_get()}
bpy.ops.object.g1cc_preview()  # on the preview: back to the cage
restored = {"objects": sorted(o.name for o in scene.objects), "cube_hidden": cube.hide_get()}

print("G1CC-SUMMARY " + json.dumps({
    "blender": bpy.app.version_string, "results": [sorted(both), sorted(cube_only)], "top_edges": len(top), "unit": unit,
    "cube_vertices": len(cube.data.vertices),
    "suzanne_world": [list(suzanne.matrix_world @ v.co) for v in suzanne.data.vertices[:3]],
    "shown": shown, "restored": restored}))

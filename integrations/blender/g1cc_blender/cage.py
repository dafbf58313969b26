"""From Blender meshes to a g1cc Mesh (positions, faces, creases), and back for the preview.
Kept apart from the operators so that it reads as plain data handling."""

import bpy
import numpy as np

# Scene length units g1cc's STEP writer names, with metres per unit.
STEP_UNITS = {"MILLIMETERS": ("mm", 1e-3), "CENTIMETERS": ("cm", 1e-2), "METERS": ("m", 1.0), "INCHES": ("in", 0.0254)}


def mesh_objects(context, selected_only: bool):
    objects = context.selected_objects if selected_only else context.scene.objects
    meshes = [o for o in objects if o.type == "MESH"]
    if not meshes:
        raise ValueError("no mesh object to export (select one or more)")
    return meshes


def crease_to_sharpness(crease):
    """Blender's mapping of a crease in [0, 1] to OpenSubdiv sharpness: c² × 10 (1 → infinitely sharp)."""
    c = np.clip(np.asarray(crease, dtype=float), 0.0, 1.0)
    return c * c * 10.0


def _layer_values(mesh, attribute: str, legacy, count: int):
    """Per-element floats of a crease layer: the attribute (Blender 4) or the legacy property."""
    values = np.zeros(count)
    if attribute in mesh.attributes:
        mesh.attributes[attribute].data.foreach_get("value", values)
        return values
    return legacy(mesh, values)


def _edge_creases(mesh):
    def legacy(mesh, values):
        mesh.edges.foreach_get("crease", values)
        return values

    return _layer_values(mesh, "crease_edge", legacy, len(mesh.edges))


def _vertex_creases(mesh):
    def legacy(mesh, values):
        layers = getattr(mesh, "vertex_creases", None)
        if layers is not None and len(layers):
            layers[0].data.foreach_get("value", values)
        return values

    return _layer_values(mesh, "crease_vert", legacy, len(mesh.vertices))


def scene_unit(scene):
    """(g1cc STEP unit, factor from Blender units to it): the scene's length unit when STEP can
    name it, else metres."""
    settings = scene.unit_settings
    name, metres = STEP_UNITS.get(settings.length_unit, ("m", 1.0)) if settings.system != "NONE" else ("m", 1.0)
    return name, settings.scale_length / metres


def g1cc_mesh(g1cc, objects, scene, apply_transforms: bool, use_creases: bool, scale=None):
    """One g1cc Mesh of the objects' own meshes (before modifiers), and its STEP unit."""
    unit, factor = scene_unit(scene)
    factor = factor if scale is None else scale
    positions, faces, creases, corners = [], [], {}, {}
    offset = 0
    for obj in objects:
        mesh = obj.data
        co = np.zeros(3 * len(mesh.vertices))
        mesh.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        if apply_transforms:
            matrix = np.array(obj.matrix_world)
            co = co @ matrix[:3, :3].T + matrix[:3, 3]
        positions.append(co * factor)
        faces += [[offset + v for v in polygon.vertices] for polygon in mesh.polygons]
        if use_creases:
            sharpness = crease_to_sharpness(_edge_creases(mesh))
            for edge, s in zip(mesh.edges, sharpness):
                if s > 0:
                    creases[(offset + edge.vertices[0], offset + edge.vertices[1])] = float(s)
            for v, s in enumerate(crease_to_sharpness(_vertex_creases(mesh))):
                if s > 0:
                    corners[offset + v] = float(s)
        offset += len(mesh.vertices)
    if not faces:
        raise ValueError("the selected meshes have no faces")
    return g1cc.Mesh(np.vstack(positions), faces, creases=creases or None, corners=corners or None), unit


def preview_object(source, tessellation, name: str):
    """A new object beside `source` showing the tessellation, with its exact normals."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(tessellation.positions.tolist(), [], tessellation.triangles.tolist())
    mesh.update()
    if hasattr(mesh, "use_auto_smooth"):
        mesh.use_auto_smooth = True  # Blender < 4.1 needs it for custom normals
    mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    mesh.normals_split_custom_set_from_vertices(tessellation.normals.tolist())
    preview = bpy.data.objects.new(name, mesh)
    preview.matrix_world = source.matrix_world.copy()
    for collection in source.users_collection:
        collection.objects.link(preview)
    return preview

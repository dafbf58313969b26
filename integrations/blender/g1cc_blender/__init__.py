"""Blender add-on: export the selected mesh objects as a G1 surface (STEP, IGES, .3dm, glTF),
and preview the surface in the viewport. The cage is each object's own mesh, before its
modifiers (a Subdivision Surface modifier is what g1cc replaces); edge and vertex creases
become g1cc creases with Blender's own mapping to OpenSubdiv sharpness (crease² × 10, so a
crease of 1 is infinitely sharp). Object transforms apply, and coordinates follow the scene's
unit settings. Installing g1cc into Blender's Python: integrations/blender/README.md.
"""

bl_info = {
    "name": "g1cc: G1 surface export",
    "author": "g1cc",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Export > G1 surface (g1cc); Object > G1 preview (g1cc)",
    "description": "Catmull-Clark cages to exactly G1 Bezier surfaces (STEP, IGES, 3dm, glTF)",
    "category": "Import-Export",
}

import bpy  # noqa: E402  (Blender's module; the add-on runs inside Blender)
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty  # noqa: E402
from bpy_extras.io_utils import ExportHelper  # noqa: E402

from . import cage  # noqa: E402

FORMATS = [("step", "STEP", "exact B-spline faces, one sewn shell (AP214)"), ("igs", "IGES", "IGES 5.3, exact"),
           ("3dm", "Rhino .3dm", "one NURBS surface a patch (needs rhino3dm)"), ("glb", "glTF binary", "tessellated")]
SCHEMES = [("g1", "G1 (biquintic at EVs)", "exactly G1 everywhere the limit is smooth"), ("acc3", "ACC3", "bicubic, G1 at regular faces only")]
STRATEGIES = [(name, name.upper(), f"G1 strategy {name.upper()} of the paper") for name in ("cs-s", "cs-as", "ncs-s", "ncs-as")]
PREVIEW_SUFFIX = " (G1 preview)"


def _g1cc():
    try:
        import g1cc
    except ImportError:
        raise RuntimeError("g1cc is not installed in Blender's Python; see integrations/blender/README.md") from None
    return g1cc


class EXPORT_SCENE_OT_g1cc(bpy.types.Operator, ExportHelper):
    """Export the selected meshes as a G1 Bezier surface"""

    bl_idname = "export_scene.g1cc"
    bl_label = "Export G1 surface"
    bl_options = {"PRESET"}
    filename_ext = ".step"
    filter_glob: StringProperty(default="*.step;*.stp;*.igs;*.iges;*.3dm;*.glb", options={"HIDDEN"})
    format: EnumProperty(name="Format", items=FORMATS, default="step")
    scheme: EnumProperty(name="Scheme", items=SCHEMES, default="g1")
    strategy: EnumProperty(name="G1 strategy", items=STRATEGIES, default="cs-s")
    selected_only: BoolProperty(name="Selected only", default=True)
    apply_transforms: BoolProperty(name="Apply object transforms", default=True)
    use_creases: BoolProperty(name="Creases", description="Edge and vertex creases become sharp features", default=True)
    samples: IntProperty(name="Samples (glTF)", min=2, max=64, default=8)

    def check(self, context):
        # Keep the file's suffix in step with the chosen format.
        wanted = "." + self.format
        changed = wanted != self.filename_ext
        self.filename_ext = wanted
        return ExportHelper.check(self, context) or changed

    def execute(self, context):
        try:
            g1cc = _g1cc()
            objects = cage.mesh_objects(context, self.selected_only)
            mesh, unit = cage.g1cc_mesh(g1cc, objects, context.scene, self.apply_transforms, self.use_creases)
            surface = g1cc.build(mesh, self.scheme, self.strategy)
            options = {"unit": unit} if self.format == "step" else {}
            surface.save(self.filepath, samples=self.samples, **options)
        except (RuntimeError, ValueError, OSError, MemoryError) as error:  # every g1cc.Error is one of these
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self.report({"INFO"}, f"g1cc: {surface.patch_count} patches written to {self.filepath}")
        return {"FINISHED"}


class OBJECT_OT_g1cc_preview(bpy.types.Operator):
    """Show the G1 surface of the active mesh in place of it (run again to go back)"""

    bl_idname = "object.g1cc_preview"
    bl_label = "G1 preview (g1cc)"
    bl_options = {"REGISTER", "UNDO"}
    scheme: EnumProperty(name="Scheme", items=SCHEMES, default="g1")
    samples: IntProperty(name="Samples", min=2, max=32, default=6)

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def execute(self, context):
        source = context.active_object
        if source.name.endswith(PREVIEW_SUFFIX):
            return self._remove(context, source)
        try:
            g1cc = _g1cc()
            mesh, _ = cage.g1cc_mesh(g1cc, [source], context.scene, apply_transforms=False, use_creases=True, scale=1.0)
            tessellation = g1cc.build(mesh, self.scheme).tessellate(self.samples, curvatures=False)
        except (RuntimeError, ValueError, MemoryError) as error:  # every g1cc.Error is one of these
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        preview = cage.preview_object(source, tessellation, source.name + PREVIEW_SUFFIX)
        source.hide_set(True)
        context.view_layer.objects.active = preview
        return {"FINISHED"}

    def _remove(self, context, preview):
        original = bpy.data.objects.get(preview.name[: -len(PREVIEW_SUFFIX)])
        data = preview.data
        bpy.data.objects.remove(preview)
        bpy.data.meshes.remove(data)
        if original is not None:
            original.hide_set(False)
            context.view_layer.objects.active = original
        return {"FINISHED"}


def _export_menu(self, context):
    self.layout.operator(EXPORT_SCENE_OT_g1cc.bl_idname, text="G1 surface (g1cc)")


def _object_menu(self, context):
    self.layout.operator(OBJECT_OT_g1cc_preview.bl_idname)


CLASSES = (EXPORT_SCENE_OT_g1cc, OBJECT_OT_g1cc_preview)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_export.append(_export_menu)
    bpy.types.VIEW3D_MT_object.append(_object_menu)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(_object_menu)
    bpy.types.TOPBAR_MT_file_export.remove(_export_menu)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)

"""Add-on preferences: when to ask before a large build, and where the documentation is.

The project has no public web address or issue tracker yet, so bl_info and the manifest carry no doc_url,
tracker_url or website (a link to nowhere would be worse than none, and bl_info must be a literal, so it cannot
point at a file whose place is known only once installed): the preferences open the README shipped inside the
add-on instead (#14).
"""
from pathlib import Path

import bpy

#: Default threshold: ~20,000 faces build in well under a second but start to make the viewport heavy.
DEFAULT_MAX_FACES = 20000


class PIP_AddonPreferences(bpy.types.AddonPreferences):
    """Preferences of PIP for Blender."""
    bl_idname = __package__

    max_faces_without_asking: bpy.props.IntProperty(
        name="Max Faces Without Asking", min=0, default=DEFAULT_MAX_FACES,
        description="Create PIP and Rebuild ask for confirmation when the estimated face count is larger")

    def draw(self, context):
        self.layout.prop(self, "max_faces_without_asking")
        draw_documentation(self.layout)


def draw_documentation(layout):
    """The Documentation button (the shipped README) and where to read about reporting a problem."""
    readme = readme_path()
    row = layout.row()
    if readme is not None:
        row.operator("wm.path_open", text="Documentation (README)", icon='HELP').filepath = str(readme)
    row.label(text="Problems: see \"Reporting a problem\" in the README")


def readme_path():
    """The README shipped in the add-on's folder (the zip and install_addon.sh put it there), else the one of the
    checkout the add-on runs from; None when neither is there."""
    here = Path(__file__).resolve().parent
    return next((path for path in (here / "README.md", here.parent.parent / "README.md") if path.is_file()), None)


def max_faces(context):
    """The threshold of the preferences (the default if the add-on's preferences are not available)."""
    addon = context.preferences.addons.get(__package__)
    return addon.preferences.max_faces_without_asking if addon and addon.preferences else DEFAULT_MAX_FACES


def register():
    """Register the preferences class."""
    bpy.utils.register_class(PIP_AddonPreferences)


def unregister():
    """Unregister the preferences class."""
    bpy.utils.unregister_class(PIP_AddonPreferences)

"""Add-on preferences: when to ask before a large build."""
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

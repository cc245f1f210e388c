"""The "PIP" tab of the 3D View sidebar, for the active PIP object."""
import bpy


class PIP_UL_pairs(bpy.types.UIList):
    """Part pairs: which loose part of A morphs into which part of B (-1: a point)"""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        row = layout.row(align=True)
        row.prop(item, "part_a", text="A")
        row.prop(item, "part_b", text="B")


class VIEW3D_PT_pip(bpy.types.Panel):
    """Settings and figures of the active PIP object"""
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "PIP"
    bl_label = "PIP"

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.pip.is_pip

    def draw(self, context):
        settings = context.active_object.pip
        layout = self.layout
        layout.use_property_split = True
        for name in ("source_a", "source_b", "method", "alignment", "motion"):
            layout.prop(settings, name)
        column = layout.column(align=True)
        column.prop(settings, "frame_start", text="Frames")
        column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "easing")
        layout.prop(settings, "ee_material")
        if settings.ee_material == "SLOT":
            layout.prop(settings, "ee_slot")
        layout.prop(settings, "live_update")
        layout.operator("pip.rebuild", icon='FILE_REFRESH')
        self.draw_pairs(layout, settings)
        self.draw_figures(layout.box(), settings)

    @staticmethod
    def draw_pairs(layout, settings):
        """The part-pair list, when either source has more than one loose part."""
        if max(settings.stat_parts) <= 1:
            return
        layout.label(text=f"Parts: {settings.stat_parts[0]} of A, {settings.stat_parts[1]} of B")
        layout.template_list("PIP_UL_pairs", "", settings, "pairs", settings, "pair_index", rows=3)
        row = layout.row()
        row.prop(settings, "custom_pairs")
        row.operator("pip.auto_pairs", text="Automatic")

    @staticmethod
    def draw_figures(box, settings):
        """Read-only figures of the last build, drawn as labels."""
        box.label(text=f"{settings.stat_vertices} vertices, {settings.stat_faces} faces")
        box.label(text="Exact boundary" if settings.stat_exact else "Superset (inner faces hidden by depth)")
        box.label(text=f"Build time {settings.stat_build_ms:.1f} ms")
        box.label(text=f"Volume at t = 0.5: {settings.stat_mid_volume:.4g}")
        if settings.status:
            box.label(text=settings.status)


CLASSES = (PIP_UL_pairs, VIEW3D_PT_pip)


def register():
    """Register the list and the panel."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    """Unregister the panel and the list."""
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)

"""The "PIP" tab of the 3D View sidebar: always there with the Create buttons, and the active PIP's settings."""
import bpy

from . import problems

#: What each Create button needs selected (the line the Create panel shows above the buttons).
SELECT_HINT = ("Select A, then B (active)", "Bézier PIP: 2 or more shapes", "PIP Patch: 4 shapes",
               "PIP Sequence: 2 or more shapes")

#: How the timing line names the interpolation of the first key (animation.EASING_KEYS' choices).
EASING_NAMES = {"LINEAR": "linear", "EASE_IN_OUT": "ease in-out", "EASE_IN": "ease in", "EASE_OUT": "ease out"}


class PIP_UL_pairs(bpy.types.UIList):
    """Part pairs: which loose part of A morphs into which part of B (-1: a point)"""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        row = layout.row(align=True)
        row.prop(item, "part_a", text="A")
        row.prop(item, "part_b", text="B")


class PIP_UL_controls(bpy.types.UIList):
    """Control shapes of a Bézier PIP in order, P0 first (reorder with the arrows)"""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        layout.use_property_split = False  # no decorator column: the sidebar is narrow
        if data.kind == "SEQUENCE":  # "P0 name" | its frame; the active shape is picked below the list
            row = layout.split(factor=0.68, align=True)
            row.label(text=f"P{index} {item.shape.name if item.shape else '(empty)'}")
            row.prop(item, "frame", text="")
            return
        row = layout.row(align=True)
        row.label(text=f"P{index}")
        row.prop(item, "shape", text="")


def draw_timing(layout, obj):
    """One line read from the keys that time the PIP (kinds.timing): their frames and interpolation, or
    "custom timing" with Reset Timing once they were edited in the Graph Editor."""
    from . import kinds
    now = kinds.timing(obj)
    if now is None:
        layout.label(text="No keys: Reset Timing writes them", icon='ERROR')
    elif now[2] == kinds.CUSTOM:
        layout.label(text=f"Custom timing, keys {now[0]:g}-{now[1]:g}", icon='GRAPH')
        layout.operator("pip.reset_timing", icon='LOOP_BACK')
    else:
        layout.label(text=f"Keys {now[0]:g}-{now[1]:g}, {EASING_NAMES[now[2]]}", icon='KEYFRAME')


def draw_motion_note(layout, settings):
    """Say what Motion does when Alignment is None: nothing moves, the shape itself travels from A to B."""
    if settings.motion != "NONE" and settings.alignment == "NONE":
        column = layout.column(align=True)
        column.label(text="No alignment: the object", icon='INFO')
        column.label(text="stays, the shape travels")


def draw_render_option(layout, settings):
    """Exact Solid in Renders, and what it does for a PIP that is not convex."""
    row = layout.row()
    row.use_property_split = False  # the label needs the width
    row.prop(settings, "exact_in_renders")
    if settings.exact_in_renders and not settings.stat_exact:  # the kernel cuts its solid at every rendered frame
        column = layout.column(align=True)
        column.label(text="Not convex: slower,", icon='INFO')  # fits the sidebar's default width
        column.label(text="seconds per frame if large")


class VIEW3D_PT_pip_create(bpy.types.Panel):
    """Create a PIP, a Bézier PIP or a PIP patch from the selected meshes"""
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "PIP"
    bl_label = "Create"

    def draw(self, context):
        layout = self.layout
        column = layout.column(align=True)
        for line in SELECT_HINT:
            column.label(text=line)
        column = layout.column(align=True)
        column.operator("pip.interpolate", icon='SHAPEKEY_DATA')
        column.operator("pip.bezier", icon='IPO_BEZIER')
        column.operator("pip.patch", icon='MESH_GRID')
        column.operator("pip.sequence", icon='SEQUENCE')
        found = problems.last()
        if found:
            box = layout.box()
            box.label(text="The last build failed:", icon='ERROR')
            box.label(text=f"'{found[0]}'")
            box.operator("pip.select_problem", icon='RESTRICT_SELECT_OFF')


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
        obj = context.active_object
        settings = obj.pip
        layout = self.layout
        layout.use_property_split = True
        if settings.kind == "SEQUENCE":
            self.draw_sequence(layout, obj)
            return
        if settings.kind != "PIP":
            self.draw_extended(layout, obj)
            return
        for name in ("source_a", "source_b", "method", "alignment", "motion"):
            layout.prop(settings, name)
        column = layout.column(align=True)
        column.prop(settings, "frame_start", text="Start")
        column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "easing")
        draw_timing(layout, obj)
        draw_motion_note(layout, settings)
        layout.prop(settings, "ee_material", text="Edges")
        if settings.ee_material == "SLOT":
            layout.prop(settings, "ee_slot")
        layout.prop(settings, "live_update")
        layout.operator("pip.rebuild", icon='FILE_REFRESH')
        layout.operator("pip.show_sources", icon='HIDE_OFF')
        layout.operator("pip.apply_at_frame", icon='MESH_DATA')
        draw_render_option(layout, settings)
        self.draw_pairs(layout, settings)
        self.draw_figures(layout.box(), settings)

    def draw_extended(self, layout, obj):
        """A Bézier PIP's control list or a patch's 2 × 2 grid, its parameters, frames and bake buttons."""
        from .core.combine import parameters_of
        settings = obj.pip
        if settings.kind == "BEZIER":
            self.draw_control_list(layout, settings)
        else:
            self.draw_patch_grid(layout, settings)
        column = layout.column(align=True)
        for name in parameters_of(settings.kind):
            if name in obj.keys():
                column.prop(obj, f'["{name}"]', text=name)
        column = layout.column(align=True)
        column.prop(settings, "frame_start", text="Start")
        column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "easing")
        draw_timing(layout, obj)
        for name in ("method", "alignment", "motion"):
            layout.prop(settings, name)
        draw_motion_note(layout, settings)
        layout.prop(settings, "live_update")
        layout.operator("pip.rebuild", icon='FILE_REFRESH')
        layout.operator("pip.show_sources", icon='HIDE_OFF')
        if settings.baked:
            layout.operator("pip.unbake_weights", icon='DRIVER')
        else:
            layout.operator("pip.bake_weights", icon='KEYFRAME')
        draw_render_option(layout, settings)
        self.draw_figures(layout.box(), settings)

    def draw_sequence(self, layout, obj):
        """A PIP Sequence: its shapes with the frame each is reached at (editable), the range, easing, figures."""
        settings = obj.pip
        self.draw_control_list(layout, settings, "Shapes, and the frame of each")
        if settings.control_index < len(settings.controls):
            row = layout.row()
            row.use_property_split = False  # the name needs the width
            row.prop(settings.controls[settings.control_index], "shape", text=f"P{settings.control_index}")
        column = layout.column(align=True)
        column.prop(settings, "frame_start", text="Start")
        column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "easing")
        draw_timing(layout, obj)
        layout.prop(settings, "live_update")
        layout.operator("pip.rebuild", icon='FILE_REFRESH')
        layout.operator("pip.show_sources", icon='HIDE_OFF')
        layout.operator("pip.apply_at_frame", icon='MESH_DATA')
        draw_render_option(layout, settings)
        self.draw_figures(layout.box(), settings)

    @staticmethod
    def draw_control_list(layout, settings, title=None):
        """The ordered control list with add, remove and move buttons beside it."""
        layout.label(text=title or f"Control Shapes (degree {max(len(settings.controls) - 1, 0)})")
        row = layout.row()
        row.template_list("PIP_UL_controls", "", settings, "controls", settings, "control_index", rows=4)
        buttons = row.column(align=True)
        buttons.operator("pip.control_add", icon='ADD', text="")
        buttons.operator("pip.control_remove", icon='REMOVE', text="")
        buttons.separator()
        buttons.operator("pip.control_move", icon='TRIA_UP', text="").direction = "UP"
        buttons.operator("pip.control_move", icon='TRIA_DOWN', text="").direction = "DOWN"

    @staticmethod
    def draw_patch_grid(layout, settings):
        """The four shapes S(u, v) as a grid laid out like the view Create placed them by: columns u = 0, 1 from
        left to right, rows v = 1, 0 from top to bottom (kinds.extended.corners_by_position); each editable."""
        from .core.combine import PATCH_CORNERS
        grid = layout.grid_flow(row_major=True, columns=3, even_columns=False, align=True)
        grid.use_property_split = False
        for text in ("", "u = 0", "u = 1"):
            grid.label(text=text)
        for v in (1, 0):
            grid.label(text=f"v = {v}")
            for u in (0, 1):
                index = PATCH_CORNERS.index((u, v))
                if index < len(settings.controls):
                    grid.prop(settings.controls[index], "shape", text="")
                else:
                    grid.label(text="(missing)")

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
        box.label(text=f"{settings.stat_vertices:,} vertices")
        box.label(text=f"{settings.stat_faces:,} faces")
        box.label(text="Exact boundary" if settings.stat_exact else "Superset: has inner faces")
        box.label(text=f"Build time {settings.stat_build_ms:.1f} ms")
        middle = {"PATCH": "u = v = 0.5", "SEQUENCE": "P0→P1 ½"}.get(settings.kind, "t = 0.5")
        if settings.stat_exact:  # a superset's faces overlap: their volume integral is not the solid's
            box.label(text=f"Volume at {middle}: {settings.stat_mid_volume:.4g}")
        if settings.status:
            box.label(text=settings.status)


CLASSES = (PIP_UL_pairs, PIP_UL_controls, VIEW3D_PT_pip_create, VIEW3D_PT_pip)


def register():
    """Register the list and the panel."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    """Unregister the panel and the list."""
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)

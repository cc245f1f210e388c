"""The last mesh problem a build ran into, and selecting it in Edit Mode so the user can fix it (#14).

A build that fails on a source mesh raises an error whose ``elements`` are the vertices, edges and faces the
message names, in the source's own numbers (core.interpolate.problem_elements), and whose ``operand`` says
which source it was. remember() keeps them with the source object; select() enters Edit Mode on that object
with exactly those elements selected, so Fill Holes, Merge by Distance or Recalculate Outside act on them.
"""
import bpy
import numpy as np

_last = {}  # "object": name, "elements": {"vertices", "edges", "faces"}, "message": str

#: pipcore's words for a problem -> what of it Blender's Select Non Manifold finds (all of them, not one).
_NON_MANIFOLD = {"not closed": (("boundary",), "the edges around its holes"),
                 "more than two faces": (("multi_face",), "the edges that more than two faces share"),
                 "fans of faces touch": (("verts",), "the vertices where separate fans of faces touch")}


def remember(exc, sources):
    """Keep the problem of the failed build ``exc`` (or the error it was raised from) on the source it names;
    ``sources`` are the build's source objects in operand order. Forgets the previous one either way."""
    _last.clear()
    error = exc
    while error is not None and getattr(error, "elements", None) is None:
        error = error.__cause__
    if error is None or error.operand is None or not 0 <= error.operand < len(sources):
        return
    if any(error.elements.values()) and sources[error.operand] is not None:
        _last.update(object=sources[error.operand].name, elements=error.elements, message=str(exc))


def forget():
    """Drop the remembered problem (a build succeeded)."""
    _last.clear()


def last():
    """(object name, elements) of the remembered problem whose object still exists, else None."""
    if _last and _last["object"] in bpy.data.objects:
        return _last["object"], _last["elements"]
    return None


def numbering_problem(obj):
    """Why the numbers of a problem cannot be selected on ``obj`` directly (its modifiers change the mesh:
    the numbers are those of the mesh Blender shows, with modifiers), else None."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        same = (len(mesh.vertices), len(mesh.polygons)) == (len(obj.data.vertices), len(obj.data.polygons))
    finally:
        evaluated.to_mesh_clear()
    if same:
        return None
    return (f"the numbers are those of '{obj.name}' with its modifiers; apply them (Ctrl A > Visual Geometry "
            f"to Mesh) or look at the modifier's result to find the problem")


def select(context):
    """Select the remembered problem's elements on its object in Edit Mode; returns a one-line summary.

    Raises ValueError when there is none or its numbers do not fit the object's mesh as it is now.
    """
    found = last()
    if found is None:
        raise ValueError("no mesh problem to select: the last build did not fail on a source mesh")
    obj = bpy.data.objects[found[0]]
    elements = found[1]
    problem = numbering_problem(obj)
    if problem:
        raise ValueError(problem)
    mesh = obj.data
    counts = {"vertices": len(mesh.vertices), "faces": len(mesh.polygons)}
    for kind, numbers in (("vertices", elements["vertices"]), ("faces", elements["faces"])):
        if any(n >= counts[kind] for n in numbers):
            raise ValueError(f"'{obj.name}' has changed since the build: it has no {kind[:-1]} {max(numbers)}")
    if context.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for other in context.view_layer.objects:
        other.select_set(other == obj)
    context.view_layer.objects.active = obj
    _flag(mesh.vertices, elements["vertices"])
    _flag(mesh.polygons, elements["faces"])
    wanted = {tuple(sorted(e)) for e in elements["edges"]}
    keys = np.empty(2 * len(mesh.edges), dtype=np.int32)
    mesh.edges.foreach_get("vertices", keys)
    edge_flags = [tuple(sorted(k)) in wanted for k in keys.reshape(-1, 2).tolist()]
    mesh.edges.foreach_set("select", np.array(edge_flags, dtype=bool))
    bpy.ops.object.mode_set(mode='EDIT')
    face_mode = bool(elements["faces"]) and not elements["vertices"]
    edge_mode = bool(elements["edges"])
    # through the operator: assigning tool_settings.mesh_select_mode here made Blender 4.3's glTF exporter
    # crash later in the session
    bpy.ops.mesh.select_mode(use_extend=False, use_expand=False,
                             type='FACE' if face_mode else 'EDGE' if edge_mode else 'VERT')
    kinds, what = _NON_MANIFOLD.get(next((k for k in _NON_MANIFOLD if k in _last["message"]), None), ((), ""))
    if kinds and not face_mode:
        # pipcore names one example; Blender's own tool selects every edge or vertex of that kind
        bpy.ops.mesh.select_non_manifold(extend=True, use_wire=False, use_boundary="boundary" in kinds,
                                         use_multi_face="multi_face" in kinds, use_non_contiguous=False,
                                         use_verts="verts" in kinds)
    if kinds and not face_mode:
        return f"Selected {what} of '{obj.name}' in Edit Mode"
    parts = [f"{len(v)} {k if len(v) != 1 else k[:-1]}" for k, v in
             (("vertices", elements["vertices"]), ("faces", elements["faces"])) if v]
    return f"Selected {' and '.join(parts)} of '{obj.name}' in Edit Mode"


def _flag(collection, numbers):
    """Set the select flag of the elements ``numbers`` of ``collection`` and clear it on all the others."""
    flags = np.zeros(len(collection), dtype=bool)
    flags[np.asarray(numbers, dtype=np.int64)] = True
    collection.foreach_set("select", flags)

"""The PIP looks like its sources: corner normals, UV maps, colour and other corner / point attributes, face
smooth flags, sharp edges and seams, read from the sources' evaluated meshes and given to the PIP's faces.

A face of a PIP never changes its normal with t, and a face that comes from a face of source s (face_dims 2)
is a scaled translate of it (docs/design.md, "Blender mapping"), so s's per-corner data applies to it
unchanged. Which source a face takes its looks from is the one it takes its material from
(core.family.material_shapes, CombinationMesh.face_shape): the first source, in control order, that gives it a
face, else the first that gives it an edge. A PIP corner is matched to a loop of that source by position (the
corner's position at that source's end is one of its vertices, moved by the source's alignment) within the
polygon face_polygons names; a face merged from several coplanar polygons finds the others through the loop at
that vertex whose polygon faces the same way.

The documented choices for faces no source gives a face to (edge ⊕ edge, and edge ⊕ edge ⊕ … for k shapes):

- normals: at each corner, the sum of the shaded normals of every contributing edge at that corner's end of
  it, where that edge is smooth (both polygons beside it shade it with one normal); a sharp edge adds nothing,
  and a face whose edges are all sharp is flat. Where the corner's vertex also has faces of some of those
  sources (a face of A next to the strip), only their edges count, so the strip joins those faces without a
  crease; where it has faces of several or of none, the normals blend. A smooth A into a smooth B then stays
  smooth across the strip that widens each edge, and a flat source stays flat.
- UVs and attributes: those of the face_shape source at the corner's end of the edge, in the polygon beside it
  (face_polygons): the strip carries the edge's texture stretched across it, in one piece with the faces of
  that source next to it.
- smooth when some edge gave a normal.

A face ⊕ face face (parallel faces) takes the first source's data, right at that end only.

Vertex groups (not attributes in Blender: names on the mesh, weights in its deform vertices) are per vertex, and
a PIP vertex moves from one vertex of each control (SourceLooks.nearest_vertex) to the next. Every group of
every control is on the PIP by name, A's first, then each later control's new names, the first control's active
group active (mesh_io.write_vertex_groups). A group takes all its weights from the first control, in control
order, that has a group of that name: at each PIP vertex, that control's weight at the vertex it moves from, and
no member where that vertex is none (no 0-weight members). So every group of A is exactly A's at t = 0, and a
group only B has is exactly B's at t = 1 (and a middle control's at its key). A weight cannot change with t, so
a name in both can be right at one end only; the start's is the one chosen, as it is what the animator set up
the PIP's modifiers on at the first frame, and the whole group comes from it rather than falling back to B's
weight where A's vertex is not a member: a Mask or Displace of A's group then shows A's region at t = 0, not
A's region plus parts of B's. (Taking the weight of the source whose faces a vertex is on has no answer per
vertex: a PIP vertex is a corner of faces from A, from B and edge ⊕ edge faces at once.)
Two groups that should blend with t can be given different names in the sources and mixed on the PIP with a
Vertex Weight Mix modifier driven by the key value. On the exact solid (of_boundary, of_pieces) a vertex at a
PIP vertex (the kernel's vertex_origins, or a corner whose weight there is 1) has its weights; a cut point
(where the PIP's faces cross) the mean over its corners of the weight interpolated in each corner's PIP face
(as the UVs are), and is a member where that is above 0.

Known limit, Blender's: custom normals are stored relative to each corner's own edges, so a corner beside an
edge that has collapsed to length 0 decodes its normal wrongly at exactly that end (t = 0 or 1). That happens
only on a smooth-shaded face of one source that is parallel to an edge or face of the other (an upright
smooth cylinder into an upright cube: its caps at t = 0); flat faces, and every frame strictly between the
ends, are right.
"""
from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from . import compat, mesh_io
from .core import kept
from .core.interpolate import native

#: Attribute names Blender itself keeps on meshes (positions, creases, bevel weights, normals): not copied.
BUILTIN_ATTRIBUTES = frozenset({"position", "crease_vert", "bevel_weight_vert", "custom_normal"})
#: Attribute types copied, with the foreach name of their value and its width.
COPIED_TYPES = {"FLOAT": ("value", 1), "INT": ("value", 1), "FLOAT2": ("vector", 2), "FLOAT_VECTOR": ("vector", 3),
                "FLOAT_COLOR": ("color", 4), "BYTE_COLOR": ("color", 4), "BOOLEAN": ("value", 1)}
#: Cosine above which the two shaded normals of an edge's end count as one (the edge is smooth there): a
#: smooth edge's two loops carry the same float normal, a sharp one differs by at least Blender's own
#: LNOR_SPACE_TRIGO_THRESHOLD (1 - 1e-4) for custom normals. pipcore.corner_looks applies it (cpp/src/looks.cpp,
#: kSmoothEdgeCosine, the same value); tests/python/test_corner_looks.py repeats it for its reference.
SMOOTH_EDGE_COSINE = 1.0 - 1e-5


@dataclass
class SourceLooks:
    """One source's evaluated mesh as corner data in world space (numbering as mesh_io.read_world_source).

    positions (V,3) float64; loop_vertex, loop_polygon, loop_next, loop_edge (L,); corner_normals (L,3) unit;
    polygon_normals (P,3) unit; smooth (P,) bool; edge_sharp, edge_seam (E,) bool; uv: name → (L,2);
    attributes: name → (data type, (L, width) values), point attributes read per corner; active_uv: the UV
    map renders use; colours: (active, render) colour attribute names ("" for none); groups: vertex group name →
    (V,) float32 weights (0 = not a member), in the object's order; active_group: the active one's name.
    """
    positions: np.ndarray
    loop_vertex: np.ndarray
    loop_polygon: np.ndarray
    loop_next: np.ndarray
    loop_edge: np.ndarray
    corner_normals: np.ndarray
    polygon_normals: np.ndarray
    smooth: np.ndarray
    edge_sharp: np.ndarray
    edge_seam: np.ndarray
    uv: dict = field(default_factory=dict)
    attributes: dict = field(default_factory=dict)
    active_uv: str = ""
    colours: tuple = ("", "")
    groups: dict = field(default_factory=dict)
    active_group: str = ""

    def moved(self, matrix):
        """These looks with positions and normals moved by the rigid 4×4 ``matrix`` (a source's alignment);
        themselves for the identity (a source that is not moved keeps its lookup tables)."""
        if np.array_equal(matrix, np.eye(4)):
            return self
        rotation = matrix[:3, :3]
        given = {f.name: getattr(self, f.name) for f in fields(self)}
        return SourceLooks(**{**given, "positions": self.positions @ rotation.T + matrix[:3, 3],
                              "corner_normals": _unit(self.corner_normals @ rotation.T),
                              "polygon_normals": _unit(self.polygon_normals @ rotation.T)})

    @cached_property
    def _tree(self):
        """(k-d tree of the vertices some loop uses, their indices): loose vertices are never a corner's."""
        used = np.unique(self.loop_vertex)
        return cKDTree(self.positions[used]), used

    def nearest_vertex(self, points, slot=None):
        """(C,) the used vertex nearest each of the (C,3) ``points``.

        A PIP's vertex at a source's end is usually that source vertex's position to the bit, so it is looked
        up exactly first (pipcore.exact_vertices, a hash table); only the points that are not (moved by an
        alignment, conditioned by the kernel) ask the k-d tree. ``slot``: the source's role (its control
        index); the answer is then kept (core.kept) for the same positions, loops and points (#13).
        """
        if slot is not None:
            key = kept.digest(self.positions, self.loop_vertex, points)
            return kept.kept(("corners", slot), key, lambda: self.nearest_vertex(points))
        found = native().exact_vertices(self.positions, self.loop_vertex, points).astype(np.int64)
        missing = np.flatnonzero(found < 0)
        if len(missing):
            tree, used = self._tree
            found[missing] = used[tree.query(points[missing])[1]]
        return found


@dataclass
class PipLooks:
    """What the PIP's mesh gets (mesh_io.write_looks): normals (L,3) per corner, smooth (F,), uv and attributes
    by name as in SourceLooks (per PIP corner), sharp and seam as (S,2) PIP vertex pairs, active_uv, colours;
    groups: vertex group name → (M,) weights per PIP vertex (0 = not a member), in order, and the active one's
    name (mesh_io.write_vertex_groups, write_mesh_vertex_groups)."""
    normals: np.ndarray
    smooth: np.ndarray
    uv: dict
    attributes: dict
    sharp: np.ndarray
    seam: np.ndarray
    active_uv: str = ""
    colours: tuple = ("", "")
    flat: bool = False  # every corner's normal is its face's own (Blender's default for flat faces)
    groups: dict = field(default_factory=dict)
    active_group: str = ""


def read_sources(objects, depsgraph, frames=None):
    """[SourceLooks] of the evaluated meshes of ``objects`` in world space, each at its frame of ``frames``
    (None: the current one), as the shapes are read (mesh_io.at_frame)."""
    frames = frames or [None] * len(objects)
    return [mesh_io.at_frame(obj, depsgraph, frame, read_source) for obj, frame in zip(objects, frames)]


def read_source(obj, depsgraph):
    """SourceLooks of obj's evaluated mesh (modifiers and shape keys applied) in world coordinates."""
    names = _group_names(obj, depsgraph)
    return mesh_io.with_evaluated_mesh(obj, depsgraph, lambda mesh, matrix: _source_looks(mesh, matrix, groups=names))


def _group_names(obj, depsgraph):
    """(names of the vertex groups of obj's evaluated mesh in order, the active one's name or "")."""
    groups = obj.evaluated_get(depsgraph).vertex_groups
    return [group.name for group in groups], groups.active.name if groups.active else ""


def read_sources_with_looks(objects, depsgraph, frames=None):
    """([(MeshArrays in world space, material index per polygon)], [SourceLooks]) of ``objects``, each at its
    frame of ``frames`` as read_sources reads them: the shape and its looks from one evaluated mesh, so a
    rebuild hands each source's mesh over once (#13), and inside mesh_io.keeping_reads both are kept."""
    frames = frames or [None] * len(objects)
    read = [mesh_io.at_frame(obj, depsgraph, frame, read_source_with_looks) for obj, frame in zip(objects, frames)]
    return [shape for shape, _ in read], [source for _, source in read]


def read_source_with_looks(obj, depsgraph):
    """((MeshArrays, material index per polygon), SourceLooks) of obj's evaluated mesh in world coordinates."""
    names = _group_names(obj, depsgraph)

    def both(mesh, matrix):
        loops = mesh_io.loop_arrays(mesh)  # polygons' loops and loop vertices read once for both
        shape = mesh_io.world_source(mesh, matrix, loops)
        return shape, _source_looks(mesh, matrix, shape[0].vertices, loops, names)
    return mesh_io.with_evaluated_mesh(obj, depsgraph, both)


def _source_looks(mesh, matrix, positions=None, loop_arrays=None, groups=((), "")):
    """SourceLooks of ``mesh`` moved by the 4×4 ``matrix``; normals by its inverse transpose. ``positions``: its
    vertices in world space when already read (mesh_io.world_source computes them the same way);
    ``loop_arrays``: its mesh_io.loop_arrays when already read; ``groups``: (its vertex group names in order,
    the active one's), whose weights are read (none: no cost)."""
    loops, polygons = len(mesh.loops), len(mesh.polygons)
    starts, sizes, loop_vertex = mesh_io.loop_arrays(mesh) if loop_arrays is None else loop_arrays
    owner = np.zeros(loops, dtype=np.int32)
    owner[starts[sizes > 0]] = 1
    owner = np.cumsum(owner) - 1
    order = np.argsort(starts, kind="stable")
    owner = order[owner].astype(np.int32)  # polygons need not store their loops in order
    position = np.arange(loops) - starts[owner]
    normal_matrix = np.linalg.inv(matrix[:3, :3]).T
    if positions is None:
        local = _get(mesh.vertices, "co", np.float32, 3 * len(mesh.vertices)).reshape(-1, 3).astype(np.float64)
        positions = local @ matrix[:3, :3].T + matrix[:3, 3]
    uv = {layer.name: _get(layer.data, "uv", np.float32, 2 * loops).reshape(-1, 2) for layer in mesh.uv_layers}
    render_uv = [layer.name for layer in mesh.uv_layers if layer.active_render]
    polygon_normals = _unit(_get(mesh.polygons, "normal", np.float32, 3 * polygons).reshape(-1, 3)
                            .astype(np.float64) @ normal_matrix.T)
    smooth = _get(mesh.polygons, "use_smooth", bool, polygons)
    if smooth.any() or mesh.has_custom_normals:
        corner_normals = _unit(compat.corner_normals(mesh).astype(np.float64) @ normal_matrix.T)
    else:  # Blender shades every corner of a flat face with the face's normal: no split normals to compute
        corner_normals = polygon_normals[owner]
    return SourceLooks(
        positions=positions,
        loop_vertex=loop_vertex, loop_polygon=owner,
        loop_next=(starts[owner] + (position + 1) % sizes[owner]).astype(np.int32),
        loop_edge=_get_index(mesh.loops, "MeshLoop", "edge_index", loops),
        corner_normals=corner_normals, polygon_normals=polygon_normals, smooth=smooth,
        edge_sharp=_get(mesh.edges, "use_edge_sharp", bool, len(mesh.edges)),
        edge_seam=_get(mesh.edges, "use_seam", bool, len(mesh.edges)),
        uv=uv, attributes=_corner_attributes(mesh, set(uv), loop_vertex), active_uv=(render_uv or [""])[0],
        colours=_colour_names(mesh), active_group=groups[1],
        groups=dict(zip(groups[0], mesh_io.read_vertex_weights(mesh, len(groups[0])))))


def _colour_names(mesh):
    """(active, render) colour attribute names of ``mesh``, "" where it has none."""
    colours = mesh.color_attributes
    active = colours.active_color.name if colours.active_color else ""
    index = colours.render_color_index
    return active, colours[index].name if 0 <= index < len(colours) else ""


def _corner_attributes(mesh, uv_names, loop_vertex):
    """name → (data type, (L, width)) of mesh's corner and point attributes (points read at each corner, whose
    vertex is ``loop_vertex`` (L,))."""
    found = {}
    for attribute in mesh.attributes:
        name, kind = attribute.name, attribute.data_type
        if (attribute.domain not in ("CORNER", "POINT") or kind not in COPIED_TYPES or name.startswith(".")
                or name in BUILTIN_ATTRIBUTES or name in uv_names or name.startswith("pip_")):
            continue
        key, width = COPIED_TYPES[kind]
        dtype = {"INT": np.int32, "BOOLEAN": bool}.get(kind, np.float32)
        values = _get(attribute.data, key, dtype, width * len(attribute.data)).reshape(-1, width)
        if attribute.domain == "POINT":
            values = values[loop_vertex]
        found[name] = (kind, values)
    return found


def _get(collection, attribute, dtype, count):
    """collection.foreach_get(attribute) into a new flat array of ``count`` elements."""
    values = np.empty(count, dtype=dtype)
    if count:
        collection.foreach_get(attribute, values)
    return values


def _get_index(collection, struct, attribute, count):
    """_get of an index property as int32, read in the dtype Blender copies at once (compat.index_dtype: in 3.4
    uint32, which reads 7,920 loops' vertices in 0.04 ms instead of 0.4 ms, #13)."""
    return _get(collection, attribute, compat.index_dtype(struct, attribute), count).astype(np.int32, copy=False)


def _unit(vectors):
    """Rows of ``vectors`` scaled to unit length (zero rows stay zero)."""
    lengths = np.linalg.norm(vectors, axis=1, keepdims=True)
    return vectors / np.where(lengths > 0.0, lengths, 1.0)


def alignments(result):
    """(k,4,4) the matrix each control's source was moved by before the sum (core.family.BuildResult): a plain
    PIP moves B only, an extended PIP every control."""
    matrix = np.asarray(result.alignment, dtype=np.float64)
    return matrix if matrix.ndim == 3 else np.stack([np.eye(4), matrix])


def pip_looks(family, sources, matrices):
    """PipLooks of the core.family.CombinationMesh ``family`` from its sources' SourceLooks (control order),
    each moved by its matrix (alignments). Which loop each PIP corner takes its looks from, the normals, smooth
    flags and edge flags come from pipcore.corner_looks (one pass in C++, the rules of this module's docstring);
    the UVs and attributes are then those loops' values."""
    moved = [source.moved(matrix) for source, matrix in zip(sources, matrices)]
    ends = [source.nearest_vertex(controls, slot=i)
            for i, (source, controls) in enumerate(zip(moved, family.controls))]  # (M,) each
    loops, normals, smooth, sharp, seam, _ = native().corner_looks(
        family.face_sizes, family.face_indices, family.face_shape, family.face_dims, family.face_polygons,
        family.interior_positions(), ends, moved)
    shape = np.repeat(np.asarray(family.face_shape), np.asarray(family.face_sizes, dtype=np.int64))
    groups = {}
    for source, end in zip(moved, ends):  # the first control that has a group gives all its weights
        for name, weights in source.groups.items():
            groups.setdefault(name, weights[end])
    # Blender shades a face that is not smooth with its own normal whatever custom normals its corners have,
    # so a PIP with no smooth face needs none (setting them costs 0.8 s per 130,000 corners in Blender)
    return PipLooks(normals=normals, smooth=smooth, uv=_gather(moved, shape, loops, "uv"),
                    attributes=_gather(moved, shape, loops, "attributes"), sharp=sharp, seam=seam,
                    active_uv=next((s.active_uv for s in moved if s.active_uv), ""),
                    colours=next((s.colours for s in moved if any(s.colours)), ("", "")), flat=not smooth.any(),
                    groups=groups, active_group=next((s.active_group for s in moved if s.active_group), ""))


def _gather(moved, shape, loops, which):
    """name → values per PIP corner of the sources' ``which`` ("uv" or "attributes"): each corner the values of
    its matched loop; zero for a source without that name; the first source's data type for attributes. One
    gather per name from the sources' values stacked in control order."""
    names = {}
    for source in moved:
        for name, values in getattr(source, which).items():
            names.setdefault(name, values)
    offsets = np.cumsum([0] + [len(source.loop_vertex) for source in moved[:-1]])
    stacked_loops = loops + offsets[shape]
    result = {}
    for name, first in names.items():
        kind, sample = first if which == "attributes" else (None, first)
        blocks = []
        for source in moved:
            data = getattr(source, which).get(name)
            data = data[1] if which == "attributes" and data is not None else data
            if data is None or data.shape[1] != sample.shape[1]:  # missing, or the same name with another width
                data = np.zeros((len(source.loop_vertex), sample.shape[1]), dtype=sample.dtype)
            blocks.append(data.astype(sample.dtype, copy=False))
        values = np.concatenate(blocks)[stacked_loops]
        result[name] = (kind, values) if which == "attributes" else values
    return result


def read_own(mesh, groups=((), "")):
    """SourceLooks of a mesh as it is, in its own coordinates (a PIP's own looks, for Apply at Frame), with the
    weights of its vertex groups ``groups`` (names in order, the active one's: its object's groups)."""
    return _source_looks(mesh, np.eye(4), groups=groups)


#: A cut point's corner whose weight at one PIP corner is above this lies on that PIP vertex (barycentric
#: weights of float32 positions near 1 are off by ~1e-7): the kernel met it as a crossing, not as the vertex.
AT_VERTEX_WEIGHT = 1.0 - 1e-5


def _solid_groups(own, vertex_origins, corner_weights, corner_vertices, corner_at=None):
    """name → (V,) weights of a solid's vertices from the PIP's own groups: a vertex at a PIP vertex
    (``vertex_origins`` (V,) ≥ 0, or a corner of it on one: ``corner_at`` (L,) that PIP loop, else -1) takes that
    vertex's weights; a cut point the mean of its corners' values, ``corner_weights(per-PIP-loop values (L_pip,))``
    (L,) (each interpolated in its PIP face), over its corners (``corner_vertices`` (L,): their solid vertex)."""
    origins = np.asarray(vertex_origins, dtype=np.int64).copy()
    if corner_at is not None:
        on = np.flatnonzero((corner_at >= 0) & (origins[corner_vertices] < 0))
        origins[corner_vertices[on]] = own.loop_vertex[corner_at[on]]
    cut = np.flatnonzero(origins < 0)
    corners = np.bincount(corner_vertices, minlength=len(origins))
    result = {}
    for name, weights in own.groups.items():
        values = weights[np.maximum(origins, 0)].astype(np.float64)
        if len(cut):
            mean = np.bincount(corner_vertices, weights=corner_weights(weights[own.loop_vertex]),
                               minlength=len(origins)) / np.maximum(corners, 1)
            values[cut] = mean[cut]
        result[name] = values.astype(np.float32)
    return result


def of_boundary(own, boundary, corner_loops, edge_loops):
    """PipLooks of the exact solid ``boundary`` (pipcore.Boundary of a PIP's family) from the PIP's own looks
    ``own`` (read_own): each corner takes the data of the PIP loop behind it (``corner_loops`` (L,)), each edge
    the flags of the PIP edge it lies on (the edge out of ``edge_loops`` (L,)), each face its PIP face's smooth
    flag. A PIP's faces keep their normals and corner data at every t, so they are right on the solid too."""
    sizes = np.asarray(boundary.face_sizes, dtype=np.int64)
    indices = np.asarray(boundary.face_indices, dtype=np.int64)
    starts = np.repeat(np.cumsum(sizes) - sizes, sizes)
    following = indices[starts + (np.arange(len(indices)) - starts + 1) % np.repeat(sizes, sizes)]
    edges = own.loop_edge[edge_loops]
    ends = np.column_stack([indices, following])
    smooth = own.smooth[np.asarray(boundary.face_origins)]
    groups = _solid_groups(own, boundary.vertex_origins, lambda values: values[corner_loops], indices)
    return PipLooks(normals=own.corner_normals[corner_loops], smooth=smooth, groups=groups,
                    active_group=own.active_group,
                    uv={name: values[corner_loops] for name, values in own.uv.items()},
                    attributes={name: (kind, values[corner_loops]) for name, (kind, values) in own.attributes.items()},
                    sharp=ends[own.edge_sharp[edges]], seam=ends[own.edge_seam[edges]], active_uv=own.active_uv,
                    colours=own.colours, flat=not smooth.any())


def of_pieces(own, solid, corner_loops, weights, edge_loops):
    """PipLooks of a solid made of pieces of a PIP's faces (core.exact_solid.Solid of a general family) from the
    PIP's own looks ``own`` (read_own): each corner the weighted sum of the data of the PIP loops behind it
    (``corner_loops``, ``weights`` (L,n): a cut point inside its face is interpolated there, core.exact_solid.
    corner_weights), corner normals normalised; integer and boolean attributes the loop of the largest weight;
    each edge on a PIP edge (``edge_loops`` (L,), the loop it runs from, -1 for none) that edge's flags; each
    face its PIP face's smooth flag."""
    sizes = np.asarray(solid.face_sizes, dtype=np.int64)
    indices = np.asarray(solid.face_indices, dtype=np.int64)
    starts = np.repeat(np.cumsum(sizes) - sizes, sizes)
    following = indices[starts + (np.arange(len(indices)) - starts + 1) % np.repeat(sizes, sizes)]
    ends = np.column_stack([indices, following])
    on = edge_loops >= 0
    edges = own.loop_edge[edge_loops[on]]
    strongest = np.take_along_axis(corner_loops, weights.argmax(axis=1)[:, None], axis=1)[:, 0]

    def mixed(values):
        if values.dtype.kind in "biu":
            return values[strongest]
        return np.einsum("ln,lnw->lw", weights, values[corner_loops].astype(np.float64)).astype(values.dtype)

    smooth = own.smooth[np.asarray(solid.face_origins)]
    at = np.where(weights.max(axis=1) > AT_VERTEX_WEIGHT, strongest, -1)
    groups = _solid_groups(own, solid.vertex_origins, lambda values: mixed(values[:, None].astype(np.float64))[:, 0],
                           indices, at)
    return PipLooks(normals=_unit(mixed(own.corner_normals)), smooth=smooth, groups=groups,
                    active_group=own.active_group,
                    uv={name: mixed(values) for name, values in own.uv.items()},
                    attributes={name: (kind, mixed(values)) for name, (kind, values) in own.attributes.items()},
                    sharp=ends[on][own.edge_sharp[edges]], seam=ends[on][own.edge_seam[edges]],
                    active_uv=own.active_uv, colours=own.colours, flat=not smooth.any())

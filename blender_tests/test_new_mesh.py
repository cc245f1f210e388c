"""A new PIP mesh gets its edges from the add-on (mesh_io._mesh_edges, #13) instead of Blender's calc_edges: they
must be the edges Blender makes, each corner's edge must join it to the next corner, and the sharp edges and seams
must land on the same vertex pairs.

References: Blender's own mesh.update(calc_edges=True) on the same polygons, and mesh.validate() (which repairs,
and so reports, a loop whose edge does not join its vertices).
"""
import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part


@pytest.fixture
def mesh_io():
    """The add-on's mesh_io module."""
    return addon_part("mesh_io")


def polygons_of(mesh):
    """(vertices (V,3), face sizes, flat face indices) of ``mesh``, read element by element."""
    vertices = np.array([v.co[:] for v in mesh.vertices])
    sizes = np.array([len(p.vertices) for p in mesh.polygons])
    indices = np.array([i for p in mesh.polygons for i in p.vertices])
    return vertices, sizes, indices


def blender_edges(vertices, sizes, indices):
    """A mesh of these polygons whose edges Blender made (calc_edges)."""
    mesh = bpy.data.meshes.new("calc_edges")
    mesh.from_pydata(vertices.tolist(), [], np.split(indices, np.cumsum(sizes)[:-1]))
    mesh.update(calc_edges=True)
    return mesh


def edge_set(mesh, which=None):
    """{(low, high)} of ``mesh``'s edges, or of those with the flag ``which``."""
    return {tuple(sorted(e.vertices)) for e in mesh.edges if which is None or getattr(e, which)}


def assert_edges_like_blenders(mesh, reference):
    """``mesh`` has the reference's edges, no loose ones, and every loop's edge runs to its polygon's next loop."""
    assert edge_set(mesh) == edge_set(reference)
    assert len(mesh.edges) == len(reference.edges)
    assert not any(e.is_loose for e in mesh.edges)
    for polygon in mesh.polygons:
        loops = list(polygon.loop_indices)
        for here, after in zip(loops, loops[1:] + loops[:1]):
            edge = mesh.edges[mesh.loops[here].edge_index]
            assert set(edge.vertices) == {mesh.loops[here].vertex_index, mesh.loops[after].vertex_index}
    assert not mesh.validate()


@pytest.mark.parametrize("kind", ["cylinder", "uvsphere", "icosphere", "cube"])
def test_a_new_mesh_has_the_edges_blender_makes(mesh_io, empty_scene, kind):
    source = add_primitive(kind, "S")
    vertices, sizes, indices = polygons_of(source.data)
    mesh = mesh_io.new_mesh("made", vertices, sizes, indices)
    assert_edges_like_blenders(mesh, blender_edges(vertices, sizes, indices))


def test_an_open_non_manifold_mesh_has_the_edges_blender_makes(mesh_io, empty_scene):
    # three quads on one edge (0, 1), a triangle hanging off another, polygons of mixed orientation
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1], [1, 0, 1], [0, -1, 0],
                         [1, -1, 0], [2, 0, 0]], dtype=float)
    sizes = np.array([4, 4, 4, 3])
    indices = np.array([0, 1, 3, 2, 1, 0, 4, 5, 0, 1, 7, 6, 1, 8, 3])
    mesh = mesh_io.new_mesh("made", vertices, sizes, indices)
    assert_edges_like_blenders(mesh, blender_edges(vertices, sizes, indices))


def test_the_pip_s_sharp_edges_are_on_the_vertex_pairs_given(mesh_io, empty_scene):
    source = add_primitive("cylinder", "S")
    vertices, sizes, indices = polygons_of(source.data)
    reference = blender_edges(vertices, sizes, indices)
    pairs = [tuple(e.vertices) for e in reference.edges][::3]
    seams = [tuple(e.vertices)[::-1] for e in reference.edges][1::5]  # either direction names an edge
    for mesh in (mesh_io.new_mesh("made", vertices, sizes, indices), reference):  # ours, and Blender's order
        mesh_io._set_edge_flags(mesh, {"use_edge_sharp": np.array(pairs), "use_seam": np.array(seams)})
        assert edge_set(mesh, "use_edge_sharp") == {tuple(sorted(p)) for p in pairs}
        assert edge_set(mesh, "use_seam") == {tuple(sorted(p)) for p in seams}


@pytest.mark.parametrize("count", [1, 7, 5340, 1 << 16, (1 << 16) + 1])
def test_edge_keys_are_numbered_as_np_unique_numbers_them(mesh_io, count):
    rng = np.random.default_rng(count)
    ends = np.sort(rng.integers(0, count, size=(3000, 2)), axis=1)
    keys, inverse = mesh_io._unique_pairs(ends[:, 0], ends[:, 1], count)
    expected_keys, expected_inverse = np.unique(ends[:, 0] * count + ends[:, 1], return_inverse=True)
    np.testing.assert_array_equal(keys, expected_keys)
    np.testing.assert_array_equal(inverse, expected_inverse)

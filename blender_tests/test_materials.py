"""Per-face materials and attributes: faces from a face of A keep its material, faces from B likewise."""
import bpy
import numpy as np
import pytest

from helpers import PLACE_A, PLACE_B, add_primitive, pip_object, rebuild, run_pip, select_pair

KINDS = {"VF": 2, "EE": 4, "EF": 5, "FV": 6, "FE": 7, "FF": 8}  # pipcore.FaceKind: 3·dim A + dim B


@pytest.fixture
def two_material_pip(empty_scene):
    """Cube A with material Red on its faces 0..2 and Blue on 3..5, cone B with Green; their PIP."""
    a = add_primitive("cube", "A", **PLACE_A)
    for name in ("Red", "Blue"):
        a.data.materials.append(bpy.data.materials.new(name))
    for polygon in a.data.polygons:
        polygon.material_index = 0 if polygon.index < 3 else 1
    b = add_primitive("cone", "B", **PLACE_B)
    b.data.materials.append(bpy.data.materials.new("Green"))
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a, b, pip_object()


def face_ints(mesh, name):
    """The integer face attribute ``name`` read element by element (not through the add-on)."""
    return np.array([item.value for item in mesh.attributes[name].data])


def test_slots_are_a_then_b(two_material_pip):
    assert [m.name for m in two_material_pip[2].data.materials] == ["Red", "Blue", "Green"]


def test_attributes_are_written_with_valid_kinds(two_material_pip):
    a, b, obj = two_material_pip
    mesh = obj.data
    kinds = face_ints(mesh, "pip_kind")
    assert set(kinds) <= set(KINDS.values())
    dims_a, dims_b = kinds // 3, kinds % 3
    # General position (A is rotated): each face of A and of B appears exactly once, as FV or VF
    assert (dims_a == 2).sum() == len(a.data.polygons) and (dims_b == 2).sum() == len(b.data.polygons)
    source_a, source_b = face_ints(mesh, "pip_source_a"), face_ints(mesh, "pip_source_b")
    assert sorted(source_a[dims_a == 2]) == list(range(6))  # the cube's 6 faces, each once
    assert sorted(source_b[dims_b == 2]) == list(range(33))  # the cone's 32 sides and base


def test_faces_from_a_and_b_keep_their_material(two_material_pip, empty_scene):
    """Match each PIP face to the source face with the same normal (independent of the add-on's maps)."""
    a, b, obj = two_material_pip
    kinds = face_ints(obj.data, "pip_kind")
    normals = np.array([tuple(p.normal) for p in obj.data.polygons])  # constant in t; Basis is t = 0 ...
    empty_scene.frame_set((empty_scene.frame_start + empty_scene.frame_end) // 2)
    mid = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    normals = np.array([tuple(p.normal) for p in mid.polygons])  # ... where B's faces have no area: use t=0.5
    for source, dim_is_face, offset in ((a, kinds // 3 == 2, 0), (b, kinds % 3 == 2, 2)):
        world = np.array(source.matrix_world.to_3x3().inverted().transposed())
        source_normals = np.array([tuple(p.normal) for p in source.data.polygons]) @ world.T
        source_normals /= np.linalg.norm(source_normals, axis=1, keepdims=True)
        expected = np.array([p.material_index for p in source.data.polygons]) + offset
        for face in np.flatnonzero(dim_is_face & (kinds != KINDS["FF"] if offset else dim_is_face)):
            match = np.argmax(source_normals @ normals[face])
            assert source_normals[match] @ normals[face] > 1 - 1e-5  # float32 normals: ~1e-7 apart
            assert mid.polygons[face].material_index == expected[match]


def test_edge_edge_faces_take_the_chosen_slot(two_material_pip):
    obj = two_material_pip[2]
    ee = face_ints(obj.data, "pip_kind") == KINDS["EE"]
    assert ee.sum() > 0
    indices = np.array([p.material_index for p in obj.data.polygons])
    assert set(indices[ee]) <= {0, 1}  # default "From A": one of A's slots
    obj.pip.ee_material, obj.pip.ee_slot = "SLOT", 2
    assert rebuild() == {'FINISHED'}
    ee = face_ints(obj.data, "pip_kind") == KINDS["EE"]
    indices = np.array([p.material_index for p in obj.data.polygons])
    assert set(indices[ee]) == {2} and set(indices[~ee]) == {0, 1, 2}

"""Hidden sources go into one "PIP Sources" collection, excluded from renders, and come back with Show Sources
(#14): through the operators, as a user would, with the sources in the user's own collections.

References: the collections Blender reports for each object (users_collection), set up here by hand; the PIP's
ends against Blender's own loop triangles of the sources (helpers.assert_end_is).
"""
import bpy
import pytest

from helpers import add_primitive, addon_part, assert_end_is, pip_object, run_pip, select_pair


@pytest.fixture
def props(empty_scene):
    """A user collection "Props" holding cube A (also linked to the scene's own collection) and cone B."""
    collection = bpy.data.collections.new("Props")
    empty_scene.collection.children.link(collection)
    a = add_primitive("cube", "A", location=(-2, 0, 0))
    b = add_primitive("cone", "B", location=(2, 0, 0))
    for obj in (a, b):
        collection.objects.link(obj)
    empty_scene.collection.objects.unlink(b)  # A is in both, B only in Props
    return collection, a, b


def sources_collection(scene):
    """The scene's child collections whose name starts with PIP Sources."""
    found = [c for c in scene.collection.children if c.name.startswith("PIP Sources")]
    assert len(found) <= 1
    return found[0] if found else None


def test_create_moves_the_sources_into_one_collection_excluded_from_renders(props, empty_scene):
    collection, a, b = props
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    home = sources_collection(empty_scene)
    assert home is not None and home.hide_render
    assert list(a.users_collection) == [home] and list(b.users_collection) == [home]
    assert not collection.objects and a.name not in empty_scene.collection.objects
    assert a.hide_get() and a.hide_render and b.hide_get()
    obj = pip_object()
    a.modifiers.new("Bevel", 'BEVEL').width = 0.2  # still read as Blender evaluates it, from the collection
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert_end_is(obj, 0, a)


def test_show_sources_puts_them_back_where_they_were(props, empty_scene):
    collection, a, b = props
    select_pair(a, b)
    run_pip()
    obj = pip_object()
    b2 = add_primitive("icosphere", "C", location=(0, 3, 0))
    a.hide_set(False)  # the user shows A (eye icon) to pick it again
    select_pair(a, b2)  # A is a source of a second PIP: where it came from must not become PIP Sources
    assert run_pip() == {'FINISHED'}
    select_pair(obj, obj)
    assert bpy.ops.pip.show_sources('EXEC_DEFAULT', True) == {'FINISHED'}
    assert set(a.users_collection) == {collection, empty_scene.collection}
    assert list(b.users_collection) == [collection]
    assert not a.hide_get() and not a.hide_render and not b.hide_get() and not b.hide_render
    assert "pip_collections" not in a.keys()
    assert sources_collection(empty_scene) is not None  # C is still in it
    assert list(b2.users_collection) == [sources_collection(empty_scene)]


def test_the_collection_goes_when_it_is_empty_and_a_lost_home_falls_back_to_the_scene(props, empty_scene):
    collection, a, b = props
    select_pair(a, b)
    run_pip()
    bpy.data.collections.remove(collection)  # the user deleted Props meanwhile
    addon_api = addon_part("api")
    addon_api.show_sources(pip_object())
    assert list(b.users_collection) == [empty_scene.collection]
    assert list(a.users_collection) == [empty_scene.collection]
    assert sources_collection(empty_scene) is None


def test_api_can_leave_the_sources_alone(props, empty_scene):
    collection, a, b = props
    api = addon_part("api")
    api.create_pip(a, b, hide_sources=False)
    assert set(a.users_collection) == {collection, empty_scene.collection} and not a.hide_get()
    assert sources_collection(empty_scene) is None

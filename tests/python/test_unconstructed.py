"""Objects that were not constructed must raise, not crash: T.__new__(T) skips __init__ and leaves no C++ object
behind it, so every method and property says so with a TypeError instead of reading garbage."""
import pytest

import pipcore
import shapes as S

#: Arguments for the methods that take some; every other public name is a property.
METHOD_ARGS = {
    (pipcore.PIP, "positions"): (0.5,),
    (pipcore.Combination, "positions"): ([0.5, 0.5],),
    (pipcore.BezierPIP, "positions"): (0.5,),
    (pipcore.BilinearPatch, "positions"): (0.5, 0.5),
    (pipcore.PIP, "boundary"): (0.5,),
    (pipcore.Combination, "boundary"): ([0.5, 0.5],),
    (pipcore.BezierPIP, "boundary"): (0.5,),
    (pipcore.BilinearPatch, "boundary"): (0.5, 0.5),
}
CLASSES = [pipcore.Polyhedron, pipcore.PIP, pipcore.Combination, pipcore.BezierPIP, pipcore.BilinearPatch,
           pipcore.Boundary]


def members(cls):
    for name in sorted(n for n in dir(cls) if not n.startswith("_")):
        if name != "from_arrays":  # a static constructor, no self
            yield name


@pytest.mark.parametrize("cls,name", [(cls, name) for cls in CLASSES for name in [*members(cls), "__repr__"]],
                         ids=lambda x: getattr(x, "__name__", x))
def test_every_member_of_an_unconstructed_object_raises(cls, name):
    empty = cls.__new__(cls)
    with pytest.raises(TypeError, match="without being initialised"):
        if isinstance(getattr(cls, name), property):
            getattr(empty, name)
        else:
            getattr(empty, name)(*METHOD_ARGS.get((cls, name), ()))


def test_an_unconstructed_polyhedron_is_refused_by_the_functions():
    """pybind11 refuses it before the call (a RuntimeError naming the missing holder): raised, not a crash."""
    empty = pipcore.Polyhedron.__new__(pipcore.Polyhedron)
    a = pipcore.Polyhedron(*S.cube())
    for call in (lambda: pipcore.interpolate(a, empty), lambda: pipcore.combine([empty, a]),
                 lambda: pipcore.bezier([a, empty]), lambda: pipcore.bilinear(a, a, a, empty)):
        with pytest.raises((TypeError, RuntimeError)):
            call()

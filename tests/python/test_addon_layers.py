"""The add-on's modules import only modules below them (docs/design.md, "Layers and data flow"): no cycle,
and no module reaches up a layer. Read from the source with ast, so nothing is imported (no bpy needed)."""
import ast
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "pip_addon"

#: Layer of each module, bottom first; a module may import modules of its own layer or lower ones.
LAYERS = {
    "core": 0,
    "guard": 1, "compat": 1, "mesh_io": 2, "looks": 2, "animation": 2, "materials": 2, "objects": 3,
    "problems": 3,
    "kinds": 4,
    "live": 5,
    "properties": 6, "preferences": 6,
    "api": 7,  # the scripting API: the operators are thin wrappers over it
    "operators": 8, "panels": 8, "render": 8,
    "": 9,  # the package's __init__: registration, above everything
}


def module_name(path):
    """'kinds.plain' for python/pip_addon/kinds/plain.py, 'kinds' for kinds/__init__.py, '' for __init__.py."""
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path):
    """The add-on modules a file imports (relative imports, resolved to dotted names)."""
    name = module_name(path)
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    package = [p for p in package if p]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = package[:len(package) - (node.level - 1)]
            if node.module:
                found.add(".".join(base + node.module.split(".")))
            else:
                found.update(".".join(base + [alias.name]) for alias in node.names)
    return found


def layer(name):
    """The layer of a module: its own entry, else its top package's (core.*, kinds.*)."""
    return LAYERS.get(name, LAYERS.get(name.split(".")[0]))


@functools.lru_cache(maxsize=None)
def graph():
    """module → the modules (of this package) it imports."""
    files = {module_name(p): p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}
    known = set(files)

    def resolve(target):  # "core.interpolate.native" style names: the longest prefix that is a module
        while target and target not in known:
            target = target.rpartition(".")[0]
        return target

    return {name: {resolve(t) for t in imports(path)} - {name} for name, path in files.items()}


def test_every_module_has_a_layer():
    assert [name for name in graph() if layer(name) is None] == []


@pytest.mark.parametrize("name", sorted(graph()))
def test_imports_go_down_only(name):
    edges = graph()[name]
    upward = sorted(t for t in edges if layer(t) > layer(name)
                    and not (t and name.startswith(t + ".")))  # a submodule may import its own package
    assert upward == [], f"{name or '__init__'} imports up: {upward}"


def test_no_import_cycle():
    g = graph()
    state, cycles = {}, []

    def visit(node, path):
        state[node] = "open"
        for nxt in g.get(node, ()):
            if state.get(nxt) == "open":
                cycles.append(path[path.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for node in g:
        if node not in state:
            visit(node, [node])
    assert cycles == []

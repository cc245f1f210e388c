"""PIP for Blender: morph one polyhedron into another with Kaul & Rossignac's PIPs.

C(t) = (1-t)·A ⊕ t·B becomes one mesh with a Basis shape key (t=0) and one key "PIP" (t=1) whose value is
keyframed from 0 to 1. The file plays without this add-on.

This module imports no bpy at load time, so ``pip_addon.core`` stays importable outside Blender; the bpy
parts are imported by register().
"""
import importlib.machinery
import importlib.util
import os
import re
import sys
from pathlib import Path

bl_info = {
    "name": "PIP: Solid-Interpolating Deformations",
    "author": "PIP for Blender contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Object > Create PIP; View3D > Sidebar > PIP",
    "description": "Morph one mesh into another by a weighted Minkowski sum (Kaul & Rossignac PIPs)",
    "category": "Animation",
}

#: Environment variable naming a pipcore build outside the package, a file or the folder holding it (for
#: development, e.g. build/cpp; the package's own pipcore*.so always wins).
PIPCORE_PATH_ENV = "PIPCORE_PATH"

_PYTHON_TAG = re.compile(r"cpython-(\d)(\d+)")


def _modules_in(folder):
    """Files in folder that may be pipcore, extension modules first."""
    found = [p for p in folder.glob("pipcore*") if p.suffix in (".so", ".pyd") or p.name == "pipcore.py"]
    return sorted(found, key=lambda p: (p.suffix == ".py", p.name))


def find_native(package_dir, env_path=None):
    """Locate the native module: return (path, None) or (None, one-line message saying what is wrong)."""
    found = _modules_in(Path(package_dir))
    if not found and env_path:
        env = Path(env_path)
        found = _modules_in(env) if env.is_dir() else [env] if env.is_file() else []
    loadable = [p for p in found if any(p.name == "pipcore" + s for s in importlib.machinery.all_suffixes())]
    if loadable:
        return loadable[0], None
    running = f"{sys.version_info.major}.{sys.version_info.minor}"
    host = f"{_blender_name()} runs Python {running}"
    if not found:
        return None, (f"PIP: native module pipcore is missing from {package_dir} ({host}; build it for "
                      f"Python {running} and copy pipcore*.so next to __init__.py)")
    tags = sorted({".".join(m.groups()) for p in found for m in [_PYTHON_TAG.search(p.name)] if m})
    built = ", ".join(tags) or "another platform"
    names = ", ".join(p.name for p in found)
    return None, (f"PIP: native module {names} was built for Python {built}, but {host}; "
                  f"install the add-on zip that carries a module for Python {running}, "
                  f"or rebuild pipcore for Python {running}")


def _blender_name():
    """The running Blender ("Blender 4.3.2"), or "this Python" outside it (the package imports without bpy)."""
    try:
        import bpy
    except ImportError:
        return "this Python"
    return f"Blender {bpy.app.version_string}"


def _load_native():
    """Import pipcore as ``pip_addon.pipcore``; return (module or None, error message or None)."""
    path, error = find_native(Path(__file__).parent, os.environ.get(PIPCORE_PATH_ENV))
    if error:
        return None, error
    module = _loaded_from(path)
    if module is None:
        try:
            module = _import_file(f"{__name__}.pipcore", path)
        except Exception as exc:  # whatever a broken build raises, the add-on must stay importable
            return None, f"PIP: native module {path.name} failed to load: {exc}"
    sys.modules[f"{__name__}.pipcore"] = module
    # Also as top-level pipcore: a pybind11 module initialised twice in one process fails ("type already
    # registered") and may abort at exit, so a later `import pipcore` of the same build must find this one.
    sys.modules.setdefault("pipcore", module)
    return module, None


def _loaded_from(path):
    """The pipcore already imported from path (before a script reload, or by a test), or None."""
    for name in (f"{__name__}.pipcore", "pipcore"):
        file = getattr(sys.modules.get(name), "__file__", None)
        if file and Path(file).resolve() == Path(path).resolve():
            return sys.modules[name]
    return None


def _import_file(name, path):
    """Execute the module file at path as module ``name``."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: The native module, or None; NATIVE_ERROR then says why (shown as the operator's poll message).
pipcore, NATIVE_ERROR = _load_native()


def _parts():
    """The bpy modules with register()/unregister(), in registration order."""
    from . import live, operators, panels, preferences, properties, render
    return (preferences, properties, operators, panels, live, render)


def register():
    """Register properties, operators, panel and live update (works without pipcore: poll then explains)."""
    for part in _parts():
        part.register()


def unregister():
    """Remove what register() added, in reverse order."""
    for part in reversed(_parts()):
        part.unregister()

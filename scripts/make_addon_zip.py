#!/usr/bin/env python3
"""Build the installable add-on zip: pip_addon/ with the native module pipcore*.so and its .pyi inside.

    /usr/bin/python3 scripts/make_addon_zip.py [--module PATH] [--output PATH]

Run it with the Python that Blender uses (Debian: /usr/bin/python3): the default module is the build's
pipcore for that interpreter's extension suffix, so a zip never carries a module for another Python.
The zip installs with Blender's Preferences > Add-ons > Install (bpy.ops.preferences.addon_install) and,
through pip_addon/blender_manifest.toml, as a Blender 4.2+ extension.
"""
import argparse
import ast
import sys
import sysconfig
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SOURCE = REPO / "python" / "pip_addon"
STUB = REPO / "cpp" / "bindings" / "pipcore.pyi"
#: Files of the source tree that never go into the zip (build products, caches, a stale module).
EXCLUDED_SUFFIXES = {".pyc", ".so", ".pyd"}


def addon_version(init_file):
    """bl_info["version"] of the add-on's __init__.py as "x.y.z", read without importing it."""
    for node in ast.parse(init_file.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "bl_info" for t in node.targets):
            return ".".join(str(v) for v in ast.literal_eval(node.value)["version"])
    raise SystemExit(f"{init_file}: no bl_info")


def default_module():
    """build/cpp/pipcore<EXT_SUFFIX> of the running interpreter."""
    return REPO / "build" / "cpp" / f"pipcore{sysconfig.get_config_var('EXT_SUFFIX')}"


def sources(folder):
    """(path, name in zip) of every add-on file to ship, in a stable order."""
    for path in sorted(folder.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix not in EXCLUDED_SUFFIXES:
            yield path, Path("pip_addon") / path.relative_to(folder)


def write_zip(output, module, stub):
    """Write the zip to ``output``; returns the number of files written."""
    output.parent.mkdir(parents=True, exist_ok=True)
    entries = list(sources(SOURCE)) + [(module, Path("pip_addon") / module.name),
                                       (stub, Path("pip_addon") / stub.name)]
    with zipfile.ZipFile(output, "w", zipfile.ZIP_DEFLATED) as archive:
        for path, name in entries:
            archive.write(path, name.as_posix())
    return len(entries)


def main(argv=None):
    """Parse the arguments, check the inputs exist and write the zip."""
    version = addon_version(SOURCE / "__init__.py")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--module", type=Path, default=default_module(), help="the pipcore extension module")
    parser.add_argument("--stub", type=Path, default=STUB, help="pipcore.pyi to ship beside the module")
    parser.add_argument("--output", type=Path, default=REPO / "build" / f"pip_addon-{version}.zip")
    args = parser.parse_args(argv)
    for path in (args.module, args.stub):
        if not path.is_file() or path.stat().st_size == 0:  # empty: a build is writing it right now
            sys.exit(f"make_addon_zip: {path} is missing or empty (build pipcore first: cmake --build build)")
    count = write_zip(args.output, args.module, args.stub)
    print(f"make_addon_zip: wrote {args.output} ({count} files, module {args.module.name})")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Build the installable add-on zip: pip_addon/ with the native module pipcore*.so, its .pyi and the README inside.

    /usr/bin/python3 scripts/make_addon_zip.py [--module PATH]... [--output PATH]

--module may be given once per Python: the modules go side by side into pip_addon/, and each Blender imports
the one whose ABI tag (cpython-311, cpython-313) is its own, so one zip serves Blender 3.x/4.x on Python 3.11
and 5.1+ or Debian 13's 4.3 on Python 3.13. Without --module the build's pipcore for the running interpreter's
extension suffix is taken (run it with the Python Blender uses; Debian: /usr/bin/python3).
The zip installs with Blender's Preferences > Add-ons > Install (bpy.ops.preferences.addon_install, 3.x) and,
through pip_addon/blender_manifest.toml, as a Blender 4.2+ extension (Get Extensions > Install from Disk).
"""
import argparse
import ast
import sys
import re
import sysconfig
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SOURCE = REPO / "python" / "pip_addon"
STUB = REPO / "cpp" / "bindings" / "pipcore.pyi"
#: The documentation shipped inside the add-on (its preferences open it: there is no project web page).
README = REPO / "README.md"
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


def python_tag(module):
    """The ABI tag of a module file name ("cpython-311"), or its whole name when it has none."""
    match = re.search(r"cpython-\d+", module.name)
    return match.group(0) if match else module.name


def write_zip(output, modules, stub):
    """Write the zip to ``output``; returns the number of files written."""
    output.parent.mkdir(parents=True, exist_ok=True)
    entries = list(sources(SOURCE)) + [(m, Path("pip_addon") / m.name) for m in modules]
    entries += [(stub, Path("pip_addon") / stub.name), (README, Path("pip_addon") / README.name)]
    with zipfile.ZipFile(output, "w", zipfile.ZIP_DEFLATED) as archive:
        for path, name in entries:
            archive.write(path, name.as_posix())
    return len(entries)


def main(argv=None):
    """Parse the arguments, check the inputs exist and write the zip."""
    version = addon_version(SOURCE / "__init__.py")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--module", type=Path, action="append", dest="modules",
                        help="a pipcore extension module (once per Python; default: the build's for this one)")
    parser.add_argument("--stub", type=Path, default=STUB, help="pipcore.pyi to ship beside the module")
    parser.add_argument("--output", type=Path, default=REPO / "build" / f"pip_addon-{version}.zip")
    args = parser.parse_args(argv)
    modules = args.modules or [default_module()]
    for path in (*modules, args.stub):
        if not path.is_file() or path.stat().st_size == 0:  # empty: a build is writing it right now
            sys.exit(f"make_addon_zip: {path} is missing or empty (build pipcore first: cmake --build build)")
    tags = [python_tag(m) for m in modules]
    if len(set(tags)) < len(tags):
        sys.exit(f"make_addon_zip: two modules for one Python ({', '.join(tags)}): Blender would load either")
    count = write_zip(args.output, modules, args.stub)
    print(f"make_addon_zip: wrote {args.output} ({count} files, modules {', '.join(m.name for m in modules)})")


if __name__ == "__main__":
    main()

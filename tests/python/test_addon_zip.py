"""scripts/make_addon_zip.py: one zip with a pipcore for each Python, side by side, and nothing stale."""
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "scripts" / "make_addon_zip.py"


def run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True,
                          timeout=60)


def fake_module(folder, tag):
    """A non-empty file named like the pipcore build for ``tag`` (e.g. 311)."""
    path = folder / f"pipcore.cpython-{tag}-x86_64-linux-gnu.so"
    path.write_bytes(b"\x7fELF not really")
    return path


def test_two_pythons_go_side_by_side(tmp_path):
    m311, m313 = fake_module(tmp_path, 311), fake_module(tmp_path, 313)
    out = tmp_path / "addon.zip"
    done = run("--module", m311, "--module", m313, "--output", out)
    assert done.returncode == 0, done.stderr
    names = zipfile.ZipFile(out).namelist()
    assert {f"pip_addon/{m311.name}", f"pip_addon/{m313.name}", "pip_addon/__init__.py",
            "pip_addon/blender_manifest.toml", "pip_addon/compat.py", "pip_addon/pipcore.pyi",
            "pip_addon/README.md"} <= set(names)  # the README: the preferences' documentation (#14)
    assert not any(name.endswith((".pyc", "/")) or "__pycache__" in name for name in names)
    # every source file of the add-on is shipped, under pip_addon/ (the manifest's folder)
    sources = {f"pip_addon/{p.relative_to(REPO / 'python' / 'pip_addon').as_posix()}"
               for p in (REPO / "python" / "pip_addon").rglob("*.py") if "__pycache__" not in p.parts}
    assert sources <= set(names)


def test_two_modules_for_one_python_are_refused(tmp_path):
    first = fake_module(tmp_path, 311)
    (tmp_path / "other").mkdir()
    second = fake_module(tmp_path / "other", 311)
    done = run("--module", first, "--module", second, "--output", tmp_path / "x.zip")
    assert done.returncode != 0 and "two modules for one Python" in done.stderr
    assert not (tmp_path / "x.zip").exists()


@pytest.mark.parametrize("content", [None, b""])
def test_a_missing_or_empty_module_is_refused(tmp_path, content):
    module = tmp_path / "pipcore.cpython-311-x86_64-linux-gnu.so"
    if content is not None:
        module.write_bytes(content)
    done = run("--module", module, "--output", tmp_path / "x.zip")
    assert done.returncode != 0 and "missing or empty" in done.stderr

"""Discoverability items of #14: where the documentation is (no project URL exists, so no links to nowhere).

References: the files on disk and Blender's own operator registry.
"""
from pathlib import Path
from types import SimpleNamespace

from helpers import addon_part
from test_extended import GridLayout


def test_preferences_open_the_readme_and_the_metadata_has_no_links_to_nowhere(addon):
    preferences = addon_part("preferences")
    shown, opened = [], []

    class Layout(GridLayout):
        def operator(self, idname, **kwargs):
            super().operator(idname, **kwargs)
            target = SimpleNamespace()
            opened.append(target)
            return target

    preferences.draw_documentation(Layout(shown))
    assert "wm.path_open" in shown
    readme = Path(opened[0].filepath)
    assert readme.name == "README.md" and "## Reporting a problem" in readme.read_text()
    assert any("Reporting a problem" in text for text in shown if isinstance(text, str))
    for key in ("doc_url", "tracker_url", "wiki_url"):
        assert key not in addon.bl_info  # no project URL exists (README, "Reporting a problem")

"""docs/gallery.py, the script that draws docs/gallery/ from the catalogue, runs."""
from __future__ import annotations

import runpy

import pytest

from paths import ROOT


def _run(tmp_path, *args):
    gallery = runpy.run_path(str(ROOT / "docs" / "gallery.py"))
    assert gallery["main"]([*args, "--out", str(tmp_path)]) == 0
    return sorted(p.name for p in tmp_path.iterdir())


def test_gallery_script_runs_on_two_files(tmp_path):
    names = _run(tmp_path, "rrrp", "fourbar", "--no-witness", "--no-cspace")
    assert names == ["README.md", "fourbar.png", "rrrp.png"]
    index = (tmp_path / "README.md").read_text(encoding="utf-8")
    for png in names[1:]:
        assert f"]({png})" in index
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_gallery_script_all_pictures_of_one_file(tmp_path):
    names = _run(tmp_path, "rrrp")
    assert names == ["README.md", "rrrp.png", "rrrp_cspace.png", "rrrp_loop-J0-J1-J2-J3.png"]
    index = (tmp_path / "README.md").read_text(encoding="utf-8")
    for png in names[1:]:
        assert f"]({png})" in index
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gallery_index_is_current():
    """docs/gallery/README.md names only pictures that are there."""
    index = (ROOT / "docs" / "gallery" / "README.md").read_text(encoding="utf-8")
    import re

    for png in re.findall(r"\]\(([^)]+\.png)\)", index):
        assert (ROOT / "docs" / "gallery" / png).is_file(), png

"""Doctests of `kcm_cli` run at the repository root, where their examples' files are
(`mechanisms/rrrp.yaml`, as a user at the root would type it)."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent


@pytest.fixture(autouse=True)
def _doctests_at_the_root(request, monkeypatch):
    if type(request.node).__name__ == "DoctestItem":
        monkeypatch.chdir(ROOT)

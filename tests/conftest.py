"""Fixtures shared by every test folder.

The folders follow the pipeline (docs/architecture.md): io/, kinematics/, singular/,
numeric/, report/, cli/, then properties/ (fuzzing, degenerate inputs, determinism),
docs/ (the docs' transcripts), literature/ and oracle/ (mechanisms built from the
literature, checked against independent numerics), snapshot/ (every command's output).
Paths come from `paths.py`.

Tests marked `slow` are the long robustness and literature tier: `python -m pytest -q`
leaves them out (pyproject's addopts), `python -m pytest -q -m slow` runs them, and
`.ci/run` runs both.
"""
import pytest

from paths import CATALOGUE


@pytest.fixture(scope="session")
def load_catalogue():
    """A loader of catalogue files by stem (`load_catalogue("rrrp")`), each loaded once."""
    from kcm_cli.io.loader import load_mechanism

    cache = {}

    def load(stem: str):
        if stem not in cache:
            cache[stem] = load_mechanism(CATALOGUE / f"{stem}.yaml")
        return cache[stem]

    return load


@pytest.fixture(scope="session")
def rrrp(load_catalogue):
    """The paper's RRRP loop (mechanisms/rrrp.yaml)."""
    return load_catalogue("rrrp")


@pytest.fixture(scope="session")
def fourbar(load_catalogue):
    """The catalogue's four-bar (mechanisms/fourbar.yaml)."""
    return load_catalogue("fourbar")

"""Tests marked `slow` (registered in pyproject.toml) are skipped unless asked for: run
them with KCM_SLOW=1 or with a -m expression that names them (e.g. -m slow)."""
import os

import pytest


def pytest_collection_modifyitems(config, items):
    if os.environ.get("KCM_SLOW") == "1" or "slow" in (config.getoption("markexpr") or ""):
        return
    skip = pytest.mark.skip(reason="slow: set KCM_SLOW=1 (or -m slow) to run")
    for item in items:
        if "slow" in item.keywords and str(item.fspath).startswith(os.path.dirname(__file__)):
            item.add_marker(skip)

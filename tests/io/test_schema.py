"""The JSON Schema agrees with the loader: the catalogue is valid, and every bad file whose
fault a schema can express is invalid.

Each bad file carries a `# schema:` line: `rejects` (the schema must refuse it),
`inexpressible` (the fault is one a schema cannot see, e.g. an undeclared symbol or a
disconnected link: the schema must accept it, so the mark stays honest), `unloadable` (not
YAML a validator could even read) or `skip` (an alias bomb: no validator should walk it).
"""
import keyword
import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import jsonschema
import pytest
import yaml

from kcm_cli.io import loader
from kcm_cli.io.schema import schema

from paths import ROOT
CATALOGUE = sorted((ROOT / "mechanisms").glob("*.yaml"))
from paths import BAD as BAD_DIR

BAD = sorted(BAD_DIR.glob("*.yaml"))


@pytest.fixture(scope="module")
def validator():
    return jsonschema.Draft202012Validator(schema())


def mark(path):
    found = re.findall(r"^# schema: (\w+)$", path.read_bytes().decode("utf-8", "replace"), re.M)
    assert len(found) == 1, f"{path.name} needs exactly one '# schema:' line"
    return found[0]


def test_schema_is_a_valid_draft_2020_12_schema():
    s = schema()
    assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(s)


def test_schema_is_a_fresh_copy():
    schema()["title"] = "changed"
    assert schema()["title"] != "changed"


def test_schema_is_package_data():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "*.json" in config["tool"]["setuptools"]["package-data"]["kcm_cli.io"]
    assert (ROOT / "kcm_cli" / "io" / "mechanism.schema.json").is_file()


def test_every_key_is_described_for_editors():
    s = schema()
    for key, sub in s["properties"].items():
        assert sub.get("description"), key
    for key, sub in s["$defs"]["joint"]["properties"].items():
        assert sub.get("description"), key
    parameter = s["$defs"]["parameter"]["oneOf"][2]["properties"]
    assert set(parameter) == set(loader.PARAMETER_KEYS)
    assert all(sub.get("description") for sub in parameter.values())


def test_schema_and_loader_know_the_same_keys():
    s = schema()
    assert set(s["properties"]) == set(loader.TOP_KEYS)
    assert set(s["required"]) == set(loader.REQUIRED_TOP_KEYS)
    assert set(s["$defs"]["joint"]["properties"]) == set(loader.JOINT_KEYS)
    assert set(s["$defs"]["link"]["oneOf"][1]["properties"]) == set(loader.LINK_KEYS)


def test_schema_and_loader_reserve_the_same_names():
    name_rules = schema()["$defs"]["parameterName"]["allOf"]
    assert set(name_rules[1]["not"]["enum"]) == loader.RESERVED_NAMES | set(keyword.kwlist)
    prefixes = re.fullmatch(r"\^\((.*)\)", name_rules[2]["not"]["pattern"]).group(1)
    assert tuple(prefixes.split("|")) == loader.RESERVED_PREFIXES
    assert name_rules[0]["$ref"] == "#/$defs/identifier"
    assert schema()["$defs"]["identifier"]["pattern"] == f"^{loader.IDENTIFIER.pattern}$"


@pytest.mark.parametrize("path", CATALOGUE, ids=lambda p: p.name)
def test_catalogue_is_valid(validator, path):
    errors = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
    assert errors == []


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.name)
def test_bad_files(validator, path):
    kind = mark(path)
    assert kind in ("rejects", "inexpressible", "unloadable", "skip")
    if kind == "skip":
        return
    try:
        data = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError):
        assert kind == "unloadable"
        return
    assert kind != "unloadable", "it loads: mark it rejects or inexpressible"
    errors = list(validator.iter_errors(data))
    if kind == "rejects":
        assert errors, "the schema must refuse it"
    else:
        assert not errors, "the schema refuses it after all: mark it rejects"


def test_most_bad_files_are_expressible():
    kinds = [mark(p) for p in BAD]
    assert kinds.count("rejects") > kinds.count("inexpressible")


@pytest.mark.skipif(shutil.which("check-jsonschema") is None, reason="needs check-jsonschema")
def test_check_jsonschema_accepts_the_catalogue():
    """What a user's CI would run (README): the schema file against the catalogue."""
    result = subprocess.run(
        ["check-jsonschema", "--schemafile", str(ROOT / "kcm_cli" / "io" / "mechanism.schema.json"),
         *map(str, CATALOGUE)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr

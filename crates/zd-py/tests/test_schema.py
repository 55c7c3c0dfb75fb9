"""The scenario file's JSON Schema (docs/scenario.md, docs/scenario.schema.json)
against a standard validator: every scenario in the repository validates,
and what the reader refuses for its shape (an unknown key, a word where a
number goes) the schema refuses too."""

import json
from pathlib import Path

import pytest

jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is not installed")
tomllib = pytest.importorskip("tomllib", reason="tomllib needs Python 3.11")

REPO = Path(__file__).resolve().parents[3]
SCHEMA = json.loads((REPO / "docs" / "scenario.schema.json").read_text())
FILES = sorted((REPO / "scenarios").glob("*.toml")) + sorted((REPO / "tests" / "scenarios").glob("*.toml"))


def errors(doc):
    return [e.message for e in jsonschema.Draft202012Validator(SCHEMA).iter_errors(doc)]


def test_the_schema_is_a_valid_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert len(FILES) >= 15


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_scenario_validates(path):
    assert errors(tomllib.loads(path.read_text())) == []


def test_what_the_reader_refuses_for_its_shape_the_schema_refuses():
    doc = tomllib.loads((REPO / "scenarios" / "example1.toml").read_text())
    assert errors(doc) == []
    assert errors({**doc, "tua": 0.01})  # a typo of a key
    assert errors({**doc, "duration": "long"})
    assert errors({**doc, "plant": {"servo_gian": 0.1}})
    assert errors({**doc, "path": {**doc["path"], "amplitud": [1, 2]}})
    assert errors({k: v for k, v in doc.items() if k != "tau"})  # required
    # serde's aliases are the schema's too.
    line = {**doc, "path": {"kind": "line", "end": [0.1, 0.2, 0.3], "duration": 2.0}}
    assert errors(line) == []

"""The config's JSON Schema: generated from the validating specs, shipped in docs/, and
referenced by every shipped config (issue 19, item 4)."""

import json
import pathlib

import jsonschema
import pytest
import yaml

from gebt.cli import main
from gebt.config import json_schema, load_config, to_dict

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCHEMA_LINE = "# yaml-language-server: $schema=../docs/config.schema.json"


def test_the_shipped_schema_is_the_generated_one(capsys):
    assert main(["config", "schema"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json_schema() == json.loads((ROOT / "docs" / "config.schema.json").read_text())


@pytest.mark.parametrize("path", sorted((ROOT / "configs").glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_config_names_the_schema_and_passes_it(path):
    text = path.read_text()
    assert text.splitlines()[0] == SCHEMA_LINE
    jsonschema.validate(yaml.safe_load(text), json_schema())


def _errors(data):
    return list(jsonschema.Draft202012Validator(json_schema()).iter_errors(data))


def test_the_schema_rejects_what_the_loader_rejects():
    assert not _errors({"task": "foraging", "ge": {"elite_size": 1, "children": "1e3"}, "world": {"size": 80}})
    for bad in ({"ge": {"elite_size": 0}}, {"ge": {"mutation_p": 1.5}}, {"task": "forage"},
                {"evolution": {"step": 10}}, {"world": {"size": [1, 2, 3]}}, {"compat": {"truncate_positions": 1}},
                {"sampling": {"fraction": 0}}, {"ge": {"children": 2.5}}):
        assert _errors(bad), bad
        from gebt.config import config_from_dict
        from gebt.errors import GebtError

        with pytest.raises(GebtError):
            config_from_dict(bad)


def test_every_key_has_its_default_and_doc():
    schema = json_schema()
    cfg = to_dict(load_config(ROOT / "configs" / "foraging.yaml"))
    ge = schema["properties"]["ge"]["properties"]
    assert ge["children"]["default"] == 24 and "children" in ge["children"]["description"]
    assert set(ge) == set(cfg["ge"])
    for section in ("world", "agents", "test", "evolution", "fitness", "sampling", "compat"):
        assert set(schema["properties"][section]["properties"]) == set(cfg[section]), section


def test_config_show_prints_the_resolved_config(capsys, tmp_path):
    assert main(["config", "show", str(ROOT / "configs" / "foraging.yaml"), "--set", "seed=4"]) == 0
    shown = yaml.safe_load(capsys.readouterr().out)
    assert shown == to_dict(load_config(ROOT / "configs" / "foraging.yaml", ["seed=4"])) and shown["seed"] == 4
    assert main(["config", "show"]) == 2 and "needs a CONFIG" in capsys.readouterr().err

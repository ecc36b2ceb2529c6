"""The config schema: defaults, layering (task, preset, file, overrides) and one-line errors."""

import pathlib
import subprocess
import sys

import pytest
import yaml

from gebt.config import (
    Config,
    apply_overrides,
    config_from_dict,
    default_config,
    dump_yaml,
    load_config,
    schema_markdown,
    schema_rows,
    to_dict,
)
from gebt.errors import GebtError

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _error(data=None, overrides=()):
    with pytest.raises(GebtError) as exc:
        config_from_dict(data or {}, overrides)
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def test_task_defaults_follow_the_spec_table():
    f, t, m = (default_config(task) for task in ("foraging", "transport", "maintenance"))
    assert f.world.size == (100.0, 100.0) and t.world.size == m.world.size == (200.0, 200.0)
    assert f.world.sites[0].position == (30.0, -30.0) and f.world.sites[0].radius == 10.0
    assert t.world.sites[0].position == (-40.0, -40.0) and t.world.sites[0].radius == 20.0
    assert m.world.sites == () and len(m.world.obstacles) == 8
    assert {d.position for d in m.world.obstacles} == {
        (100.0, 0.0), (-100.0, 0.0), (0.0, 100.0), (0.0, -100.0),
        (100.0, 100.0), (100.0, -100.0), (-100.0, 100.0), (-100.0, -100.0)}
    assert f.world.items[0].weight == (5.0, 5.0) and t.world.items[0].weight == (11.0, 14.0)
    assert m.world.items[0].type == "debris" and m.world.items[0].spread == 10.0
    assert (f.evolution.steps, t.evolution.steps, m.evolution.steps) == (12000, 8000, 8000)
    assert (f.test.steps, t.test.steps, m.test.steps) == (5000, 5000, 2000)
    assert f.evolution_start() == "uniform" and m.evolution_start() == "hub" and f.test_start() == "hub"
    assert f.test.runs == 50 and f.test_agents() == 100 and f.world.boundary == 40.0


def test_presets_set_defaults_that_explicit_keys_override():
    p = default_config("foraging", "paper")
    assert (p.ge.mutation_p, p.ge.codon_max, p.ge.trigger, p.ge.grammar) == (0.01, 1000, 10, "bt")
    g = default_config("foraging", "geese2019")
    assert (g.ge.mutation_p, g.ge.codon_max, g.ge.trigger, g.ge.grammar) == (0.1, 2000, None, "sf")
    assert (g.fitness.task_weight, g.fitness.prospective_weight, g.fitness.beta) == (8.0, 4.0, 0.0)
    assert g.evolution_agents() == 50 and g.test_agents() == 100
    assert default_config("transport", "geese2019").ge.grammar == "ct"
    assert default_config("maintenance", "geese2019").evolution_agents() == 100
    c = config_from_dict({"preset": "geese2019", "ge": {"mutation_p": 0.05}})
    assert c.ge.mutation_p == 0.05 and c.ge.codon_max == 2000


def test_file_keys_and_overrides_layer_over_the_task(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("task: transport\nworld: {sensing_radius: 1}\ntest: {runs: 3}\n")
    c = load_config(path, ["test.steps=1e3", "world.hubs.0.radius=5", "seed=7", "task=transport"])
    assert c.world.size == (200.0, 200.0) and c.world.sensing_radius == 1 and c.test.runs == 3
    assert c.test.steps == 1000 and c.world.hubs[0].radius == 5.0 and c.seed == 7
    # An override chooses the task before the task's defaults are layered.
    c = load_config(path, ["task=maintenance"])
    assert c.task == "maintenance" and len(c.world.obstacles) == 8 and c.test.runs == 3


def test_shipped_configs_are_valid_and_match_the_task_defaults():
    for task in ("foraging", "transport", "maintenance"):
        cfg = load_config(ROOT / "configs" / f"{task}.yaml")
        assert to_dict(cfg) == to_dict(default_config(task))


def test_unknown_key_names_the_closest_valid_key():
    assert _error({"world": {"sise": 3}}) == "config: unknown key 'world.sise' (did you mean 'world.size'?)"
    assert "did you mean 'record_every'" in _error({"record_evry": 3})
    assert "unknown key 'test.stepz'" in _error(overrides=["test.stepz=4"])
    assert "did you mean 'world.hubs.0.radius'" not in _error({"world": {"hubs": [{"radios": 3}]}})
    assert "unknown key 'world.hubs[0].radios' (did you mean 'world.hubs[0].radius'?)" in _error(
        {"world": {"hubs": [{"radios": 3}]}})


@pytest.mark.parametrize(
    "data,overrides,needle",
    [
        ({"test": {"steps": "many"}}, (), "test.steps: expected an integer, got 'many'"),
        ({"test": {"steps": 2.5}}, (), "test.steps: expected an integer, got 2.5"),
        ({"debug": 1}, (), "debug: expected true or false"),
        ({"arch": "gpu"}, (), "arch: expected one of cpu|cuda|vulkan, got 'gpu'"),
        ({"world": {"size": [1, 2, 3]}}, (), "world.size: expected a list of two"),
        ({"world": "big"}, (), "world: expected a mapping"),
        ({}, ("test.runs=0",), "test.runs: 0 is out of range (minimum 1)"),
        ({}, ("ge.mutation_p=1.5",), "ge.mutation_p: 1.5 is out of range (maximum 1)"),
        ({}, ("world.cell_size=0",), "world.cell_size: 0 is out of range (must be > 0)"),
        ({"world": {"items": [{"weight": [14, 11]}]}}, (), "is empty (max below min)"),
        ({"world": {"hubs": []}}, (), "at least one hub"),
        ({"world": {"sites": []}}, (), "placement is 'site' but world.sites is empty"),
        ({"world": {"hubs": [{"position": [90, 0]}]}}, (), "is outside the 100 x 100 tile"),
        ({}, ("noequals",), "expected dotted.key=value"),
        ({}, ("world.hubs.5.radius=3",), "no element 5"),
        ({"sweep": {"test.stepz": [1, 2]}}, (), "unknown key 'test.stepz'"),
        ({"sweep": {"test.steps": [100, 0]}}, (), "sweep test.steps=0: test.steps: 0 is out of range"),
        ({"sweep": {"test.steps": 5}}, (), "expected a non-empty list"),
    ],
)
def test_bad_values_are_one_line_errors(data, overrides, needle):
    assert needle in _error(data, overrides)


def test_missing_file_bad_yaml_and_non_mapping(tmp_path):
    with pytest.raises(GebtError, match="config file not found"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("world: [1, 2\n")
    with pytest.raises(GebtError, match="not valid YAML") as exc:
        load_config(bad)
    assert "\n" not in str(exc.value)
    lst = tmp_path / "list.yaml"
    lst.write_text("- 1\n- 2\n")
    with pytest.raises(GebtError, match="top level must be a mapping"):
        load_config(lst)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    assert load_config(empty).task == "foraging"


def test_yaml_is_read_with_the_safe_loader(tmp_path):
    evil = tmp_path / "evil.yaml"
    evil.write_text("seed: !!python/object/apply:os.system ['echo hacked']\n")
    with pytest.raises(GebtError, match="not valid YAML"):
        load_config(evil)


def test_round_trip_through_to_dict_and_yaml(tmp_path):
    cfg = config_from_dict({"task": "transport", "sweep": {"seed": [1, 2]}}, ["world.sensing_radius=2"])
    path = tmp_path / "resolved.yaml"
    path.write_text(dump_yaml(cfg))
    again = load_config(path)
    assert again == cfg
    assert yaml.safe_load(dump_yaml(cfg))["world"]["items"][0]["weight"] == [11.0, 14.0]


def test_apply_overrides_on_a_resolved_config():
    cfg = default_config("foraging")
    new = apply_overrides(cfg, ["agents.count=7", "world.sites.0.position=[10, 10]"])
    assert new.agents.count == 7 and new.world.sites[0].position == (10.0, 10.0)
    assert cfg.agents.count == 100  # configs are immutable values
    with pytest.raises(GebtError, match="out of range"):
        apply_overrides(cfg, ["agents.count=0"])


def test_docs_list_every_key():
    doc = (ROOT / "docs" / "CONFIG.md").read_text()
    keys = [row[0] for row in schema_rows()]
    assert len(keys) > 60
    missing = [k for k in keys if f"`{k}`" not in doc]
    assert not missing, f"docs/CONFIG.md lacks {missing}"
    assert schema_markdown().count("\n") + 1 == len(keys) + 2


def test_every_leaf_key_is_settable_by_override():
    cfg = default_config("foraging")
    d = to_dict(cfg)
    for key, *_ in schema_rows():
        if ".N." in key or key == "sweep":
            continue
        node = d
        for part in key.split("."):
            node = node[part]
        value = yaml.safe_dump(node, default_flow_style=True).strip().removesuffix("...").strip()
        assert apply_overrides(cfg, [f"{key}={value}"]) == cfg, key


def test_a_command_line_error_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text("world: {sise: 3}\n")
    proc = subprocess.run(
        [sys.executable, "-m", "gebt", "simulate", str(bad), "--bt", "handcoded"],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "gebt simulate: error: " + str(bad) + ": unknown key 'world.sise' (did you mean 'world.size'?)"
    assert isinstance(Config(), Config)

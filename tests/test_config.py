"""The config schema: defaults, layering (task, preset, file, overrides) and one-line errors."""

import dataclasses
import math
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
    assert f.evolution_start() == "uniform" and m.evolution_start() == "hub" and f.start_in_test() == "hub"
    assert f.test.runs == 50 and f.agents_in_test() == 100 and f.world.boundary == 40.0


def test_presets_set_defaults_that_explicit_keys_override():
    p = default_config("foraging", "paper")
    assert (p.ge.mutation_p, p.ge.codon_max, p.ge.trigger, p.ge.grammar) == (0.01, 1000, 10, "bt")
    g = default_config("foraging", "geese2019")
    assert (g.ge.mutation_p, g.ge.codon_max, g.ge.trigger, g.ge.grammar) == (0.1, 2000, None, "sf")
    assert (g.fitness.task_weight, g.fitness.prospective_weight, g.fitness.beta) == (8.0, 4.0, 0.0)
    assert g.evolution_agents() == 50 and g.agents_in_test() == 100
    assert default_config("transport", "geese2019").ge.grammar == "ct"
    assert default_config("maintenance", "geese2019").evolution_agents() == 100
    c = config_from_dict({"preset": "geese2019", "ge": {"mutation_p": 0.05}})
    assert c.ge.mutation_p == 0.05 and c.ge.codon_max == 2000


def test_file_keys_and_overrides_layer_over_the_task(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("task: transport\nworld: {sensing_radius: 1}\ntest: {runs: 3}\n")
    c = load_config(path, ["test.steps=1e3", "world.hubs.0.radius=5", "seed=7"])
    assert c.world.size == (200.0, 200.0) and c.world.sensing_radius == 1 and c.test.runs == 3
    assert c.test.steps == 1000 and c.world.hubs[0].radius == 5.0 and c.seed == 7
    # An override chooses the task before the task's defaults are layered.
    c = load_config(path, ["task=maintenance"])
    assert c.task == "maintenance" and len(c.world.obstacles) == 8 and c.test.runs == 3


# Each row: an override to a value other than the default (checked below against
# default_config), and where it must land. The expected values are written out by hand.
OVERRIDES = [
    ("test.steps=777", lambda c: c.test.steps, 777),
    ("test.steps=1e3", lambda c: c.test.steps, 1000),  # YAML 1.1 reads 1e3 as a string
    ("ge.mutation_p=0.25", lambda c: c.ge.mutation_p, 0.25),
    ("fitness.beta=0", lambda c: c.fitness.beta, 0.0),
    ("debug=true", lambda c: c.debug, True),
    ("ge.crossover_within_used=false", lambda c: c.ge.crossover_within_used, False),
    ("sampling.method=best", lambda c: c.sampling.method, "best"),
    ("sampling.combine=parallel", lambda c: c.sampling.combine, "parallel"),
    ("fitness.feedback_weight=2.5", lambda c: c.fitness.feedback_weight, 2.5),
    ("arch=vulkan", lambda c: c.arch, "vulkan"),
    ("evolution.start=hub", lambda c: c.evolution_start(), "hub"),
    ("ge.grammar=nm", lambda c: c.ge.grammar, "nm"),
    ("ge.trigger=null", lambda c: c.ge.trigger, None),
    ("test.agents=7", lambda c: c.agents_in_test(), 7),
    ("world.size=[120, 80]", lambda c: c.world.size, (120.0, 80.0)),
    ("world.size=150", lambda c: c.world.size, (150.0, 150.0)),
    ("world.tiles=[3, 2]", lambda c: c.world.tiles, (3, 2)),
    ("world.hubs.0.radius=4.5", lambda c: (c.world.hubs[0].radius, c.world.hubs[0].position), (4.5, (0.0, 0.0))),
    ("world.sites.0.position=[-20, 15]", lambda c: c.world.sites[0].position, (-20.0, 15.0)),
    ("world.items.0.weight=[3, 4]", lambda c: c.world.items[0].weight, (3.0, 4.0)),
    ("world.items.0.count=12", lambda c: c.world.items[0].count, 12),
    ("world.hubs=[{position: [10, 10], radius: 3}]", lambda c: [(d.position, d.radius) for d in c.world.hubs],
     [((10.0, 10.0), 3.0)]),
    ("world.traps=[{position: [-20, 5], radius: 2}]", lambda c: [(d.position, d.radius) for d in c.world.traps],
     [((-20.0, 5.0), 2.0)]),
    # A preset or task chosen by override brings its defaults (docs/MODEL.md §2 and 3 tables).
    ("preset=geese2019", lambda c: (c.preset, c.ge.mutation_p, c.ge.codon_max, c.ge.grammar, c.evolution_agents()),
     ("geese2019", 0.1, 2000, "sf", 50)),
    ("task=maintenance", lambda c: (c.task, c.world.size, len(c.world.obstacles), c.test.steps, c.world.items[0].type),
     ("maintenance", (200.0, 200.0), 8, 2000, "debris")),
    ("task=transport", lambda c: (c.task, c.world.sites[0].position, c.world.items[0].weight),
     ("transport", (-40.0, -40.0), (11.0, 14.0))),
]


@pytest.mark.parametrize("override, get, expected", OVERRIDES, ids=[o for o, *_ in OVERRIDES])
def test_an_override_lands_in_the_config(override, get, expected):
    assert get(default_config()) != expected  # else the row would prove nothing
    assert get(config_from_dict({}, [override])) == expected
    if not override.startswith(("task=", "preset=")):  # on a resolved config they set only the key
        assert get(apply_overrides(default_config(), [override])) == expected


def test_the_last_override_of_a_key_wins_and_overrides_beat_the_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("seed: 3\ntest: {steps: 40}\n")
    c = load_config(path, ["seed=5", "test.steps=50", "seed=9"])
    assert (c.seed, c.test.steps) == (9, 50)


def test_an_empty_section_keeps_the_defaults_below_it(tmp_path):
    # "test:" with nothing under it is null in YAML; it used to replace the task's and the
    # preset's values with the schema defaults (5000 test steps for maintenance, the
    # paper's fitness weights for geese2019).
    path = tmp_path / "c.yaml"
    path.write_text("task: maintenance\npreset: geese2019\ntest:\nfitness:\n")
    c = load_config(path)
    assert c.test.steps == 2000
    assert (c.fitness.task_weight, c.fitness.prospective_weight, c.fitness.beta) == (8.0, 4.0, 0.0)


def test_a_group_may_refine_a_set_mapping_with_vary():
    # The inverse of the "would be overridden" error: vary applies after set, so a vary key
    # below a set key refines it, and that stays valid.
    c = config_from_dict({"sweep": [{"name": "b", "set": {"fitness": {"beta": 0.5}}, "vary": {"fitness.beta": [0.1, 0.2]}}]})
    assert c.sweep[0]["vary"] == {"fitness.beta": [0.1, 0.2]} and c.sweep[0]["title"] == "b"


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
        # An elite of 0 would leave an agent nothing to adopt but children: rejected, not clamped.
        ({}, ("ge.elite_size=0",), "ge.elite_size: 0 is out of range (minimum 1)"),
        ({}, ("world.cell_size=0",), "world.cell_size: 0 is out of range (must be > 0)"),
        ({"world": {"items": [{"weight": [14, 11]}]}}, (), "is empty (max below min)"),
        ({"world": {"hubs": []}}, (), "at least one hub"),
        ({"world": {"sites": []}}, (), "placement is 'site' but world.sites is empty"),
        ({"world": {"hubs": [{"position": [90, 0]}]}}, (), "is outside the 100 x 100 tile"),
        ({"world": {"traps": [{"position": [0, -51]}]}}, (), "world.traps[0].position [0.0, -51.0] is outside the 100 x 100 tile"),
        ({}, ("noequals",), "expected dotted.key=value"),
        ({}, ("world.hubs.5.radius=3",), "no element 5"),
        ({"sweep": {"test.stepz": [1, 2]}}, (), "unknown key 'test.stepz'"),
        ({"sweep": {"test.steps": [100, 0]}}, (), "sweep test.steps=0: test.steps: 0 is out of range"),
        ({"sweep": {"test.steps": 5}}, (), "expected a non-empty list"),
    ],
)
def test_bad_values_are_one_line_errors(data, overrides, needle):
    assert needle in _error(data, overrides)


INF_DIGITS = "9" * 400  # an integer YAML reads exactly, too large for a float


@pytest.mark.parametrize(
    "data,overrides,message",
    [
        # bool is a subclass of int: true must not be read as 1
        ({"test": {"steps": True}}, (), "config: test.steps: expected an integer, got True"),
        ({}, ("test.steps=true",), "config: test.steps: expected an integer, got True"),
        ({"ge": {"mutation_p": False}}, (), "config: ge.mutation_p: expected a number, got False"),
        ({"test": {"steps": [5]}}, (), "config: test.steps: expected an integer, got list [5]"),
        ({"ge": {"grammar": ["bt"]}}, (), "config: ge.grammar: expected a non-empty string, got ['bt']"),
        ({"ge": {"mutation_p": float("inf")}}, (), "config: ge.mutation_p: expected a finite number, got inf"),
        ({"fitness": {"beta": float("nan")}}, (), "config: fitness.beta: expected a finite number, got nan"),
        ({}, ("world.boundary=inf",), "config: world.boundary: expected a finite number, got inf"),
        ({}, ("agents.force=nan",), "config: agents.force: expected a finite number, got nan"),
        ({}, ("test.steps=1e400",), "config: test.steps: expected a finite number, got inf"),
        ({}, (f"fitness.task_weight={INF_DIGITS}",),
         "config: fitness.task_weight: expected a finite number, got an integer too large for a float"),
        ({}, ("agents.count=-5",), "config: agents.count: -5 is out of range (minimum 1)"),
        ({}, ("world.items.0.count=-1",), "config: world.items[0].count: -1 is out of range (minimum 0)"),
        ({"debug": "true"}, (), "config: debug: expected true or false, got 'true'"),
        ({}, ("debug='yes'",), "config: debug: expected true or false, got 'yes'"),
        ({"world": {"size": [100, "wide"]}}, (), "config: world.size[1]: expected a number, got 'wide'"),
        ({"world": {"tiles": [2, 1.5]}}, (), "config: world.tiles[1]: expected an integer, got 1.5"),
        ({"world": {"hubs": [5]}}, (), "config: world.hubs[0]: expected a mapping, got int 5"),
        ({"world": {"hubs": {"radius": 5}}}, (), "config: world.hubs: expected a list, got dict {'radius': 5}"),
        ({"world": {"items": [{"weight": [5]}]}}, (),
         "config: world.items[0].weight: expected a number or [min, max], got [5]"),
        # sweeps
        ({"sweep": 5}, (), "config: sweep: expected a mapping of dotted keys to lists, got 5"),
        ({"sweep": "seed"}, (), "config: sweep: expected a mapping of dotted keys to lists, got 'seed'"),
        ({"sweep": {"seed": []}}, (), "config: sweep.seed: expected a non-empty list of values (or a mapping of labels to values), got []"),
        ({"sweep": {"seed": {}}}, (), "config: sweep.seed: expected a non-empty list of values (or a mapping of labels to values), got {}"),
        ({"sweep": {"seed": {"a b": 1}}}, (), "config: sweep.seed: value label 'a b' must be letters, digits or _.+-"),
        ({"sweep": {"seed": {"a": -1}}}, (), "config: sweep seed=-1: seed: -1 is out of range (minimum 0)"),
        ({"sweep": {"sweep": [1]}}, (), "config: sweep.sweep: a sweep cannot sweep itself"),
        ({"sweep": {1: [2]}}, (), "config: sweep: sweep key 1 is not a dotted key"),
        ({"sweep": {"test.steps": [True]}}, (), "config: sweep test.steps=True: test.steps: expected an integer, got True"),
        ({"sweep": {"world.hubs.3.radius": [1]}}, (), "config: sweep world.hubs.3.radius: no element 3 in 'world.hubs'"),
        # sweep groups
        ({"sweep": [5]}, (), "config: sweep[0]: expected a group mapping (name, title, set, vary), got 5"),
        ({"sweep": [{"nmae": "a"}]}, (), "config: sweep[0]: unknown group key 'nmae' (did you mean 'name'?)"),
        ({"sweep": [{"name": "a"}, {"name": "a"}]}, (), "config: sweep[1]: two groups are named 'a'"),
        ({"sweep": [{"name": "group1"}, {}]}, (), "config: sweep[1]: two groups are named 'group1'"),
        ({"sweep": [{"name": ["a"]}]}, (), "config: sweep[0].name: expected a non-empty string, got ['a']"),
        ({"sweep": [{"name": "a/b"}]}, (),
         "config: sweep[0].name: 'a/b' cannot be a file name (no '/', '\\' or leading '.')"),
        ({"sweep": [{"title": 5}]}, (), "config: sweep[0].title: expected a non-empty string, got 5"),
        ({"sweep": [{"set": [1]}]}, (), "config: sweep[0].set: expected a mapping of dotted keys to values, got [1]"),
        ({"sweep": [{"set": []}]}, (), "config: sweep[0].set: expected a mapping of dotted keys to values, got []"),
        ({"sweep": [{"vary": []}]}, (), "config: sweep[0].vary: expected a mapping of dotted keys to lists, got []"),
        ({"sweep": [{"vary": {"seed": 3}}]}, (), "config: sweep[0].vary.seed: expected a non-empty list of values (or a mapping of labels to values), got 3"),
        ({"sweep": [{"set": {"test.steps": "x"}}]}, (),
         "config: sweep test.steps='x': test.steps: expected an integer, got 'x'"),
        ({"sweep": [{"runs": 0}]}, (), "config: sweep[0].runs: 0 is out of range (minimum 1)"),
        ({"sweep": [{"runs": True}]}, (), "config: sweep[0].runs: expected an integer, got True"),
        ({"sweep": [{"set": {"seed": 1}, "vary": {"seed": [1, 2]}}]}, (),
         "config: sweep[0]: set key 'seed' would be overridden by vary key 'seed'"),
        ({"sweep": [{"set": {"fitness.beta": 0.5}, "vary": {"fitness": [{"beta": 0.1}]}}]}, (),
         "config: sweep[0]: set key 'fitness.beta' would be overridden by vary key 'fitness'"),
        # dotted keys
        ({}, ("world.size.x=3",), "override world.size.x: 'world.size' has no sub-keys"),
        ({}, ("seed.0=3",), "override seed.0: 'seed' has no sub-keys"),
        ({}, ("world.0=3",), "unknown key 'world.0'"),
        ({}, ("world.hubs.x.radius=3",), "override world.hubs.x.radius: 'world.hubs' is a list: index it with a number"),
        ({}, ("world.hubs.-1.radius=3",), "override world.hubs.-1.radius: 'world.hubs' is a list: index it with a number"),
        ({}, ("world.hubs.\u00b2.radius=3",),  # str.isdigit() is true for a superscript two
         "override world.hubs.\u00b2.radius: 'world.hubs' is a list: index it with a number"),
        ({}, ("world.hubs.0=5",), "config: world.hubs[0]: expected a mapping, got int 5"),
        ({"world": 5}, ("world.size=3",), "override world.size: 'world' is not a mapping"),
        ({}, ("=3",), "bad override '=3': expected dotted.key=value"),
        ({}, ("world..size=3",), "bad override 'world..size=3': expected dotted.key=value"),
        ({}, ([1],), "bad override [1]: expected dotted.key=value"),
        # --set with nothing after the '=' is null
        ({}, ("test.steps=",), "config: test.steps: expected an integer, got null"),
        ({}, ("ge.grammar=",), "config: ge.grammar: expected a non-empty string, got null"),
        ({}, ("world.hubs=",), "config: world.hubs: expected a list, got null"),
        ({}, ("task=",), "task: expected one of foraging|transport|maintenance, got null"),
    ],
)
def test_bad_values_give_this_one_line(data, overrides, message):
    assert _error(data, overrides) == message


def test_an_override_that_is_not_yaml():
    assert _error(overrides=["seed=[1,"]).startswith("bad override 'seed=[1,': value is not YAML (")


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


def _other(spec, default):
    """A valid value of ``spec`` other than ``default`` (written for the specs the schema uses)."""
    name = type(spec).__name__
    if name == "Optional":
        if default is None and type(spec.inner).__name__ in ("Int", "Float"):
            default = spec.inner.lo or 0
        return _other(spec.inner, default)
    if name == "Bool":
        return not default
    if name == "Choice":
        return next(c for c in spec.choices if c != default)
    if name == "Str":
        return "sf" if default != "sf" else "ct"
    if name == "Pair":
        first = _other(spec.inner, default[0])
        return [first, _other(spec.inner, first)]
    lo = spec.lo if spec.lo is not None else -math.inf
    hi = spec.hi if spec.hi is not None else math.inf
    steps = (1, -1) if name == "Int" else (0.5, -0.5, -default / 2)
    for step in steps:
        v = default + step
        if lo <= v <= hi and not (getattr(spec, "lo_open", False) and v == lo):
            return v
    raise AssertionError(f"no other value for {spec.describe()} near {default}")


def test_every_leaf_key_is_settable_by_override():
    cfg = default_config("foraging")
    d = to_dict(cfg)
    checked = 0
    for key, *_ in schema_rows():
        if ".N." in key or key == "sweep" or key.endswith(("hubs", "sites", "obstacles", "traps", "items")):
            continue  # list entries: rows of OVERRIDES
        *path, last = key.split(".")
        node, section = d, cfg
        for part in path:
            node, section = node[part], getattr(section, part)
        node = node[last]
        spec = {f.name: f for f in dataclasses.fields(section)}[last].metadata["spec"]
        value = _other(spec, node)
        assert value != node, key
        text = yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
        got = apply_overrides(cfg, [f"{key}={text}"])
        for part in key.split("."):
            got = getattr(got, part)
        assert got == (tuple(value) if isinstance(value, list) else value), key
        checked += 1
    assert checked >= 45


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


def test_a_sweep_group_s_set_keys_are_checked_together():
    # A world's size and its sites depend on each other: a group that sets both is valid,
    # although the size alone would leave the task's site outside the tile.
    group = {"name": "small", "set": {"world.size": [50, 50], "world.sites": [{"position": [15, -15], "radius": 5}]},
             "vary": {"seed": [1, 2]}}
    cfg = config_from_dict({"task": "foraging", "sweep": [group]})
    assert cfg.sweep[0]["set"]["world.size"] == [50, 50]
    with pytest.raises(GebtError, match=r"sweep world.size=\[50, 50\]: world.sites\[0\].position \[30.0, -30.0\] is outside"):
        config_from_dict({"task": "foraging", "sweep": [{"name": "a", "set": {"world.size": [50, 50]}}]})
    # Each vary value is checked on top of the group's set keys, and names itself.
    bad = {**group, "vary": {"world.sites.0.position": [[0, 0], [40, 0]]}}
    with pytest.raises(GebtError, match=r"sweep world.sites.0.position=\[40, 0\]: world.sites\[0\].position \[40.0, 0.0\]"):
        config_from_dict({"task": "foraging", "sweep": [bad]})

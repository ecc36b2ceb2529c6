"""The configuration schema: every key, its type, default and check, in one place.

A config is a YAML mapping read with ``yaml.safe_load``. Values are resolved in layers, each
overriding the one before:

1. the schema defaults below;
2. the task's defaults (``gebt.tasks.TASK_DEFAULTS[task]``: world layout, steps, starts);
3. the preset's defaults (``preset: paper`` or ``geese2019``, docs/MODEL.md §2 table);
4. the keys in the file;
5. ``--set dotted.key=value`` overrides (values parsed with ``yaml.safe_load``).

Mappings merge key by key; lists (hubs, sites, obstacles, traps, items) replace as a whole, but a
dotted override may index into one (``world.hubs.0.radius=5``).

Every problem raises :class:`gebt.errors.GebtError` with a one-line message: an unknown key
(naming the closest valid key), a wrong type, a value out of range, a missing file.
``load_config(path, overrides)`` returns a frozen :class:`Config`; ``to_dict(cfg)`` gives the
fully resolved mapping back (what a run folder records). ``docs/CONFIG.md`` lists every key;
``schema_markdown()`` generates its tables from this module.
"""

import copy
import dataclasses
import difflib
import math
import re
import typing
from dataclasses import dataclass, field

import yaml

from gebt.errors import GebtError, read_text
from gebt.tasks import GRAMMAR_2019, TASK_DEFAULTS, TASKS

PRESETS = ("paper", "geese2019", "geese2019-exact", "betr")
# BeTr-GEESE's PPA grammar per task. The nest grammar's Boundary is a site beyond the boundary
# (BETR_NEST_SITE); the authors' code has no transport task, so ppa_transport is designed here
# by analogy (heavy-item carry actions in the foraging grammar's PPA shape).
GRAMMAR_BETR = {"foraging": "ppa_foraging", "maintenance": "ppa_nest", "transport": "ppa_transport"}
# BeTr-GEESE's nest world has a Boundary object at (30, 30) r 10 in a 100 x 100 world; in this
# maintenance world (200 x 200, boundary 40 from the hub's centre) the analogous object is a
# site wholly beyond the boundary, on the same diagonal: (40, 40) r 10, 46.6-66.6 from the hub.
BETR_NEST_SITE = {"position": [40, 40], "radius": 10}
# BeTr-GEESE's world holds an obstacle at (45, 45) r 5 and a trap at (-45, -45) r 5
# (../shared/BETR.md). The nest world here keeps the trap and moves the obstacle to the free
# quadrant, (-45, 45): (45, 45) would overlap its Boundary site; the transport world keeps the
# obstacle and moves the trap to (45, -45), clear of its site at (-40, -40) r 20.
BETR_OBSTACLE = {"foraging": {"position": [45, 45], "radius": 5}, "maintenance": {"position": [-45, 45], "radius": 5},
                 "transport": {"position": [45, 45], "radius": 5}}
BETR_TRAP = {"foraging": {"position": [-45, -45], "radius": 5}, "maintenance": {"position": [-45, -45], "radius": 5},
             "transport": {"position": [45, -45], "radius": 5}}
ARCHS = ("cpu", "cuda", "vulkan")
STARTS = ("hub", "uniform")
ITEM_TYPES = ("food", "debris")
PLACEMENTS = ("site", "hub", "uniform")
GENOME_SELECTIONS = ("diversity", "random", "simplified")
SAMPLINGS = ("top", "best")
COMBINES = ("deal", "parallel")
SAMPLE_RANKS = ("fitness", "task")
TRIGGER_RULES = ("repository", "geese2019", "betr")
# What BT feedback B counts (BeTr-GEESE, ../shared/BETR.md): the successful Selectors only, as
# released, or also + postconditions that succeeded - 2 x constraints that failed, as intended.
FEEDBACKS = ("selectors", "intended")
# How a genetic step picks the genome an agent adopts: GEESE's breeding, or social learning.
ADOPTIONS = ("breed", "fittest")
EXCHANGES = ("repository", "storage")
# Whose work O, P and G credit to an agent: all it does (the paper), or only what its current
# genome did: items it picked up, or heavy items it attached to, in this generation.
CREDITS = ("all", "own")
# What P counts: every load the agent carries (the paper), or only loads that never reached
# their goal (delivered food picked up again in a hub earns nothing).
PROSPECTIVES = ("carried", "undelivered")
DELIVERIES = ("first", "net")
# How E is read from an agent's hashed exploration set (arenas of more cells than its bits).
EXPLORE_ESTIMATES = ("count", "linear")


# --------------------------------------------------------------------------------------------
# Value checkers. Each takes (value, where) and returns the normalised value or raises.


class _Spec:
    """How one key is checked; ``describe()`` is its type in docs/CONFIG.md."""

    def check(self, value, where):
        """The checked (and normalised) value; a GebtError naming ``where`` if it is not valid."""
        raise NotImplementedError

    def describe(self):
        """The key's type as docs/CONFIG.md shows it, e.g. ``int >= 1``."""
        raise NotImplementedError


def _fail(where, problem):
    raise GebtError(f"{where}: {problem}")


def _shown(value):
    # An empty --set value or a bare YAML key is None: say "null", the word the user can write.
    return "null" if value is None else repr(value)


def _got(value):
    return "null" if value is None else f"{type(value).__name__} {value!r}"


def _number(value, where, want_int):
    # YAML 1.1 reads "1e4" as a string; accept numeric strings, reject anything else.
    if isinstance(value, bool):
        _fail(where, f"expected {'an integer' if want_int else 'a number'}, got {value!r}")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            _fail(where, f"expected {'an integer' if want_int else 'a number'}, got {value!r}")
    if not isinstance(value, (int, float)):
        _fail(where, f"expected {'an integer' if want_int else 'a number'}, got {_got(value)}")
    if isinstance(value, float) and not math.isfinite(value):
        _fail(where, f"expected a finite number, got {value!r}")
    if want_int:
        if isinstance(value, float):
            if not value.is_integer():
                _fail(where, f"expected an integer, got {value!r}")
            value = int(value)
        return int(value)
    try:
        return float(value)
    except OverflowError:  # a YAML integer of hundreds of digits
        _fail(where, "expected a finite number, got an integer too large for a float")


class Int(_Spec):
    def __init__(self, lo=None, hi=None):
        self.lo, self.hi = lo, hi

    def check(self, value, where):
        v = _number(value, where, True)
        if self.lo is not None and v < self.lo:
            _fail(where, f"{v} is out of range (minimum {self.lo})")
        if self.hi is not None and v > self.hi:
            _fail(where, f"{v} is out of range (maximum {self.hi})")
        return v

    def describe(self):
        return "int" + _range_text(self.lo, self.hi)


class Float(_Spec):
    def __init__(self, lo=None, hi=None, lo_open=False):
        self.lo, self.hi, self.lo_open = lo, hi, lo_open

    def check(self, value, where):
        v = _number(value, where, False)
        if self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo)):
            _fail(where, f"{v:g} is out of range (must be {'>' if self.lo_open else '>='} {self.lo:g})")
        if self.hi is not None and v > self.hi:
            _fail(where, f"{v:g} is out of range (maximum {self.hi:g})")
        return v

    def describe(self):
        if self.lo_open:
            return f"float > {self.lo:g}" + (f", <= {self.hi:g}" if self.hi is not None else "")
        return "float" + _range_text(self.lo, self.hi)


def _range_text(lo, hi):
    def num(v):
        return str(v) if isinstance(v, int) else f"{v:g}"

    if lo is not None and hi is not None:
        return f" in [{num(lo)}, {num(hi)}]"
    if lo is not None:
        return f" >= {num(lo)}"
    if hi is not None:
        return f" <= {num(hi)}"
    return ""


class Bool(_Spec):
    def check(self, value, where):
        if not isinstance(value, bool):
            _fail(where, f"expected true or false, got {_shown(value)}")
        return value

    def describe(self):
        return "bool"


class Choice(_Spec):
    def __init__(self, choices):
        self.choices = tuple(choices)

    def check(self, value, where):
        if not isinstance(value, str) or value not in self.choices:
            close = difflib.get_close_matches(str(value), self.choices, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            _fail(where, f"expected one of {'|'.join(self.choices)}, got {_shown(value)}{hint}")
        return value

    def describe(self):
        return "|".join(self.choices)


class Str(_Spec):
    def check(self, value, where):
        if not isinstance(value, str) or not value:
            _fail(where, f"expected a non-empty string, got {_shown(value)}")
        return value

    def describe(self):
        return "string"


class Optional(_Spec):
    def __init__(self, inner):
        self.inner = inner

    def check(self, value, where):
        return None if value is None else self.inner.check(value, where)

    def describe(self):
        return self.inner.describe() + " or null"


class Pair(_Spec):
    """Two numbers ``[a, b]``; a single number ``a`` means ``[a, a]`` when ``scalar_ok``."""

    def __init__(self, inner, scalar_ok=False):
        self.inner, self.scalar_ok = inner, scalar_ok

    def check(self, value, where):
        if self.scalar_ok and not isinstance(value, (list, tuple)):
            v = self.inner.check(value, where)
            return (v, v)
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            _fail(where, f"expected a list of two {self.inner.describe()} values, got {_shown(value)}")
        return (self.inner.check(value[0], f"{where}[0]"), self.inner.check(value[1], f"{where}[1]"))

    def describe(self):
        one = self.inner.describe()
        return f"[{one}, {one}]" + (f" or {one}" if self.scalar_ok else "")


class WeightRange(_Spec):
    """An item weight: a number, or ``[lo, hi]`` drawn once per run (integers if both are)."""

    def check(self, value, where):
        if isinstance(value, (list, tuple)):
            if len(value) != 2:
                _fail(where, f"expected a number or [min, max], got {value!r}")
            lo = Float(0, lo_open=True).check(value[0], f"{where}[0]")
            hi = Float(0, lo_open=True).check(value[1], f"{where}[1]")
            if hi < lo:
                _fail(where, f"range [{lo:g}, {hi:g}] is empty (max below min)")
            return (lo, hi)
        v = Float(0, lo_open=True).check(value, where)
        return (v, v)

    def describe(self):
        return "float > 0 or [min, max]"


class Records(_Spec):
    """A list of records of one dataclass type."""

    def __init__(self, cls):
        self.cls = cls

    def check(self, value, where):
        if not isinstance(value, (list, tuple)):
            _fail(where, f"expected a list, got {_got(value)}")
        return tuple(_build(self.cls, v, f"{where}[{i}]") for i, v in enumerate(value))

    def describe(self):
        return f"list of {self.cls.__name__}"


class Sweep(_Spec):
    """``dotted.key: [values...]`` pairs (one cartesian product), or a list of *groups*, each
    ``{name, title, set: {dotted.key: value}, vary: {dotted.key: [values...]}, runs: seeds}``:
    the batch is the union of the groups' products (and ``gebt plot`` draws one figure a
    group); ``runs`` (optional) is the group's seeds per point."""

    def _pairs(self, value, where):
        if not isinstance(value, dict):
            _fail(where, f"expected a mapping of dotted keys to lists, got {value!r}")
        out = {}
        for key, values in value.items():
            if not isinstance(key, str):
                _fail(where, f"sweep key {key!r} is not a dotted key")
            if isinstance(values, dict) and values:
                # Labelled values: the labels name the batch's points (``clean: {...}``).
                for label in values:
                    if not isinstance(label, str) or not re.fullmatch(r"[A-Za-z0-9_.+-]+", label):
                        _fail(f"{where}.{key}", f"value label {label!r} must be letters, digits or _.+-")
            elif not isinstance(values, (list, tuple)) or not values:
                _fail(f"{where}.{key}", f"expected a non-empty list of values (or a mapping of labels to values), got {values!r}")
            if key.split(".")[0] == "sweep":
                _fail(f"{where}.{key}", "a sweep cannot sweep itself")
            _check_dotted_key(key, f"{where}.{key}")
            out[key] = dict(values) if isinstance(values, dict) else list(values)
        return out

    def check(self, value, where):
        if value is None:
            return {}
        if isinstance(value, (list, tuple)):
            groups, names = [], set()
            for i, g in enumerate(value):
                w = f"{where}[{i}]"
                if not isinstance(g, dict):
                    _fail(w, f"expected a group mapping (name, title, set, vary), got {g!r}")
                extra = set(g) - {"name", "title", "set", "vary", "runs"}
                if extra:
                    bad = sorted(extra)[0]
                    close = difflib.get_close_matches(bad, ["name", "title", "set", "vary", "runs"], n=1)
                    _fail(w, f"unknown group key '{bad}'" + (f" (did you mean '{close[0]}'?)" if close else ""))
                name = f"group{i}" if g.get("name") is None else Str().check(g["name"], f"{w}.name")
                if "/" in name or "\\" in name or name.startswith("."):
                    # gebt plot writes the group's figure to <name>.png
                    _fail(f"{w}.name", f"{name!r} cannot be a file name (no '/', '\\' or leading '.')")
                if name in names:
                    _fail(w, f"two groups are named {name!r}")
                names.add(name)
                title = name if g.get("title") is None else Str().check(g["title"], f"{w}.title")
                fixed = {} if g.get("set") is None else g["set"]
                if not isinstance(fixed, dict):
                    _fail(f"{w}.set", f"expected a mapping of dotted keys to values, got {fixed!r}")
                self._pairs({k: [v] for k, v in fixed.items()}, f"{w}.set")
                vary = {} if g.get("vary") is None else self._pairs(g["vary"], f"{w}.vary")
                for k in fixed:
                    # A batch point applies set, then vary: a vary key at or above a set key
                    # would silently replace the set value.
                    over = [v for v in vary if k == v or k.startswith(v + ".")]
                    if over:
                        _fail(w, f"set key {k!r} would be overridden by vary key {over[0]!r}")
                runs = g.get("runs")
                if runs is not None:
                    runs = Int(1).check(runs, f"{w}.runs")
                groups.append({"name": name, "title": title, "set": dict(fixed), "vary": vary, "runs": runs})
            return groups
        return self._pairs(value, where)

    def describe(self):
        return "mapping: dotted key -> list; or a list of groups {name, title, set, vary}"


def sweep_groups(sweep):
    """The sweep as a list of groups (a plain mapping is one group named ``sweep``)."""
    if isinstance(sweep, (list, tuple)):
        return list(sweep)
    return [{"name": "sweep", "title": "sweep", "set": {}, "vary": dict(sweep or {}), "runs": None}] if sweep else []


def _meta(spec, doc):
    return {"spec": spec, "doc": doc}


def _f(default, spec, doc):
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: copy.deepcopy(default), metadata=_meta(spec, doc))
    return field(default=default, metadata=_meta(spec, doc))


# --------------------------------------------------------------------------------------------
# The schema.


@dataclass(frozen=True)
class Disc:
    """A static object (hub, site, obstacle): a disc in tile coordinates."""

    position: tuple = _f((0.0, 0.0), Pair(Float()), "centre (x, y), relative to the tile centre")
    radius: float = _f(10.0, Float(0, lo_open=True), "radius; > cell size occupies (2k+1)^2 cells, k = floor(r / cell)")


@dataclass(frozen=True)
class ItemGroup:
    """A group of movable items placed at the start of a run."""

    type: str = _f("food", Choice(ITEM_TYPES), "item type: food (goal: inside a hub) or debris (goal: beyond the boundary)")
    count: typing.Optional[int] = _f(None, Optional(Int(0)), "items per tile; null = as many as agents per tile")
    weight: tuple = _f((5.0, 5.0), WeightRange(), "weight; [min, max] draws one value per run (integers when both are)")
    placement: str = _f("site", Choice(PLACEMENTS), "site: at the tile's sites (round robin); hub: around the hubs; uniform: anywhere")
    spread: float = _f(0.0, Float(0), "standard deviation of a normal(0, spread) offset per item and axis")
    site: typing.Optional[int] = _f(None, Optional(Int(0)), "placement site: every item at this site (its index in world.sites); null = round robin")


@dataclass(frozen=True)
class WorldConfig:
    size: tuple = _f((100.0, 100.0), Pair(Float(0, lo_open=True), scalar_ok=True), "tile width and height (origin at the centre)")
    tiles: tuple = _f((1, 1), Pair(Int(1), scalar_ok=True), "tiles across and down: the arena is this grid of copies of the tile")
    cell_size: float = _f(10.0, Float(0, lo_open=True), "side of a square grid cell (sensing, proximity, exploration)")
    hubs: tuple = _f((), Records(Disc), "hubs of a tile (agents know their home hub from the start)")
    sites: tuple = _f((), Records(Disc), "sites of a tile")
    obstacles: tuple = _f((), Records(Disc), "obstacles of a tile (accept drops; block moves only with solid_obstacles)")
    solid_obstacles: bool = _f(False, Bool(), "obstacles block moves: an agent never enters a cell an obstacle covers (BeTr-GEESE: not passable)")
    traps: tuple = _f((), Records(Disc), "traps of a tile: an agent whose move ends in a cell a trap covers is caught there for good (CanMove fails; BeTr-GEESE)")
    items: tuple = _f((), Records(ItemGroup), "item groups of a tile")
    boundary: float = _f(40.0, Float(0), "debris counts as cleared farther than this from its home hub's centre")
    sensing_radius: int = _f(0, Int(0, 8), "cells sensed around the agent's own cell (0 = own cell only)")
    ppa_moves: bool = _f(False, Bool(), "BeTr-GEESE's PPA-style moves: MoveTowards X and MoveAway X succeed without moving when X is sensed (their postcondition, as released, for both)")
    exchange_range: int = _f(0, Int(0, 8), "cells around an agent's cell whose agents exchange genomes with it (0 = same cell)")
    exact_senders: bool = _f(True, Bool(), "repositories know their senders exactly; false: in arenas of more than 32,767 agents they keep the low 16 bits of a sender's index (2 bytes a slot less; two senders 65,536 apart that meet one receiver in one generation count as one)")
    explore_bits: int = _f(2048, Int(32, 2048), "bits of an agent's hashed exploration set, used in arenas with more cells than this (an exact bitset otherwise): 4 bytes an agent per 32 bits")
    explore_estimate: str = _f("count", Choice(EXPLORE_ESTIMATES), "E from a hashed exploration set: count (bits set; 2.4 % low at 100 cells with 2048 bits) or linear (the linear-counting estimate -m ln(1 - set/m): unbiased, for sets of fewer bits)")


@dataclass(frozen=True)
class AgentsConfig:
    count: int = _f(100, Int(1), "agents per tile")
    radius: float = _f(3.0, Float(0), "agent radius (informational: an agent occupies its centre's cell)")
    weight: float = _f(5.0, Float(0, lo_open=True), "agent weight (move step = force / (weight + carried))")
    force: float = _f(10.0, Float(0, lo_open=True), "agent force")
    capacity: float = _f(10.0, Float(0, lo_open=True), "carrying capacity; an item fits while remaining capacity > its weight")
    start: str = _f("hub", Choice(STARTS), "where agents start when a phase does not say: at the hub or uniformly at random")


@dataclass(frozen=True)
class TestConfig:
    steps: int = _f(5000, Int(1), "steps of a test run")
    runs: int = _f(50, Int(1), "test runs (fresh worlds, new seeds)")
    start: typing.Optional[str] = _f(None, Optional(Choice(STARTS)), "agents' start in the test phase; null = agents.start")
    agents: typing.Optional[int] = _f(None, Optional(Int(1)), "agents per tile in the test phase; null = agents.count")


@dataclass(frozen=True)
class EvolutionConfig:
    steps: int = _f(12000, Int(1), "steps of the evolution phase")
    start: typing.Optional[str] = _f(None, Optional(Choice(STARTS)), "agents' start in evolution; null = agents.start")
    agents: typing.Optional[int] = _f(None, Optional(Int(1)), "agents per tile in evolution; null = agents.count")


@dataclass(frozen=True)
class GEConfig:
    grammar: str = _f("bt", Str(), "grammar: a shipped name (bt = the paper's full grammar, sf, ct, nm; ppa_foraging, ppa_nest = BeTr-GEESE's PPA grammars, ppa_transport = one by analogy) or a BNF file path")
    codon_max: int = _f(1000, Int(1), "codon values are 0..codon_max")
    max_genome_length: int = _f(50, Int(1), "children longer than this many codons are rejected")
    max_depth: int = _f(10, Int(1), "derivations deeper than this are invalid (start symbol = level 1)")
    max_wraps: int = _f(0, Int(0), "genome wraps allowed while mapping")
    trigger: typing.Optional[int] = _f(10, Optional(Int(1)), "genomes collected that trigger a genetic step; null = agents / 10")
    exchange: str = _f("repository", Choice(EXCHANGES), "repository: each sender once per generation into `trigger` slots (the paper); storage: every step every cellmate, self included, stored again with duplicates (BeTr-GEESE and the 2019 code), fitness read at breeding")
    trigger_rule: str = _f("repository", Choice(TRIGGER_RULES), "repository: breed when the repository (or storage) holds `trigger`; geese2019: the 2019 code's triggers; betr: BeTr-GEESE's (breed at `trigger` stored, stalled after `stall_steps` with E < 2)")
    stall_steps: int = _f(100, Int(1), "geese2019, betr: an agent with fitness <= 0 (betr: E < 2) after this many steps adds random genomes and breeds")
    stall_genomes: int = _f(10, Int(1), "geese2019, betr: random genomes added by a stalled agent")
    min_generation_steps: int = _f(200, Int(0), "geese2019: steps a generation lasts before a full repository triggers")
    lifetime: int = _f(0, Int(0), "repository rule: steps a generation lasts at least; a repository that is full sooner waits, full, until then (0 = breed as soon as it is full, the paper; this project's own variant)")
    mutation_p: float = _f(0.01, Float(0, 1), "per-codon integer-flip mutation probability")
    crossover_p: float = _f(0.9, Float(0, 1), "variable one-point crossover probability")
    crossover_within_used: bool = _f(True, Bool(), "pick crossover points within the used codons")
    mutation_within_used: bool = _f(False, Bool(), "mutate only the used codons (PonyGE2's within_used; costs a second mapping of every child)")
    children: int = _f(24, Int(1), "children bred per genetic step")
    elite_size: int = _f(1, Int(1), "best parents kept unchanged (candidates for adoption)")
    parent_fraction: float = _f(0.5, Float(0, 1, lo_open=True), "fraction of the repository kept as parents (truncation)")
    genome_selection: str = _f("diversity", Choice(GENOME_SELECTIONS), "how the adopted genome is chosen among the new population")
    keep_fittest: bool = _f(False, Bool(), "an agent whose own genome is fitter than every other candidate of its genetic step keeps it (a new generation of the same genome), as a (1+lambda) strategy keeps a parent no child has beaten (a variant of this project's own; repository exchange only)")
    adoption: str = _f("breed", Choice(ADOPTIONS), "breed: a genetic step breeds a new population and adopts by genome_selection (GEESE); fittest: social learning as in embodied evolution (mEDEA, odNEAT): adopt the candidate of highest fitness (own genome included), mutated with mutation_p (an invalid mutant: the candidate itself)")


@dataclass(frozen=True)
class FitnessConfig:
    beta: float = _f(0.9, Float(0, 1), "A = beta * A_prev + (wO O + wE E + wP P + wB B + wG G) (paper Eq. 1; B: BT feedback; G: progress)")
    task_weight: float = _f(1.0, Float(0), "wO: weight of the task fitness O")
    exploration_weight: float = _f(1.0, Float(0), "wE: weight of the exploration fitness E")
    prospective_weight: float = _f(1.0, Float(0), "wP: weight of the prospective fitness P")
    feedback_weight: float = _f(0.0, Float(0), "wB: weight of BT feedback B, from the agent's last tick (BeTr-GEESE; 0 = off)")
    progress_weight: float = _f(0.0, Float(0), "wG: weight of progress along the delivery chain G: per item, its weight x the share of its way to its goal covered for the first time, credited to whoever carries it (0 = off; this project's own variant)")
    credit: str = _f("all", Choice(CREDITS), "all: O, P and G credit whatever the agent delivers, carries or moves (the paper); own: only items it picked up (or heavy items it attached to) in the current generation, so a genome is not credited for a load that an earlier genome of the agent picked up (this project's own variant)")
    prospective: str = _f("carried", Choice(PROSPECTIVES), "what P counts: carried = the weight the agent carries now (the paper); undelivered = only loads that have not reached their goal yet, so carrying food out of a hub (or debris back in) earns nothing (this project's own variant)")
    delivery: str = _f("first", Choice(DELIVERIES), "what O pays: first = an item's weight the first time it reaches its goal (the paper); net = its weight each time the agent brings it into its goal, less its weight each time the agent takes it out (picks it up there, or pushes a heavy item out), so O is the agent's net change to the weight in goal and can be negative (this project's own variant)")
    feedback: str = _f("selectors", Choice(FEEDBACKS), "B counts: selectors = the Selectors that returned SUCCESS (BeTr-GEESE as released); intended = also +1 per postcondition leaf that succeeded and -2 per constraint leaf that failed (the grammar's roles)")


@dataclass(frozen=True)
class SamplingConfig:
    method: str = _f("top", Choice(SAMPLINGS), "best: every test agent runs the best BT; top: the best ceil(f N) BTs dealt out")
    fraction: float = _f(0.1, Float(0, 1, lo_open=True), "f, the top fraction sampled")
    rank: str = _f("fitness", Choice(SAMPLE_RANKS), "what ranks the agents sampled: fitness = A, Eq. 1 (the paper); task = O, the weight the agent delivered this generation, ties by A (this project's own variant)")
    combine: str = _f("deal", Choice(COMBINES), "deal: the sampled BTs dealt out to the test agents in turn (GEESE-BT); parallel: every test agent runs all of them under one Parallel root, in its own shuffled order (BeTr-GEESE)")


@dataclass(frozen=True)
class CompatConfig:
    """Where the authors' 2019 code differs from the clean semantics (COMPAT2019.md 1-9), one
    switch each, all off by default (docs/WORLD.md says what each reproduces, file and line)."""

    truncate_positions: bool = _f(False, Bool(), "1: positions truncated toward zero after every move (agents and items)")
    always_true_conditions: bool = _f(False, Bool(), "2: a bare NeighbourObjects always succeeds; IsDropable Hub/Obstacles succeed wherever the object is remembered")
    adoption_2019: bool = _f(False, Bool(), "3: stored genomes ranked by their senders' agent fitness, children and stall genomes by diversity x 25, all together")
    exchange_2019: bool = _f(False, Bool(), "4: every step every cellmate, self included, stored again (duplicates kept, unbounded); fitness read at breeding; the 2019 triggers")
    sample_food_stamps: bool = _f(False, Bool(), "5: sampling also ranks the phenotypes stamped on items by the last agent that picked them up or dropped them")
    task_credit_state: bool = _f(False, Bool(), "6: O is the weight of items lying in their goal last touched by the agent with its current phenotype")
    pickup_needs_sense: bool = _f(False, Bool(), "7: a pick-up needs a NeighbourObjects of that item (or bare) earlier in the tick, with no other NeighbourObjects after it")
    details_2019: bool = _f(False, Bool(), "8: E counts visited cells minus one, mutation within the used codons, no length cap on initial genomes")
    handcoded_world_2019: bool = _f(False, Bool(), "9: the hand-coded baseline is tested in the 2019 hand-coded script's world (foraging: four sites, food at the first)")

    def any(self):
        """True if any 2019 compatibility switch is on."""
        return any(dataclasses.astuple(self))


COMPAT_SWITCHES = tuple(f.name for f in dataclasses.fields(CompatConfig))


@dataclass(frozen=True)
class Config:
    task: str = _f("foraging", Choice(TASKS), "the swarm task; selects the task's world defaults")
    preset: str = _f("paper", Choice(PRESETS), "paper (Table 1), geese2019 (the 2019 code's parameters and triggers), geese2019-exact (also every compat switch and the 2019 script's setup) or betr (BeTr-GEESE, 2022: PPA grammar, storage exchange, its triggers, BT-feedback fitness, Parallel test; transport by analogy); explicit keys override it")
    seed: int = _f(0, Int(0, 2**31 - 1), "master seed; every random draw derives from it")
    threads: int = _f(0, Int(0), "CPU threads for Taichi (cpu_max_num_threads); 0 = all cores")
    arch: str = _f("cpu", Choice(ARCHS), "Taichi backend")
    record_every: int = _f(100, Int(1), "steps between two recorded task scores")
    arenas: int = _f(1, Int(1), "independent arenas (copies of the world) stepped together in the evolution phase")
    debug: bool = _f(False, Bool(), "check the world invariants after every step (slow)")
    world: WorldConfig = field(default_factory=WorldConfig, metadata=_meta(None, "the world"))
    agents: AgentsConfig = field(default_factory=AgentsConfig, metadata=_meta(None, "the agents"))
    test: TestConfig = field(default_factory=TestConfig, metadata=_meta(None, "the test phase"))
    evolution: EvolutionConfig = field(default_factory=EvolutionConfig, metadata=_meta(None, "the evolution phase"))
    ge: GEConfig = field(default_factory=GEConfig, metadata=_meta(None, "grammatical evolution"))
    fitness: FitnessConfig = field(default_factory=FitnessConfig, metadata=_meta(None, "agent fitness"))
    sampling: SamplingConfig = field(default_factory=SamplingConfig, metadata=_meta(None, "behaviour sampling"))
    compat: CompatConfig = field(default_factory=CompatConfig, metadata=_meta(None, "the 2019 code's semantics, switch by switch"))
    sweep: dict = _f({}, Sweep(), "batch sweeps: dotted key -> list of values, or a mapping of point labels to values (full cartesian product); or a list of groups {name, title, set, vary, runs} (the union of their products)")

    def agents_in_test(self):
        """Agents per tile in the test phase."""
        return self.test.agents if self.test.agents is not None else self.agents.count

    def start_in_test(self):
        """Where agents start in the test phase (``test.start``, else ``agents.start``)."""
        return self.test.start if self.test.start is not None else self.agents.start

    def evolution_agents(self):
        """Agents per tile in evolution (``evolution.agents``, else ``agents.count``)."""
        return self.evolution.agents if self.evolution.agents is not None else self.agents.count

    def evolution_start(self):
        """Where agents start in evolution (``evolution.start``, else ``agents.start``)."""
        return self.evolution.start if self.evolution.start is not None else self.agents.start


SECTIONS = {
    "world": WorldConfig,
    "agents": AgentsConfig,
    "test": TestConfig,
    "evolution": EvolutionConfig,
    "ge": GEConfig,
    "fitness": FitnessConfig,
    "sampling": SamplingConfig,
    "compat": CompatConfig,
}


def preset_defaults(preset, task):
    """The keys a preset sets (shaped like a config), possibly depending on the task."""
    if preset == "paper":
        return {
            "ge": {"grammar": "bt", "codon_max": 1000, "mutation_p": 0.01, "trigger": 10, "trigger_rule": "repository"},
            "fitness": {"beta": 0.9, "task_weight": 1.0, "exploration_weight": 1.0, "prospective_weight": 1.0},
        }
    if preset == "geese2019":
        out = {
            "ge": {
                "grammar": GRAMMAR_2019[task],
                "codon_max": 2000,
                "mutation_p": 0.1,
                "trigger": None,
                "trigger_rule": "geese2019",
            },
            # 2019 code: A = E + 4P + 8O, no beta.
            "fitness": {"beta": 0.0, "task_weight": 8.0, "exploration_weight": 1.0, "prospective_weight": 4.0},
        }
        if task == "foraging":
            out["evolution"] = {"agents": 50}
        return out
    if preset == "geese2019-exact":
        # geese2019, every compat switch, and the 2019 scripts' test: one 5000-step run of 100
        # agents per evolution (sf/experiment.py test_loop). The 2019 GE parameters
        # (parameters/swarm_sf.txt) are geese2019's already.
        out = preset_defaults("geese2019", task)
        out["compat"] = {name: True for name in COMPAT_SWITCHES}
        out["test"] = {"runs": 1, "agents": 100}
        return out
    if preset == "betr":
        # ../shared/BETR.md: parameters/forge.txt and examples/resilience_goal/agent.py. Its
        # fitness f = (1 - 0.9) R_prev + E + B is Eq. 1 with beta = 0.1, no task or
        # prospective term, and B as released (the Selectors that succeeded).
        return {
            "ge": {"grammar": GRAMMAR_BETR[task], "codon_max": 2000, "max_genome_length": 100, "max_depth": 10,
                   "mutation_p": 0.1, "crossover_p": 0.9, "children": 24, "elite_size": 1, "parent_fraction": 0.5,
                   "genome_selection": "diversity", "exchange": "storage", "trigger": None, "trigger_rule": "betr",
                   "stall_steps": 200, "stall_genomes": 10},
            "fitness": {"beta": 0.1, "task_weight": 0.0, "exploration_weight": 1.0, "prospective_weight": 0.0,
                        "feedback_weight": 1.0},
            "evolution": {"agents": 50, "steps": 12000},
            "sampling": {"combine": "parallel"},
            "test": {"steps": 5000},
            "world": {"ppa_moves": True, "solid_obstacles": True, "obstacles": [BETR_OBSTACLE[task]], "traps": [BETR_TRAP[task]],
                      **({"sites": [BETR_NEST_SITE]} if task == "maintenance" else {})},
        }
    raise GebtError(f"unknown preset {preset!r}")


# --------------------------------------------------------------------------------------------
# Building and checking.


def _fields(cls):
    return {f.name: f for f in dataclasses.fields(cls)}


def _build(cls, data, where):
    if data is None:
        data = {}
    if dataclasses.is_dataclass(data):
        data = to_dict(data)
    if not isinstance(data, dict):
        _fail(where or "config", f"expected a mapping, got {type(data).__name__} {data!r}")
    fields = _fields(cls)
    for key in data:
        if key not in fields:
            _unknown(key, list(fields), where)
    kwargs = {}
    for name, f in fields.items():
        sub = f"{where}.{name}" if where else name
        if name not in data:
            continue
        value = data[name]
        spec = f.metadata.get("spec")
        if spec is None:  # a nested section
            kwargs[name] = _build(SECTIONS[name], value, sub)
        else:
            kwargs[name] = spec.check(value, sub)
    return cls(**kwargs)


def _unknown(key, valid, where):
    close = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.5)
    full = f"{where}.{key}" if where else str(key)
    hint = f" (did you mean '{where + '.' if where else ''}{close[0]}'?)" if close else ""
    raise GebtError(f"unknown key '{full}'{hint}")


def _index(part):
    """The list index a dotted-key part names (ASCII digits only), or None."""
    return int(part) if re.fullmatch(r"[0-9]+", part) else None


def _check_dotted_key(key, where):
    """Raise unless ``key`` names a key of the schema (list indices allowed)."""
    cls: type = Config
    path: list = []
    parts = key.split(".")
    i = 0
    while i < len(parts):
        part = parts[i]
        fields = _fields(cls)
        if part not in fields:
            _unknown(part, list(fields), ".".join(path))
        path.append(part)
        f = fields[part]
        spec = f.metadata.get("spec")
        i += 1
        if spec is None:
            cls = SECTIONS[part]
            continue
        if isinstance(spec, Records) and i < len(parts):
            if _index(parts[i]) is None:
                _fail(where, f"'{'.'.join(path)}' is a list: index it with a number")
            path.append(parts[i])
            cls = spec.cls
            i += 1
            continue
        if i < len(parts):
            _fail(where, f"'{'.'.join(path)}' has no sub-keys")
    return True


def _deep_merge(base, top):
    """``top`` over ``base``: mappings merge, everything else replaces. A null over a mapping
    (``test:`` with nothing under it) is an empty mapping: it keeps the defaults below."""
    if isinstance(base, dict) and top is None:
        return copy.deepcopy(base)
    if isinstance(base, dict) and isinstance(top, dict):
        out = copy.deepcopy(base)  # never share (and later mutate) the task/preset tables
        for k, v in top.items():
            out[k] = _deep_merge(base[k], v) if k in base else copy.deepcopy(v)
        return out
    return copy.deepcopy(top)


def _parse_override(text):
    if not isinstance(text, str) or "=" not in text:
        raise GebtError(f"bad override {text!r}: expected dotted.key=value")
    key, _, raw = text.partition("=")
    key = key.strip()
    if not key or any(not p for p in key.split(".")):
        raise GebtError(f"bad override {text!r}: expected dotted.key=value")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        raise GebtError(f"bad override {text!r}: value is not YAML ({_yaml_problem(exc)})") from None
    return key, value


def _set_dotted(data, key, value, strict, what="override"):
    """Set ``data[a][b]... = value``; returns False when a list index has nothing to index yet."""
    parts = key.split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        if isinstance(node, list):
            idx = _index(part)
            if idx is None or idx >= len(node):
                if strict:
                    raise GebtError(f"{what} {key}: no element {part} in '{'.'.join(parts[:i])}'")
                return False
            node = node[idx]
            continue
        if not isinstance(node, dict):
            raise GebtError(f"{what} {key}: '{'.'.join(parts[:i])}' is not a mapping")
        nxt = node.get(part)
        if nxt is None:
            if _index(parts[i + 1]) is not None:
                if strict:
                    raise GebtError(f"{what} {key}: '{'.'.join(parts[: i + 1])}' is not a list here")
                return False
            nxt = node[part] = {}
        node = nxt
    last = parts[-1]
    if isinstance(node, list):
        idx = _index(last)
        if idx is None or idx >= len(node):
            if strict:
                raise GebtError(f"{what} {key}: no element {last} in '{'.'.join(parts[:-1])}'")
            return False
        node[idx] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise GebtError(f"{what} {key}: '{'.'.join(parts[:-1])}' is not a mapping")
    return True


def _resolve(raw, overrides=(), source="config"):
    """Layer schema, task and preset defaults under ``raw`` and the overrides, then check."""
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise GebtError(f"{source}: the top level must be a mapping of keys, got {type(raw).__name__}")
    raw = copy.deepcopy(raw)
    parsed = [_parse_override(o) for o in overrides]
    for key, _ in parsed:
        _check_dotted_key(key, f"override {key}")
    deferred = [(k, v) for k, v in parsed if not _set_dotted(raw, k, v, strict=False)]
    task = Choice(TASKS).check(raw.get("task", "foraging"), "task")
    preset = Choice(PRESETS).check(raw.get("preset", "paper"), "preset")
    layered = _deep_merge(_deep_merge(TASK_DEFAULTS[task], preset_defaults(preset, task)), raw)
    for k, v in deferred:
        _set_dotted(layered, k, v, strict=True)
    try:
        cfg = _build(Config, layered, "")
    except GebtError as exc:
        raise GebtError(f"{source}: {exc}") from None
    _cross_checks(cfg, source)
    # The sweep's values must each be valid on this config: a group's `set` keys together
    # (they may depend on each other, as a world's size and its sites), then each `vary` value
    # on top of them.
    for g in sweep_groups(cfg.sweep):
        base = copy.deepcopy(layered)
        base.pop("sweep", None)
        _check_sweep_point(base, list(g["set"].items()), source)
        for key, vs in g["vary"].items():
            for v in list(vs.values()) if isinstance(vs, dict) else vs:
                _check_sweep_point(copy.deepcopy(base), [(key, v)], source)
    return cfg


def _check_sweep_point(probe, assignment, source):
    """Set the (key, value) pairs of ``assignment`` on the layered mapping ``probe`` (in
    place) and check the config they make."""
    for key, v in assignment:
        try:
            _set_dotted(probe, key, v, strict=True, what="sweep")
        except GebtError as exc:
            raise GebtError(f"{source}: {exc}") from None
    if assignment:
        try:
            _cross_checks(_build(Config, probe, ""), source)
        except GebtError as exc:
            what = ", ".join(f"{k}={v!r}" for k, v in assignment)
            raise GebtError(f"{source}: sweep {what}: {str(exc).removeprefix(f'{source}: ')}") from None


def _cross_checks(cfg, source):
    w = cfg.world
    for kind in ("hubs", "sites", "obstacles", "traps"):
        for i, d in enumerate(getattr(w, kind)):
            x, y = d.position
            if abs(x) > w.size[0] / 2 or abs(y) > w.size[1] / 2:
                raise GebtError(f"{source}: world.{kind}[{i}].position {list(d.position)} is outside the {w.size[0]:g} x {w.size[1]:g} tile")
    if not w.hubs:
        raise GebtError(f"{source}: world.hubs: at least one hub is needed (every agent knows its home hub)")
    if cfg.ge.adoption == "fittest" and cfg.compat.adoption_2019:
        raise GebtError(f"{source}: ge.adoption 'fittest' replaces the genetic step that compat.adoption_2019 "
                        "changes: set one of them")
    if cfg.ge.lifetime > 0 and cfg.ge.trigger_rule != "repository":
        raise GebtError(f"{source}: ge.lifetime is the repository rule's minimum lifetime; ge.trigger_rule "
                        f"{cfg.ge.trigger_rule!r} has its own (geese2019: ge.min_generation_steps): set ge.lifetime to 0")
    if cfg.fitness.credit == "own" and cfg.compat.task_credit_state:
        raise GebtError(f"{source}: fitness.credit 'own' credits deliveries, and compat.task_credit_state makes O "
                        "a state of the items lying in their goal instead: set one of them")
    if cfg.fitness.delivery == "net" and cfg.compat.task_credit_state:
        raise GebtError(f"{source}: fitness.delivery 'net' credits and debits deliveries, and compat.task_credit_state "
                        "makes O a state of the items lying in their goal instead: set one of them")
    if cfg.sampling.rank == "task" and cfg.compat.sample_food_stamps:
        raise GebtError(f"{source}: sampling.rank 'task' ranks agents, and compat.sample_food_stamps also ranks "
                        "the phenotypes stamped on items, which have no task fitness: set one of them")
    for i, g in enumerate(w.items):
        if g.placement == "site" and not w.sites:
            raise GebtError(f"{source}: world.items[{i}].placement is 'site' but world.sites is empty")
        if g.site is not None and g.site >= len(w.sites):
            raise GebtError(f"{source}: world.items[{i}].site {g.site}: there are only {len(w.sites)} sites")
    cells = math.ceil(w.size[0] * w.tiles[0] / w.cell_size) * math.ceil(w.size[1] * w.tiles[1] / w.cell_size)
    if cells > 2**31 // 4:
        raise GebtError(f"{source}: world has {cells} cells, too many (reduce world.size or world.tiles)")


def flat_keys(d, prefix=""):
    """A nested mapping's leaves as {dotted.key: value} (an empty mapping has none)."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat_keys(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def preset_shadows(path, overrides=()):
    """When ``overrides`` choose the preset (``preset=...``), the keys the config file sets to
    other values than that preset does, which the file's values then replace: explicit keys
    override a preset. Keys the overrides set are left out (set on purpose), and so is a preset
    the file names itself (its author chose both). For a note to the user:
    ``gebt run configs/maintenance.yaml --set preset=betr`` keeps the file's world."""
    parsed = dict(_parse_override(o) for o in overrides)
    if "preset" not in parsed:
        return []
    raw = yaml.safe_load(read_text(path, "config file")) or {}
    if not isinstance(raw, dict):
        return []
    preset = parsed["preset"]
    task = parsed.get("task", raw.get("task", "foraging"))
    if preset not in PRESETS or task not in TASKS:
        return []  # load_config reports those
    mine = flat_keys({k: v for k, v in raw.items() if k not in ("sweep", "preset", "task")})
    return sorted(k for k, v in flat_keys(preset_defaults(preset, task)).items()
                  if k in mine and k not in parsed and mine[k] != v)


def load_config(path, overrides=()):
    """Read a YAML config file, apply ``--set`` style overrides, return a checked :class:`Config`."""
    if str(path) == "-":
        raise GebtError("a config must be a file, not standard input")
    text = read_text(path, "config file")
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise GebtError(f"{path}: not valid YAML ({_yaml_problem(exc)})") from None
    return _resolve(raw, overrides, source=str(path))


def config_from_dict(data, overrides=(), source="config"):
    """A checked :class:`Config` from a mapping (as if it had been read from a file)."""
    return _resolve(data, overrides, source=source)


def default_config(task="foraging", preset="paper"):
    """The config of ``task`` and ``preset`` with every other key at its default."""
    return _resolve({"task": task, "preset": preset})


def apply_overrides(cfg, overrides):
    """A new config with ``["dotted.key=value", ...]`` applied (values parsed as YAML).

    On a resolved :class:`Config` the overrides edit the resolved values: changing ``task``
    or ``preset`` this way does not bring in the other task's or preset's defaults (put them
    in the file, or pass the overrides to :func:`load_config`, for that).
    """
    if isinstance(cfg, Config):
        data = to_dict(cfg)
        for text in overrides:
            key, value = _parse_override(text)
            _check_dotted_key(key, f"override {key}")
            _set_dotted(data, key, value, strict=True)
        out = _build(Config, data, "")
        _cross_checks(out, "config")
        return out
    return _resolve(cfg, overrides)


def _yaml_problem(exc):
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if mark is not None:
        return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"
    return problem


def to_dict(cfg):
    """The config as plain YAML/JSON-able data (tuples become lists)."""

    def plain(v):
        if dataclasses.is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        return v

    out = plain(cfg)
    # A fixed weight reads back as a plain number.
    for g in out.get("world", {}).get("items", []) if isinstance(out, dict) else []:
        lo, hi = g["weight"]
        if lo == hi:
            g["weight"] = lo
    return out


def dump_yaml(cfg):
    """The resolved config as YAML text."""
    return yaml.safe_dump(to_dict(cfg), sort_keys=False)


# --------------------------------------------------------------------------------------------
# Documentation.


def schema_rows():
    """(dotted key, type, default, meaning) for every leaf key of the schema."""
    rows = []

    def walk(cls, prefix, instance):
        for f in dataclasses.fields(cls):
            key = f"{prefix}{f.name}"
            spec = f.metadata.get("spec")
            value = getattr(instance, f.name)
            if spec is None:
                walk(SECTIONS[f.name], key + ".", value)
                continue
            if isinstance(spec, Records):
                rows.append((key, spec.describe(), "(task)", f.metadata["doc"]))
                walk(spec.cls, key + ".N.", spec.cls())
                continue
            rows.append((key, spec.describe(), _default_text(value), f.metadata["doc"]))

    walk(Config, "", Config())
    return rows


def _default_text(v):
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple):
        return "[" + ", ".join(_default_text(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, dict):
        return "{}"
    return str(v)


def schema_markdown():
    """The key table of docs/CONFIG.md."""
    lines = ["| key | type | default | meaning |", "|---|---|---|---|"]
    for key, typ, default, doc in schema_rows():
        cells = (f"`{key}`", typ, default, doc)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# JSON Schema (gebt config schema): editor completion and check-jsonschema.

_NUMBER_TEXT = r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$"  # YAML 1.1 reads 1e4 as a string


def _spec_schema(spec):
    if isinstance(spec, Int) or isinstance(spec, Float):
        num: dict = {"type": "integer" if isinstance(spec, Int) else "number"}
        if isinstance(spec, Int):
            num = {"type": ["integer", "number"], "multipleOf": 1}
        if spec.lo is not None:
            num["exclusiveMinimum" if getattr(spec, "lo_open", False) else "minimum"] = spec.lo
        if spec.hi is not None:
            num["maximum"] = spec.hi
        return {"anyOf": [num, {"type": "string", "pattern": _NUMBER_TEXT}]}
    if isinstance(spec, Bool):
        return {"type": "boolean"}
    if isinstance(spec, Choice):
        return {"enum": list(spec.choices)}
    if isinstance(spec, Str):
        return {"type": "string", "minLength": 1}
    if isinstance(spec, Optional):
        return {"anyOf": [_spec_schema(spec.inner), {"type": "null"}]}
    if isinstance(spec, Pair):
        one = _spec_schema(spec.inner)
        pair = {"type": "array", "items": one, "minItems": 2, "maxItems": 2}
        return {"anyOf": [pair, one]} if spec.scalar_ok else pair
    if isinstance(spec, WeightRange):
        one = _spec_schema(Float(0, lo_open=True))
        return {"anyOf": [one, {"type": "array", "items": one, "minItems": 2, "maxItems": 2}]}
    if isinstance(spec, Records):
        return {"type": "array", "items": _class_schema(spec.cls, spec.cls())}
    if isinstance(spec, Sweep):
        return {"anyOf": [{"type": "object"}, {"type": "array", "items": {"type": "object"}}, {"type": "null"}],
                "description": spec.describe()}
    return {}


def _json_default(v):
    if isinstance(v, tuple):
        return [_json_default(x) for x in v]
    if isinstance(v, dict):
        return {k: _json_default(x) for k, x in v.items()}
    return v


def _class_schema(cls, instance):
    props = {}
    for f in dataclasses.fields(cls):
        spec = f.metadata.get("spec")
        value = getattr(instance, f.name)
        if spec is None:
            props[f.name] = _class_schema(SECTIONS[f.name], value)
            continue
        entry = dict(_spec_schema(spec))
        entry["description"] = f.metadata["doc"] + (f" ({spec.describe()})" if not isinstance(spec, Sweep) else "")
        if not isinstance(spec, (Records, Sweep)):
            entry["default"] = _json_default(value)
        props[f.name] = entry
    return {"type": "object", "additionalProperties": False, "properties": props}


def json_schema():
    """A JSON Schema (draft 2020-12) of the config file, from the same specs that validate it:
    every key, its type, range, default and doc string. The schema checks types and ranges;
    the loader's cross-key checks (docs/CONFIG.md) are not in it."""
    schema = _class_schema(Config, Config())
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "https://gebt.invalid/config.schema.json",
            "title": "gebt config", "description": "A gebt experiment config (docs/CONFIG.md).", **schema}

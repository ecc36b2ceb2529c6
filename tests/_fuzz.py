"""Fuzzing the command line in-process with hypothesis (issue 16, item 4).

Every input kind a user hands gebt: YAML configs, ``--set`` values, tree JSON, tree XML, BNF
grammars and genome files, valid and broken. Each case runs ``gebt.cli.main`` in this
process and must end in success (exit 0) or one line of error with exit 2: never a traceback
(exit 1 is gebt's internal-error path), never an exception out of ``main``, never a hang (a
deadline per case). The suite runs a fast subset (tests/test_fuzz.py); the dedicated run is

    python tests/_fuzz.py --cases 10000 [--kinds config,set,tree,xml,grammar,genomes]

which prints the cases, outcomes and time per kind.
"""

import contextlib
import io
import json
import pathlib
import string
import sys
import tempfile

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = pathlib.Path(__file__).resolve().parents[1]
GRAMMARS = {p.stem: p.read_text() for p in sorted((ROOT / "gebt" / "grammars").glob("*.bnf"))}
FORAGING = (ROOT / "configs" / "foraging.yaml").read_text()

KEYS = ["task", "preset", "seed", "threads", "arch", "record_every", "arenas", "debug", "world.size", "world.tiles",
        "world.cell_size", "world.items", "world.hubs", "world.sensing_radius", "agents.count", "test.steps",
        "test.runs", "evolution.steps", "ge.grammar", "ge.codon_max", "ge.elite_size", "ge.children", "ge.mutation_p",
        "ge.trigger", "fitness.beta", "sampling.method", "sampling.fraction", "compat.truncate_positions", "sweep",
        "nosuch", "ge.nosuch", "world.items.0.count", "world.hubs.0.radius", "ge", "world", ""]

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), st.floats(allow_nan=True),
                    st.text(string.printable, max_size=12), st.sampled_from(["foraging", "paper", "1e4", "-0", "inf",
                                                                             "bt", "sf", "[1, 2]", "{a: 1}"]))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.sampled_from(KEYS + ["x", "type", "count"]),
                                                                       inner, max_size=4)), max_leaves=12)


def _nested(key, value):
    out = value
    for part in reversed(key.split(".")):
        out = {part: out}
    return out


@st.composite
def configs(draw):
    """YAML text: the foraging config with keys set to random values, or random text."""
    import yaml

    kind = draw(st.sampled_from(["mutated", "mutated", "mutated", "text", "yaml"]))
    if kind == "text":
        return draw(st.text(max_size=200))
    if kind == "yaml":
        return yaml.safe_dump(draw(values))
    data = yaml.safe_load(FORAGING)
    for _ in range(draw(st.integers(1, 4))):
        key = draw(st.sampled_from(KEYS))
        if key:
            data.update(_nested(key, draw(values)) if "." not in key else {})
            if "." in key:
                top, rest = key.split(".", 1)
                sec = data.setdefault(top, {}) if isinstance(data.get(top, {}), dict) else {}
                if isinstance(sec, dict):
                    sec[rest.split(".")[0]] = draw(values)
    text = yaml.safe_dump(data)
    if draw(st.booleans()):  # a few bytes of damage
        i = draw(st.integers(0, max(0, len(text) - 1)))
        text = text[:i] + draw(st.text(max_size=3)) + text[i + draw(st.integers(0, 3)):]
    return text


@st.composite
def set_values(draw):
    key = draw(st.one_of(st.sampled_from(KEYS), st.text(string.printable, max_size=15)))
    value = draw(st.one_of(st.text(string.printable, max_size=20), values.map(json.dumps)))
    return [f"{key}={value}" if draw(st.integers(0, 9)) else key]


def _tree_json(draw, depth=0):
    import gebt.kernels.bytecode as bc

    leaf = draw(st.booleans()) if depth else False
    if depth >= 3 or leaf:
        kind = draw(st.sampled_from(["condition", "action", "condition", "leaf", None, 3]))
        names = list(bc.CONDITIONS if kind == "condition" else bc.ACTIONS)
        node = {"type": kind, "behavior": draw(st.one_of(st.sampled_from(names), st.text(max_size=6), st.none())),
                "object": draw(st.one_of(st.sampled_from(list(bc.OBJECTS) + [None]), st.integers(), st.text(max_size=4))),
                "invert": draw(st.one_of(st.booleans(), st.booleans(), st.none(), st.integers(0, 2)))}
    else:
        node = {"type": draw(st.sampled_from(["sequence", "selector", "sequence", "parallel", "SEQUENCE"])),
                "children": [_tree_json(draw, depth + 1) for _ in range(draw(st.integers(0, 3)))]}
    if draw(st.integers(0, 9)) == 0:  # a stray, missing or wrongly typed key
        key = draw(st.sampled_from(list(node) + ["extra"]))
        if draw(st.booleans()):
            node.pop(key, None)
        else:
            node[key] = draw(values)
    return node


@st.composite
def tree_files(draw):
    if draw(st.integers(0, 4)) == 0:
        return draw(st.one_of(st.text(max_size=100), values.map(json.dumps)))
    return json.dumps(_tree_json(draw))


@st.composite
def xml_files(draw):
    from gebt.bt.tree import from_json

    tree = _tree_json(draw)
    try:
        text = from_json(tree).to_btcpp_xml()
    except Exception:
        text = '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><Action ID="Explore"/></Sequence></BehaviorTree></root>'
    for _ in range(draw(st.integers(0, 3))):
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.sampled_from(["<", ">", "/", '"', "Fallback", "Inverter", " x=\"1\"", "", "&"])) + \
            text[i + draw(st.integers(0, 4)):]
    return text


@st.composite
def grammars(draw):
    text = GRAMMARS[draw(st.sampled_from(sorted(GRAMMARS)))]
    lines = text.splitlines()
    for _ in range(draw(st.integers(0, 4))):
        op = draw(st.sampled_from(["drop", "dup", "edit", "garble"]))
        i = draw(st.integers(0, max(0, len(lines) - 1)))
        if not lines:
            break
        if op == "drop":
            lines.pop(i)
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "edit":
            j = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:j] + draw(st.sampled_from(["<", ">", "|", "::=", "\"", "<x>", " ", ""])) + lines[i][j + 1:]
        else:
            lines[i] = draw(st.text(max_size=30))
    return "\n".join(lines)


@st.composite
def genome_files(draw):
    rows = draw(st.lists(st.one_of(st.lists(st.integers(-5, 10**6), max_size=30).map(lambda g: ",".join(map(str, g))),
                                   st.text(string.printable, max_size=20)), max_size=8))
    return "\n".join(rows)


def _run(argv):
    from gebt.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: a usage error
            code = exc.code
    return code, err.getvalue()


def check(argv):
    """Run one case; AssertionError unless it succeeded or failed in one line with exit 2."""
    code, err = _run(argv)
    assert "Traceback" not in err, err
    assert code in (0, 2), (code, err)
    if code == 2:
        lines = [ln for ln in err.strip().splitlines() if not ln.startswith(("usage:", "  ", "[Taichi]"))
                 and "warning:" not in ln]
        assert len(lines) == 1 and lines[0].strip(), err
    return code


KINDS = {
    "config": (configs(), lambda f: ["config", "show", str(f)], ".yaml"),
    "set": (set_values(), None, None),
    "tree": (tree_files(), lambda f: ["tree", str(f), "--format", "json"], ".json"),
    "xml": (xml_files(), lambda f: ["tree", str(f), "--format", "json"], ".xml"),
    "grammar": (grammars(), lambda f: ["grammar", str(f)], ".bnf"),
    "genomes": (genome_files(), lambda f: ["map", "--grammar", "sf", "--genomes", str(f)], ".txt"),
}


def case_runner(kind, folder, tally=None):
    """A function of one generated input that writes it where its command reads it and checks
    the outcome."""
    _, command, suffix = KINDS[kind]
    path = pathlib.Path(folder) / f"input{suffix or ''}"

    def run_case(data):
        if kind == "set":
            argv = ["config", "show", str(ROOT / "configs" / "foraging.yaml")]
            for item in data:
                argv += ["--set", item]
        else:
            path.write_text(data)
            argv = command(path)
        code = check(argv)
        if tally is not None:
            tally[code] = tally.get(code, 0) + 1

    return run_case


def fuzz(kind, cases, folder, tally=None, deadline_ms=10_000):
    strategy = KINDS[kind][0]
    run_case = case_runner(kind, folder, tally)
    test = settings(max_examples=cases, deadline=deadline_ms, database=None, derandomize=False,
                    suppress_health_check=list(HealthCheck))(given(strategy)(run_case))
    test()


def main(argv=None):
    import argparse
    import time

    ap = argparse.ArgumentParser(description="the dedicated fuzzing run of gebt's command line")
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--kinds", default=",".join(KINDS))
    args = ap.parse_args(argv)
    for kind in args.kinds.split(","):
        tally = {}
        t0 = time.time()
        with tempfile.TemporaryDirectory() as tmp:
            fuzz(kind, args.cases, tmp, tally)
        print(f"{kind}: {sum(tally.values())} cases, exit 0: {tally.get(0, 0)}, exit 2: {tally.get(2, 0)}, "
              f"no other outcome; {time.time() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

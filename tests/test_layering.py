"""The package's layers as a test: what may import what (docs/ARCHITECTURE.md).

Every module of gebt/, kernels/ (installed as ``gebt.kernels``) and analysis/
(``gebt.analysis``) is parsed with ``ast`` under its installed name, and every import is
collected: module level and function local, ``import x`` and ``from x import y`` (``y``
counts as the module ``x.y`` when that is a module), relative imports resolved against the
module's package. The rules:

1. ``gebt.kernels`` imports nothing else of gebt: only ``gebt.kernels`` itself, taichi,
   numpy and the standard library.
2. ``gebt.analysis`` never imports the simulator (``gebt.sim``, ``gebt.evolution``,
   ``gebt.kernels``): it reads result folders, and replays come to it recorded.
3. The import graph of the subpackages has no cycle. Its nodes are the first two parts of a
   module's name: the subpackages (``gebt.ge``, ``gebt.sim``, ``gebt.kernels``, ...) and the
   top-level modules (``gebt.config``, ``gebt.errors``, ``gebt.runfolder``) on their own.
4. No module uses another module's private name (one leading underscore, not a dunder):
   neither ``from x import _y`` nor ``x._y`` on a module or name imported from another
   module (``import x``, ``import x as m``, ``from p import x``, ``from x import C``: ``C._y``).
5. No module, the tests' included, imports the bare folder names ``kernels`` or
   ``analysis``: installed, they exist only as ``gebt.kernels`` and ``gebt.analysis``.

``test_planted_violations_are_caught`` plants one violation of each rule into the parsed
project and checks that the rules report it, so the checks cannot pass by looking at nothing.
"""

import ast
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
FOLDERS = {"gebt": "gebt", "kernels": "gebt.kernels", "analysis": "gebt.analysis"}
SIMULATOR = ("gebt.sim", "gebt.evolution", "gebt.kernels")
KERNELS_MAY_USE = {"taichi", "numpy"}
BARE = ("kernels", "analysis")


def project_modules():
    """``{installed module name: (source, is_package)}`` of every module of the three folders."""
    out = {}
    for folder, package in FOLDERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("").parts
            is_pkg = rel[-1] == "__init__"
            name = ".".join([package, *(rel[:-1] if is_pkg else rel)])
            out[name] = (path.read_text(), is_pkg)
    return out


def suite_sources():
    """``{relative path: source}`` of the test suite's own Python files."""
    return {str(p.relative_to(ROOT)): p.read_text() for p in sorted((ROOT / "tests").rglob("*.py"))}


def within(name, prefix):
    return name == prefix or name.startswith(prefix + ".")


def is_private(name):
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def node_of(name):
    """The layer a module belongs to: its subpackage, or itself for a top-level module."""
    return ".".join(name.split(".")[:2])


def owner_module(dotted, modules):
    """The longest prefix of ``dotted`` that is a project module (None: not the project's)."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        if ".".join(parts[:k]) in modules:
            return ".".join(parts[:k])
    return None


def scan(name, source, is_pkg, modules):
    """One module's imports and private-name uses.

    Returns ``(imports, raw, private)``: ``imports`` the absolute names imported (modules, or
    the module a name comes from), ``raw`` the names as written in ``import``/``from``
    (relative ones resolved), ``private`` the uses of another module's private names; each
    a list of ``(line, text)``."""
    tree = ast.parse(source)
    package = name if is_pkg else name.rpartition(".")[0]
    imports, raw, private = [], [], []
    aliases = {}  # local name -> what it is (absolute dotted name)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                imports.append((node.lineno, a.name))
                raw.append((node.lineno, a.name))
                if a.asname:
                    aliases[a.asname] = a.name
                else:
                    top = a.name.split(".")[0]
                    aliases[top] = top
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base_parts = package.split(".")
                base_parts = base_parts[:len(base_parts) - (node.level - 1)]
                base = ".".join(base_parts + ([node.module] if node.module else []))
            else:
                base = node.module
            raw.append((node.lineno, base))
            for a in node.names:
                full = f"{base}.{a.name}"
                imports.append((node.lineno, full if full in modules else base))
                aliases[a.asname or a.name] = full
                if is_private(a.name) and base in modules and base != name:
                    private.append((node.lineno, f"from {base} import {a.name}"))
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Attribute) and is_private(node.attr)):
            continue
        chain, value = [], node.value
        while isinstance(value, ast.Attribute):
            chain.append(value.attr)
            value = value.value
        if isinstance(value, ast.Name) and value.id in aliases:
            target = ".".join([aliases[value.id], *reversed(chain)])
            owner = owner_module(target, modules)
            if owner is not None and owner != name:
                private.append((node.lineno, f"{target}.{node.attr}"))
    return imports, raw, private


def graph_cycle(graph):
    """One cycle of ``{node: set(nodes)}`` as a list of nodes, or None."""
    state = {}  # node -> 1 on the current path, 2 done
    path = []

    def visit(n):
        state[n] = 1
        path.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        path.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def violations(modules, tests=None):
    """Every broken rule, one line each (empty: the layers hold)."""
    out = []
    graph = {}
    stdlib = set(sys.stdlib_module_names)
    for name, (source, is_pkg) in sorted(modules.items()):
        imports, raw, private = scan(name, source, is_pkg, modules)
        for line, target in imports:
            if within(name, "gebt.kernels"):
                top = target.split(".")[0]
                if not (within(target, "gebt.kernels") or top in KERNELS_MAY_USE or top in stdlib):
                    out.append(f"rule 1: {name}:{line} gebt.kernels imports {target}")
            if within(name, "gebt.analysis") and any(within(target, s) for s in SIMULATOR):
                out.append(f"rule 2: {name}:{line} gebt.analysis imports the simulator: {target}")
            if within(target, "gebt") and node_of(target) != node_of(name):
                graph.setdefault(node_of(name), set()).add(node_of(target))
        out += [f"rule 4: {name}:{line} uses a private name of another module: {text}" for line, text in private]
        out += [f"rule 5: {name}:{line} imports the bare name {r} (installed: gebt.{r})"
                for line, r in raw if r.split(".")[0] in BARE]
    cycle = graph_cycle(graph)
    if cycle:
        out.append("rule 3: import cycle between subpackages: " + " -> ".join(cycle))
    for path, source in sorted((tests or {}).items()):
        _, raw, _ = scan("tests", source, False, modules)
        out += [f"rule 5: {path}:{line} imports the bare name {r} (installed: gebt.{r})"
                for line, r in raw if r.split(".")[0] in BARE]
    return out


def test_the_layers_hold():
    modules = project_modules()
    # Not vacuous: the three folders were all found, under their installed names.
    assert {"gebt.cli", "gebt.sim.world", "gebt.kernels.bytecode", "gebt.analysis.stats"} <= set(modules)
    assert len(modules) > 60
    assert violations(modules, suite_sources()) == []


def test_the_subpackage_graph_is_the_documented_one():
    """The subpackage graph has edges where docs/ARCHITECTURE.md says data flows."""
    modules = project_modules()
    graph = {}
    for name, (source, is_pkg) in modules.items():
        for _, target in scan(name, source, is_pkg, modules)[0]:
            if within(target, "gebt") and node_of(target) != node_of(name):
                graph.setdefault(node_of(name), set()).add(node_of(target))
    assert graph.get("gebt.kernels", set()) == set()
    assert "gebt.kernels" in graph["gebt.sim"] and "gebt.sim" in graph["gebt.evolution"]
    assert "gebt.evolution" in graph["gebt.experiments"] and "gebt.analysis" in graph["gebt.experiments"]
    assert not graph["gebt.analysis"] & set(SIMULATOR)


PLANTED = [
    # (module, its source, is_package, the rule that must fire)
    ("gebt.analysis.planted", "import gebt.sim\n", False, "rule 2"),
    ("gebt.analysis.planted", "def f():\n    from ..sim import replay\n", False, "rule 2"),
    ("gebt.analysis.planted", "from gebt.kernels.frames import AGENT_IDLE\n", False, "rule 2"),
    ("gebt.kernels.planted", "from gebt.errors import GebtError\n", False, "rule 1"),
    ("gebt.kernels.planted", "import scipy.stats\n", False, "rule 1"),
    ("gebt.kernels.planted", "from .. import config\n", False, "rule 1"),
    ("gebt.bt.planted", "def f():\n    from gebt.evolution import geese\n", False, "rule 3"),
    ("gebt.sim.planted", "from gebt.ge.mapper import _hidden\n", False, "rule 4"),
    ("gebt.sim.planted", "from ..ge.mapper import _hidden\n", False, "rule 4"),
    ("gebt.sim.planted", "from gebt.ge import mapper\nx = mapper._hidden\n", False, "rule 4"),
    ("gebt.sim.planted", "import gebt.ge.mapper\nx = gebt.ge.mapper._hidden\n", False, "rule 4"),
    ("gebt.sim.planted", "import gebt.ge.mapper as m\nx = m._hidden\n", False, "rule 4"),
    ("gebt.sim.planted", "from gebt.sim.world import World\nx = World._hidden\n", False, "rule 4"),
    ("gebt.cli.planted", "import kernels.rng\n", False, "rule 5"),
    ("gebt.cli.planted", "from analysis import stats\n", False, "rule 5"),
]


@pytest.mark.parametrize("name, source, is_pkg, rule", PLANTED)
def test_planted_violations_are_caught(name, source, is_pkg, rule):
    modules = project_modules()
    modules[name] = (source, is_pkg)
    found = violations(modules)
    assert any(v.startswith(rule) for v in found), found


def test_a_bare_import_in_the_tests_is_caught():
    found = violations(project_modules(), {"tests/test_planted.py": "def f():\n    from kernels import rng\n"})
    assert found == ["rule 5: tests/test_planted.py:2 imports the bare name kernels (installed: gebt.kernels)"]


def test_uses_within_a_module_and_dunders_are_allowed():
    modules = project_modules()
    modules["gebt.sim.planted"] = ("import gebt\n_x = 1\ny = _x + len(gebt.__version__)\n", False)
    assert violations(modules) == []

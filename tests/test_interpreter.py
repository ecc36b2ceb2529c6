"""The tick kernel on hand-worked trees, the scripted leaf providers, and determinism."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from gebt.bt.compiler import compile_many, compile_tree
from gebt.bt.store import ProgramStore
from gebt.bt.tree import Action, Condition, Selector, Sequence, Tree, random_forest
from gebt.kernels import bytecode as bc

S, F, R = bc.SUCCESS, bc.FAILURE, bc.RUNNING


def c(name="IsCarrying", obj="Food", inv=False):
    return Condition(name, obj, inv)


def act(name="Explore", obj=None):
    return Action(name, obj)


def run_script(trees, table, ticks):
    """Tick each tree (agent i = trees[i]) with statuses table[i][leaf][tick]; per tick the
    lists of (status, leaves ticked, nodes visited, running leaf) of every agent."""
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import ScriptedLeaves

    table = np.asarray(table, np.int32)
    store = ProgramStore(len(trees))
    store.set_programs(np.arange(len(trees)), trees)
    leaves = ScriptedLeaves(table, record=True)
    interp = Interpreter(store.programs, leaves)
    out = []
    for t in range(ticks):
        before = store.programs.visited.to_numpy()
        interp.tick(t)
        p = store.programs
        out.append(list(zip(p.status.to_numpy().tolist(), leaves.traces(t),
                            (p.visited.to_numpy() - before).tolist(), p.running_leaf.to_numpy().tolist())))
    return out


def test_hand_worked_selector_of_sequence(ti_cpu):
    # Selector[ Sequence[NOT IsCarrying Food, CompositeSingleCarry Food], Explore ]
    tree = Tree(Selector(Sequence(c(inv=True), act("CompositeSingleCarry", "Food")), act()))
    # leaf 0 raw statuses S, F, R; leaf 1 S; leaf 2 F, S, S
    table = [[[S, F, R], [S, S, S], [F, S, S]]]
    (t0,), (t1,), (t2,) = run_script([tree], table, 3)
    # tick 0: leaf0 S -> inverted F -> Sequence fails -> Explore F -> root F (4 nodes)
    assert t0 == (F, [0, 2], 4, bc.NO_LEAF)
    # tick 1: leaf0 F -> inverted S -> leaf1 S -> Sequence S -> root S
    assert t1 == (S, [0, 1], 4, bc.NO_LEAF)
    # tick 2: leaf0 RUNNING (inverter passes it) -> root RUNNING; node 2 is leaf 0
    assert t2 == (R, [0], 3, 2)


def test_sequence_resumes_running_child(ti_cpu):
    tree = Tree(Sequence(c(), c("IsDropable", "Hub"), act()))
    table = [[[S, S, S], [R, S, S], [S, F, S]]]
    ticks = run_script([tree], table, 3)
    assert ticks[0][0] == (R, [0, 1], 3, 2)
    # tick 1 resumes at leaf 1 (leaf 0 is not ticked again): only the root and leaf 1, 2
    assert ticks[1][0] == (F, [1, 2], 3, bc.NO_LEAF)
    # tick 2 starts over
    assert ticks[2][0] == (S, [0, 1, 2], 4, bc.NO_LEAF)


def test_selector_restarts_and_nested_sequence_resumes(ti_cpu):
    # Selector[ Sequence[A, B], C ]: the Selector restarts at child 0, whose Sequence resumes.
    tree = Tree(Selector(Sequence(c(), c("IsDropable", "Hub")), act()))
    table = [[[S, F], [R, S], [F, F]]]
    ticks = run_script([tree], table, 2)
    assert ticks[0][0] == (R, [0, 1], 4, 3)
    assert ticks[1][0] == (S, [1], 3, bc.NO_LEAF)


def test_higher_priority_child_interrupts_running_branch(ti_cpu):
    # Selector[ A, Sequence[B, C] ]: C runs, then A interrupts (RUNNING, later SUCCESS) and
    # fails again: the Sequence starts afresh at B each time, as py_trees invalidates a
    # lower-priority branch when a higher-priority child runs or succeeds.
    tree = Tree(Selector(c(), Sequence(c("IsDropable", "Hub"), act())))
    table = [[[F, R, F, F, S, F], [S] * 6, [R, S, S, R, S, S]]]
    ticks = [t[0] for t in run_script([tree], table, 6)]
    assert ticks[0] == (R, [0, 1, 2], 5, 4)
    assert ticks[1] == (R, [0], 2, 1)                 # interrupt by a RUNNING child
    assert ticks[2] == (S, [0, 1, 2], 5, bc.NO_LEAF)  # fresh Sequence: B ticks again
    assert ticks[3] == (R, [0, 1, 2], 5, 4)
    assert ticks[4] == (S, [0], 2, bc.NO_LEAF)        # interrupt by a SUCCESS
    assert ticks[5] == (S, [0, 1, 2], 5, bc.NO_LEAF)


def test_lone_leaf_tree_and_inverted_root(ti_cpu):
    trees = [Tree(c()), Tree(c(inv=True)), Tree(act())]
    table = [[[S, F, R]]] * 3
    ticks = run_script(trees, table, 3)
    assert [t[0] for t in ticks[0]] == [S, F, S]
    assert [t[0] for t in ticks[1]] == [F, S, F]
    assert [t[0] for t in ticks[2]] == [R, R, R]
    assert [t[3] for t in ticks[2]] == [0, 0, 0]


def test_leaf_arguments_reach_the_provider(ti_cpu):
    """The leaf gets the agent, the behaviour and object ids, the ordinal and the step."""
    import taichi as ti

    from gebt.kernels.interpreter import Interpreter

    @ti.data_oriented
    class Recorder:
        def __init__(self, n):
            self.log = ti.field(ti.i32, shape=(n, 8, 5))
            self.count = ti.field(ti.i32, shape=n)

        @ti.func
        def leaf(self, agent, behaviour, obj, ordinal, step):
            k = self.count[agent]
            self.log[agent, k, 0] = agent
            self.log[agent, k, 1] = behaviour
            self.log[agent, k, 2] = obj
            self.log[agent, k, 3] = ordinal
            self.log[agent, k, 4] = step
            self.count[agent] = k + 1
            return bc.SUCCESS

    tree = Tree(Sequence(c("IsVisitedBefore", "Sites"), Selector(act("MoveTowards", "Hub"), act())))
    store = ProgramStore(3)
    store.set_programs([1], [tree])
    rec = Recorder(3)
    Interpreter(store.programs, rec).tick(42)
    assert rec.count.to_numpy().tolist() == [0, 2, 0]
    log = rec.log.to_numpy()[1, :2].tolist()
    assert log == [[1, bc.B_IS_VISITED_BEFORE, bc.OBJ_SITES, 0, 42], [1, bc.B_MOVE_TOWARDS, bc.OBJ_HUB, 1, 42]]


def test_n_active_and_agents_without_programs(ti_cpu):
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves

    tree = Tree(Selector(c(), act()))
    store = ProgramStore(6)
    store.set_programs([0, 1, 3, 4, 5], [tree] * 5)  # agent 2 has no program
    interp = Interpreter(store.programs, HashLeaves(seed=3))
    interp.tick(0, n_active=4)
    p = store.programs
    status = p.status.to_numpy()
    assert set(status[[0, 1, 3]]) <= {S, F}
    assert status[2] == bc.INVALID and p.visited.to_numpy()[2] == 0
    assert (status[4:] == bc.INVALID).all() and (p.visited.to_numpy()[4:] == 0).all()
    with pytest.raises(ValueError):
        interp.tick(1, n_active=7)


def test_a_buffer_without_counts_ticks_the_same(ti_cpu):
    # keep_visits / keep_selectors = False (what worlds and evolutions build): the statuses and
    # running leaves equal those of a full buffer, the stubs stay untouched, and an Interpreter
    # that would count Selectors into a stub is refused.
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves

    trees = random_forest(np.random.default_rng(11), 40, max_depth=4)
    full, lean = ProgramStore(40), ProgramStore(40, keep_visits=False, keep_selectors=False)
    for store in (full, lean):
        store.set_programs(np.arange(40), trees)
    ticks = [Interpreter(store.programs, HashLeaves(seed=12, p_success=0.4, p_running=0.3)) for store in (full, lean)]
    for t in range(6):
        for interp in ticks:
            interp.tick(t)
        for name in ("status", "running_leaf"):
            assert np.array_equal(getattr(full.programs, name).to_numpy(), getattr(lean.programs, name).to_numpy())
    assert full.programs.visited.to_numpy().sum() > 0
    assert lean.programs.visited.shape == (1,) and lean.programs.visited.to_numpy()[0] == 0
    assert lean.programs.nbytes() == full.programs.nbytes() - 2 * 4 * 40 + 2 * 4
    with pytest.raises(ValueError, match="keep_selectors"):
        Interpreter(lean.programs, HashLeaves(seed=1), count_selectors=True)


def test_serial_and_parallel_kernels_agree(ti_cpu):
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves

    forest = random_forest(np.random.default_rng(5), 3000)
    results = []
    for serial_below in (0, 10**9):
        store = ProgramStore(3000)
        store.set_programs(np.arange(3000), forest)
        interp = Interpreter(store.programs, HashLeaves(seed=9, p_success=0.4, p_running=0.2),
                             serial_below=serial_below)
        for t in range(4):
            interp.tick(t)
        p = store.programs
        results.append((p.status.to_numpy(), p.visited.to_numpy(), p.running_leaf.to_numpy()))
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)
    assert set(np.unique(results[0][0])) == {S, F, R}


def test_hash_leaves_match_the_host_mirror(ti_cpu):
    """HashLeaves on the device and gebt.cli.benchmarks.bt.hash_status on the host agree (both
    modes, ordinals below and above 32)."""
    from gebt.cli.benchmarks.bt import hash4, hash_status
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves, thresholds

    ordinals = np.array([0, 1, 5, 31, 32, 33, 63, 64, 200, 1000])
    n = len(ordinals) * 7
    agent_ordinal = np.tile(ordinals, 7)
    # one-leaf programs whose leaf has a chosen ordinal
    words = np.empty(2 * n, np.int32)
    words[0::2] = bc.pack_node(bc.KIND_CONDITION, 0, bc.B_IS_CARRYING, bc.OBJ_FOOD, agent_ordinal)
    words[1::2] = bc.pack_links(bc.TARGET_SUCCESS, bc.TARGET_FAILURE)
    programs = (words, 2 * np.arange(n), np.ones(n, np.int64))
    for kwargs in (dict(), dict(p_success=0.3, p_running=0.25)):
        store = ProgramStore(n)
        store.set_programs(np.arange(n), programs)
        seed = 77
        interp = Interpreter(store.programs, HashLeaves(seed=seed, **kwargs))
        for step in (0, 1, 12345):
            interp.tick(step)
            got = store.programs.status.to_numpy()
            if kwargs:
                t_s, t_r = thresholds(**kwargs)
                h = np.array([hash4(seed, a, int(k), step) for a, k in enumerate(agent_ordinal)])
                want = np.where(h < t_s, S, np.where(h < t_r, R, F))
            else:
                want = np.array([hash_status(seed, a, int(k), step) for a, k in enumerate(agent_ordinal)])
            np.testing.assert_array_equal(got, want)
        if kwargs:
            assert set(got) == {S, F, R}
        else:
            assert 0.25 < got.mean() < 0.75


# The same run in a subprocess (one thread, bounds-checked debug mode) and in this process.
RUN = textwrap.dedent(
    """
    import numpy as np
    from gebt.bt.store import ProgramStore
    from gebt.bt.tree import random_forest
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves
    forest = random_forest(np.random.default_rng(11), 400, node_range=(1, 40))
    store = ProgramStore(400, capacity_words=2048)   # forces growth and compaction
    store.set_programs(np.arange(400), forest)
    store.set_programs(np.arange(0, 400, 3), random_forest(np.random.default_rng(12), 134))
    interp = Interpreter(store.programs, HashLeaves(seed=5, p_success=0.45, p_running=0.2), serial_below=0)
    for t in range(6):
        interp.tick(t)
    p = store.programs
    result = [p.status.to_numpy().tolist(), p.visited.to_numpy().tolist(),
              p.running_leaf.to_numpy().tolist(), store.stats]
    """
)
SUBPROCESS = (
    "import json, sys\nimport taichi as ti\n"
    "ti.init(arch=ti.cpu, cpu_max_num_threads=1, debug=True, default_ip=ti.i32, log_level=ti.ERROR)\n"
    + RUN + "json.dump(result, sys.stdout)\n"
)


def test_one_thread_debug_mode_matches_two_threads(ti_cpu):
    """Bounds-checked (debug) run on one thread equals this process's two-thread run."""
    env = dict(os.environ, TI_SKIP_VERSION_CHECK="ON")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    proc = subprocess.run([sys.executable, "-c", SUBPROCESS], capture_output=True, text=True,
                          cwd=root, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    theirs = json.loads(proc.stdout.strip().splitlines()[-1])
    assert theirs[3]["growths"] >= 1 and theirs[3]["compactions"] >= 1
    scope = {}
    exec(RUN, scope)
    assert scope["result"] == theirs
    assert set(theirs[0]) == {S, F, R}


def test_compiled_tree_and_interpreter_share_the_format():
    """compile_tree output decodes with the interpreter's constants (no Taichi needed)."""
    code = compile_tree(Tree(Sequence(c(), act())))
    kind, inv, beh, obj, ordl = bc.unpack_node(code[0::2])
    assert kind.tolist() == [bc.KIND_SEQUENCE, bc.KIND_CONDITION, bc.KIND_ACTION]
    assert compile_many([Tree(c())])[0].dtype == np.int32


def test_bench_bt_smoke(ti_cpu, capsys):
    """`gebt bench bt --json` runs (tiny sizes) and prints one clean JSON list with the
    documented keys; its py_trees cross-check passed, or it would have failed."""
    from gebt.cli import main

    rc = main(["bench", "bt", "--agents", "300", "700", "--runs", "1", "--ticks", "1",
               "--py-trees-sample", "25", "--py-trees-ticks", "2", "--json"])
    out = capsys.readouterr().out
    assert rc == 0
    rows = json.loads(out)
    assert [r["agents"] for r in rows] == [300, 700]
    for r in rows:
        assert r["agent_ticks_per_s"] > 0 and r["py_trees_ticks_per_s"] > 0
        assert r["distinct_programs"] == r["agents"] and 20 <= r["mean_tree_nodes"] <= 40
        # The memory-copy yardstick: a tick's time over one copy pass over the ticked state.
        assert r["memcopy_s"] > 0
        assert r["tick_over_memcopy"] == pytest.approx(r["agents"] / r["agent_ticks_per_s"] / r["memcopy_s"])
    assert rows[1]["state_bytes"] == pytest.approx(rows[0]["state_bytes"] * 700 / 300, rel=1e-3)


def test_distinct_programs_counts_duplicates():
    from gebt.cli.benchmarks.bt import distinct_programs

    a = compile_tree(Tree(Sequence(c(), act())))
    b = compile_tree(Tree(Selector(c(), act())))
    code = np.concatenate([a, b, a, a])
    offsets = np.array([0, 6, 12, 18])
    lengths = np.array([3, 3, 3, 3])
    assert distinct_programs(code, offsets, lengths) == 2
    assert distinct_programs(code, offsets, lengths, chunk=1) == 2

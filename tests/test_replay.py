"""gebt replay: recording frames from a world, drawing them, and the command line.

The recorded frames are compared with an independent read-back (``World.agents_numpy``,
``World.items_numpy``, ``World.scores``) of a second world stepped without recording; a
replay of a run folder is compared with the test phase's own computation (``simulate`` with
the sampled trees and the test seed); the drawing is checked pixel by pixel on a replay built
by hand.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest
from conftest import require_tool

from gebt.cli import main
from gebt.config import dump_yaml, load_config
from gebt.tasks import handcoded_tree

ROOT = pathlib.Path(__file__).resolve().parents[1]
FORAGING = ROOT / "configs" / "foraging.yaml"
# Small worlds whose step kernels the tests share (Taichi's offline cache): 30 agents, test
# worlds of 1 arena (replays, the overhead's plain world) or 2 (simulate, the frames test);
# tests/test_report.py makes its run folder with the same settings.
SMALL = ["agents.count=30", "test.steps=150", "test.runs=2"]
EXPLORE = {"type": "action", "behavior": "Explore", "object": None, "invert": False}
ENV = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON", "PYTHONPATH": str(ROOT)}


def _hex(h):
    h = h.lstrip("#")
    return np.array([int(h[i:i + 2], 16) for i in (0, 2, 4)])


# ---- recording -------------------------------------------------------------------------------


def test_frames_match_an_unrecorded_world(ti_cpu):
    from gebt.kernels import frames as fr
    from gebt.sim.replay import Recorder, replay_world
    from gebt.sim.simulate import world_for_runs

    cfg = load_config(FORAGING, SMALL)
    tree = handcoded_tree("foraging")
    recorded, buffer = replay_world(cfg, [0, 1])
    recorded.set_trees([tree])
    rec = Recorder(recorded, arena=1, every=1, buffer=buffer)
    cap = rec.capacity
    assert cap == 256
    steps = cap + 40  # every step a frame: the buffer fills and wraps
    replay = rec.record(steps)
    assert replay.steps.tolist() == list(range(steps + 1))
    # One copy for the first frame, then one per `cap` frames.
    assert rec.copies == 1 + 2

    plain = world_for_runs(cfg, [0, 1])  # no recording in its step
    plain.set_trees([tree])
    A, I = plain.dims.agents_per_arena, plain.dims.items_per_arena
    a1, i1 = slice(A, 2 * A), slice(I, 2 * I)
    carried_any = False
    check = sorted(set(range(0, steps + 1, 9)) | {cap - 1, cap, cap + 1, steps})  # around the wrap too
    for k in check:
        step = replay.steps[k]
        plain.step(int(step) - plain.step_index)
        ag, it = plain.agents_numpy(), plain.items_numpy()  # items_numpy syncs carried items
        np.testing.assert_array_equal(replay.agent_xy[k, :, 0], ag["x"][a1])
        np.testing.assert_array_equal(replay.agent_xy[k, :, 1], ag["y"][a1])
        np.testing.assert_array_equal(replay.item_xy[k, :, 0], it["x"][i1])
        np.testing.assert_array_equal(replay.item_xy[k, :, 1], it["y"][i1])
        assert replay.score[k] == plain.scores()[1]  # exactly: the same fixed-point sum and formula
        carrier = it["carrier"][i1]
        np.testing.assert_array_equal((replay.item_code[k] & fr.ITEM_CARRIED) != 0, carrier >= 0)
        food_carrier = ag["ncarry"][a1] > 0
        np.testing.assert_array_equal(replay.agent_code[k] == fr.AGENT_FOOD, food_carrier)
        assert np.all(replay.agent_code[k][~food_carrier] == fr.AGENT_IDLE)
        carried_any |= bool(food_carrier.any())
        # The in-goal bits add up to the score.
        in_goal = (replay.item_code[k] & fr.ITEM_IN_GOAL) != 0
        w = it["weight"][i1].astype(np.float64)
        assert abs(100.0 * w[in_goal].sum() / w.sum() - replay.score[k]) < 1e-6
    assert carried_any and replay.score[-1] > 0  # the run did something worth checking
    # Recording left the run alone: the recorded world ends where the plain one does.
    np.testing.assert_array_equal(recorded.agents_numpy()["x"], plain.agents_numpy()["x"])
    assert recorded.step_index == plain.step_index == steps


def test_overhead_measurement_runs(ti_cpu):
    from gebt.sim.replay import measure_overhead

    cfg = load_config(FORAGING, SMALL)
    (row,) = measure_overhead(cfg, handcoded_tree("foraging"), every=[10], steps=200, repeats=1)
    assert row["every"] == 10 and row["frames"] == 21 and row["copies"] == 1 + 1
    assert row["agents"] == 30
    assert row["plain_us_per_step"] > 0 and row["recorded_us_per_step"] > 0


# ---- drawing ---------------------------------------------------------------------------------


def test_frame_codes_are_named_for_the_drawing():
    """The drawing (gebt.analysis.replay) reads the codes' meaning from the replay, by name."""
    from gebt.kernels import frames as fr
    from gebt.sim.replay import Replay

    codes = (fr.AGENT_IDLE, fr.AGENT_FOOD, fr.AGENT_DEBRIS, fr.AGENT_ATTACHED)
    assert [fr.AGENT_STATES[c] for c in codes] == ["idle", "food", "debris", "attached"]
    assert len(fr.AGENT_STATES) == len(codes)
    assert fr.ITEM_BITS == {"carried": fr.ITEM_CARRIED, "in_goal": fr.ITEM_IN_GOAL, "held": fr.ITEM_HELD}
    r = Replay(steps=np.zeros(1))
    assert r.agent_states == fr.AGENT_STATES and r.item_bits == fr.ITEM_BITS
    assert Replay(steps=np.zeros(1), agent_states=("idle",)).agent_states == ("idle",)



def _hand_replay(n_frames=4):
    """Two agents and three items in a 100 x 100 world with a hub, a site and an obstacle."""
    from gebt.kernels import frames as fr
    from gebt.sim.replay import Replay

    F = n_frames
    agent_xy = np.zeros((F, 2, 2), np.float32)
    agent_xy[:, 0] = (-30, 30)  # idle
    agent_xy[:, 1] = (30, 30)   # carries food
    agent_xy[:, 1, 0] += np.arange(F)  # it moves right
    item_xy = np.array([[[-30, -30], [30, 30], [5, 5]]] * F, np.float32)
    item_code = np.array([[0, fr.ITEM_CARRIED, fr.ITEM_IN_GOAL]] * F, np.int8)
    return Replay(steps=np.arange(F) * 10, agent_xy=agent_xy,
                  agent_code=np.array([[fr.AGENT_IDLE, fr.AGENT_FOOD]] * F, np.int8), item_xy=item_xy,
                  item_code=item_code, score=np.linspace(0, 33.3, F), item_food=np.array([True, True, False]),
                  item_weight=np.array([5, 5, 2], np.float32), agent_tree=np.array([0, 1]), n_trees=2,
                  statics=[("hub", 0.0, 0.0, 10.0), ("site", 30.0, -30.0, 10.0), ("obstacle", -35.0, 35.0, 8.0)],
                  bounds=(-50.0, 50.0, -50.0, 50.0), boundary=40.0, agent_radius=3.0, capacity=10.0,
                  title="hand-made")


def _pixel(painter, rgb, x, y):
    px, py = painter.ax.transData.transform((x, y))
    return rgb[int(round(painter.px - py)), int(round(px))].astype(int)


def test_frames_show_layout_agents_items_and_score():
    from gebt.analysis.replay import (
        AGENT_COLOURS,
        BOUNDARY_COLOUR,
        HUB_COLOURS,
        ITEM_COLOURS,
        OBSTACLE_COLOURS,
        SITE_COLOURS,
        Painter,
    )

    r = _hand_replay()
    p = Painter(r, colour="carry")
    rgb = p.frame(2)
    assert rgb.shape == (640, 640, 3) and rgb.dtype == np.uint8
    close = lambda got, want: np.abs(got - _hex(want)).max() <= 12  # noqa: E731
    assert close(_pixel(p, rgb, -30, 30), AGENT_COLOURS["idle"])
    assert close(_pixel(p, rgb, 32, 30), AGENT_COLOURS["food"])  # frame 2: moved 2 units right
    assert close(_pixel(p, rgb, -30, -30), ITEM_COLOURS["food"])  # an item lying about
    assert close(_pixel(p, rgb, 5, 5), ITEM_COLOURS["debris_goal"])  # in its goal
    assert close(_pixel(p, rgb, -5, -5), HUB_COLOURS[0])
    assert close(_pixel(p, rgb, 30, -34), SITE_COLOURS[0])
    assert close(_pixel(p, rgb, -35, 35), OBSTACLE_COLOURS[0])
    # The carried item is not drawn by itself: the carrier's colour shows it.
    assert not close(_pixel(p, rgb, 30, 30), ITEM_COLOURS["food"])
    # The drop boundary, a dashed circle of radius 40 around the hub: drawn along about half of
    # the circle (dashes), and not at all in a world without debris (boundary None).
    def boundary_share(painter, pixels):
        want = _hex(BOUNDARY_COLOUR)
        hits = []
        for a in np.linspace(0, 2 * np.pi, 360, endpoint=False):
            px, py = painter.ax.transData.transform((40 * np.cos(a), 40 * np.sin(a)))
            r0, c0 = int(round(painter.px - py)), int(round(px))
            patch = pixels[r0 - 1:r0 + 2, c0 - 1:c0 + 2].reshape(-1, 3).astype(int)
            hits.append(np.abs(patch - want).max(axis=1).min() <= 40)
        return np.mean(hits)

    assert 0.35 < boundary_share(p, rgb) < 0.95
    r.boundary = None
    p0 = Painter(r, colour="carry")
    assert boundary_share(p0, p0.frame(2)) < 0.05
    r.boundary = 40.0
    assert "step     20 / 30" in p.text.get_text() and "score  22.2 %" in p.text.get_text()
    # By tree: agent 0 runs tree 0, agent 1 tree 1 (tab10 colours), carriers get a dark rim.
    from matplotlib import colormaps

    p2 = Painter(r, colour="tree", trails=2)
    rgb2 = p2.frame(3)
    tab = colormaps["tab10"]
    for agent, (x, y) in enumerate([(-30, 30), (33, 30)]):
        want = np.round(np.array(tab(agent)[:3]) * 255)
        assert np.abs(_pixel(p2, rgb2, x, y) - want).max() <= 12
    assert len(p2.trail.get_segments()) == 2  # one trail per agent


def test_gif_and_mp4(tmp_path):
    from PIL import Image

    from gebt.analysis.replay import render, video_available

    r = _hand_replay(5)
    gif = tmp_path / "r.gif"
    assert render(r, gif, fps=10) == 5
    im = Image.open(gif)
    assert im.format == "GIF" and im.n_frames == 5 and im.size == (640, 640)
    assert im.info["duration"] == 100 and im.info.get("loop") == 0
    frames = []
    for k in range(5):
        im.seek(k)
        frames.append(np.asarray(im.convert("RGB")).astype(int))
    assert all(np.abs(frames[k + 1] - frames[k]).sum() > 0 for k in range(4))  # every frame differs (text, agent)
    assert not list(tmp_path.glob("*.part*"))
    require_tool(video_available(), "imageio-ffmpeg is not installed (the optional 'video' extra): MP4 not checked")
    import imageio_ffmpeg

    mp4 = tmp_path / "r.mp4"
    assert render(r, mp4, fps=10) == 5
    reader = imageio_ffmpeg.read_frames(str(mp4))
    meta = reader.__next__()
    assert tuple(meta["size"]) == (640, 640)
    assert sum(1 for _ in reader) == 5


# ---- the command line ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fake_run(tmp_path_factory):
    """A run folder as gebt run writes it, with chosen trees: arena 0 sampled the hand-coded
    tree and an Explore-only tree (dealt out in turn), arena 1 only the Explore tree."""
    d = tmp_path_factory.mktemp("replay") / "run"
    (d / "sampled").mkdir(parents=True)
    cfg = load_config(FORAGING, SMALL)
    (d / "config.yaml").write_text(dump_yaml(cfg))
    for arena, trees in ((0, [handcoded_tree("foraging"), EXPLORE]), (1, [EXPLORE])):
        for rank, tree in enumerate(trees):
            (d / "sampled" / f"arena{arena:03d}_rank{rank:03d}.json").write_text(
                json.dumps({"tree": tree, "fitness": 1.0, "genome": [1], "arena": arena, "rank": rank}))
    return d


def _final_score(out):
    line = next(ln for ln in out.splitlines() if "final score" in ln)
    return float(line.split("final score")[1].split("%")[0])


def test_replay_of_a_run_folder_is_its_test_run(ti_cpu, fake_run, tmp_path, capsys):
    from PIL import Image

    from gebt.experiments.protocol import seed_for_tests
    from gebt.sim.simulate import simulate

    cfg = load_config(fake_run / "config.yaml")
    expected = simulate(cfg, None, trees=[handcoded_tree("foraging"), EXPLORE], seed=seed_for_tests(cfg))
    hand = simulate(cfg, handcoded_tree("foraging"), seed=seed_for_tests(cfg))
    out = tmp_path / "a0.gif"
    assert main(["replay", str(fake_run), "--run", "1", "--every", "50", "--colour", "tree", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "2 sampled trees of arena 0, test run 1" in text
    assert _final_score(text) == pytest.approx(expected["runs"][1]["final_score"], abs=0.005)
    assert Image.open(out).n_frames == 4  # steps 0, 50, 100, 150 (test.steps)
    # The mixed team is not the hand-coded one: the deal matters.
    assert expected["runs"][1]["final_score"] != hand["runs"][1]["final_score"]
    # Arena 1's Explore-only team collects nothing; without -o the GIF goes into the run folder.
    assert not (fake_run / "replay.gif").exists()
    assert main(["replay", str(fake_run), "--arena", "1", "--steps", "30", "--every", "10"]) == 0
    text = capsys.readouterr().out
    assert "1 sampled tree of arena 1" in text and _final_score(text) == 0.0
    assert Image.open(fake_run / "replay.gif").n_frames == 4
    (fake_run / "replay.gif").unlink()


def test_replay_of_a_config(ti_cpu, tmp_path, capsys):
    from gebt.sim.simulate import simulate

    cfg = load_config(FORAGING, SMALL)
    expected = simulate(cfg, handcoded_tree("foraging"))  # what gebt simulate CONFIG --bt handcoded runs
    out = tmp_path / "c.gif"
    argv = ["replay", str(FORAGING), "--bt", "handcoded", "--run", "1", "--every", "75", "-o", str(out)]
    assert main(argv + [f"--set={s}" for s in SMALL]) == 0
    assert _final_score(capsys.readouterr().out) == pytest.approx(expected["runs"][1]["final_score"], abs=0.005)
    assert expected["runs"][1]["final_score"] > 0


def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "gebt", "replay", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, env=env or ENV, timeout=300)


def test_replay_errors(fake_run, tmp_path, monkeypatch, capsys):
    def err(argv):
        code = main(["replay", *map(str, argv)])
        e = capsys.readouterr().err
        assert code == 2 and e.count("\n") == 1, e
        return e

    assert "-o must end in .gif or .mp4" in err([fake_run, "-o", tmp_path / "x.png"])
    assert "give the tree" in err([FORAGING, "-o", tmp_path / "x.gif"])
    assert "no trees sampled from arena 5 (it has arenas 0, 1)" in err([fake_run, "--arena", "5", "-o", tmp_path / "x.gif"])
    assert "no such run folder or config" in err([tmp_path / "nothing", "-o", tmp_path / "x.gif"])
    assert "--every must be at least 1" in err([fake_run, "--every", "0", "-o", tmp_path / "x.gif"])
    import gebt.analysis.replay as rp

    monkeypatch.setattr(rp, "video_available", lambda: False)
    assert "pip install 'gebt[video]'" in err([fake_run, "-o", tmp_path / "x.mp4"])


def test_live_without_a_display_says_so(fake_run, tmp_path):
    env = {k: v for k, v in ENV.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = _cli(fake_run, "--live", "--steps", "10", env=env)
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if not ln.startswith("[Taichi]")]
    assert len(lines) == 1 and "no display" in lines[0] and "--live" in lines[0], r.stderr
    assert r.stdout == ""


LIVE = """
import sys
from gebt.analysis.replay import live
from gebt.sim.replay import Recorder
from gebt.config import load_config
from gebt.tasks import handcoded_tree
from gebt.sim.runtime import init_taichi
from gebt.sim.world import World
init_taichi("cpu", 2)
cfg = load_config(sys.argv[1], sys.argv[3:])
w = World(cfg, runs=[0], phase="test")
w.set_trees([handcoded_tree("foraging")])
print("shown", live(Recorder(w, every=50), 150, snapshot=sys.argv[2]))
"""


def test_live_window_under_xvfb(tmp_path):
    xvfb = shutil.which("xvfb-run")
    require_tool(xvfb is not None, "xvfb-run is not installed (Debian: xvfb): the live window is not checked")
    from PIL import Image

    from gebt.analysis.replay import AGENT_COLOURS

    snap = tmp_path / "live.png"
    r = subprocess.run([xvfb, "-a", sys.executable, "-c", LIVE, str(FORAGING), str(snap), *SMALL], capture_output=True,
                       text=True, cwd=ROOT, env=ENV, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "shown 4" in r.stdout  # steps 0, 50, 100, 150
    rgb = np.asarray(Image.open(snap).convert("RGB")).reshape(-1, 3).astype(int)
    assert len(rgb) == 640 * 640
    agent = np.abs(rgb - _hex(AGENT_COLOURS["idle"])).max(axis=1) <= 8
    assert agent.sum() > 30  # agents drawn in the window


# ---- an evolving swarm (gebt replay --evolution) ---------------------------------------------

# A small evolution with genetic steps from the start (exchange within 1 cell) and food strewn
# over a small tile, so that arenas' scores differ from each other and change as agents move it.
EVOLVING = ["arenas=3", "seed=5", "record_every=50", "evolution.steps=300", "world.size=[40, 40]",
            "world.sites=[{position: [10, -10], radius: 5}]", "world.exchange_range=1",
            "world.items=[{type: food, count: null, weight: 5, placement: uniform}]", "test.steps=150", "test.runs=2"]


@pytest.fixture(scope="module")
def plain_evolution():
    """The EVOLVING evolution without recording: its history, genomes and last positions."""
    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution
    from gebt.sim.runtime import init_taichi

    cfg = config_from_dict({"task": "foraging"}, EVOLVING)
    init_taichi(cfg.arch, cfg.threads)
    evo = Evolution(cfg)
    evo.run(300)
    xy = evo.world.agents_numpy()
    return {"cfg": cfg, "history": evo.history, "genetic_steps": evo.genetic_steps, "A": evo.agents_per_arena,
            "genomes": [evo.pool.genome(int(i)) for i in evo.genomes()], "xy": np.stack([xy["x"], xy["y"]], axis=1)}


def test_recording_an_evolution_leaves_it_the_same(ti_cpu, plain_evolution):
    from gebt.evolution.geese import Evolution
    from gebt.sim.replay import evolution_recorder

    plain = plain_evolution
    evo = Evolution(plain["cfg"])
    replay = evolution_recorder(evo, arena=1, every=50).record(300)
    assert plain["genetic_steps"] > 1000 and evo.genetic_steps == plain["genetic_steps"]
    assert evo.history == plain["history"]
    assert [evo.pool.genome(int(i)) for i in evo.genomes()] == plain["genomes"]
    # Each frame is arena 1 at that step: its score is the history's, at every row.
    assert replay.steps.tolist() == [h["step"] for h in plain["history"]] == list(range(0, 301, 50))
    scores = [h["arena_task_scores"][1] for h in plain["history"]]
    assert replay.score.tolist() == pytest.approx(scores, abs=1e-9)
    assert len(set(scores)) > 1 and scores != [h["arena_task_scores"][0] for h in plain["history"]]
    # Food strewn over the tile lies in the hub from the start: it scores, but nobody delivered it.
    first = plain["history"][0]
    assert first["task_score"] > 0 and first["delivered"] == 0 and first["arena_delivered"] == [0.0, 0.0, 0.0]
    delivered = [h["arena_delivered"] for h in plain["history"]]
    assert all(b >= a for r, s in zip(delivered, delivered[1:]) for a, b in zip(r, s))  # deliveries stay counted
    A = plain["A"]
    np.testing.assert_array_equal(replay.agent_xy[-1], plain["xy"][A:2 * A])


@pytest.fixture(scope="module")
def evolved_run(tmp_path_factory, plain_evolution):
    """A run folder of the EVOLVING config, with the summary.json a run of it writes (its
    arenas' scores at the end of evolution, from the plain evolution)."""
    scores = plain_evolution["history"][-1]["arena_task_scores"]
    d = tmp_path_factory.mktemp("evolved") / "run"
    d.mkdir()
    (d / "config.yaml").write_text(dump_yaml(plain_evolution["cfg"]))
    summary = {"evolution": {"task_score": float(np.mean(scores)),
                             "arenas": [{"arena": k, "task_score": s} for k, s in enumerate(scores)]}}
    (d / "summary.json").write_text(json.dumps(summary))
    return d, scores


def test_replay_of_an_evolving_swarm(ti_cpu, evolved_run, capsys):
    from PIL import Image

    run, scores = evolved_run
    best = int(np.argmax(scores))
    assert sorted(scores)[-1] > sorted(scores)[-2]  # a best arena, not picked by a tie
    assert main(["replay", str(run), "--evolution", "--arena", "best", "--every", "100"]) == 0
    out = capsys.readouterr().out
    assert f"the evolving swarm of arena {best}:" in out
    assert _final_score(out) == pytest.approx(scores[best], abs=0.005)
    assert f"has {scores[best]:.2f} % for arena {best} at the end of evolution: the same" in out
    assert Image.open(run / "evolution.gif").n_frames == 4  # steps 0, 100, 200, 300


def test_a_summary_of_another_evolution_is_said_to_differ():
    from gebt.cli.commands.replay import summary_check

    same, text = summary_check(12.004, 12.0, 4)
    assert same and text.endswith("for arena 4 at the end of evolution: the same")
    same, text = summary_check(12.006, 12.0, 4)
    assert not same and "this replay 12.01 %: not the same evolution" in text


def test_replay_evolution_errors(evolved_run, tmp_path, capsys):
    run, _ = evolved_run

    def err(argv):
        code = main(["replay", *map(str, argv)])
        e = capsys.readouterr().err
        assert code == 2 and e.count("\n") == 1, e
        return e

    gif = ["-o", tmp_path / "x.gif"]
    assert "drop --bt" in err([run, "--evolution", "--bt", "handcoded", *gif])
    assert "--run picks a test run" in err([run, "--evolution", "--run", "1", *gif])
    assert "every agent runs its own" in err([run, "--evolution", "--colour", "tree", *gif])
    assert "use it with --evolution" in err([run, "--arena", "best", *gif])
    assert "an arena index or 'best', not 'x'" in err([run, "--evolution", "--arena", "x", *gif])
    assert "arena 3 is not in this evolution (it has 3" in err([run, "--evolution", "--arena", "3", *gif])
    assert "needs a finished run folder" in err([FORAGING, "--evolution", "--arena", "best", *gif])

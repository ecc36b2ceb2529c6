import json
import pathlib

import pytest

from gebt.cli import main
from gebt.evolution.geese import HOST_PHASES

TINY = ["--set", "arenas=2", "--set", "evolution.agents=20", "--set", "preset=geese2019", "--set", "ge.stall_steps=5",
        "--set", "world.size=[60,60]"]
FORAGING = str(pathlib.Path(__file__).parents[1] / "configs" / "foraging.yaml")  # found from any working folder


@pytest.fixture
def cwd(tmp_path, monkeypatch):
    """An empty working folder: the commands write where they are asked and nowhere else."""
    d = tmp_path / "cwd"
    d.mkdir()
    monkeypatch.chdir(d)
    return d


def test_profile_reports_kernels_host_phases_and_overhead(tmp_path, cwd, capsys):
    png = tmp_path / "p.png"
    assert main(["profile", FORAGING, "--steps", "30", "--warmup", "5", "--repeats", "1",
                 "--plot", str(png), "--json", "-o", str(tmp_path / "profile"), *TINY]) == 0
    assert sorted(cwd.iterdir()) == []
    res = json.loads(capsys.readouterr().out)
    names = [k["name"] for k in res["kernels"]]
    assert "step" in names and all(k["seconds_per_step"] >= 0 for k in res["kernels"])
    assert set(HOST_PHASES) <= {h["name"] for h in res["host"]}
    assert sum(h["seconds_per_step"] for h in res["host"]) > 0  # genetic steps did happen
    # The overhead is the profiled median wall time over the plain one (not a timing test).
    assert res["overhead"] == pytest.approx(res["seconds_per_step"] / res["seconds_per_step_unprofiled"] - 1, rel=1e-9)
    # It is subtracted: the parts add up to the unprofiled step, and the profiler's own cost is
    # shared out over the kernels whose tasks it recorded.
    parts = (sum(k["seconds_per_step"] for k in res["kernels"]) + sum(h["seconds_per_step"] for h in res["host"])
             + res["device_other_seconds_per_step"])
    if res["device_other_seconds_per_step"] > 0:
        assert parts == pytest.approx(res["seconds_per_step_unprofiled"], rel=1e-9)
    else:
        assert parts >= res["seconds_per_step_unprofiled"]
    prof = res["profiler"]
    assert prof["seconds_per_step"] == pytest.approx(res["seconds_per_step"] - res["seconds_per_step_unprofiled"])
    assert sum(k["seconds_per_step"] for k in prof["kernels"]) == pytest.approx(max(0.0, prof["seconds_per_step"]))
    assert {k["name"] for k in prof["kernels"]} == set(names) and prof["records_per_step"] >= 1
    assert res["repeats"] == 1 and res["steps"] == 30 and res["agents"] == 40
    assert png.stat().st_size > 1000
    # -o DIR: the same result as a folder.
    out = tmp_path / "profile"
    assert sorted(p.name for p in out.iterdir()) == ["meta.json", "profile.csv", "profile.json", "profile.png"]
    assert json.loads((out / "profile.json").read_text()) == res
    kinds = [ln.split(",")[0] for ln in (out / "profile.csv").read_text().splitlines()[1:]]
    assert kinds.count("host") == len(res["host"]) and kinds.count("kernels") == len(res["kernels"])
    assert kinds.count("profiler") == len(res["kernels"]) and kinds.count("device") == 1
    assert json.loads((out / "meta.json").read_text())["steps"] == 30


def test_scale_points_in_both_modes(tmp_path, cwd, capsys):
    png = tmp_path / "s.png"  # --json prints the rows and writes only the --plot asked for
    assert main(["scale", FORAGING, "--agents", "200,800", "--plot", str(png), "--json", "--set", "world.size=[60,60]"]) == 0
    assert sorted(cwd.iterdir()) == [] and png.stat().st_size > 1000
    rows = json.loads(capsys.readouterr().out)
    assert [(r["phase"], r["agents"]) for r in rows] == [("evolve", 200), ("evolve", 800), ("test", 200), ("test", 800)]
    for r in rows:
        for key in ("steps_per_s", "agent_steps_per_s", "peak_bytes", "bytes_per_agent", "compile_s"):
            assert r[key] >= 0
        assert r["agent_steps_per_s"] == r["steps_per_s"] * r["agents"] or abs(
            r["agent_steps_per_s"] / (r["steps_per_s"] * r["agents"]) - 1) < 1e-9


def test_scale_writes_nothing_into_the_cwd_unless_asked(tmp_path, cwd, capsys):
    # (With --json: the two tests above.) Without --json, nothing is written unless asked.
    cfg = FORAGING
    assert main(["scale", cfg, "--agents", "200", "--phase", "test", "--set", "world.size=[60,60]"]) == 0
    assert "wrote" not in capsys.readouterr().out and sorted(cwd.iterdir()) == []
    # Asked with -o/--out DIR: a result folder (here of a point in one large world: --mode world
    # tiles the world instead of adding arenas).
    out = tmp_path / "scale"
    assert main(["scale", cfg, "--agents", "400", "--mode", "world", "--phase", "test", "--json", "-o", str(out),
                 "--set", "world.size=[60,60]"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["tiles"] == [2, 2] and row["arenas"] == 1 and row["agents"] == 400
    assert sorted(p.name for p in out.iterdir()) == ["meta.json", "scale.csv", "scale.png"]
    lines = (out / "scale.csv").read_text().splitlines()
    assert len(lines) == 2 and lines[0].split(",")[:2] == list(row)[:2]
    meta = json.loads((out / "meta.json").read_text())
    assert meta["set"] == ["world.size=[60,60]"] and meta["machine"]["cores"] >= 1 and meta["versions"]["taichi"]
    assert sorted(cwd.iterdir()) == []


def test_selfcheck(capsys):
    # With a CUDA device the check runs (small sizes) and must find the CPU's state; without
    # one it says so in one line and exits 2.
    code = main(["selfcheck", "--arch", "cuda", "--steps", "60", "--agents", "2e4", "--json"])
    out, err = capsys.readouterr()
    if code == 2:
        assert len(err.strip().splitlines()) == 1 and "no cuda device" in err
    else:
        res = json.loads(out)
        assert code == 0 and res["identical"] is True and res["throughput"][0]["agents"] == 20000
    assert main(["selfcheck", "--arch", "cpu", "--steps", "60", "--agents", "2000", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["identical"] is True and res["throughput"][0]["agents"] == 2000

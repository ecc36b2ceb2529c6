"""Checkpoints: an interrupted run goes on from its last checkpoint and ends exactly as the
uninterrupted run does (gebt.evolution.checkpoint)."""

import json

import pytest
import yaml

from gebt.config import config_from_dict
from gebt.evolution import checkpoint
from gebt.experiments.protocol import run_protocol
from tests._tiny import tiny

# The 2019 storage exchange and food stamps hold the most state; 300 steps are three of the
# checkpointer's 100-step chunks, with genetic steps in each.
OVERRIDES = ["ge.exchange=storage", "compat.sample_food_stamps=true", "evolution.steps=300", "arenas=2"]


def _cfg(*more):
    return config_from_dict(yaml.safe_load(tiny()), [*OVERRIDES, *more])


def _results(folder):
    """The run folder's results that must not depend on an interruption (not the timings)."""
    files = ["history.csv", "arena_history.csv", "test_scores.csv"]
    files += sorted(str(p.relative_to(folder)) for p in (folder / "sampled").glob("*.json"))
    return {name: (folder / name).read_bytes() for name in files}


class Killed(Exception):
    """Stands for the process dying just after it wrote a checkpoint."""


def test_an_interrupted_run_goes_on_from_its_checkpoint_to_the_same_results(ti_cpu, tmp_path, monkeypatch, capsys):
    cfg = _cfg()
    run_protocol(cfg, tmp_path / "whole", checkpoint_minutes=0)
    assert not (tmp_path / "whole" / checkpoint.FILE).exists()

    saved = checkpoint.save

    def save_then_die(evo, path, extra=None):
        saved(evo, path, extra)
        raise Killed(evo.world.step_index)

    out = tmp_path / "interrupted"
    monkeypatch.setattr(checkpoint, "save", save_then_die)
    with pytest.raises(Killed):
        run_protocol(cfg, out, checkpoint_minutes=1e-9)  # due after every chunk
    assert (out / checkpoint.FILE).exists() and not (out / "DONE").exists()
    monkeypatch.setattr(checkpoint, "save", saved)
    _refused_and_unchanged(out / checkpoint.FILE, tmp_path, capsys, monkeypatch)


    run_protocol(cfg, out, checkpoint_minutes=1e-9)
    err = capsys.readouterr().err
    assert "resuming the evolution at step 100" in err
    assert "checkpoint at step 200" in err and "checkpoint at step 300" in err
    assert (out / "DONE").exists() and not (out / checkpoint.FILE).exists()
    assert json.loads((out / "meta.json").read_text())["resumed_at_step"] == 100
    whole, resumed = _results(tmp_path / "whole"), _results(out)
    assert list(whole) == list(resumed)
    for name in whole:
        assert resumed[name] == whole[name], name


def _refused_and_unchanged(path, tmp_path, capsys, monkeypatch):
    """A checkpoint of another config or code, or a broken one, is refused before anything
    changes; a run folder's stale checkpoint is said, dropped, and the evolution starts at step 0."""
    import gebt.provenance as provenance
    from gebt.evolution.geese import Evolution

    other = Evolution(_cfg("seed=6"))
    genomes = other.genomes().copy()
    with pytest.raises(checkpoint.CheckpointMismatch, match="another config"):
        checkpoint.restore(other, path)
    with monkeypatch.context() as m:  # the source has changed since (the code is checked first)
        m.setattr(provenance, "code_digest", lambda: "edited")
        with pytest.raises(checkpoint.CheckpointMismatch, match="another code"):
            checkpoint.restore(other, path)
    broken = tmp_path / "broken.npz"
    broken.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(checkpoint.CheckpointMismatch, match="cannot be read"):
        checkpoint.restore(other, broken)
    stale = tmp_path / "stale.npz"
    stale.write_bytes(path.read_bytes())
    capsys.readouterr()
    assert checkpoint.Checkpointer(stale, minutes=10).resume(other) == 0 and not stale.exists()
    assert "another config" in capsys.readouterr().err
    assert other.world.step_index == 0 and (other.genomes() == genomes).all()


def test_a_batch_keeps_the_checkpoint_of_a_run_that_died_and_passes_its_interval(tmp_path, monkeypatch):
    import gebt.experiments.protocol as protocol
    import gebt.sim.runtime as runtime
    from gebt.experiments.batch import batch_jobs, execute

    jobs, _ = batch_jobs(yaml.safe_load(tiny()), [], 1, tmp_path / "batch", threads=1, checkpoint_minutes=2.5)
    (job,) = jobs
    assert job.checkpoint_minutes == 2.5
    run = tmp_path / "batch" / "runs" / job.point / f"seed-{job.seed}"
    (run / "sampled").mkdir(parents=True)
    (run / "history.csv").write_text("half written\n")
    (run / checkpoint.FILE).write_bytes(b"the evolution so far")
    calls = []
    monkeypatch.setattr(runtime, "init_taichi", lambda *a, **k: None)
    monkeypatch.setattr(protocol, "run_protocol", lambda cfg, out, progress, checkpoint_minutes: calls.append(
        (sorted(p.name for p in out.iterdir()), checkpoint_minutes)) or {})
    execute(job)
    assert calls == [([checkpoint.FILE], 2.5)]
    # Without --checkpoint-minutes the run's default applies (None).
    (job,) = batch_jobs(yaml.safe_load(tiny()), [], 1, tmp_path / "batch", threads=1)[0]
    execute(job)
    assert calls[-1][1] is None


def test_the_checkpoint_interval_is_checked(tmp_path, capsys):
    from gebt.cli import main

    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(tiny())
    for bad in ("-1", "soon", "inf"):
        with pytest.raises(SystemExit) as exc:
            main(["run", str(cfg), "-o", str(tmp_path / "r"), "--checkpoint-minutes", bad])
        assert exc.value.code == 2 and "--checkpoint-minutes" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()

"""A config file's explicit keys override its preset (docs/CONFIG.md): when ``--set`` chooses the
preset, ``preset_shadows`` names the keys where the file's value replaces a different one of
the preset's, and the commands that run a config say so on stderr. The trap it is for: the task configs spell out their
defaults, so ``gebt run configs/maintenance.yaml --set preset=betr`` keeps the file's world
and step counts, not BeTr-GEESE's."""

import pathlib

from gebt.cli import main
from gebt.config import load_config, preset_defaults, preset_shadows

ROOT = pathlib.Path(__file__).resolve().parents[1]
MAINTENANCE = ROOT / "configs" / "maintenance.yaml"


def test_the_task_config_shadows_betr_s_world_and_steps():
    keys = preset_shadows(MAINTENANCE, ["preset=betr"])
    assert keys == ["evolution.steps", "test.steps", "world.obstacles", "world.sites"]
    # Each one is real: the loaded config holds the file's value, not the preset's.
    cfg = load_config(MAINTENANCE, ["preset=betr"])
    betr = preset_defaults("betr", "maintenance")
    assert cfg.evolution.steps == 8000 != betr["evolution"]["steps"]
    assert cfg.test.steps == 2000 != betr["test"]["steps"]


def test_keys_set_on_the_command_line_and_values_equal_to_the_preset_s_are_not_named():
    assert "evolution.steps" not in preset_shadows(MAINTENANCE, ["preset=betr", "evolution.steps=100"])
    assert preset_shadows(MAINTENANCE, ["preset=paper"]) == []  # the file agrees with it
    assert preset_shadows(ROOT / "configs" / "study_followup7.yaml", ["preset=betr"]) == []  # no world keys


def test_a_preset_the_file_names_itself_is_the_author_s_choice(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("task: maintenance\npreset: betr\nevolution: {steps: 100}\n")
    assert preset_shadows(cfg, []) == []
    assert preset_shadows(cfg, ["preset=betr"]) == ["evolution.steps"]


def test_batch_names_the_shadowed_keys_on_stderr(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("task: maintenance\nevolution: {steps: 100}\n")
    assert main(["batch", str(cfg), "--list", "--set", "preset=betr", "-o", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "sets evolution.steps to other values than its preset does" in err
    cfg.write_text("task: maintenance\n")
    assert main(["batch", str(cfg), "--list", "--set", "preset=betr", "-o", str(tmp_path / "out")]) == 0
    assert "note" not in capsys.readouterr().err

"""The golden set (tests/golden/cases.py): the same seeds give byte-identical test scores and
evolution histories on the three tasks and both presets, whatever is refactored underneath,
and whichever compile mode (``GEBT_COMPILE``) built the kernels."""

import os
import pathlib
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent / "golden"))
from cases import CASES, differences, run_case  # noqa: E402

from gebt.sim.runtime import compile_options  # noqa: E402

SCRIPT = pathlib.Path(__file__).parent / "golden" / "cases.py"


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_case_is_byte_identical(name, tmp_path, ti_cpu):
    # In the suite's compile mode (fast, tests/conftest.py).
    assert ti_cpu.lang.impl.current_cfg().advanced_optimization == ("advanced_optimization" not in compile_options())
    out = run_case(name, tmp_path / name)
    assert differences(name, out) == [], f"{name} differs from tests/data/golden"


def test_the_optimised_compile_gives_the_same_bytes():
    # What users run by default (one case: each costs a full optimised compile), in a process
    # of its own.
    env = {**os.environ, "GEBT_COMPILE": "optimized"}
    res = subprocess.run([sys.executable, str(SCRIPT), "--check", "foraging-paper"], env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "advanced_optimization=True opt_level=1" in res.stdout  # Taichi's defaults: really optimised


def test_a_compile_mode_that_does_not_exist_is_refused(monkeypatch):
    from gebt.errors import GebtError

    monkeypatch.setenv("GEBT_COMPILE", "fast")
    assert compile_options() == {"advanced_optimization": False, "cfg_optimization": False, "opt_level": 0}
    monkeypatch.setenv("GEBT_COMPILE", "optimized")
    assert compile_options() == {}
    monkeypatch.setenv("GEBT_COMPILE", "fastest")
    with pytest.raises(GebtError, match="GEBT_COMPILE='fastest': expected one of optimized, fast"):
        compile_options()

"""The golden set: short runs of the three tasks under both presets whose ``test_scores.csv``
and ``history.csv`` must stay byte-identical across refactors and behind every switch that is
off (tests/test_golden.py). ``python tests/golden/cases.py`` writes them again into
tests/data/golden/ -- do that only for a deliberate change of results, and say so.
``python tests/golden/cases.py --check NAME...`` runs the named cases and compares them with
the committed files instead (exit status 1 on a difference), in the compile mode that
``GEBT_COMPILE`` names.

Evolutions start at the hub so that agents meet and the genetic step runs from the first
steps, two arenas so that the arena handling is in the record too.
"""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "golden"
FILES = ("test_scores.csv", "history.csv")

COMMON = ["arenas=2", "evolution.steps=200", "record_every=25", "test.runs=3", "test.steps=300",
          "evolution.start=hub", "seed=5"]
CASES = {f"{task}-{preset}": {"task": task, "overrides": [f"preset={preset}", *COMMON]}
         for task in ("foraging", "transport", "maintenance") for preset in ("paper", "geese2019")}


def run_case(name, out):
    """Run one golden case into the run folder ``out``."""
    from gebt.config import config_from_dict
    from gebt.experiments.protocol import run_protocol

    case = CASES[name]
    cfg = config_from_dict({"task": case["task"]}, case["overrides"])
    run_protocol(cfg, out)
    return out


def differences(name, out):
    """The files of run folder ``out`` that differ from the committed ones of case ``name``."""
    return [f for f in FILES if (out / f).read_bytes() != (DATA / name / f).read_bytes()]


def main(argv):
    import shutil
    import tempfile

    from gebt.sim.runtime import init_taichi

    check = argv[:1] == ["--check"]
    names = argv[1:] if check else list(CASES)
    ti = init_taichi("cpu", 2)
    cfg = ti.lang.impl.current_cfg()
    print(f"advanced_optimization={cfg.advanced_optimization} opt_level={cfg.opt_level}")
    differ = []
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            out = run_case(name, pathlib.Path(tmp) / name)
            if check:
                differ += [f"{name}/{f}" for f in differences(name, out)]
                continue
            (DATA / name).mkdir(parents=True, exist_ok=True)
            for f in FILES:
                shutil.copy(out / f, DATA / name / f)
        print("wrote", DATA / name)
    if differ:
        print("differ from tests/data/golden:", ", ".join(differ))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main(sys.argv[1:]))

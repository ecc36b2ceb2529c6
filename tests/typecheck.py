"""mypy over the public API: ``python tests/typecheck.py`` (what .ci/run runs).

mypy reads sources, and ``kernels/`` and ``analysis/`` become ``gebt.kernels`` and
``gebt.analysis`` only through the install's package-dir mapping, so the check runs on a
temporary tree of symlinks in the installed layout."""

import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
MODULES = ["gebt.sim.world", "gebt.evolution.geese", "gebt.bt.store", "gebt.evolution.breed", "gebt.ge.mapper",
           "gebt.config", "gebt.experiments.batch", "gebt.analysis.results"]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        pkg = pathlib.Path(tmp) / "gebt"
        pkg.mkdir()
        for entry in (ROOT / "gebt").iterdir():
            (pkg / entry.name).symlink_to(entry)
        (pkg / "kernels").symlink_to(ROOT / "kernels")
        (pkg / "analysis").symlink_to(ROOT / "analysis")
        args = [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml")]
        for m in MODULES:
            args += ["-m", m]
        return subprocess.call(args, cwd=tmp)


if __name__ == "__main__":
    sys.exit(main())

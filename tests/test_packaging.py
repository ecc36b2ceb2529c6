"""The installed package: one top-level name, ``gebt``.

pyproject.toml maps the folders kernels/ and analysis/ to ``gebt.kernels`` and
``gebt.analysis`` (``package-dir``), so a wheel holds ``gebt`` and its dist-info only. This
test builds the wheel and installs it where nothing else of gebt can be seen:

- The sources (pyproject.toml, README.md, gebt/, kernels/, analysis/) are copied to a
  temporary folder and the wheel is built there (``pip wheel --no-deps``), so the checkout
  gets no build/ folder. Without build isolation when this environment has setuptools >= 77
  (the dev extra brings it), else pip fetches the build backend as usual.
- The wheel is installed, without its dependencies, into a fresh virtual environment made
  with ``python -m venv --without-pip``; this environment's pip does the install
  (``pip --python``), so the venv's console script and files are pip's own.
- The fresh venv sees the third-party dependencies through a .pth file naming a folder of
  symlinks to this environment's site-packages entries, less everything of gebt: its
  dist-info, the editable install's finder module and .pth, any installed gebt/ (a
  non-editable install) and kernels/ or analysis/ folder. ``--system-site-packages`` would
  not do (this environment's editable finder would map gebt back onto the checkout), nor
  would a .pth naming site-packages itself (a non-editable install's gebt/ is there).
  So the only gebt the venv can import is the wheel's.

Then, from a temporary working directory (at the repository root the bare folders would be
importable): the console script runs, ``gebt.kernels`` and ``gebt.analysis`` and the package
data come from the venv, and ``import kernels`` and ``import analysis`` fail.
"""

import fnmatch
import json
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
FOLDERS = {"gebt": "gebt", "kernels": "gebt/kernels", "analysis": "gebt/analysis"}
NOT_DEPENDENCIES = ("gebt", "gebt-*", "gebt.*", "__editable__*", "kernels", "analysis", "*.pth", "__pycache__")

CHECK = """
import importlib.util, json, pathlib
import gebt, gebt.kernels, gebt.analysis, gebt.kernels.bytecode, gebt.analysis.stats
from gebt.ge.grammar import load_grammar
from gebt.tasks import handcoded_tree
print(json.dumps({
    "files": [gebt.__file__, gebt.kernels.__file__, gebt.analysis.__file__],
    "bare": [n for n in ("kernels", "analysis") if importlib.util.find_spec(n) is not None],
    "grammar": len(load_grammar("bt").behaviours),
    "task": handcoded_tree("foraging")["type"],
}))
"""


def _run(cmd, cwd, **kw):
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True, timeout=300, check=False, **kw)
    assert proc.returncode == 0, f"{cmd}:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


def _setuptools_new_enough():
    from importlib.metadata import PackageNotFoundError, version

    try:
        return int(version("setuptools").split(".")[0]) >= 77
    except (PackageNotFoundError, ValueError):
        return False


def _build_wheel(tmp):
    src = tmp / "src"
    src.mkdir()
    for f in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / f, src / f)
    for folder in FOLDERS:
        shutil.copytree(ROOT / folder, src / folder, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    isolation = ["--no-build-isolation"] if _setuptools_new_enough() else []
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", *isolation, "-q", "-w", tmp / "dist", src], cwd=tmp)
    (wheel,) = (tmp / "dist").glob("gebt-*.whl")
    return wheel


def _dependencies_folder(tmp):
    """Symlinks to this environment's site-packages entries, without anything of gebt."""
    deps = tmp / "deps"
    deps.mkdir()
    for site in dict.fromkeys([sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]):
        for entry in sorted(pathlib.Path(site).iterdir()):
            if any(fnmatch.fnmatch(entry.name, p) for p in NOT_DEPENDENCIES) or (deps / entry.name).exists():
                continue
            (deps / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
    return deps


def test_the_wheel_installs_one_package_gebt(tmp_path):
    wheel = _build_wheel(tmp_path)

    # The wheel: gebt and its dist-info at the top; every module of the three folders and the
    # package data inside gebt/.
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {"gebt", "gebt-0.1.0.dist-info"}
    want = {f"{FOLDERS[folder]}/{p.relative_to(ROOT / folder).as_posix()}"
            for folder in FOLDERS for p in (ROOT / folder).rglob("*.py")}
    assert want == {n for n in names if n.endswith(".py")}
    data = {f"gebt/grammars/{p.name}" for p in (ROOT / "gebt" / "grammars").glob("*.bnf")}
    data |= {f"gebt/tasks/{p.name}" for p in (ROOT / "gebt" / "tasks").glob("*.json")}
    from gebt.ge.grammar import SHIPPED
    from gebt.tasks import TASKS

    assert len(data) == len(SHIPPED) + len(TASKS) and data <= set(names)  # every shipped grammar and task

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=tmp_path)
    python = venv / "bin" / "python"
    site = pathlib.Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             cwd=tmp_path).stdout.strip())
    (site / "gebt_test_dependencies.pth").write_text(f"{_dependencies_folder(tmp_path)}\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index", "-q", wheel],
         cwd=tmp_path)

    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "TI_SKIP_VERSION_CHECK": "ON", "HOME": str(tmp_path)}
    out = _run([venv / "bin" / "gebt", "--help"], cwd=work, env=env).stdout
    assert out.startswith("usage: gebt") and "replay" in out and "bench" in out
    assert "behaviours (16)" in _run([venv / "bin" / "gebt", "grammar", "bt"], cwd=work, env=env).stdout
    got = json.loads(_run([python, "-c", CHECK], cwd=work, env=env).stdout)
    assert all(pathlib.Path(f).is_relative_to(site / "gebt") for f in got["files"]), got["files"]
    assert got["bare"] == []  # import kernels, import analysis: no such modules
    assert got["grammar"] == 16 and got["task"] in ("sequence", "selector")
    for bare in ("kernels", "analysis"):
        proc = subprocess.run([python, "-c", f"import {bare}"], cwd=work, env=env, capture_output=True, text=True,
                              check=False)
        assert proc.returncode == 1 and f"No module named '{bare}'" in proc.stderr


def test_ci_runs_exactly_the_readme_s_test_command():
    import re

    readme = (ROOT / "README.md").read_text()
    (stated,) = re.findall(r"The test command is `([^`]+)`", readme)
    assert f'pip install -e ".[dev]" && {stated}\n' in readme  # the one-line install and test
    ci = [ln.strip() for ln in (ROOT / ".ci" / "run").read_text().splitlines() if "pytest" in ln and
          not ln.lstrip().startswith("#")]
    assert ci == [stated]

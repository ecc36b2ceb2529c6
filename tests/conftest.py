import os
import pathlib

import pytest

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")

DATA = pathlib.Path(__file__).parent / "data"


def pytest_configure(config):
    """The tests import the installed names, ``gebt.kernels`` and ``gebt.analysis``, whose
    folders are kernels/ and analysis/ at the top of the repository. ``python -m pytest`` puts
    the repository first on ``sys.path``, where ``import gebt`` finds the source folder gebt/:
    only an editable install maps the two folders into it. Say so once instead of failing
    every test."""
    import importlib

    try:
        importlib.import_module("gebt.kernels")
        importlib.import_module("gebt.analysis")
    except ImportError as exc:
        pytest.exit(f"{exc}: install the project editable to run its tests (pip install -e '.[dev]')", returncode=4)


@pytest.fixture(scope="session")
def ti_cpu():
    """Initialise Taichi once for the whole test session (CPU, two threads)."""
    import taichi as ti

    ti.init(
        arch=ti.cpu,
        cpu_max_num_threads=2,
        default_ip=ti.i32,
        default_fp=ti.f32,
        random_seed=0,
        log_level=ti.WARN,
    )
    return ti


def require_tool(found, message):
    """Skip a test whose system tool (Graphviz, Chromium, Xvfb, ffmpeg) is missing here, unless
    ``GEBT_REQUIRE_TOOLS=1``, which ``.ci/run`` sets: in CI a missing tool fails the test."""
    if found:
        return
    if os.environ.get("GEBT_REQUIRE_TOOLS") == "1":
        pytest.fail(f"{message} (GEBT_REQUIRE_TOOLS=1: this run must have it)")
    pytest.skip(message)

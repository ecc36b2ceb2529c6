import os
import pathlib

import pytest

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
# Kernels compile in gebt's fast mode (GEBT_COMPILE, gebt.sim.runtime), here and in every
# process the tests start: the suite compiles far more than it steps. tests/test_golden.py
# checks that the optimised mode users get gives the same bytes.
os.environ.setdefault("GEBT_COMPILE", "fast")

# One Taichi kernel cache for the whole session, kept between sessions (a rerun starts warm):
# this process, the other pytest-xdist worker, the gebt processes they start and every worker
# of every batch (GEBT_KERNEL_CACHE, below), so each kernel is compiled once. (Processes that
# exit at the same moment contend for its lock, and the loser skips saving: seen once in a
# suite run.) GEBT_TEST_CACHE moves it (a fresh folder measures a cold start, as on a new CI
# machine).
CACHE = pathlib.Path(os.environ.get("GEBT_TEST_CACHE")
                     or pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache") / "gebt-tests")
os.environ["TI_OFFLINE_CACHE_FILE_PATH"] = str(CACHE)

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


# The slowest files first (pytest-xdist with --dist loadfile hands out whole files in this
# order), so that the quick ones fill in at the end instead of one long file running alone
# while the other worker idles. Measured with --durations on the 2-core VM, 2026-12-21.
SLOW_FILES_FIRST = ("test_experiment.py", "test_golden.py", "test_batch_folder.py", "test_profile_scale.py",
                    "test_dask_real.py", "test_compat.py", "test_runs_table.py", "test_geese.py", "test_replay.py",
                    "test_betr.py", "test_determinism.py", "test_report.py")


def pytest_collection_modifyitems(session, config, items):
    """Run the files of SLOW_FILES_FIRST first, in that order; the rest keep pytest's order
    (and every file its own order of tests)."""
    rank = {name: i for i, name in enumerate(SLOW_FILES_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


# A fresh Taichi for the next test file once this many field trees are used: Taichi 1.7 crashes
# beyond 512 per process (gebt.sim.runtime.check_field_room), and the whole suite builds far more.
FRESH_TAICHI_AFTER_TREES = 200


def _init_taichi():
    import taichi as ti

    from gebt.sim.runtime import compile_options

    ti.init(arch=ti.cpu, cpu_max_num_threads=2, default_ip=ti.i32, default_fp=ti.f32, random_seed=0, log_level=ti.WARN,
            **compile_options())
    return ti


@pytest.fixture(scope="session")
def ti_cpu():
    """Initialise Taichi once for the whole test session (CPU, two threads); see
    :func:`fresh_taichi_between_files` for when it starts afresh."""
    return _init_taichi()


@pytest.fixture(scope="session", autouse=True)
def shared_kernel_cache():
    """Every batch's workers use the session's Taichi cache (``GEBT_KERNEL_CACHE``): by
    default each batch folder has its own, and the suite's many small batches spent most of
    their time compiling the same kernels again."""
    from gebt.experiments.batch import KERNEL_CACHE_ENV

    old = os.environ.get(KERNEL_CACHE_ENV)
    os.environ[KERNEL_CACHE_ENV] = str(CACHE)
    yield
    if old is None:
        os.environ.pop(KERNEL_CACHE_ENV, None)
    else:
        os.environ[KERNEL_CACHE_ENV] = old


@pytest.fixture(scope="module", autouse=True)
def fresh_taichi_between_files():
    """Before a test file: when the session's Taichi has used many field trees, reset it and
    initialise it again (the previous files' worlds and fields are gone by then; their
    module-scoped fixtures are torn down), so that no file runs into Taichi's limit."""
    import sys

    if "taichi" in sys.modules:
        from gebt.sim import runtime

        if runtime.field_trees() > FRESH_TAICHI_AFTER_TREES:
            import taichi as ti

            runtime.WorldCache.clear_all()
            if "_worlds" in sys.modules:  # the shared lab worlds die with this runtime
                for cached in (sys.modules["_worlds"].lab_world, sys.modules["_worlds"].range_lab_world):
                    cached.cache_clear()
            ti.reset()
            _init_taichi()
    yield


def require_tool(found, message):
    """Skip a test whose system tool (Graphviz, Chromium, Xvfb, ffmpeg) is missing here, unless
    ``GEBT_REQUIRE_TOOLS=1``, which ``.ci/run`` sets: in CI a missing tool fails the test."""
    if found:
        return
    if os.environ.get("GEBT_REQUIRE_TOOLS") == "1":
        pytest.fail(f"{message} (GEBT_REQUIRE_TOOLS=1: this run must have it)")
    pytest.skip(message)

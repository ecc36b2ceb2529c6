import os
import pathlib

import pytest

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")

DATA = pathlib.Path(__file__).parent / "data"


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

"""The golden set (tests/golden/cases.py): the same seeds give byte-identical test scores and
evolution histories on the three tasks and both presets, whatever is refactored underneath."""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent / "golden"))
from cases import CASES, DATA, FILES, run_case  # noqa: E402


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_case_is_byte_identical(name, tmp_path, ti_cpu):
    out = run_case(name, tmp_path / name)
    for f in FILES:
        assert (out / f).read_bytes() == (DATA / name / f).read_bytes(), f"{name}/{f} differs from tests/data/golden"

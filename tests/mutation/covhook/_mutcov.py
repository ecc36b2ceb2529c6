"""pytest plugin for the baseline's coverage map: each test's lines under its node id."""

import os

import coverage
import pytest


def _switch(name):
    cov = coverage.Coverage.current()
    if cov is not None:
        cov.switch_context(name)


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    _switch(item.nodeid)
    with open(os.environ["MUTCOV_ORDER"], "a") as f:  # the run order, for the selection
        f.write(item.nodeid + "\n")


@pytest.hookimpl(trylast=True)
def pytest_runtest_logfinish(nodeid, location):
    _switch("")

"""Shared fixtures: the paper cases and two reference schedules."""
from __future__ import annotations

import math

import matplotlib
import pytest

matplotlib.use("Agg")

from wave_actuator_ocp.models import PAPER_CASES  # noqa: E402
from wave_actuator_ocp.simulation.valves import PhaseSchedule  # noqa: E402


@pytest.fixture
def case2():
    """Paper Case 2 (f = 0.3 Hz, H = 1.25 m)."""
    return PAPER_CASES[2]


@pytest.fixture
def trough_rule() -> PhaseSchedule:
    """Outlet open in the trough, inlet on the crest: the paper's rule shifted by 180 deg,
    in phase with the consistent variant's plate force F_w = m z''."""
    return PhaseSchedule((0.0, math.pi), (0.0, 1.0), (1.0, 0.0))


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run tests marked slow")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)

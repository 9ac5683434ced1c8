"""The OCP with water-column states: spring at resonance, closures at rest, verification."""
from __future__ import annotations

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.ocp.columns_guess import tuned_stiffness


@pytest.fixture(scope="module")
def columns_optimum():
    """Case 2, 0.5 m nozzle column, tank-water inertia and plate mass off, c_t free."""
    case = wao.paper_case(2)
    boat = case.boat.with_tank(nozzle_length_m=0.5, tank_water_inertia=False,
                               plate_mass_kg=0.0)
    return wao.optimize(case.sea, boat=boat, intervals=40)


def test_spring_tunes_the_columns(columns_optimum):
    """c_t leaves its lower bound for the order of the columns' tuned stiffness, and the
    bang-bang timing closes each valve where its column is at rest."""
    res = columns_optimum
    assert res.success
    assert 1e6 <= res.c_t <= 2e7
    we = res.sea.encounter_frequency(res.cruise_speed_m_s)
    assert 0.2 < res.c_t / tuned_stiffness(res.boat, we) < 5.0
    tr = res.trajectory
    assert np.all(tr["V_out"] >= -1e-6) and np.all(tr["V_in"] >= -1e-6)
    # the plate stays off the stops: the spring centres it
    assert 0.0 < tr["zt"].min() and tr["zt"].max() < res.boat.tank.stroke


def test_verify_resimulates_the_optimum(columns_optimum):
    """The event-driven simulator with the same water-column states reproduces the
    collocated optimum (cruise speed within 1 %)."""
    check = wao.verify(columns_optimum, surge=False)
    assert check.passed, check

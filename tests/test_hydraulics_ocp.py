"""The OCP with water-column states: spring at resonance, closures at rest, verification."""
from __future__ import annotations

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.ocp.columns_guess import tuned_stiffness


def _columns_boat():
    return wao.paper_case(2).boat.with_tank(nozzle_length_m=0.5, tank_water_inertia=False,
                                            plate_mass_kg=0.0)


@pytest.fixture(scope="module")
def columns_optimum():
    """Case 2, 0.5 m nozzle column, tank-water inertia and plate mass off, c_t free."""
    return wao.optimize(wao.paper_case(2).sea, boat=_columns_boat(), intervals=40)


@pytest.fixture(scope="module")
def soft_spring_optimum():
    """The same with c_t fixed at 0 (reached by continuation from the free-c_t polish)."""
    return wao.optimize(wao.paper_case(2).sea, boat=_columns_boat(), intervals=40,
                        c_t_bounds=(0.0, 0.0))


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


def test_fixed_soft_spring_by_continuation(columns_optimum, soft_spring_optimum):
    """c_t fixed at 0: the polish follows c_t down from the free optimum (a stage vanishes on
    the way and a switch crosses tau = 0), converges, loses speed against the tuned spring,
    and the simulator reproduces it."""
    res = soft_spring_optimum
    assert res.success and res.c_t == 0.0
    assert res.solver["c_t_continued_from_N_per_m"] == pytest.approx(columns_optimum.c_t)
    assert res.cruise_speed_m_s < columns_optimum.cruise_speed_m_s
    check = wao.verify(res, surge=False)
    assert check.passed, check

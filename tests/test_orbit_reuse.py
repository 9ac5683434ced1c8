"""A periodic orbit started from a neighbouring orbit's fixed point and Jacobian (the warm
start of :func:`simulation.consistent.periodic_steady_state`) is the cold search's orbit."""
from __future__ import annotations

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.models.waves import regular_wave
from wave_actuator_ocp.ocp.seed import CHECK_VALVES
from wave_actuator_ocp.simulation.consistent import (COLUMNS, I_ZT, OrbitGuess, OrbitGuesses,
                                                     periodic_steady_state)

TOL = 1e-6  #: the fixed-point tolerance (periodicity residual) of every orbit here


@pytest.fixture(scope="module")
def tank():
    """The whole tank (water columns, plate mass, tank water, BEM hull), Case 2's sea, a
    spring near the check-valve seed's."""
    case = wao.paper_case(2)
    return wao.case_boat(case).with_tank(stiffness=5.3e6), case.sea


def _orbit(boat, sea, speed, guess=None):
    return periodic_steady_state(boat, sea, speed, CHECK_VALVES, tol=TOL, samples=0,
                                 guess=guess)


def _scaled_start(st, boat, sea):
    """The orbit's start (z_t / H_t, V / (omega_e A)) at theta = 0, from its end state."""
    wave = regular_wave(sea)
    vs = wave.encounter_frequency(st.speed) * wave.amplitude
    return np.array([st.final_state[I_ZT] / boat.tank.stroke, *(st.final_state[COLUMNS] / vs)])


@pytest.mark.parametrize("speed, c_factor", [(0.55, 1.0), (0.535, 1.1), (0.6, 0.9)])
def test_a_warm_orbit_is_the_cold_orbit(tank, speed, c_factor):
    boat, sea = tank
    near = _orbit(boat, sea, 0.535)  # the neighbour whose guess starts the warm search
    assert near.converged and near.guess is not None  # (a Jacobian where a root found it)
    b = boat.with_tank(stiffness=boat.tank.stiffness * c_factor)
    cold = _orbit(b, sea, speed)
    warm = _orbit(b, sea, speed, near.guess)
    assert cold.converged and warm.converged
    assert warm.periodicity_residual < TOL
    # both are fixed points to within their tolerances: the starts agree to a few TOL (the
    # map contracts: its drift bounds the distance to the fixed point), and so do the period
    # means: relative to their own size for the positive ones, relative to the jet thrust's
    # size rho A_n V_j^2 ~ 2 P_jet A_n / Q_out for the thrust (a mean of either sign)
    d = np.max(np.abs(_scaled_start(warm, b, sea) - _scaled_start(cold, b, sea)))
    assert d < 10 * TOL
    for key in ("jet_power", "hydraulic_power", "Q_out"):
        assert warm.means[key] == pytest.approx(cold.means[key], rel=10 * TOL)
    jet_thrust = 2.0 * cold.means["jet_power"] * b.tank.nozzle_area / cold.means["Q_out"]
    assert abs(warm.means["thrust"] - cold.means["thrust"]) < 10 * TOL * jet_thrust
    assert warm.periods_used <= cold.periods_used + 1  # never much dearer than cold


def test_an_orbit_from_its_own_guess_takes_a_period_or_two(tank):
    boat, sea = tank
    cold = _orbit(boat, sea, 0.55)
    again = _orbit(boat, sea, 0.55, cold.guess)
    assert again.converged and again.periods_used <= 2 < cold.periods_used
    assert again.means["Q_out"] == pytest.approx(cold.means["Q_out"], rel=10 * TOL)


def test_a_far_guess_falls_back_to_the_cold_search(tank):
    boat, sea = tank
    cold = _orbit(boat, sea, 0.5)
    bad = OrbitGuess(np.array([0.02, 3.0, 0.0]), -np.eye(3))  # far from any orbit
    warm = _orbit(boat, sea, 0.5, bad)
    assert warm.converged
    assert warm.means["Q_out"] == pytest.approx(cold.means["Q_out"], rel=10 * TOL)


def test_guesses_pick_the_nearest_and_extrapolate_along_a_line():
    bank = OrbitGuesses()

    class St:  # the two fields OrbitGuesses reads
        converged = True

        def __init__(self, s):
            self.guess = OrbitGuess(np.array(s, dtype=float))

    bank.add(1e6, 0.5, St([0.1, 0.2, 0.3]))
    bank.add(1e6, 0.6, St([0.2, 0.3, 0.4]))
    assert bank.nearest(1e8, 0.5) is None  # too far (ln 100 > MAX_GUESS_DISTANCE)
    # on the line c_t = 1e6: the secant in ln U through the two orbits
    g = bank.nearest(1e6, 0.66)
    w = (np.log(0.66) - np.log(0.6)) / (np.log(0.6) - np.log(0.5))
    assert np.allclose(g.s, [0.2 + 0.1 * w, 0.3 + 0.1 * w, 0.4 + 0.1 * w])
    # off the line: the nearest orbit's own guess
    assert np.allclose(bank.nearest(1.1e6, 0.6).s, [0.2, 0.3, 0.4])
    unconverged = St([9.0, 9.0, 9.0])
    unconverged.converged = False
    bank.add(1e6, 0.61, unconverged)
    assert len(bank) == 2  # an orbit not found is no start

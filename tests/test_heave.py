"""Hull heave against the closed-form steady state of docs/model.md §3 (the paper's constant
coefficients: ``case.paper_boat``)."""
from __future__ import annotations

import numpy as np
import pytest

from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.models.hull import heave_transfer, steady_heave
from wave_actuator_ocp.simulation.consistent import simulate


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_heave_from_rest_settles_on_closed_form(number):
    """From rest, the free transient decays at b/2(m+a) = 0.2 1/s: after 70 s it is ~1e-6 of
    the response, so amplitude and phase must match the closed form to < 1e-4."""
    case = PAPER_CASES[number]
    boat, sea, u = case.paper_boat, case.sea, case.initial_speed
    res = simulate(boat, sea, speed=u, hold_speed=True, duration=70.0, initial="rest",
                   sample_dt=0.01)
    we = sea.encounter_frequency(u)
    last = res.t >= 70.0 - 2 * sea.encounter_period(u)
    z_cf, zd_cf, _ = steady_heave(boat.hull, sea.amplitude, we, res.outputs["theta"][last])
    h = heave_transfer(boat.hull, we) * sea.amplitude
    # amplitude and phase by projecting the simulated signal on sin/cos of the wave phase
    th = res.outputs["theta"][last]
    basis = np.column_stack([np.sin(th), np.cos(th)])
    coef, *_ = np.linalg.lstsq(basis, res.outputs["z"][last], rcond=None)
    sim = coef[0] + 1j * coef[1]  # z = Im(H A0 e^{i th}) = Re(H) sin + Im(H) cos
    assert abs(abs(sim) - abs(h)) / abs(h) < 1e-4
    assert abs(np.angle(sim) - np.angle(h)) < 1e-4
    assert np.max(np.abs(res.outputs["z"][last] - z_cf)) / abs(h) < 1e-4
    assert np.max(np.abs(res.outputs["z_dot"][last] - zd_cf)) / (we * abs(h)) < 1e-4


def test_transfer_function_limits():
    """Quasi-static limit H -> 1 at low frequency, H -> a/(m+a) at high frequency."""
    hull = PAPER_CASES[1].paper_boat.hull
    assert abs(heave_transfer(hull, 1e-4) - 1.0) < 1e-6
    assert abs(heave_transfer(hull, 1e4) - hull.added_mass / (hull.mass + hull.added_mass)) < 1e-4


def test_steady_start_stays_on_orbit(case2):
    """Started on the closed-form orbit, the integrated hull stays on it (integrator error)."""
    boat, sea, u = case2.paper_boat, case2.sea, case2.initial_speed
    res = simulate(boat, sea, speed=u, hold_speed=True, duration=20.0)
    z_cf, _, _ = steady_heave(boat.hull, sea.amplitude, sea.encounter_frequency(u),
                              res.outputs["theta"])
    assert np.max(np.abs(res.outputs["z"] - z_cf)) < 1e-6 * sea.amplitude

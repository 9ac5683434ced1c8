"""The BEM hydrodynamics in the symbolic model: closed form, plate force, audit, limits."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.models.dynamics import paper_model
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import (bem_hull, heave_transfer, hull_for, plate_transfer,
                                           steady_heave)
from wave_actuator_ocp.simulation.consistent import periodic_steady_state, simulate
from wave_actuator_ocp.simulation.valves import PhaseSchedule


@pytest.fixture(scope="module")
def bem_boat():
    return replace(PAPER_CASES[2].boat.quasi_steady(), hull=bem_hull("default"))


def _project(theta, signal):
    basis = np.column_stack([np.sin(theta), np.cos(theta)])
    coef, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return coef[0] + 1j * coef[1]  # Im(Q e^{i theta}) = Re(Q) sin + Im(Q) cos


def test_bem_heave_from_rest_settles_on_closed_form(bem_boat):
    """Free transient decays at B33/(2(m+A33)) ~ 0.5 1/s at 0.3 Hz and 0.5 m/s: after 40 s
    it is ~1e-9 of the response."""
    sea, u = PAPER_CASES[2].sea, 0.5
    res = simulate(bem_boat, sea, speed=u, hold_speed=True, duration=40.0, initial="rest",
                   sample_dt=0.01)
    we = sea.encounter_frequency(u)
    last = res.t >= 40.0 - 2 * sea.encounter_period(u)
    th = res.outputs["theta"][last]
    h = heave_transfer(bem_boat.hull, we, sea.omega, sea.cos_heading) * sea.amplitude
    sim = _project(th, res.outputs["z"][last])
    assert abs(sim - h) / abs(h) < 1e-4
    z_cf, _, _ = steady_heave(bem_boat.hull, sea.amplitude, we, th, sea.omega, sea.cos_heading)
    assert np.max(np.abs(res.outputs["z"][last] - z_cf)) / abs(h) < 1e-4
    # the plate force the model integrates is the closed-form plate transfer function
    g = plate_transfer(bem_boat.hull, None, we, sea.omega, sea.cos_heading) * sea.amplitude
    assert abs(_project(th, res.outputs["Fw"][last]) - g) / abs(g) < 1e-4


@pytest.mark.parametrize("plate_force", ["pressure", "hull"])
def test_energy_audit_closes_with_bem(bem_boat, plate_force):
    boat = replace(bem_boat, hull=replace(bem_boat.hull, plate_force=plate_force))
    trough = PhaseSchedule((0.0, math.pi), (0.0, 1.0), (1.0, 0.0))
    st = periodic_steady_state(boat, PAPER_CASES[2].sea, 0.3, trough)
    assert st.converged
    assert abs(st.audit["balance_error_rel"]) < 1e-9


def test_hull_plate_force_is_m_z_ddot(bem_boat):
    sea = PAPER_CASES[1].sea
    hull = replace(bem_boat.hull, plate_force="hull")
    we = sea.encounter_frequency(1.0)
    h = heave_transfer(hull, we, sea.omega, sea.cos_heading)
    assert plate_transfer(hull, None, we, sea.omega, sea.cos_heading) == pytest.approx(
        -hull.mass * we**2 * h, rel=1e-12)


def test_paper_hydrodynamics_with_hull_force_is_the_original_model():
    boat = PAPER_CASES[2].paper_boat
    assert hull_for("paper", "hull") == boat.hull


def test_paper_variant_refuses_bem_hydrodynamics(bem_boat):
    with pytest.raises(InputError, match="hydrodynamics"):
        paper_model(bem_boat)


def test_plate_area_must_match_the_database(bem_boat):
    boat = bem_boat.with_tank(length=4.0)
    with pytest.raises(InputError, match="plate"):
        plate_transfer(boat.hull, "pressure", 2.0, plate_length=boat.tank.length,
                       plate_beam=boat.tank.beam)


def test_excitation_at_the_wave_frequency_radiation_at_encounter(bem_boat):
    """Forward-speed approximation: with U > 0 the RAO uses X3(omega) and A33, B33(omega_e);
    at U = 0 both are at omega."""
    from wave_actuator_ocp.models.hydro_database import (excitation_forces,
                                                         radiation_coefficients)
    hull, sea = bem_boat.hull, PAPER_CASES[2].sea
    db = hull.db
    we = sea.encounter_frequency(1.5)
    a, b, *_ = radiation_coefficients(db, we)
    x3 = excitation_forces(db, sea.omega, -1.0)[0]
    expect = np.conj(x3) / (hull.stiffness - (hull.mass + a) * we**2 + 1j * b * we)
    assert heave_transfer(hull, we, sea.omega, sea.cos_heading) == pytest.approx(expect,
                                                                                rel=1e-12)
    assert heave_transfer(hull, sea.omega) == pytest.approx(
        heave_transfer(hull, sea.omega, sea.omega, -1.0), rel=1e-12)


def test_heave_transfer_takes_arrays(bem_boat):
    """One value per component (irregular seas): the same as the scalar calls."""
    w = np.array([0.8, 1.3, 2.2, 3.5])
    h = heave_transfer(bem_boat.hull, w, 0.9 * w, -1.0)
    for i, x in enumerate(w):
        assert h[i] == pytest.approx(heave_transfer(bem_boat.hull, float(x), 0.9 * x, -1.0),
                                     rel=1e-12)


def test_the_default_boat_is_the_bem_hull_read_once():
    """Boat()'s hull is the BEM database ``default_tank`` (the hull + tank body) with the plate
    pressure, and the database
    is read once: every later Boat() takes the cached one (no file read, the same object);
    Boat.paper() is the published model (paper constants, hull force, quasi-steady tank)."""
    from wave_actuator_ocp.models import Boat, Hull, Tank
    from wave_actuator_ocp.models import hydro_database
    from wave_actuator_ocp.models.parameters import QUASI_STEADY
    first = Boat()
    assert first.hull == bem_hull("default_tank", plate_force="pressure")
    assert first.hull.kind == "bem" and first.hull.plate_force == "pressure"
    reads = hydro_database._load.cache_info().misses
    later = [Boat() for _ in range(20)]
    assert hydro_database._load.cache_info().misses == reads  # not read again
    assert all(b.hull.db is first.hull.db and b == first for b in later)
    paper = Boat.paper()
    assert paper.hull == Hull() and paper.hull.plate_force == "hull"
    assert paper.tank == Tank(**QUASI_STEADY) and not paper.tank.inertial
    assert Boat.paper(water=first.water) == paper

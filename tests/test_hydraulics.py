"""Water columns with inertance, plate mass, tank-water inertia, spring neutral position (on
the paper's hull, ``Boat.paper()``, whose constant coefficients the closed forms take)."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from wave_actuator_ocp.models import Boat, InputError, SeaState, Tank
from wave_actuator_ocp.models.parameters import DEFAULT_PLATE_MASS, DEFAULT_TANK_HEADER, \
    QUASI_STEADY
from wave_actuator_ocp.models.dynamics import (consistent_model, tank_vector,
                                               hydraulic_vector)
from wave_actuator_ocp.simulation.consistent import periodic_steady_state, simulate
from wave_actuator_ocp.simulation.valves import PhaseSchedule


def _linear_tank(boat: Boat):
    """Jacobians of the water-column form at rest (calm sea, both valves open): the tank
    sub-state [z_t, V_out, V_in] and the hull heave z as the forcing input."""
    model = consistent_model(boat)
    x = ca.SX.sym("x", 7)
    xdot, _ = model.inertial_rhs(x, ca.DM([1.0, 1.0]), ca.DM([0.0, 1.0, 0.1, -1.0]),
                                 tank_vector(boat.tank), hydraulic_vector(boat.tank), 0.0, 0.0)
    idx = [2, 5, 6]
    f = ca.Function("lin", [x], [ca.jacobian(xdot[idx], x)])
    x0 = np.zeros(7)
    x0[2] = boat.tank.spring_neutral
    jac = np.asarray(f(x0))
    return jac[:, idx], jac[:, 0]


@pytest.mark.parametrize("plate_mass, c_t", [(0.0, 6e6), (300.0, 2e6)])
def test_linear_plate_column_oscillator(plate_mass, c_t):
    """Linearised at rest with both valves open (quadratic losses vanish there), the plate and
    the two columns are one oscillator: (m_p + rho A1^2 / (A2/L_out + A_in/L_in)) z_t''
    + b_t z_t' + c_t (z_t - z_n) = F. Its resonance and its amplitude under the sinusoidal
    force of a heaving hull (F = F_w - m_p z'' = -(m - m_p) c z / (m + a) per metre of heave,
    tank water inertia off) match the closed form."""
    boat = Boat.paper().with_water_columns().with_tank(
        nozzle_length_m=0.5, inlet_length_m=0.2, plate_mass_kg=plate_mass,
        tank_water_inertia=False, stiffness=c_t, damping=5e4)
    t, h, rho = boat.tank, boat.hull, boat.water.density
    a_mat, b_vec = _linear_tank(boat)
    mass = plate_mass + rho * t.plate_area**2 / (t.nozzle_area / t.nozzle_column_length
                                                  + t.inlet_area_m2 / t.inlet_column_length)
    w0 = math.sqrt(c_t / mass)
    eig = np.linalg.eigvals(a_mat)
    assert np.max(np.abs(eig.imag)) == pytest.approx(
        w0 * math.sqrt(1 - (t.damping / (2 * mass * w0))**2), rel=1e-9)
    f_per_z = -(h.mass - plate_mass) * h.stiffness / (h.mass + h.added_mass)
    for w in (0.5 * w0, w0, 1.7 * w0):
        resp = np.linalg.solve(1j * w * np.eye(3) - a_mat, b_vec)[0]
        closed = f_per_z / (c_t - mass * w**2 + 1j * t.damping * w)
        assert abs(resp - closed) <= 1e-9 * abs(closed)


def _case2(**tank) -> tuple[Boat, SeaState]:
    sea = SeaState(1.25, 0.3)
    return Boat.paper().with_water_columns().with_tank(damping=20.0, **tank), sea


@pytest.mark.parametrize("closure", ["instant", "at_rest"])
@pytest.mark.parametrize("tank", [
    # every effect on, default geometry; with the paper's 20 N/m spring the plate's mean
    # position is a mode slower than 400 periods under instant closures (residual 1.8e-5).
    # No tank header: with h_0 = 0.2 m the tank (m_p + rho A1 h = 4.9 t at mid-stroke)
    # outweighs this hull (4.4 t), the plate's drive (m - m_p - rho A1 h) z'' reverses and
    # the trough rule's check valves hold the plate still: no flow to audit
    {"stiffness": 2e3, "tank_header_m": 0.0},
    {"stiffness": 6e6, "tank_water_inertia": False, "plate_mass_kg": 0.0,
     "nozzle_length_m": 0.5},
])
def test_energy_audit_with_kinetic_energy(tank, closure, trough_rule):
    """Plate power + inertial power = damper + jet + orifice losses + closure losses + storage
    (spring and kinetic energy of plate and columns) to integrator accuracy, over the periodic
    orbit and over a transient window (where the storage terms do not vanish). The trough
    rule shuts each valve while its column flows: with instant closures that energy is
    destroyed and booked, with closures at rest the check valves stop the columns."""
    boat, sea = _case2(valve_closure=closure, **tank)
    st = periodic_steady_state(boat, sea, 0.5, trough_rule)
    assert st.converged
    assert st.audit["balance_error_rel"] < 1e-7
    assert st.means["jet_power"] > 0 and st.means["outlet_loss"] > 0
    res = simulate(boat, sea, trough_rule, speed=0.5, hold_speed=True, duration=7.3)
    audit = res.summary["energy_audit"]
    assert audit["balance_error_rel"] < 1e-7
    assert abs(audit["stored_energy_change_W"]) > 1e-3 * abs(audit["plate_power"])
    if closure == "instant":
        assert res.summary["events"]["closure"] > 0
        assert audit["closure_loss"] > 1e-3 * abs(audit["plate_power"])
    else:
        assert res.summary["events"]["check_close"] > 0
        assert res.summary["events"]["closure"] == 0 and audit["closure_loss"] == 0.0


@pytest.mark.parametrize("plate_mass", [0.0, 300.0])
def test_instant_closure_conserves_the_other_columns_momentum(plate_mass):
    """closure_jump: the closing column stops; the momentum conjugate to the other column's
    velocity (rho L_k A_k V_k + m_p (dz_t'/dV_k) z_t') is unchanged, and kinetic energy is only
    lost. Without plate mass the other column does not notice."""
    from wave_actuator_ocp.models.tank import closure_jump
    rho, a1, lo, li, a2, ai = 1025.0, 10.0, 0.585, 0.157, 0.0314, 0.0314
    vo, vi = 1.6, 0.9

    def zt_dot(v_o, v_i):
        return (a2 * v_o - ai * v_i) / a1

    def energy(v_o, v_i):
        return 0.5 * (rho * (lo * a2 * v_o**2 + li * ai * v_i**2) + plate_mass * zt_dot(v_o, v_i)**2)

    for close_out in (True, False):
        vo2, vi2 = closure_jump(plate_mass, a1, rho, lo, li, a2, ai, vo, vi, close_out,
                                not close_out)
        if close_out:
            assert vo2 == 0.0
            before = rho * li * ai * vi - plate_mass * (ai / a1) * zt_dot(vo, vi)
            after = rho * li * ai * vi2 - plate_mass * (ai / a1) * zt_dot(vo2, vi2)
        else:
            assert vi2 == 0.0
            before = rho * lo * a2 * vo + plate_mass * (a2 / a1) * zt_dot(vo, vi)
            after = rho * lo * a2 * vo2 + plate_mass * (a2 / a1) * zt_dot(vo2, vi2)
        assert after == pytest.approx(before, rel=1e-14)
        assert energy(vo2, vi2) < energy(vo, vi)
        if plate_mass == 0.0:
            assert (vi2 if close_out else vo2) == (vi if close_out else vo)


def test_stop_impact_is_booked(trough_rule):
    """Outlet always open, inlet shut: the plate is pumped onto the top stop; the column stops
    with it and its kinetic energy appears as impact loss, the audit still closes."""
    boat, sea = _case2(stiffness=0.0)
    sched = PhaseSchedule((0.0,), (1.0,), (0.0,))
    res = simulate(boat, sea, sched, speed=0.5, hold_speed=True, duration=30.0, zt0=0.48)
    ev = res.summary["events"]
    assert ev["stop_top"] + ev["stop_bottom"] > 0
    audit = res.summary["energy_audit"]
    assert audit["impact_loss"] > 0
    assert audit["balance_error_rel"] < 1e-7
    o = res.outputs
    assert o["zt"].max() <= boat.tank.stroke + 1e-12 and o["zt"].min() >= -1e-12
    assert o["V_out"].min() >= -1e-9 and o["V_in"].min() >= -1e-9  # check valves


def test_short_columns_tend_to_the_quasi_steady_law(trough_rule):
    """L -> 0 (plate mass and tank-water inertia off, spring neutral at 0): the period-mean
    thrust tends to the quasi-steady orifice law's, the gap shrinking with L."""
    boat, sea = _case2()
    qs = periodic_steady_state(boat.quasi_steady(), sea, 0.5, trough_rule).means["thrust"]
    gaps = []
    for length in (0.04, 0.01):
        b = boat.quasi_steady().with_tank(nozzle_length_m=length, inlet_length_m=length)
        gaps.append(abs(periodic_steady_state(b, sea, 0.5, trough_rule).means["thrust"] - qs))
    assert gaps[1] < 0.4 * gaps[0]
    assert gaps[1] / abs(qs) < 5e-3


def test_closure_loss_vanishes_with_the_columns(trough_rule):
    """Instant closures destroy the kinetic energy 1/2 rho L A V^2 of the column they stop, so
    the closure loss must vanish with L at least at first order (V stays bounded; it also falls
    here, as the quasi-steady flow at the rule's switch is ~0). Measured (trough rule, H 1.25 m,
    f 0.3 Hz, U 0.5 m/s): 0.375, 0.120, 0.0385, 0.0124 W at L = 0.08, 0.04, 0.02, 0.01 m
    (ratios 3.1-3.2), against 35-36 W of plate power."""
    boat, sea = _case2()
    loss = []
    for length in (0.04, 0.02, 0.01):
        b = boat.quasi_steady().with_tank(nozzle_length_m=length, inlet_length_m=length)
        st = periodic_steady_state(b, sea, 0.5, trough_rule)
        assert st.audit["balance_error_rel"] < 1e-7
        loss.append((st.means["closure_loss"], st.means["plate_power"]))
    assert all(a[0] >= 2.0 * b[0] > 0.0 for a, b in zip(loss, loss[1:]))
    assert loss[-1][0] < 1e-3 * loss[-1][1]


def test_tank_water_inertia_vanishes_without_water_above_the_plate(trough_rule):
    """rho h z'' vanishes with h = H_t - z_t + h_0: the switch is exact where h = 0, and the
    inertia output is -(m_p + rho A1 h) z'' z_t' (h_0 the tank header)."""
    boat, sea = _case2(stiffness=6e6)
    st = periodic_steady_state(boat, sea, 0.5, trough_rule)
    o, t = st.outputs, boat.tank
    h = t.stroke - o["zt"] + t.tank_header_m
    f_i = (t.plate_mass_kg + boat.water.density * t.plate_area * h) * o["z_ddot"]
    np.testing.assert_allclose(o["F_inertial"], f_i, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(o["inertia_power"], -f_i * o["zt_dot"], rtol=1e-12, atol=1e-9)


def test_hydraulic_parameters_are_validated():
    """Bad hydraulic parameters name the field and the range."""
    with pytest.raises(InputError, match="plate_mass_kg"):
        Boat().with_tank(plate_mass_kg=-1.0)
    with pytest.raises(InputError, match="inlet_length_m"):
        Boat().with_tank(nozzle_length_m=0.5, inlet_length_m=0.0)
    with pytest.raises(InputError, match="plate_mass_kg"):
        Boat().with_tank(nozzle_length_m=0.0, inlet_length_m=0.0, plate_mass_kg=10.0)
    with pytest.raises(InputError, match="spring_neutral_m"):
        Boat().with_tank(spring_neutral_m=0.6)
    with pytest.raises(InputError, match="valve_closure"):
        Boat().with_tank(valve_closure="slow")
    # the quasi-steady tank alone refuses the default plate mass, naming the way to it
    with pytest.raises(InputError, match=r"plate_mass_kg.*QUASI_STEADY"):
        Tank(nozzle_length_m=0.0)
    have = Boat.paper().tank.hydraulics()
    assert not Boat.paper().tank.inertial and {k: have[k] for k in QUASI_STEADY} == QUASI_STEADY
    assert Boat().quasi_steady().tank == Tank(**QUASI_STEADY) == Boat.paper().tank
    # the default tank: every effect on, the geometric values (WATER_COLUMNS)
    t = Boat().tank
    assert t == Tank() == Boat.paper().with_water_columns().tank
    assert t.inertial and t.tank_water_inertia and t.plate_mass_kg == DEFAULT_PLATE_MASS
    assert t.hydraulics()["valve_closure"] == "instant"  # the default
    assert t.nozzle_column_length == pytest.approx(0.5 + 0.85 * t.nozzle_radius)
    assert t.inlet_column_length == t.nozzle_column_length  # an inlet nozzle like the outlet
    assert Boat().with_tank(nozzle_length_m=0.5).tank.inlet_column_length == 0.5
    assert t.spring_neutral == pytest.approx(0.5 * t.stroke)
    assert t.tank_header_m == DEFAULT_TANK_HEADER


def test_study_valve_closure_key():
    """The [tank] key valve_closure reaches the tank; a bad value names the field."""
    from wave_actuator_ocp.studies.study import parse_study
    doc = {"study": {"name": "v"}, "tank": {"nozzle_length_m": 0.5, "valve_closure": "at_rest"},
           "sea_states": [{"case": 2}]}
    assert parse_study(doc).tank_changes()["valve_closure"] == "at_rest"
    doc["tank"]["valve_closure"] = "slow"
    with pytest.raises(InputError, match=r"tank\.valve_closure: must be instant or at_rest"):
        parse_study(doc)

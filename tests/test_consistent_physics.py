"""Consistent variant: orifice law, energy balance, stops, periodicity, convergence (on the
paper's published model, ``case.paper_boat``: its hull, the plate driven by F_w = m z'', the
quasi-steady tank)."""
from __future__ import annotations

import numpy as np
import pytest

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.simulation.consistent import cruise_speed, periodic_steady_state, simulate
from wave_actuator_ocp.simulation.valves import PhaseSchedule


def test_orifice_law_closed_form(case2, trough_rule):
    """With b_t = 0 and the outlet open, p = (F_w - c_t z_t)/A1 and T = 2 C^2 A2 p exactly."""
    boat = case2.paper_boat.with_tank(damping=0.0)
    st = periodic_steady_state(boat, case2.sea, 0.5, trough_rule)
    o, tank = st.outputs, boat.tank
    free = (o["u_out"] > 0) & (o["blocked"] == 0) & (o["F_net"] > 0)
    assert free.sum() > 50
    p_cf = o["F_net"][free] / tank.plate_area
    np.testing.assert_allclose(o["p"][free], p_cf, rtol=1e-12, atol=1e-9)
    t_cf = 2 * tank.discharge_coefficient**2 * tank.nozzle_area * p_cf
    np.testing.assert_allclose(o["thrust"][free], t_cf, rtol=1e-12, atol=1e-9)


def test_closed_valves_hold_the_plate(case2):
    """Both valves shut: no flow, the plate holds, p carries the whole net force."""
    shut = PhaseSchedule((0.0,), (0.0,), (0.0,))
    res = simulate(case2.paper_boat, case2.sea, shut, speed=1.0, hold_speed=True,
                   duration=10.0)
    assert np.ptp(res.outputs["zt"]) == 0.0
    np.testing.assert_allclose(res.outputs["p"] * case2.paper_boat.tank.plate_area,
                               res.outputs["F_net"], rtol=1e-12)


@pytest.mark.parametrize("speed", [0.3, 1.0])
def test_energy_balance_over_a_period(case2, trough_rule, speed):
    """Plate power = damper + jet + orifice losses (+ spring storage) within 0.1 %; and the
    exact quadratures agree with an independent trapezoid of the samples (a sampling check
    that would catch a wrong quadrature)."""
    boat = case2.paper_boat.with_tank(damping=2000.0, stiffness=2000.0)
    st = periodic_steady_state(boat, case2.sea, speed, trough_rule, samples=4000)
    assert st.audit["balance_error_rel"] < 1e-3
    assert st.means["jet_power"] > 0 and st.means["damper_loss"] > 0
    trap = np.trapezoid(st.outputs["plate_power"], st.t) / st.period_s
    assert abs(trap - st.means["plate_power"]) / st.means["plate_power"] < 1e-2


def test_stops_bound_the_plate(case2):
    """A schedule pumping out more than it takes in drives the plate onto the top stop; it
    never passes it and no flow passes while it rests there."""
    import math
    sched = PhaseSchedule((0.0, math.pi, 1.5 * math.pi), (0.0, 1.0, 1.0), (0.0, 0.0, 1.0))
    boat = case2.paper_boat
    st = periodic_steady_state(boat, case2.sea, 0.5, sched)
    o = st.outputs
    assert st.converged
    assert o["zt"].max() <= boat.tank.stroke + 1e-12 and o["zt"].min() >= -1e-12
    assert o["zt"].max() > boat.tank.stroke - 1e-9  # it reached the stop
    on = o["blocked"] > 0
    assert on.any() and np.all(o["Q_out"][on] == 0.0) and np.all(o["Q_in"][on] == 0.0)
    # periodic orbit: what leaves comes back (the plate returns to where it started)
    assert abs(st.means["Q_out"] - st.means["Q_in"]) <= 1e-9


@pytest.mark.parametrize("start_deg", [0.0, 135.0, 180.0, 225.0])
def test_volume_balance_with_stiff_spring_and_big_nozzle(start_deg):
    """Half-wave rules with a large nozzle and a stiff spring leave and rest on the stops
    within the period; the periodic orbit must still return all the water it expels."""
    import math
    from wave_actuator_ocp.models import SeaState
    a, w = math.radians(start_deg), math.pi
    cuts = sorted({0.0, *((x % (2 * math.pi)) for x in (a, a + w))})
    mids = [(c + e) / 2 for c, e in zip(cuts, cuts[1:] + [2 * math.pi])]
    out = [float((m - a) % (2 * math.pi) < w) for m in mids]
    sched = PhaseSchedule.from_arrays(cuts, out, [1.0 - x for x in out])
    boat = Boat.paper().with_tank(nozzle_radius=0.5, stiffness=500.0)
    st = periodic_steady_state(boat, SeaState(2.0, 0.25), 0.6, sched)
    assert st.converged
    assert abs(st.means["Q_out"] - st.means["Q_in"]) <= 1e-6 * max(st.means["Q_out"], 1e-3)
    assert st.audit["balance_error_rel"] < 1e-6


def test_periodic_steady_state_is_periodic(case2, trough_rule):
    st = periodic_steady_state(case2.paper_boat, case2.sea, 0.6, trough_rule)
    assert st.converged and st.periodicity_residual < 1e-6
    o = st.outputs
    for name in ("z", "z_dot", "zt"):
        assert abs(o[name][-1] - o[name][0]) <= 1e-6 * max(np.ptp(o[name]), 1e-3)


def test_tolerance_refinement_converges(case2, trough_rule):
    """Mean thrust converges as the integrator tolerance tightens."""
    boat, sea = case2.paper_boat, case2.sea
    t = [periodic_steady_state(boat, sea, 0.6, trough_rule, rtol=r).means["thrust"]
         for r in (1e-5, 1e-7, 1e-9, 1e-11)]
    errs = [abs(x - t[-1]) for x in t[:-1]]
    assert errs[0] >= errs[1] >= errs[2]
    assert errs[2] / abs(t[-1]) < 1e-7


def test_cruise_speed_balances_thrust_and_resistance(case2, trough_rule):
    """At the cruise speed, mean thrust = R(U); tenths of a m/s with the paper's nozzle."""
    cr = cruise_speed(case2.paper_boat, case2.sea, trough_rule)
    assert 0.1 < cr.speed < 1.5
    assert abs(cr.mean_thrust - cr.resistance) < 1e-4 * cr.resistance


def test_paper_rule_is_out_of_phase_in_the_consistent_model(case2, trough_rule):
    """The plate force m z'' peaks in the trough below heave resonance, so the paper's
    crest-outlet rule gives (almost) no thrust here, and its trough mirror does."""
    boat, sea = case2.paper_boat, case2.sea
    paper = periodic_steady_state(boat, sea, 0.6).means["thrust"]
    trough = periodic_steady_state(boat, sea, 0.6, trough_rule).means["thrust"]
    assert trough > 100 * abs(paper)


def test_surge_accelerates_towards_cruise(case2, trough_rule):
    """With surge, from rest the boat speeds up; from above cruise it slows down."""
    boat, sea = case2.paper_boat, case2.sea
    up = simulate(boat, sea, trough_rule, speed=0.05, duration=20.0)
    down = simulate(boat, sea, trough_rule, speed=2.0, duration=20.0)
    assert up.summary["final_speed_m_s"] > 0.1
    assert down.summary["final_speed_m_s"] < 1.9


def test_energy_balance_with_surge_window(case2, trough_rule):
    """Over an arbitrary window the audit closes with the spring energy change included."""
    boat = case2.paper_boat.with_tank(stiffness=3000.0)
    res = simulate(boat, case2.sea, trough_rule, speed=0.5, duration=7.3)
    assert res.summary["energy_audit"]["balance_error_rel"] < 1e-6

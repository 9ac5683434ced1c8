"""The OCP with water-column states: spring at resonance, closures at rest, verification."""
from __future__ import annotations

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.ocp.columns_guess import tuned_stiffness


#: Effective column length (m) of a bare hole of the nozzle's radius in the hull bottom,
#: pi r / 2: the inlet the mesh-convergence figures below were measured with (with the
#: default inlet, a nozzle like the outlet, 40 intervals land on another local optimum).
BARE_HOLE_INLET = 0.5 * np.pi * 0.1
#: The mesh of the shared optima and of the closure-law comparisons below (not of the
#: limit and convergence studies, which state their own). Their optima are those of 40 to the
#: figures the checks use, in about half the time: measured at 20 / 40 intervals, c_t free
#: 0.693065 / 0.693064 m/s at 6.0883e6 N/m both, closures at rest 0.688097 / 0.688095, c_t = 0
#: 0.52740 / 0.52657, verify's cruise-speed error 2.2e-7 / 9.4e-7, the energy balance 3.5e-6
#: / 2.2e-6; geometric columns at c_t = 0 (ablation) 0.497252 / 0.497248 (instant) and
#: 0.494470 / 0.494469 (at rest).
INTERVALS = 20


def _columns_boat():
    """Case 2's paper boat (its hull constants, hull force) with a 0.5 m nozzle column, the
    inlet nozzle like it and the spring centred mid-stroke."""
    return wao.paper_case(2).paper_boat.with_water_columns().with_tank(
        nozzle_length_m=0.5, tank_water_inertia=False, plate_mass_kg=0.0)


@pytest.fixture(scope="module")
def columns_optimum():
    """Case 2, 0.5 m nozzle column, tank-water inertia and plate mass off, c_t free, from the
    relaxed start (the properties below are the relaxed start's; the seed's are in
    tests/test_seed_pipeline.py)."""
    return wao.optimize(wao.paper_case(2).sea, boat=_columns_boat(), intervals=INTERVALS,
                        starts="relaxed")


@pytest.fixture(scope="module")
def soft_spring_optimum():
    """The same with c_t fixed at 0, from the relaxed start (reached by continuation from
    the free-c_t polish)."""
    return wao.optimize(wao.paper_case(2).sea, boat=_columns_boat(), intervals=INTERVALS,
                        c_t_bounds=(0.0, 0.0), starts="relaxed")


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
    collocated optimum (cruise speed within 1 %). Not vacuously: the periodic state, the mean
    thrust, the energy balance, the simulated cruise speed and its reach are counted checks."""
    check = wao.verify(columns_optimum, surge=False)
    assert check.passed, check
    for name in ("periodic_steady_state", "mean_thrust", "energy_balance", "cruise_speed",
                 "reach"):
        assert check.checks[name].get("counted", True) and check.checks[name]["ok"], name
    assert check.checks["cruise_speed"]["rel_error"] <= 0.01


def test_scalar_decisions_start_inside_their_bounds():
    """A solution read back from IPOPT may sit its bound relaxation outside a bound (c_t =
    -0.1 N/m at 0 once broke the polish: a Tank rejects c_t < 0); decisions are clipped."""
    from wave_actuator_ocp.ocp.solve import ScalarDecisions
    d = ScalarDecisions(6.5, -0.1, 0.049, (0.0, 6.0), (0.0, 5e7), (0.05, 0.5))
    assert (d.speed, d.c_t, d.radius) == (6.0, 0.0, 0.05)
    assert ScalarDecisions(0.3, 4e6, 0.1, (0.0, 6.0), (0.0, 5e7), (0.1, 0.1)).c_t == 4e6


def _limit_boat(length: float):
    """Case 2's boat (paper hydrodynamics, hull force) with the quasi-steady tank, plus nozzle
    and inlet columns of ``length`` (m): tank-water inertia and plate mass off, spring neutral
    at z_t = 0, so that ``length`` -> 0 is exactly the quasi-steady model."""
    boat = wao.paper_case(2).paper_boat
    return boat if length == 0.0 else boat.with_tank(nozzle_length_m=length,
                                                     inlet_length_m=length)


def test_short_columns_tend_to_the_quasi_steady_optimum():
    """The optimised cruise speed (c_t free, 40 intervals) with columns of length L tends to
    the quasi-steady optimum (0.6802 m/s) linearly in L (docs/model.md 4c).

    Measured (40 intervals, instant closures): U(0.08, 0.04 m) = 0.666311, 0.673481 m/s (c_t*
    = 113 and 4862 N/m), errors 0.01389, 0.00672: local order 1.05. (On the code of 15
    December, c_t* = 0: U(0.32, 0.16, 0.08, 0.04 m) = 0.58187, 0.64515, 0.66674, 0.67447 m/s,
    local orders 1.49, 1.38, 1.23, approaching 1 from above: an O(L^2) remainder; with
    closures at rest 1.27, 1.21, 1.04.) So the order observed between L = 0.08 and 0.04 m
    must be 1 within 0.25, and the first-order (Richardson) extrapolation 2 U(L/2) - U(L)
    must then meet the quasi-steady optimum within |2 - 2^p| e(L/2) <= 0.4 e(L/2) for p in
    [0.75, 1.25]."""
    case = wao.paper_case(2)
    u = {}
    for length in (0.0, 0.08, 0.04):
        res = wao.optimize(case, _limit_boat(length), intervals=40)
        assert res.success and res.outcome == "optimal", (length, res.status)
        u[length] = res.cruise_speed_m_s
    assert u[0.0] == pytest.approx(0.6802, abs=5e-5)  # the quasi-steady optimum, as stated
    e1, e2 = u[0.0] - u[0.08], u[0.0] - u[0.04]
    assert e1 > e2 > 0.0  # the columns cost speed, less for shorter ones
    order = np.log2(e1 / e2)
    assert abs(order - 1.0) <= 0.25, order
    assert abs(2.0 * u[0.04] - u[0.08] - u[0.0]) <= 0.4 * e2


def test_mesh_convergence_with_column_states():
    """Case 2, 0.5 m nozzle column, a bare hole as inlet, closures at rest, c_t held at
    6e6 N/m: the polished
    cruise speed converges with the interval count N at the order of Radau IIA with 3 points,
    2 * 3 - 1 = 5 (the switches are free, so every stage is smooth).

    c_t is held in a 6 N/m window rather than fixed: a fixed c_t is reached by continuation
    from the free-c_t polish, and both land on mesh-dependent local optima (free: 0.62952 m/s
    at 3.80e6 N/m at 40 and 160 intervals, 0.63455 at 4.50e6 at 80; fixed 6e6: 0.59651 at 20
    and 40, 0.62686 at 80). Held at 6e6 the polish runs directly and stays on one optimum
    from 40 intervals on. Measured: U(40, 80, 160) = 0.59651307482, 0.59651272277,
    0.59651271069 m/s, differences 3.5e-7 and 1.2e-8 (order 4.86; 20 intervals reach the same
    optimum; the 1e-9 spread between runs is IPOPT's tolerance). (On the code of 15 December
    the three gave 0.626862763, 0.626862597, 0.626862593 m/s, order 5.7, and 20 intervals an
    unstable 0.0549 m/s.) The observed order must be at
    least 4 (a first-order error in the switch placement would give 1) and the Richardson
    estimate of the error left at N = 160 below 1e-8 m/s."""
    case = wao.paper_case(2)
    boat = case.paper_boat.with_water_columns().with_tank(
        nozzle_length_m=0.5, tank_water_inertia=False, plate_mass_kg=0.0, stiffness=6e6,
        valve_closure="at_rest", inlet_length_m=BARE_HOLE_INLET)
    u, structure = {}, {}
    for n in (40, 80, 160):  # a factor 2 apart: no polish mesh is reused across them
        res = wao.optimize(case, boat, intervals=n, c_t_bounds=(6e6, 6e6 + 6.0))
        assert res.success and res.outcome == "optimal", (n, res.status)
        u[n] = res.cruise_speed_m_s
        structure[n] = [t["valve"] for t in res.timing]  # the open arcs per valve
    assert structure[40] == structure[80] == structure[160]  # one switching structure
    d1, d2 = abs(u[40] - u[80]), abs(u[80] - u[160])
    order = np.log2(d1 / d2)
    assert order >= 4.0, (order, u)
    assert d2 / (2.0**order - 1.0) < 1e-8


def test_mesh_convergence_with_instant_closures():
    """The default closure law (instant: each stage boundary that shuts a valve stops its
    column, the jump exact in the NLP), c_t free: one switching structure and the cruise speed
    settled to the solver's resolution between 80 and 100 intervals. Measured: U(80, 100, 120)
    = 0.69462923298, 0.69462923285, 0.69462923223 m/s at c_t = 6.669e6 N/m (+-1 N/m: the optimum is
    flat in c_t, IPOPT's tolerance sets the last digits); a first-order error in the closure
    jump would leave ~1e-4. (At 20 and 40 intervals the relaxed problem leads the polish to
    another local optimum, 0.693065 m/s at 6.09e6 N/m; at 160 the instant relaxed problem
    stops at the iteration limit and the at-rest one takes over, 0.69462923 m/s:
    ocp/README.md.) The relaxed start alone (the check-valve seed's polish lands on the
    other local optimum at 80 intervals, 0.69177 m/s)."""
    case = wao.paper_case(2)
    u, structure = {}, {}
    for n in (80, 100):
        res = wao.optimize(case, _columns_boat(), intervals=n, starts="relaxed")
        assert res.success and res.outcome == "optimal", (n, res.status)
        u[n] = res.cruise_speed_m_s
        structure[n] = [t["valve"] for t in res.timing]
    assert structure[80] == structure[100]
    assert abs(u[80] - u[100]) < 1e-7, u


def test_instant_closure_beats_closure_at_rest(columns_optimum):
    """Shutting a flowing column costs its kinetic energy, but the at-rest law is a restriction
    of the instant one (every schedule that shuts only at rest is also instant-feasible, with
    no energy lost), so the instant optimum is at least as fast; the OCP's period means book
    the destroyed energy and the audit closes to the collocation error."""
    res_rest = wao.optimize(wao.paper_case(2).sea,
                            boat=_columns_boat().with_tank(valve_closure="at_rest"),
                            intervals=INTERVALS)
    assert res_rest.success and res_rest.outcome == "optimal"
    assert columns_optimum.cruise_speed_m_s > res_rest.cruise_speed_m_s
    m = columns_optimum.metrics
    assert m["closure_loss_W"] > 1e-3 * m["plate_power_W"]
    assert res_rest.metrics["closure_loss_W"] == 0.0
    assert m["energy_balance_error_rel"] < 1e-4


def test_instant_closures_never_below_closures_at_rest_with_a_fixed_spring():
    """Every schedule of the at-rest law is feasible for the instant law, so the instant
    optimum must not be slower. With c_t fixed the continuation alone ended below it (paper
    Case 2, geometric columns, c_t = 0, 40 intervals: 0.4826 against 0.4945 m/s); the polish
    restarted from the at-rest optimum reaches 0.4963 m/s. At :data:`INTERVALS` intervals
    the two optima are those of 40 (module text) in less than half the time (the at-rest
    law's continuation: 3.5 s of CPU against 17 s)."""
    case = wao.paper_case(2)
    from wave_actuator_ocp.studies.ablation import configured_boat
    boat = configured_boat(case.paper_boat, {"nozzle_length_m": None, "inlet_length_m": None})
    soft = boat.with_tank(stiffness=0.0)
    inst = wao.optimize(case, soft, intervals=INTERVALS, c_t_bounds=(0.0, 0.0))
    rest = wao.optimize(case, soft.with_tank(valve_closure="at_rest"), intervals=INTERVALS,
                        c_t_bounds=(0.0, 0.0))
    assert inst.outcome == rest.outcome == "optimal"
    assert inst.cruise_speed_m_s >= rest.cruise_speed_m_s * (1 - 1e-9)
    assert inst.c_t == rest.c_t == 0.0


def test_fixed_soft_spring_by_continuation(columns_optimum, soft_spring_optimum):
    """c_t fixed at 0: the polish follows c_t down from the free optimum (a stage may vanish on
    the way, a switch may cross tau = 0), converges, loses speed against the tuned spring,
    and the simulator reproduces it."""
    res = soft_spring_optimum
    assert res.success and res.c_t == 0.0
    assert res.solver["c_t_continued_from_N_per_m"] == pytest.approx(columns_optimum.c_t)
    assert res.cruise_speed_m_s < columns_optimum.cruise_speed_m_s
    check = wao.verify(res, surge=False)
    assert check.passed, check


def test_failed_instant_relaxed_problem_falls_back_to_closures_at_rest(monkeypatch,
                                                                       columns_optimum):
    """When the instant law's relaxed problem does not converge (Case 2 at 160 intervals: the
    iteration limit), the relaxed problem of the at-rest law suggests the switching structure
    and the instant polish follows; the failed solve is counted, the result says so. Here the
    first relaxed solve is made to fail."""
    from dataclasses import replace

    import wave_actuator_ocp.ocp.relaxed_start as opt
    real_run, calls = opt.run, []

    def failing_first(nlp, *args, **kw):
        sol = real_run(nlp, *args, **kw)
        calls.append(nlp)
        if len(calls) == 1:
            return replace(sol, success=False, status="Maximum_Iterations_Exceeded")
        return sol
    monkeypatch.setattr(opt, "run", failing_first)
    res = wao.optimize(wao.paper_case(2).sea, boat=_columns_boat(), intervals=INTERVALS,
                       starts="relaxed")
    assert res.success and res.outcome == "optimal"
    assert res.solver["relaxed_with_closures_at_rest"] is True
    assert calls[1].model.boat.tank.valve_closure == "at_rest"
    assert res.boat.tank.valve_closure == "instant"
    assert res.iterations > columns_optimum.iterations  # the failed solve is in the totals
    assert res.cruise_speed_m_s >= 0.69

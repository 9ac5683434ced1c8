"""The outer-convexified relaxed start of the whole tank (ocp/convexified.py, docs §5b)."""
from __future__ import annotations

import json
import math

import casadi as ca
import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.models import regular_wave
from wave_actuator_ocp.models.dynamics import (COLUMN_MODES, CONSISTENT_OUTPUTS,
                                               consistent_model, hydraulic_vector, sea_vector,
                                               tank_vector)
from wave_actuator_ocp.models.layout import COLLOCATED_COLUMNS, STATE_COLUMNS
from wave_actuator_ocp.ocp import convexified as cv
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.polish import guess_from_state, schedule_from_timing
from wave_actuator_ocp.ocp.seed import check_valve_seed
from wave_actuator_ocp.ocp.solve import nlp_parameters, scalar_decisions

#: The convexified start's mesh. 12 intervals: the relaxed NLP and its rounding solves take
#: 2-3 s instead of 10-18 s at 24, and the checks below are no weaker there. The weights'
#: bounds and sum and the rounding's one-interval bound hold on any grid; the bound check is
#: tighter, since the relaxed optimum grows with the grid's freedom while the polish (free
#: switching instants) does not: measured relaxed / rounded / polished 0.38758 / 0.38660 /
#: 0.38706 (at rest) and 0.38758 / 0.38740 / 0.38715 (instant) at 12 intervals against
#: 0.39187 / 0.39122 / 0.38707 and 0.39187 / 0.39194 / 0.38716 at 24, so the polish sits
#: 0.11-0.13 % below the relaxed optimum at 12 (1.2 % at 24), one interval is fractional.
#: The whole-tank solves below (starts "all" and "relaxed", 20 intervals before) converge at
#: 12 to the same polish, 0.38715 and 0.38736 m/s, under a relaxed optimum of 0.38758 (at 20:
#: 0.38737 under 0.39226), in three quarters of the time.
INTERVALS = 12


@pytest.fixture(scope="module")
def at_rest():
    """Paper Case 1 with the whole tank, valves closing at rest (where the relaxation is a
    bound), and its sea."""
    case = wao.paper_case(1)
    boat = wao.case_boat(case).with_water_columns().with_tank(valve_closure="at_rest")
    return case, boat, regular_wave(case.sea)


@pytest.fixture(scope="module", params=["at_rest", "instant"])
def start(request, at_rest):
    """The convexified start from the check-valve orbit (as ocp.starts), :data:`INTERVALS`
    intervals, for valves closing at rest (no closure jumps) and instantly (with them)."""
    _, boat, sea = at_rest
    boat = boat.with_tank(valve_closure=request.param)
    cfg = OcpConfig(intervals=INTERVALS)
    dec = scalar_decisions(boat, sea, cfg, 0.3, False)
    seed = check_valve_seed(boat, sea, dec.c_t_bounds)
    dec.c_t, dec.speed = seed.c_t, seed.speed_m_s
    return cv.convexified_start(boat, nlp_parameters(boat, sea, cfg), dec, cfg, 0.0,
                                guess_from_state(seed.state,
                                                 schedule_from_timing(seed.timing, 2)))


def test_weights_are_convex_on_every_interval(start):
    assert start.relaxed.success
    w = np.asarray(start.relaxed_ev["start_u"])  # (4, intervals)
    assert w.shape == (len(COLUMN_MODES), INTERVALS)
    # IPOPT's bound relaxation and constraint tolerance (1e-8) with a margin
    assert np.all(w > -1e-6) and np.all(w < 1 + 1e-6)
    assert np.allclose(w.sum(axis=0), 1.0, atol=1e-7)
    # sum-up rounding: one whole mode per interval, each mode's rounded time within one
    # interval of its relaxed time (the rounding's bound on a uniform grid)
    modes = cv.sum_up_rounding(w.T)
    for m in range(len(COLUMN_MODES)):
        assert abs(np.sum(modes == m) - w[m].sum()) <= 1.0 + 1e-9


def _solve_algebraic(model, x, theta, speed, u, c_t, radius, p):
    """The convexified point model's algebraic variables solved (the residuals are linear in
    them) and its (xdot, y) there."""
    z = ca.SX.sym("z", model.n_z)
    xdot, res, y = model.evaluate(ca.DM(x), z, theta, speed, ca.DM(u), c_t, radius, ca.DM(p))
    jac = ca.Function("j", [z], [ca.jacobian(res, z), res])
    a, r0 = (np.asarray(v) for v in jac(np.zeros(model.n_z)))
    zsol = np.linalg.solve(a, -r0.ravel())
    out = ca.Function("o", [z], [xdot, y])(zsol)
    return np.asarray(out[0]).ravel(), np.asarray(out[1]).ravel()


@pytest.mark.parametrize("mode", range(len(COLUMN_MODES)))
def test_binary_weights_give_the_exact_mode_law(at_rest, mode):
    """With one mode's weight 1 the convexified dynamics are that mode's exact law (the
    simulator's closed form, u = 0 or 1): a shut column at rest stays at rest, an open one
    follows the orifice law. The collocated form smooths |V| with eps = 1e-3 m/s, so they
    agree to ~(eps / V)^2 = 1e-6 relative at V ~ 1 m/s."""
    _, boat, sea = at_rest
    cfg = OcpConfig()
    p = nlp_parameters(boat, sea, cfg)
    c_t, radius, speed, theta = 1.2e7, boat.tank.nozzle_radius, 0.6, 1.1
    o, i = COLUMN_MODES[mode]
    x = np.array([0.05, -0.3, 0.2, 1.3 if o else 0.0, 0.9 if i else 0.0])
    model = cv.ConvexifiedModel(boat, cv.CLOSING_TIME_S)
    w = np.eye(len(COLUMN_MODES))[mode]
    xdot, y = _solve_algebraic(model, x, theta, speed, w, c_t, radius, p)
    tb = boat.with_tank(stiffness=c_t)
    x7 = STATE_COLUMNS.pack(**COLLOCATED_COLUMNS.unpack(x), theta=theta, speed=speed)
    xe, ye = consistent_model(boat).inertial_rhs(x7, [float(o), float(i)], sea_vector(sea),
                                                 tank_vector(tb.tank), hydraulic_vector(tb.tank),
                                                 0.0, 0.0)
    xe = np.asarray(xe).ravel()[[STATE_COLUMNS.index(n) for n in COLLOCATED_COLUMNS.names]]
    assert np.allclose(xdot, xe, rtol=1e-4, atol=1e-6)
    k = CONSISTENT_OUTPUTS.index("thrust")
    assert math.isclose(y[k], float(np.asarray(ye).ravel()[k]), rel_tol=1e-4, abs_tol=1e-6)


def test_a_shut_flowing_column_follows_the_closing_law(at_rest):
    """Both valves shut, both columns flowing: V' = -V / tau_c for each."""
    _, boat, sea = at_rest
    p = nlp_parameters(boat, sea, OcpConfig())
    x = np.array([0.0, 0.1, 0.3, 2.0, 0.5])
    xdot, _ = _solve_algebraic(cv.ConvexifiedModel(boat, 0.05), x, 0.3, 0.5,
                               np.eye(4)[3], 1e7, boat.tank.nozzle_radius, p)
    assert np.allclose(xdot[3:], -x[3:] / 0.05, rtol=1e-9)


def test_relaxed_bounds_rounded_and_polished_where_it_is_a_bound(start):
    """Closures at rest (no jumps) or instant (with the convexified jumps): the relaxed
    optimum is an upper bound. The rounded schedule (the same grid) and the polish (free
    switching instants, its own mesh, the tank's closure law) stay below it; the polish's
    margin is the collocation error and the grid's resolution (a switch moves off the grid),
    bounded here by ocp.convexified.BOUND_RTOL (0.1 %)."""
    assert start.bound and start.is_bound()
    rel, rnd = start.relaxed_objective, start.rounded_objective
    pol = float(start.polished.ev["objective"])
    assert start.polished.sol.success
    # the relaxed NLP is not convex: its optimum may sit a little below a point of it (the
    # rounded schedule, measured 1.6e-4 relative at 24 intervals, instant closures; at 12
    # both rounded schedules are below it), within BOUND_RTOL
    assert rel >= rnd * (1 - cv.BOUND_RTOL)
    assert rel >= pol * (1 - cv.BOUND_RTOL)
    assert 0.0 <= start.fractional <= 1.0
    rec = start.record()
    assert rec["bound"] is True and rec["rounding_gap"] == pytest.approx(rel - rnd)


def test_without_closure_jumps_instant_closures_are_no_bound(at_rest):
    _, boat, _ = at_rest
    instant = boat.with_tank(valve_closure="instant")
    ok, note = cv.bound_status(instant, jumps=False)
    assert not ok and "instant" in note
    assert cv.bound_status(instant)[0] and cv.bound_status(boat)[0]


class _Rows:
    """The part of PeriodicNlp that a boundary jump uses (variables and rows)."""

    def __init__(self):
        self.syms, self._lbg_rows = [], []

    def _add(self, group, size):
        self.syms.append(ca.SX.sym(group, size))
        return self.syms[-1]

    def _grow(self, group, start, size):
        pass

    def _rows(self, expr, n, lo=0.0, hi=0.0):
        self._lbg_rows += [lo] * n


def test_closure_jumps_hold_the_instant_closures_and_only_dissipate(at_rest):
    """A vertex of the convexified jump is the instant closure (models.tank.closure_jump,
    plate mass coupling the columns); any convex weight loses kinetic energy (the loss >= 0
    to rounding, 1e-9 J on ~100 J)."""
    from wave_actuator_ocp.models.tank import closure_jump, kinetic_energy
    _, boat, sea = at_rest
    p = nlp_parameters(boat, sea, OcpConfig())
    model = cv.ConvexifiedJumpModel(boat, cv.CLOSING_TIME_S)
    rows = _Rows()
    x = ca.SX.sym("x", 5)
    x_out, lost = model.boundary_jump(rows, x, boat.tank.nozzle_radius, ca.DM(p))
    fn = ca.Function("jump", [x, rows.syms[0]], [x_out, lost])
    t, rho = boat.tank, boat.water.density
    h = t.hydraulics()
    xv = np.array([0.0, 0.2, 0.3, 2.0, 1.5])
    for k, (c_out, c_in) in enumerate(cv.CLOSURES):
        xo, e = (np.asarray(v).ravel() for v in fn(xv, np.eye(3)[k]))
        vo, vi = closure_jump(h["plate_mass_kg"], t.plate_area, rho, h["nozzle_length_m"],
                              h["inlet_length_m"], t.nozzle_area, t.inlet_area_m2, 2.0, 1.5,
                              c_out, c_in)
        assert np.allclose(xo, [0.0, 0.2, 0.3, vo, vi], rtol=1e-12, atol=1e-12)

        def energy(a, b):
            return kinetic_energy(rho, h["plate_mass_kg"], h["nozzle_length_m"],
                                  h["inlet_length_m"], t.nozzle_area, t.inlet_area_m2, a, b,
                                  (t.nozzle_area * a - t.inlet_area_m2 * b) / t.plate_area)
        assert e[0] == pytest.approx(energy(2.0, 1.5) - energy(vo, vi), rel=1e-9)
    rng = np.random.default_rng(1)
    for lam in rng.dirichlet(np.ones(4), size=50)[:, :3]:
        assert float(fn(xv, lam)[1]) >= -1e-9


def test_the_record_in_schedule_json(at_rest, tmp_path):
    """``starts = "all"``, the default (instant) closures: the seed's polish and the
    convexified start, the latter recorded with its bound in solver.starts and
    metrics.convexified_bound of schedule.json."""
    from wave_actuator_ocp.ocp.optimize import write_outputs
    case, boat, _ = at_rest
    res = wao.optimize(case, boat.with_tank(valve_closure="instant"), intervals=INTERVALS,
                       starts="all")
    write_outputs(res, tmp_path, plot=False)
    data = json.loads((tmp_path / "schedule.json").read_text()) if res.success else \
        json.loads((tmp_path / "failed.json").read_text())
    starts = data["solver"]["starts"]
    assert [s["start"] for s in starts] == ["seed", "relaxed"]
    rec = starts[1]
    assert rec["form"] == "outer convexification" and rec["bound"] is True
    assert 0.0 <= rec["fractional_share"] <= 1.0
    assert rec["relaxed_objective"] >= rec["rounded_objective"] * (1 - cv.BOUND_RTOL)
    bound = data["metrics"]["convexified_bound"]
    assert bound["objective"] == pytest.approx(rec["relaxed_objective"])
    assert data["metrics"]["check_valve_seed"]["speed_m_s"] > 0.0
    if rec.get("relaxed_ge_polished") is not None:  # the check recorded with the polish
        assert rec["relaxed_ge_polished"] == (rec["relaxed_objective"] >= rec["objective"])


def test_the_relaxed_start_alone_takes_the_check_valve_orbit_as_its_guess(at_rest):
    """:func:`ocp.starts.optimize_whole_tank` with ``starts = "relaxed"``: the convexified
    start only (the seed computed as its guess, not polished), kept."""
    from wave_actuator_ocp.ocp.starts import optimize_whole_tank
    _, boat, sea = at_rest
    res = optimize_whole_tank(boat, sea, OcpConfig(intervals=INTERVALS, starts="relaxed"))
    assert res.success
    assert [s["start"] for s in res.solver["starts"]] == ["relaxed"]
    assert res.solver["start_kept"] == "relaxed"
    assert res.metrics["check_valve_seed"] is not None
    assert res.relaxed_objective >= res.bangbang_objective * (1 - cv.BOUND_RTOL)


def test_a_failed_convexified_problem_falls_back_to_the_fractional_relaxed_start(
        at_rest, monkeypatch):
    """If the convexified relaxed problem does not converge, the fractional-opening relaxed
    start is solved in its place, recorded as the fallback and as no bound."""
    from dataclasses import replace

    import wave_actuator_ocp.ocp.starts as starts
    real = starts.convexified_start

    def failing(*args, **kw):
        out = real(*args, **kw)
        out.relaxed = replace(out.relaxed, success=False, status="Maximum_Iterations_Exceeded")
        out.polished = None
        return out
    monkeypatch.setattr(starts, "convexified_start", failing)
    _, boat, sea = at_rest
    res = starts.optimize_whole_tank(boat, sea, OcpConfig(intervals=INTERVALS, starts="all"))
    rec = res.solver["starts"][1]
    assert rec["start"] == "relaxed" and "fallback" in rec and rec["bound"] is False
    assert rec["convexified"]["relaxed_status"] == "Maximum_Iterations_Exceeded"
    assert "convexified_bound" not in res.metrics

"""The non-causal optimum with the whole tank (ocp.noncausal_tank), its window OCP
(ocp.window_tank) and the forced valve modes it collocates (models.dynamics)."""
import numpy as np
import pytest

from wave_actuator_ocp.models import Boat, InputError
from wave_actuator_ocp.models.dynamics import (COLUMN_MODES, CONSISTENT_OUTPUTS, column_modes,
                                               forced_column_modes, hydraulic_vector,
                                               sea_vector, tank_vector)
from wave_actuator_ocp.models.layout import FORCING
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.models.waves import RegularWave

#: The test's coarse control grid and short windows (the defaults are 0.1 s and 20 s + 5 s)
H, WINDOW, OVERLAP, RECORD, RAMP = 0.2, 10.0, 2.0, 20.0, 5.0


@pytest.fixture(scope="module")
def sea():
    return SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=60.0)


@pytest.fixture(scope="module")
def optimum(sea):
    from wave_actuator_ocp.ocp.noncausal_tank import non_causal_tank
    seen = []
    nc = non_causal_tank(Boat(), sea, None, duration=RECORD, ramp_s=RAMP, pilot_s=0.0, h=H,
                         window_s=WINDOW, overlap_s=OVERLAP, iterations=1,
                         progress=lambda i, n, rep: seen.append((i, n)))
    return nc, seen


@pytest.mark.parametrize("mode", range(len(COLUMN_MODES)))
def test_forced_mode_is_the_phase_mode_with_the_regular_seas_forcing(mode):
    """At one instant of a regular wave, the forced valve mode given the forcing that the
    phase-based mode computes there (the wave, the hull's heave and the plate force are among
    its outputs) returns the same rates, residuals and outputs (omega_e aside: a forced form
    reports 0): both are one algebra with the wave supplied two ways."""
    boat = Boat()
    reg = RegularWave(0.5, 0.25)
    x5 = np.array([0.03, -0.2, 0.31, 1.7, 0.4])  # z, z', z_t, V_out, V_in
    z = np.array([2.0e3, 3.0, -1.0])  # p, V_out', V_in'
    args = (tank_vector(boat.tank), hydraulic_vector(boat.tank), 1e-3, 0.1)
    xd, res, y = (np.asarray(v).ravel() for v in column_modes(boat)[mode](
        x5, z, 1.1, 0.6, sea_vector(reg), *args))
    ix = CONSISTENT_OUTPUTS.index
    forcing = FORCING.pack(zeta=y[ix("zeta")], zeta_dot=y[ix("zeta_dot")],
                           zeta_ddot=y[ix("zeta_ddot")], z=x5[0], z_dot=x5[1],
                           z_ddot=y[ix("z_ddot")], Fw=y[ix("Fw")])
    xf, rf, yf = (np.asarray(v).ravel() for v in forced_column_modes(boat)[mode](
        x5[2:], z, 0.6, forcing, *args))
    assert np.abs(y).max() > 0 and np.abs(xd).max() > 0
    np.testing.assert_allclose(xf, xd[2:], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(rf, res, rtol=1e-9, atol=1e-9)
    keep = [i for i, n in enumerate(CONSISTENT_OUTPUTS) if n != "omega_e"]
    np.testing.assert_allclose(yf[keep], y[keep], rtol=1e-9, atol=1e-12)


def test_forcing_on_the_path_is_the_simulators_in_the_forcing_layout(sea):
    """The window OCP's forcing (ocp.horizon_window.forcing_on_path) at the last Radau point
    of each interval (tau = 1, the interval's end) is the whole-tank simulator's forcing there
    on the same path, field by field of models.layout.FORCING (the wave, the hull's z, z',
    z'' and F_w): at a held speed both take the transfers at that speed, so they agree to
    rounding."""
    from wave_actuator_ocp.ocp.horizon_window import forcing_on_path
    from wave_actuator_ocp.simulation.irregular_tank import simulate_irregular_tank
    boat = Boat()
    run = simulate_irregular_tank(boat, sea, None, speed=0.4, duration=5.0, hold_speed=True,
                                  sample_dt=H)
    o = run.outputs
    F, U = forcing_on_path(boat, sea, run.t, o["x"], o["speed"], 3, block_steps=1000)
    assert F.shape == (FORCING.size, run.t.size - 1, 3)
    np.testing.assert_allclose(U, 0.4, rtol=1e-12)
    for name in FORCING.names:
        sim = o[name][1:]
        np.testing.assert_allclose(F[FORCING.index(name), :, -1], sim,
                                   atol=1e-9 * np.abs(sim).max(), err_msg=name)


def test_sum_up_rounding_of_modes_tracks_the_relaxed_time_and_pulses_merge():
    """Sum-up rounding picks one mode per interval and keeps every mode's accumulated
    difference to the relaxed weights within one interval; merging pulses removes the
    interior runs shorter than the threshold and leaves the rest."""
    from wave_actuator_ocp.ocp.noncausal_tank import merge_pulses, round_modes
    rng = np.random.default_rng(1)
    w = rng.dirichlet(np.ones(4), size=300)
    modes = round_modes(w)
    b = np.eye(4)[modes]
    acc = np.cumsum(w - b, axis=0)
    assert np.abs(acc).max() <= 1.0 + 1e-12
    assert np.array_equal(round_modes(np.eye(4)[[3, 0, 0, 2]]), [3, 0, 0, 2])
    o = np.array([[1, 1, 0, 1, 1, 1, 0, 0, 0, 1], [0, 0, 0, 0, 1, 0, 0, 0, 0, 0]], float).T
    m = merge_pulses(o, 2)
    assert np.array_equal(m[:, 0], [1, 1, 1, 1, 1, 1, 0, 0, 0, 1])  # last run left alone
    assert np.array_equal(m[:, 1], np.zeros(10))
    assert np.array_equal(merge_pulses(o, 1), o)


def test_relaxed_window_bounds_the_rounded_schedule_on_its_grid(sea):
    """One window along the check valves' path: the NLP restricted to the rounded modes'
    gates (one mode per interval; an open gate's column may rest, a shut gate closes at the
    interval's start) is a subset of the relaxed NLP, so the relaxed optimum is at least its
    optimum. The NLP is not convex: where IPOPT's relaxed optimum ends below the restricted
    one (a local optimum; it does on this window), the relaxed problem is solved again from
    that point (warm, as ocp/convexified.py does), and the bound holds there to IPOPT's
    tolerance. Both solutions keep the cap and the check valves (no column reverses)."""
    from wave_actuator_ocp.ocp.horizon_window import forcing_on_path
    from wave_actuator_ocp.ocp.noncausal_tank import round_modes
    from wave_actuator_ocp.ocp.window_tank import gate_weight_bounds, solve_tank_window
    from wave_actuator_ocp.simulation.consistent import I_SPEED, I_V, I_ZT
    from wave_actuator_ocp.simulation.irregular_tank import simulate_irregular_tank
    boat, n = Boat(), 50
    pre = simulate_irregular_tank(boat, sea, None, speed=0.3, duration=RAMP, sample_dt=0.1)
    X = pre.end_state
    ref = simulate_irregular_tank(boat, sea, None, speed=float(X[I_SPEED]), duration=n * H,
                                  sample_dt=H, start=X)
    o = ref.outputs
    F, U = forcing_on_path(boat, sea, ref.t, o["x"], o["speed"], 3, block_steps=50)
    xs = np.array([X[I_ZT], X[I_V[0]], X[I_V[1]]])
    caps = {n: float(o["zt"][-1])}
    guess = np.vstack([o["zt"], o["V_out"], o["V_in"]])
    rel = solve_tank_window(boat, F, U, H, xs, caps, guess_x=guess)
    assert rel.success, rel.status
    modes = round_modes(rel.weights)
    rnd = solve_tank_window(boat, F, U, H, xs, caps, guess=rel.raw, fixed_modes=modes)
    assert rnd.success, rnd.status
    _, allowed = gate_weight_bounds(modes)
    assert np.all(rnd.weights <= allowed + 1e-9)
    if rnd.objective_N > rel.objective_N:
        rel = solve_tank_window(boat, F, U, H, xs, caps, warm=rnd)
        assert rel.success, rel.status
    # both at IPOPT's tol 1e-8 on the objective scaled by 1e-2 / N: 1e-6 N, with a margin
    assert rel.objective_N >= rnd.objective_N - 1e-5
    for s in (rel, rnd):
        assert s.x[0, -1] <= caps[n] + 1e-8 and np.all(s.x[1:] >= -1e-8)


def test_schedule_is_on_off_and_not_slower_than_the_check_valves(optimum):
    """The stitched schedule opens and shuts only (every opening 0 or 1), every window NLP
    converged, every window keeps a value x + tau U at its end no lower than the start law
    continued from the same state, and the re-simulation over the record is at least as fast
    as the check valves on the same realisation. The windows' guarantee is on each window's
    value from its own start state, not on the record's mean speed, so that is checked
    (here, as in tests/test_noncausal.py), with the one tolerance the figure itself carries:
    the reported speed is the single run's, which differs from the chained windows' by up to
    CHAIN_RTOL (test_chained_windows_are_the_single_run)."""
    nc, seen = optimum
    assert nc.success and nc.status == "optimal"
    assert seen == [(1, 2), (2, 2)] and len(nc.windows) == 2
    assert set(np.unique(nc.schedule.outlet)) <= {0.0, 1.0}
    assert set(np.unique(nc.schedule.inlet)) <= {0.0, 1.0}
    u_nc = nc.result.summary["mean_speed_m_s"]
    u_c = nc.causal.summary["mean_speed_m_s"]
    assert u_nc >= u_c * (1.0 - CHAIN_RTOL)
    assert any(w.accepted for w in nc.windows) and u_nc > u_c  # here the optimum gains
    for w in nc.windows:
        assert w.value_gain_m >= 0.0
        assert all(t["success"] for t in w.tries)
        if w.accepted:
            assert w.tries[w.accepted - 1]["volume_ok"]
    assert nc.end_volume_short_m3 <= 1e-4 * Boat().tank.plate_area
    d = nc.as_dict()
    assert d["chatter"]["threshold_s"] == pytest.approx(2 * H)
    assert d["chatter"]["short_pulses"] >= 0 and np.isfinite(d["relaxed_mean_thrust_N"])


#: Relative difference allowed between the chained window runs and the single run of the
#: stitched schedule: the two integrate the same schedule from the same states, but the
#: window runs evaluate the hull's transfers at their own start speed while the single run
#: re-evaluates them when the speed has moved by 1e-3 m/s, at most every 10 s
#: (simulation/irregular_tank.py SPEED_REFRESH, REFRESH_S): the forcing differs by up to that
#: speed change times its sensitivity (below 1e-3 of itself here); the integrator's own
#: error (rtol 1e-9) is four orders smaller.
CHAIN_RTOL = 1e-4


def test_chained_windows_are_the_single_run(optimum, sea):
    """The record run as chained windows (each started from the previous one's end state)
    and the stitched schedule re-simulated in one run from the start give the same mean
    speed to CHAIN_RTOL; with the speed held (no transfer refresh: the premise of the
    chaining, where it applies) a schedule run in two chained parts is the single run to
    the integrator's tolerance."""
    nc, _ = optimum
    u = nc.result.summary["mean_speed_m_s"]
    assert nc.chain_mean_speed_m_s == pytest.approx(u, rel=CHAIN_RTOL)
    from wave_actuator_ocp.simulation.consistent import RTOL
    from wave_actuator_ocp.simulation.irregular_tank import simulate_irregular_tank
    boat, sched = Boat(), nc.schedule
    kw = dict(hold_speed=True, sample_dt=0.5)
    one = simulate_irregular_tank(boat, sea, sched, speed=0.4, duration=RAMP + RECORD, **kw)
    first = simulate_irregular_tank(boat, sea, sched, speed=0.4, duration=RAMP + 10.0, **kw)
    second = simulate_irregular_tank(boat, sea, sched, speed=0.4, duration=RECORD - 10.0,
                                     start=first.end_state, **kw)
    scale = np.abs(one.end_state[:-1]) + 1e-3  # every state, quadrature and the distance
    err = np.abs(second.end_state - one.end_state)
    # DOP853 at rtol 1e-9 restarted once: observed 1.3e-8 of a state's scale
    assert np.all(err[:-1] <= 1e2 * RTOL * scale)
    assert err[-1] <= 1e2 * RTOL * abs(one.end_state[-1])


def test_bad_inputs_are_refused(sea):
    from wave_actuator_ocp.ocp.noncausal_tank import non_causal_tank
    from wave_actuator_ocp.ocp.window_tank import solve_tank_window
    boat = Boat()
    for kw, field in ((dict(window_s=0.0), "window"), (dict(window_s=-5.0), "window"),
                      (dict(overlap_s=-1.0), "overlap"), (dict(h=0.0), "control step"),
                      (dict(iterations=0), "iterations"), (dict(duration=0.0), "duration"),
                      (dict(pulse_steps=0), "pulse_steps"), (dict(pilot_s=-1.0), "pilot_s")):
        with pytest.raises(InputError, match=field):
            non_causal_tank(boat, sea, None, **{"duration": RECORD, **kw})
    with pytest.raises(InputError, match="tank"):
        non_causal_tank(boat.quasi_steady(), sea, None, duration=RECORD)
    with pytest.raises(InputError, match="forcing"):
        solve_tank_window(boat, np.zeros((7, 10, 2)), np.zeros((10, 3)), H, np.zeros(3))
    with pytest.raises(InputError, match="caps"):
        solve_tank_window(boat, np.zeros((7, 10, 3)), np.zeros((10, 3)), H, np.zeros(3),
                          caps={11: 0.2})


def test_a_failed_solve_is_retried_along_other_routes_and_a_window_fails_only_on_all(
        sea, monkeypatch):
    """A window whose solve fails is solved again from the path along RETRIES (twice the
    iterations, the adaptive barrier, the caps with slack), every attempt in its report.
    Faked here: in the first window every solve fails, so it keeps the start law, is marked
    failed and named in the status; in the second, all attempts but the last fail and the
    last counts, so that window is not failed."""
    import dataclasses

    import wave_actuator_ocp.ocp.window_tank as wt
    from wave_actuator_ocp.ocp.noncausal_tank import RETRIES, non_causal_tank
    real, calls, solved = wt.solve_tank_window, {}, {}

    def flaky(*args, **kw):  # one real solve a window, its result replayed after
        t0 = round(kw["t0_s"], 6)
        if t0 not in solved:
            solved[t0] = real(*args, **kw)
        sol = solved[t0]
        calls[t0] = calls.get(t0, 0) + 1
        if t0 == round(RAMP, 6) or calls[t0] <= len(RETRIES):
            return dataclasses.replace(sol, success=False,
                                       status="Maximum_Iterations_Exceeded")
        return dataclasses.replace(sol)
    monkeypatch.setattr(wt, "solve_tank_window", flaky)
    nc = non_causal_tank(Boat(), sea, None, duration=RECORD, ramp_s=RAMP, pilot_s=0.0, h=H,
                         window_s=WINDOW, overlap_s=OVERLAP, iterations=1, max_iter=500)
    first, second = nc.windows
    routes = [("monotone", 500, 0.0)] + [(b, f * 500, c) for b, f, c in RETRIES]
    for w in (first, second):
        att = w.tries[0]["attempts"]
        assert [(a["barrier"], a["max_iter"], a["cap_slack_m"]) for a in att] == routes
        fails = len(RETRIES)
        assert [a["status"] for a in att[:fails]] == ["Maximum_Iterations_Exceeded"] * fails
    assert first.failed and first.accepted == 0 and not first.tries[0]["success"]
    assert not second.failed and second.tries[0]["success"]
    assert second.tries[0]["attempts"][-1]["status"] == second.tries[0]["status"]
    assert not nc.success and nc.status.startswith("not converged")
    assert f"at {RAMP:g} s" in nc.status and "1 of 2 windows" in nc.status

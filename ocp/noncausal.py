"""The optimum with perfect wave knowledge (non-causal) over a realisation, with surge.

The figure is the one :func:`simulation.irregular.simulate_irregular` gives a causal law: the
mean speed with surge over the record (after the same ramp and pilot, same control step), the
schedule re-simulated from the start. The schedule is built window by window along the
record, each window's start state the end of the previous one (stored volume, speed,
position and the path predictor handed over exactly):

1. **Reference**: the start law (a tuned causal law) continued from the window's start state
   over the window and an overlap: a path x(t), U(t) and openings.
2. **Fixed point on the path**: the horizon OCP of :mod:`ocp.horizon_window` along the path
   (forcing at the encounter phases the path gives, U(t) given), started from the path's
   openings, with the stored volume at the window's end and at the overlap's end at least
   the reference's (z_t capped there); its openings, rounded to on/off per control step
   (:func:`sum_up_rounding`: a valve is open or shut, never partly open), re-simulated with
   surge from the same state give a new path; repeat while the window's value rises (at most ``iterations``).
   The value is the distance run by the window's end plus what the speed there will still
   carry the boat, x + tau U, tau = M / R'(U) the surge time constant (a window that ends
   faster is worth that much more to the rest of the record).
3. **Accept** the best of the reference and the tries (the stored volume at the window's end
   not below the reference's by more than ``ZT_TOL`` of plate travel; at the record's end not
   below what the start law's own run ends the record with either); keep the window (not the
   overlap); move on. In the last window a try that meets the record's end volume is kept
   over a reference that does not, even at a lower value; where no try does,
   ``end_volume_short_m3`` says by how much the record ends emptier.

The reference is always a candidate, so the schedule is never worse than the start law in
any window by that value; the causal law's openings on its own path are a feasible point of
each window's OCP. Windows are whole multiples of the simulator's chunk, so the final
re-simulation of the stitched schedule repeats the windows' runs exactly (the start law's
openings are replayed as a schedule there too: the simulator's path iteration converges to
``X_TOL`` from where it starts, so a law and the replay of its openings differ by ~1e-4 m).
Each window's NLP has the same size and is banded: the cost is linear in the record length.

A BEM hull meets the sea cut once, at the start speed, to the frequencies it resolves
(:func:`models.hull.resolve_irregular`, ``max_unresolved_energy``): the start law's run, the
windows and the final re-simulation all see that sea (``NonCausalResult.sea``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import DEFAULT_MAX_UNRESOLVED_ENERGY
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.models.waves import Sea

WINDOW_S = 40.0  #: kept part of a window (rounded to whole simulator chunks), s
OVERLAP_S = 5.0  #: planned beyond the kept part, s
ITERATIONS = 3  #: most fixed-point tries per window
ZT_TOL = 1e-4  #: m of plate travel the re-simulated volume may fall short of the cap by


@dataclass
class WindowReport:
    """One window: its start, steps, the tries and which was kept (0 = the start law)."""

    start_s: float
    steps: int
    tries: list[dict] = field(default_factory=list)
    accepted: int = 0
    value_gain_m: float = 0.0
    start_state: np.ndarray | None = None  #: the simulator's state at the window's start
    reference_mean_thrust_N: float = math.nan  #: the start law's, window and overlap
    #: False where the start law misses the window's volume cap (only the record's end can)
    reference_volume_ok: bool = True

    def as_dict(self) -> dict:
        return {"start_s": self.start_s, "steps": self.steps, "accepted": self.accepted,
                "reference_mean_thrust_N": self.reference_mean_thrust_N,
                "reference_volume_ok": self.reference_volume_ok,
                "value_gain_m": self.value_gain_m, "tries": self.tries}


@dataclass
class NonCausalResult:
    """The stitched schedule, its re-simulation with surge and the start law's run."""

    schedule: object  #: TimeSchedule over the whole run (ramp and pilot included)
    result: object  #: IrregularResult of the schedule
    causal: object  #: IrregularResult of the start law, same settings
    windows: list[WindowReport]
    success: bool
    status: str
    window_steps: int
    overlap_steps: int
    dt: float
    wall_time_s: float
    build_time_s: float
    solve_time_s: float
    chain_mean_speed_m_s: float  #: the windows' runs, before the final re-simulation
    #: stored volume the record ends with below the start law's record (0 when it holds), m^3
    end_volume_short_m3: float = 0.0
    sea: Sea | None = None  #: the sea as the hull met it (cut to its resolved range)

    def as_dict(self) -> dict:
        tries = [t for w in self.windows for t in w.tries]
        return {"status": self.status, "success": self.success,
                "windows": len(self.windows), "window_s": self.window_steps * self.dt,
                "overlap_s": self.overlap_steps * self.dt, "dt_s": self.dt,
                "solves": len(tries),
                "windows_improved": sum(w.accepted > 0 for w in self.windows),
                "tries_per_window": [len(w.tries) for w in self.windows],
                "ipopt_iterations": [t["iterations"] for t in tries],
                "solve_time_s": self.solve_time_s, "build_time_s": self.build_time_s,
                "wall_time_s": self.wall_time_s,
                "chain_mean_speed_m_s": self.chain_mean_speed_m_s,
                "end_volume_short_m3": self.end_volume_short_m3,
                "window_reports": [w.as_dict() for w in self.windows]}


def window_count(steps: int, window_steps: int) -> int:
    """Windows a record of ``steps`` is cut into (a remainder under 1.5 windows is the last)."""
    n, left = 1, steps
    while left >= window_steps + window_steps // 2:
        n, left = n + 1, left - window_steps
    return n


def surge_time_constant(boat: Boat, speed: float) -> float:
    """tau = M / R'(U) (s): M the surge mass, R' the resistance slope at ``speed`` (m/s)."""
    m = boat.hull.mass * (1.0 + boat.resistance.surge_added_mass_fraction)
    e = 1e-3 * max(speed, 0.1)
    slope = (float(resistance(boat, speed + e)) - float(resistance(boat, max(speed - e, 0.0))))
    slope /= (speed + e) - max(speed - e, 0.0)
    return m / slope if slope > 0 else 0.0


def _window_schedule(t: np.ndarray, outlet: np.ndarray, inlet: np.ndarray):
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    if t[0] > 0:
        t, outlet, inlet = np.append(0.0, t), np.append(0.0, outlet), np.append(0.0, inlet)
    return TimeSchedule(t, outlet, inlet)


#: An opening further than this from 0 and 1 is fractional (:func:`fractional_share`), -:
#: IPOPT's interior point leaves an opening on its bound ~1e-5-1e-4 inside it.
FRACTIONAL_TOL = 1e-3


def sum_up_rounding(openings: np.ndarray) -> np.ndarray:
    """On/off openings (0 or 1 per control step) from relaxed ones in [0, 1], per valve.

    Sum-up rounding: step k opens where the relaxed openings accumulated to the end of step k
    exceed the on/off ones accumulated before it by at least half a step,

        b_k = 1  if  sum_{j<=k} u_j - sum_{j<k} b_j >= 1/2,  else 0,

    so that the accumulated difference stays within half a step at every k
    (|sum_{j<=k} (u_j - b_j)| <= 1/2): the on/off schedule passes the same volume-time
    integral of opening as the relaxed one to half a control step, and converges to it in the
    weak sense as dt -> 0 (the rounding error of the dynamics is O(dt)).

    Parameters
    ----------
    openings : numpy.ndarray
        Relaxed openings, shape (valves, steps), each in [0, 1], -.

    Returns
    -------
    numpy.ndarray
        The on/off openings, same shape, each 0.0 or 1.0, -.
    """
    u = np.clip(np.atleast_2d(np.asarray(openings, dtype=float)), 0.0, 1.0)
    out = np.zeros_like(u)
    acc = np.zeros(u.shape[0])
    for k in range(u.shape[1]):
        acc += u[:, k]
        out[:, k] = acc >= 0.5
        acc -= out[:, k]
    return out


def fractional_share(openings: np.ndarray) -> float:
    """Share of (valve, step) entries of ``openings`` that are neither 0 nor 1 (-)."""
    u = np.asarray(openings, dtype=float)
    frac = (u > FRACTIONAL_TOL) & (u < 1.0 - FRACTIONAL_TOL)
    return float(np.mean(frac)) if u.size else 0.0


def compress(t: np.ndarray, outlet: np.ndarray, inlet: np.ndarray):
    """The TimeSchedule of per-step openings, consecutive equal rows merged (same ``at``)."""
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    keep = np.ones(t.size, dtype=bool)
    keep[1:] = (np.diff(outlet) != 0) | (np.diff(inlet) != 0)
    return TimeSchedule(t[keep], outlet[keep], inlet[keep])


def non_causal_optimum(boat: Boat, sea: Sea, start, speed: float = 0.5,
                       duration: float | None = None, ramp_s: float | None = None,
                       pilot_s: float | None = None, dt: float | None = None,
                       window_s: float = WINDOW_S, overlap_s: float = OVERLAP_S,
                       iterations: int = ITERATIONS, degree: int = 3, max_iter: int = 500,
                       progress=None,
                       max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY,
                       report_relaxed: bool = True) -> NonCausalResult:
    """The non-causal optimum with surge (module text), from the causal law ``start``.

    ``speed`` (m/s), ``duration``, ``ramp_s``, ``pilot_s``, ``dt`` (s) and
    ``max_unresolved_energy`` (-) as for :func:`simulation.irregular.simulate_irregular`;
    ``progress(i, n, report)`` is called after each window. Each try's openings are made
    on/off by :func:`sum_up_rounding` before they are simulated and compared, so the stitched
    schedule opens and shuts its valves only (every opening 0 or 1: it has an events.csv);
    with ``report_relaxed`` each try also records what its fractional openings would have
    gained (``relaxed_value_gain_m``, one more simulation of the window), never kept.
    """
    from wave_actuator_ocp.models.hull import resolve_irregular
    from wave_actuator_ocp.simulation.irregular import (CHUNK_STEPS, DEFAULT_PILOT_S,
                                                        DEFAULT_RAMP_S, I_SPEED, I_X, I_ZT,
                                                        R_OPENINGS, R_THRUST,
                                                        SegmentSimulator, default_step,
                                                        simulate_irregular)

    from .horizon_window import forcing_on_path, solve_window
    wall = time.perf_counter()
    sea, _ = resolve_irregular(boat.hull, sea, speed, max_unresolved_energy)
    ramp_s = DEFAULT_RAMP_S if ramp_s is None else float(ramp_s)
    pilot_s = DEFAULT_PILOT_S if pilot_s is None else float(pilot_s)
    duration = float(getattr(sea, "duration_s", 1200.0) if duration is None else duration)
    dt = default_step(sea.components) if dt is None else float(dt)
    if not window_s > 0 or not overlap_s >= 0:
        raise InputError("window", "> 0 s (overlap >= 0 s)", window_s)
    if iterations < 1:
        raise InputError("iterations", ">= 1", iterations)
    sim = dict(speed=speed, duration=duration, ramp_s=ramp_s, pilot_s=pilot_s, dt=dt,
               max_unresolved_energy=max_unresolved_energy)
    causal = simulate_irregular(boat, sea, start, **sim)
    seg = SegmentSimulator(boat, sea, dt, ramp_s, pilot_s)
    n_pre, n_rec = seg.n_pre, int(round(duration / dt))
    n_total = n_pre + n_rec
    pre = seg.run(start, seg.initial_state(speed), 0, n_pre, 0.0)
    opening = np.zeros((R_OPENINGS.stop - R_OPENINGS.start, n_total))
    opening[:, :n_pre] = pre.records[R_OPENINGS]
    if n_pre:  # the law's openings replayed (as the final run will: module text)
        pre = seg.run(compress(np.arange(n_pre) * dt, *pre.records[R_OPENINGS]),
                      seg.initial_state(speed), 0, n_pre, 0.0)
    X, acc = pre.end_state, pre.acc
    x_start = X[I_X]
    wn = max(1, int(round(window_s / (CHUNK_STEPS * dt)))) * CHUNK_STEPS
    on = int(round(overlap_s / dt))
    tau = surge_time_constant(boat, causal.summary["mean_speed_m_s"])
    z_causal_end = float(causal.summary["zt_record_end_m"])
    windows: list[WindowReport] = []
    ok, build, solve = True, 0.0, 0.0
    seen_builds: set = set()

    def run_two(policy, X, k, keep):
        a = seg.run(policy, X, k, keep, acc)
        b = seg.run(policy, a.end_state, k + keep, on, a.acc) if on else None
        states = a.states if b is None else np.hstack([a.states, b.states[:, 1:]])
        records = a.records if b is None else np.hstack([a.records, b.records])
        return a, states, records

    k = n_pre
    while k < n_total:
        left = n_total - k
        keep = wn if left >= wn + wn // 2 else left  # a short remainder joins the last window
        steps = keep + on
        rep = WindowReport(k * dt, keep, start_state=X.copy())
        t = (k + np.arange(steps + 1)) * dt
        _, _, r_law = run_two(start, X, k, keep)
        # the law's openings replayed as a schedule: the path iteration of the simulator
        # (to X_TOL) then runs as in the final re-simulation of the stitched schedule
        a_ref, s_ref, r_ref = run_two(_window_schedule(t[:-1], *r_law[R_OPENINGS]), X, k, keep)
        v_ref = s_ref[I_X, keep] + tau * s_ref[I_SPEED, keep]
        best = (v_ref, a_ref, r_ref[R_OPENINGS, :keep])
        rep.reference_mean_thrust_N = float(np.mean(r_ref[R_THRUST, :steps]))
        caps = {keep: float(s_ref[I_ZT, keep]), steps: float(s_ref[I_ZT, steps])}
        if k + keep == n_total:  # the record ends no emptier than the start law's record
            caps[keep] = min(caps[keep], z_causal_end)
        rep.reference_volume_ok = bool(s_ref[I_ZT, keep] <= caps[keep] + ZT_TOL)
        if not rep.reference_volume_ok:  # the last window's cap: the law is a fallback only
            best = (-math.inf, a_ref, r_ref[R_OPENINGS, :keep])
        path_s, path_r = s_ref, r_ref
        for it in range(1, iterations + 1):
            F, U = forcing_on_path(boat, sea, t, path_s[I_X], path_s[I_SPEED], degree)
            sol = solve_window(boat, F, U, dt, float(X[I_ZT]), caps, t0_s=k * dt, degree=degree,
                               guess_openings=path_r[R_OPENINGS].T, guess_zt=path_s[I_ZT],
                               max_iter=max_iter)
            if not sol.success:  # once more from the check-valve guess of the forcing
                sol = solve_window(boat, F, U, dt, float(X[I_ZT]), caps, t0_s=k * dt,
                                   degree=degree, max_iter=2 * max_iter)
            key = (steps, len(caps))
            if key not in seen_builds:
                seen_builds.add(key)
                build += sol.build_time_s
            solve += sol.solve_time_s
            tr = {"try": it, "status": sol.status, "success": sol.success,
                  "iterations": sol.iterations, "solve_time_s": sol.solve_time_s,
                  "ocp_mean_thrust_N": sol.mean_thrust_N, "variables": sol.variables}
            rep.tries.append(tr)
            if not sol.success:
                ok = False
                break
            relaxed = np.vstack([sol.outlet, sol.inlet])
            if report_relaxed:  # what the fractional openings would give (not kept)
                _, s_x, _ = run_two(_window_schedule(t[:-1], *relaxed), X, k, keep)
                tr["relaxed_value_gain_m"] = float(
                    s_x[I_X, keep] + tau * s_x[I_SPEED, keep] - v_ref)
            on_off = sum_up_rounding(relaxed)
            a_c, s_c, r_c = run_two(_window_schedule(t[:-1], *on_off), X, k, keep)
            v = s_c[I_X, keep] + tau * s_c[I_SPEED, keep]
            vol_ok = bool(s_c[I_ZT, keep] <= caps[keep] + ZT_TOL)
            tr.update(value_gain_m=float(v - v_ref), volume_ok=vol_ok,
                      resim_mean_thrust_N=float(np.mean(r_c[R_THRUST, :steps])),
                      fractional_share=fractional_share(relaxed),
                      rounding_shift_steps=float(np.max(np.abs(np.cumsum(relaxed - on_off,
                                                                         axis=1)))))
            if not (vol_ok and v > best[0]):
                break  # the value no longer rises: the fixed point is reached
            best = (v, a_c, r_c[R_OPENINGS, :keep])
            rep.accepted = it
            path_s, path_r = s_c, r_c
        rep.value_gain_m = float(best[0] - v_ref) if rep.accepted else 0.0
        opening[:, k:k + keep] = best[2]
        X, acc = best[1].end_state, best[1].acc
        k += keep
        windows.append(rep)
        if progress is not None:
            progress(len(windows), window_count(n_rec, wn), rep)
    chain_speed = float((X[I_X] - x_start) / (n_rec * dt))
    short = max(0.0, float(X[I_ZT]) - z_causal_end) * boat.tank.plate_area
    schedule = compress(np.arange(n_total) * dt, *opening)
    result = simulate_irregular(boat, sea, schedule, **sim)
    bad = [i for i, w in enumerate(windows) if any(not t["success"] for t in w.tries)]
    status = "optimal" if ok else (f"not converged: the window NLP failed in {len(bad)} of "
                                   f"{len(windows)} windows (first at {windows[bad[0]].start_s:g}"
                                   " s); those windows keep the start law")
    return NonCausalResult(schedule, result, causal, windows, ok, status, wn, on, dt,
                           time.perf_counter() - wall, build, solve, chain_speed, short, sea)

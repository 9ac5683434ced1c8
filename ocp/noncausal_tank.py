"""The non-causal optimum with the whole tank (water columns) over a realisation, with surge,
as on/off switching instants (docs/model.md §13b).

The figure is the one :func:`simulation.irregular_tank.simulate_irregular_tank` gives a start
law (check valves by default): the mean speed with surge over the record, after the same
ramp, the exported schedule re-simulated from the start. The schedule is built window by
window along the record on a control grid of step h, each window's start state the end of
the previous one (plate, columns, speed, position and clock handed over exactly as the
simulator's augmented state, ``start=``):

1. **Reference**: the start law continued from the window's start state over the window and
   an overlap (a causal law's realised openings are replayed as a schedule, so the final
   re-simulation repeats the windows).
2. **Window OCP along the path**: the outer-convexified whole-tank OCP of
   :mod:`ocp.window_tank` (forcing at the path's encounter phases, U(t) given, mode weights
   per control interval, instant closures convexified, z_t capped at the window's end and at
   the overlap's end at the reference's; the objective the kept intervals' mean thrust with
   the overlap's weighted :data:`OVERLAP_WEIGHT`), from the path's states and openings in
   effect.
3. **Rounding**: sum-up rounding of the mode weights (:func:`round_modes`: one mode per
   interval), the modes' gates as a :class:`simulation.irregular.TimeSchedule` of on/off
   openings, re-simulated with surge by the whole-tank simulator from the same state (the
   check valves act within an open gate). The window's value is x + tau U at its kept end
   (tau = M / R'(U) the surge time constant, :func:`ocp.noncausal.surge_time_constant`);
   a try is kept if the value rises and the stored volume at the kept end is at least the
   reference's (z_t no higher than its by :data:`ocp.noncausal.ZT_TOL`). The next try, at
   most ``iterations`` solves in all: where the re-simulation missed the cap, the same path
   with the OCP's cap tightened by the miss; where the kept try moved the path by more than
   :data:`PATH_TOL`, the new path (a fixed point on the path); with ``refine``, where the NLP
   restricted to the rounding's gates ends above the relaxed optimum, the relaxed NLP again
   warm from that point (it was a local optimum).
4. **Polish** (``polish``): every pulse (an opening or a closure of one valve) shorter than
   ``pulse_steps`` control steps inside the kept window is merged into its neighbours, and
   the result re-simulated; kept where the value does not fall and the volume cap holds.
   The pulses left are counted on the stitched schedule (:func:`chatter`).

The stitched schedule (every opening 0 or 1; the start law's openings during the ramp and in
the windows that keep it) is re-simulated from the start over the whole record: that is the
reported mean speed. The reference is always a candidate, so no window is worse than the
start law continued from the same state by the window's value. Every window's NLP has the
same size and is banded: the cost is linear in the record length.

Why not the package's other roundings: :func:`ocp.convexified.sum_up_rounding` rounds a
periodic sequence cyclically and :func:`ocp.noncausal.sum_up_rounding` each valve's opening
on its own; the modes here are one choice among four per interval on an open horizon, whose
dynamics are linear in the mode weights (not in the openings), so the rounding is the
sum-up rounding of the four weights from the window's start.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from wave_actuator_ocp.models.dynamics import COLUMN_MODES
from wave_actuator_ocp.models.errors import InputError, require_int, require_range
from wave_actuator_ocp.models.hull import DEFAULT_MAX_UNRESOLVED_ENERGY
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.waves import MAX_DURATION_S, Sea
from wave_actuator_ocp.simulation.irregular_record import TANK_PILOT_S, TANK_RAMP_S

from .noncausal import ZT_TOL, surge_time_constant

WINDOW_S = 20.0  #: kept part of a window, s (rounded to whole control steps)
OVERLAP_S = 5.0  #: planned beyond the kept part, s
CONTROL_STEP_S = 0.1  #: the schedule's grid h, s (docs/model.md §13b: accuracy vs cost)
#: Weight of the overlap's intervals in the window OCP's objective (the kept ones: 1), -: the
#: value is taken at the kept end; the overlap credits the end state with part of what it
#: can still give (docs/model.md §13b: 0.25 measured against 0 and 1)
OVERLAP_WEIGHT = 0.25
#: Radau degree of the window OCP (docs/model.md §13b: degree 2 gained more than 3 on the
#: realisations measured, at 0.85 times the CPU time)
DEGREE = 2
ITERATIONS = 3  #: most relaxed OCP solves per window (the first along the reference's path)
#: Where a window's solve fails: solved again from the path with (barrier route of
#: :data:`ocp.window_tank.BARRIERS`, iteration limit in multiples of ``max_iter``, slack added
#: to the volume caps in m), in order. The slack is for windows where the start law's own
#: z_t sits at its cap and the collocated dynamics, which differ from the simulator's by the
#: discretisation error (~1e-4 m of z_t at h = 0.1 s), cannot meet it: IPOPT then stalls
#: at the cap. The rounded schedule is re-simulated and held to the cap without slack.
RETRIES = (("monotone", 2, 0.0), ("adaptive", 2, 0.0), ("monotone", 2, 1e-3))
PULSE_STEPS = 2  #: pulses shorter than this many control steps are chatter, -
#: The start-up: ramp and surge pilot, s, those of every whole-tank record
#: (:func:`simulation.irregular_record.simulate_record`), so a causal law's figure and this
#: one start the record from the same state.
DEFAULT_RAMP_S, DEFAULT_PILOT_S = TANK_RAMP_S, TANK_PILOT_S
#: A try whose re-simulated path is within this of the path its OCP was solved along is a
#: fixed point (no further try), m (a phase error k x of 0.06 rad at 2.5 s waves)
PATH_TOL = 0.1
#: Transfers of the OCP's forcing re-evaluated at the path's speed every this many s (the
#: simulator's :data:`simulation.irregular_tank.REFRESH_S`)
REFRESH_S = 10.0


@dataclass
class TankWindowReport:
    """One window: its start, steps, the tries, the polish and which candidate was kept (0 =
    the start law)."""

    start_s: float
    steps: int
    tries: list[dict] = field(default_factory=list)
    accepted: int = 0
    value_gain_m: float = 0.0
    start_state: np.ndarray | None = None  #: the simulator's augmented state at the start
    reference_mean_thrust_N: float = math.nan  #: the start law's, kept part
    reference_volume_ok: bool = True  #: False where the start law misses the record's end cap
    #: the relaxed OCP's mean thrust over the kept part (the kept try's, else the first), N
    relaxed_mean_thrust_N: float = math.nan
    polish: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    #: the first try's NLP did not converge along any route (:data:`RETRIES`): the window
    #: keeps the start law
    failed: bool = False

    def as_dict(self) -> dict:
        return {"start_s": self.start_s, "steps": self.steps, "accepted": self.accepted,
                "reference_mean_thrust_N": self.reference_mean_thrust_N,
                "reference_volume_ok": self.reference_volume_ok,
                "relaxed_mean_thrust_N": self.relaxed_mean_thrust_N,
                "value_gain_m": self.value_gain_m, "tries": self.tries,
                "polish": self.polish, "wall_time_s": self.wall_time_s,
                "failed": self.failed}


@dataclass
class NonCausalTankResult:
    """The stitched on/off schedule, its re-simulation with surge and the start law's run."""

    schedule: object  #: TimeSchedule over the whole run (ramp included), openings 0 or 1
    result: object  #: IrregularTankResult of the schedule
    causal: object  #: IrregularTankResult of the start law, same settings
    windows: list[TankWindowReport]
    success: bool
    status: str
    window_steps: int
    overlap_steps: int
    dt: float  #: the control step h, s
    wall_time_s: float
    build_time_s: float
    solve_time_s: float
    chain_mean_speed_m_s: float  #: the windows' runs chained, before the final re-simulation
    #: the relaxed OCPs' mean thrust over the record (keep-weighted), N
    relaxed_mean_thrust_N: float
    end_volume_short_m3: float = 0.0
    chatter: dict = field(default_factory=dict)
    sea: Sea | None = None  #: the sea as the hull met it (cut to its resolved range)
    degree: int = DEGREE  #: Radau degree of the window OCPs

    def as_dict(self) -> dict:
        tries = [t for w in self.windows for t in w.tries]
        return {"status": self.status, "success": self.success,
                "windows": len(self.windows), "window_s": self.window_steps * self.dt,
                "overlap_s": self.overlap_steps * self.dt, "dt_s": self.dt,
                "degree": self.degree, "solves": len(tries),
                "windows_improved": sum(w.accepted > 0 for w in self.windows),
                "windows_polished": sum(bool(w.polish.get("kept")) for w in self.windows),
                "tries_per_window": [len(w.tries) for w in self.windows],
                "ipopt_iterations": [t["iterations"] for t in tries],
                "solve_time_s": self.solve_time_s, "build_time_s": self.build_time_s,
                "wall_time_s": self.wall_time_s,
                "mean_speed_m_s": float(self.result.summary["mean_speed_m_s"]),
                "start_mean_speed_m_s": float(self.causal.summary["mean_speed_m_s"]),
                "chain_mean_speed_m_s": self.chain_mean_speed_m_s,
                "relaxed_mean_thrust_N": self.relaxed_mean_thrust_N,
                "on_off_mean_thrust_N": float(self.result.summary["means"]["thrust"]),
                "start_mean_thrust_N": float(self.causal.summary["means"]["thrust"]),
                "end_volume_short_m3": self.end_volume_short_m3, "chatter": self.chatter,
                "window_reports": [w.as_dict() for w in self.windows]}


# --------------------------------------------------------------------------- rounding
def round_modes(weights: np.ndarray) -> np.ndarray:
    """Sum-up rounding of mode weights (n, 4) on an open horizon: interval k takes the mode
    whose relaxed time accumulated to its end exceeds its rounded time before it most,

        m_k = argmax_m ( sum_{j<=k} w_jm - sum_{j<k} b_jm ),

    so the accumulated difference of every mode stays bounded by a constant times one
    interval (Sager's sum-up rounding for one choice among several): the rounded modes pass
    the relaxed ones' time integrals to O(h), and the dynamics, linear in the weights, to
    O(h). Returns the mode index per interval (:data:`models.dynamics.COLUMN_MODES`)."""
    w = np.clip(np.asarray(weights, dtype=float), 0.0, 1.0)
    if w.ndim != 2 or w.shape[1] != len(COLUMN_MODES):
        raise InputError("weights", f"an array (n, {len(COLUMN_MODES)})", w.shape)
    modes = np.zeros(w.shape[0], dtype=int)
    acc = np.zeros(w.shape[1])
    for k in range(w.shape[0]):
        acc += w[k]
        m = int(np.argmax(acc))
        modes[k] = m
        acc[m] -= 1.0
    return modes


def openings_of_modes(modes: np.ndarray) -> np.ndarray:
    """(n, 2) on/off openings (outlet, inlet) of mode indices (n,)."""
    table = np.array(COLUMN_MODES, dtype=float)
    return table[np.asarray(modes, dtype=int)]


def merge_pulses(openings: np.ndarray, min_steps: int, before: np.ndarray | None = None
                 ) -> np.ndarray:
    """``openings`` (n, 2, each 0 or 1) with every interior run of one valve (an opening or
    a closure bounded by switches on both sides) shorter than ``min_steps`` steps given its
    neighbours' value, shortest first; ``before`` (2,) is the value before step 0 (a run
    touching step 0 then has a switch on its left). The last run is left alone (the next
    window continues it)."""
    out = np.array(openings, dtype=float)
    for v in range(out.shape[1]):
        seq = out[:, v] if before is None else np.append(before[v], out[:, v])
        while True:
            runs = _runs(seq)
            inner = [(a, b) for a, b in runs[1:-1] if b - a < min_steps]
            if not inner:
                break
            a, b = min(inner, key=lambda r: r[1] - r[0])
            seq[a:b] = 1.0 - seq[a]
        out[:, v] = seq if before is None else seq[1:]
    return out


def _runs(seq: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of the maximal runs of equal values of ``seq``."""
    cut = np.flatnonzero(np.diff(seq) != 0) + 1
    edges = np.concatenate([[0], cut, [seq.size]])
    return list(zip(edges[:-1].tolist(), edges[1:].tolist()))


def chatter(schedule, t0: float, t1: float, min_s: float) -> dict:
    """Switches and short pulses of ``schedule`` (a TimeSchedule) in [t0, t1] (s): per
    valve, the runs between two switches inside the interval shorter than ``min_s`` s."""
    out = {"threshold_s": float(min_s), "duration_s": float(t1 - t0)}
    ts = np.asarray(schedule.time_s, dtype=float)
    for name, vals in (("outlet", schedule.outlet), ("inlet", schedule.inlet)):
        v = np.asarray(vals, dtype=float)
        sw = np.flatnonzero(np.diff(v) != 0) + 1
        times = ts[sw]
        times = times[(times > t0) & (times < t1)]
        dur = np.diff(times)
        out[f"{name}_switches"] = int(times.size)
        out[f"{name}_short_pulses"] = int(np.sum(dur < min_s - 1e-9))
    out["short_pulses"] = out["outlet_short_pulses"] + out["inlet_short_pulses"]
    out["switches_per_min"] = 60.0 * (out["outlet_switches"] + out["inlet_switches"]) / max(
        t1 - t0, 1e-12)
    return out


# --------------------------------------------------------------------------- schedules
def _grid_schedule(t0: float, h: float, openings: np.ndarray):
    """A TimeSchedule with ``openings`` (n, 2) on the rows t0 + j h (and before t0, the first
    row's)."""
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    o = np.asarray(openings, dtype=float)
    t = t0 + h * np.arange(o.shape[0])
    if t[0] > 0:
        t, o = np.append(0.0, t), np.vstack([o[:1], o])
    else:
        t[0] = 0.0
    return TimeSchedule(t, o[:, 0], o[:, 1])


class _Piece:
    """The openings of [t0, t1): a grid of on/off openings, or a law's schedule (None: both
    gates open) restricted to it."""

    def __init__(self, t0: float, t1: float, schedule=None, grid: tuple | None = None):
        self.t0, self.t1, self.schedule, self.grid = t0, t1, schedule, grid

    def rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.grid is not None:
            h, o = self.grid
            return self.t0 + h * np.arange(o.shape[0]), o[:, 0], o[:, 1]
        if self.schedule is None:
            return np.array([self.t0]), np.array([1.0]), np.array([1.0])
        s = self.schedule
        ts = np.asarray(s.time_s, dtype=float)
        inside = (ts > self.t0) & (ts < self.t1)
        o0, i0 = s.at(self.t0)
        return (np.concatenate([[self.t0], ts[inside]]),
                np.concatenate([[float(o0)], s.outlet[inside]]),
                np.concatenate([[float(i0)], s.inlet[inside]]))


def _stitch(pieces: list[_Piece]):
    """One TimeSchedule of consecutive pieces, equal consecutive rows merged."""
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    t, o, i = (np.concatenate(a) for a in zip(*(p.rows() for p in pieces)))
    keep = np.ones(t.size, dtype=bool)
    keep[1:] = (np.diff(o) != 0) | (np.diff(i) != 0)
    t, o, i = t[keep], o[keep], i[keep]
    t[0] = 0.0
    return TimeSchedule(t, o, i)


def _law_schedule(law, run):
    """The openings a start law commanded in ``run``: None (check valves) stays None, a
    TimeSchedule is itself, a causal law's are the run's realised schedule."""
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    if law is None or isinstance(law, TimeSchedule):
        return law
    realised = getattr(run, "schedule", None)
    if realised is None:
        raise InputError("start", "check valves (None), a TimeSchedule or a law whose run "
                         "records its schedule", type(law).__name__)
    return realised


# --------------------------------------------------------------------------- the driver
@dataclass
class _Run:
    """A window candidate's simulation: the kept part (``a``) and, for a path, the overlap
    (``b``); the path at the control grid's boundaries and the openings in effect at its
    midpoints."""

    a: object
    b: object | None
    path: dict | None = None

    @property
    def end(self) -> np.ndarray:
        return self.a.end_state


class _Window:
    """The simulator and OCP calls of one record (settings shared by every window)."""

    def __init__(self, boat: Boat, sea: Sea, h: float, degree: int, rtol: float,
                 max_iter: int, tau: float, overlap_weight: float) -> None:
        self.boat, self.sea, self.h, self.degree = boat, sea, h, degree
        self.rtol, self.max_iter, self.tau = rtol, max_iter, tau
        self.overlap_weight = overlap_weight
        self.sim_sea = _components_only(sea)

    def simulate(self, schedule, X: np.ndarray, steps: int, sample: bool):
        from wave_actuator_ocp.simulation.irregular_tank import I_SPEED, \
            simulate_irregular_tank
        h = self.h
        return simulate_irregular_tank(self.boat, self.sim_sea, schedule,
                                       speed=float(X[I_SPEED]),
                                       duration=steps * h, ramp_s=0.0,
                                       sample_dt=0.5 * h if sample else steps * h,
                                       rtol=self.rtol, start=X)

    def run(self, schedule, X: np.ndarray, keep: int, on: int, path: bool) -> _Run:
        """The kept part from ``X`` and, with ``path``, its samples and the overlap from its
        end (``on`` 0: the overlap later, :meth:`extend`)."""
        a = self.simulate(schedule, X, keep, path)
        out = _Run(a, None)
        if path:
            self.extend(out, schedule, on)
        return out

    def extend(self, run: _Run, schedule, on: int) -> None:
        """``run``'s overlap of ``on`` steps (if not run yet) and its path."""
        if on and run.b is None:
            run.b = self.simulate(schedule, run.a.end_state, on, True)
        run.path = self._path(run.a, run.b)

    def _path(self, a, b) -> dict:
        """States at the 2n + 1 half-steps of the kept part and overlap: boundaries (even)
        and midpoints (odd)."""
        names = ("x", "speed", "zt", "V_out", "V_in", "u_out_eff", "u_in_eff")
        parts = [a] if b is None else [a, b]
        t = np.concatenate([p.t if i == 0 else p.t[1:] for i, p in enumerate(parts)])
        out = {"t": t}
        for nm in names:
            out[nm] = np.concatenate([p.outputs[nm] if i == 0 else p.outputs[nm][1:]
                                      for i, p in enumerate(parts)])
        return out

    def value(self, X: np.ndarray) -> float:
        from wave_actuator_ocp.simulation.irregular_tank import I_SPEED, I_X
        return float(X[I_X] + self.tau * X[I_SPEED])

    def solve(self, X: np.ndarray, t0: float, path: dict, caps: dict, keep: int, warm=None):
        """The relaxed window OCP along ``path`` (from its states and openings in effect, or
        ``warm``: a solve of the same window); where it fails, again from the path along
        :data:`RETRIES`. The solution's ``attempts`` lists every solve (barrier, iteration
        limit, cap slack, status, iterations, s)."""
        from wave_actuator_ocp.simulation.consistent import I_V, I_ZT

        from .horizon_window import forcing_on_path
        from .window_tank import solve_tank_window
        h, d = self.h, self.degree
        tb = path["t"][::2]
        F, U = forcing_on_path(self.boat, self.sea, tb, path["x"][::2], path["speed"][::2], d,
                               block_steps=max(1, int(round(REFRESH_S / h))))
        xs = np.array([X[I_ZT], X[I_V[0]], X[I_V[1]]])
        gx = np.vstack([path["zt"][::2], path["V_out"][::2], path["V_in"][::2]])
        gop = np.vstack([path["u_out_eff"][1::2], path["u_in_eff"][1::2]]).T
        om = np.where(np.arange(U.shape[0]) < keep, 1.0, self.overlap_weight)
        self.last = (F, U, xs, caps, om)
        routes = [("warm" if warm is not None else "monotone", 1, 0.0)] + list(RETRIES)
        attempts = []
        for i, (barrier, factor, slack) in enumerate(routes):
            caps_i = {c: v + slack for c, v in caps.items()}
            sol = solve_tank_window(self.boat, F, U, h, xs, caps_i, t0_s=t0, degree=d,
                                    guess_x=gx, guess_openings=(gop > 0.5),
                                    warm=warm if i == 0 else None,
                                    interval_weights=om, max_iter=factor * self.max_iter,
                                    barrier="monotone" if barrier == "warm" else barrier)
            attempts.append({"barrier": barrier, "max_iter": factor * self.max_iter,
                             "cap_slack_m": slack, "status": sol.status, "iterations": sol.iterations,
                             "solve_time_s": sol.solve_time_s,
                             "build_time_s": sol.build_time_s})
            if sol.success:
                break
        sol.attempts = attempts
        return sol

    def restricted(self, sol, modes: np.ndarray):
        """The last window OCP restricted to the gates of ``modes``, from ``sol``
        (:func:`ocp.window_tank.solve_tank_window` ``fixed_modes``)."""
        from .window_tank import solve_tank_window
        F, U, xs, caps, om = self.last
        return solve_tank_window(self.boat, F, U, self.h, xs, caps, degree=self.degree,
                                 guess=sol.raw, fixed_modes=modes, interval_weights=om,
                                 max_iter=self.max_iter)


def _components_only(sea: Sea) -> Sea:
    """``sea``'s components as a plain :class:`models.waves.IrregularWave` (the same arrays,
    so the same forcing): the window runs' summaries then skip a spectrum's figures (its
    realised H_m0 over the whole record, ~0.3 s a run at 751 components), which only the
    final run and the start law's report. ``sea`` itself where its components are not
    those of an IrregularWave."""
    from wave_actuator_ocp.models.waves import IrregularWave
    c = sea.components
    try:
        plain = IrregularWave(c.amplitude_m, c.frequency_hz, c.phase_rad, c.direction_deg,
                              c.gravity)
    except InputError:
        return sea
    p = plain.components
    same = all(np.array_equal(getattr(c, a), getattr(p, a)) for a in
               ("amplitude_m", "frequency_hz", "phase_rad", "direction_deg"))
    return plain if same and p.gravity == c.gravity else sea


def _check(boat: Boat, duration: float, ramp_s: float, h: float, window_s: float,
           overlap_s: float, iterations: int, degree: int, pulse_steps: int,
           overlap_weight: float, max_iter: int) -> None:
    """Raise :class:`InputError` on a bad setting (one line: field, allowed range, value)."""
    if not boat.tank.inertial:
        raise InputError("tank", "a tank with water columns for the whole-tank non-causal "
                         "optimum (the quasi-steady tank: ocp/noncausal.py)", "quasi-steady")
    require_range("duration", duration, 0.0, MAX_DURATION_S, lo_open=True, unit="s")
    require_range("ramp_s", ramp_s, 0.0, MAX_DURATION_S, unit="s")
    require_range("control step h", h, 1e-3, 1.0, unit="s")
    require_range("window", window_s, 2.0 * h, MAX_DURATION_S, unit="s")
    require_range("overlap", overlap_s, 0.0, MAX_DURATION_S, unit="s")
    require_int("iterations", iterations, 1, 10)
    require_int("degree", degree, 1, 5)
    require_int("pulse_steps", pulse_steps, 1, 100)
    require_range("overlap_weight", overlap_weight, 0.0, 1.0, unit="-")
    require_int("max_iter", max_iter, 1, 100000)
    if duration < 2.0 * h:
        raise InputError("duration", f">= 2 control steps ({2 * h:g} s)", duration)


def non_causal_tank(boat: Boat, sea: Sea, start=None, speed: float = 0.5,
                    duration: float | None = None, ramp_s: float = DEFAULT_RAMP_S,
                    pilot_s: float = DEFAULT_PILOT_S,
                    h: float = CONTROL_STEP_S, window_s: float = WINDOW_S,
                    overlap_s: float = OVERLAP_S, iterations: int = ITERATIONS,
                    degree: int = DEGREE, max_iter: int = 500, polish: bool = True,
                    refine: bool = False, overlap_weight: float = OVERLAP_WEIGHT,
                    pulse_steps: int = PULSE_STEPS, rtol: float | None = None,
                    progress=None,
                    max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY
                    ) -> NonCausalTankResult:
    """The non-causal optimum of the whole tank with surge (module text), from the start law
    ``start`` (anything :func:`simulation.irregular_tank.simulate_irregular_tank` accepts as
    its schedule; None: check valves).

    Parameters
    ----------
    boat : Boat
        A boat whose tank has water columns (the default boat).
    sea : Sea
        The realisation (a BEM hull meets it cut to its resolved range at ``speed``).
    speed : float
        Start speed, m/s.
    duration, ramp_s, pilot_s : float
        Record length after the ramp and the pilot, the ramp and the surge pilot, s
        (duration: the sea's, default 1200 s; the pilot divides the surge inertia by
        :data:`simulation.irregular_tank.PILOT_GAIN`, as every whole-tank record does).
    h : float
        Control step (the schedule's grid), s.
    window_s, overlap_s : float
        Kept part of a window and the overlap planned beyond it, s (a remainder under 1.5
        windows joins the last).
    iterations : int
        Most OCP tries per window.
    degree : int
        Radau degree of the window OCP.
    max_iter : int
        IPOPT iterations per solve.
    polish : bool
        Merge pulses shorter than ``pulse_steps`` control steps (kept where not worse).
    refine : bool
        After each solve, solve the NLP restricted to its rounding's gates and, where that
        ends above the relaxed optimum (a local one), the relaxed NLP again warm from it; its
        rounding is the next try (off by default: on a 60 s record it changed the gain over
        the start law by +4 % and -2 % in two settings, at 1.6 to 2 times the solve time;
        docs/model.md §13b).
    overlap_weight : float
        Weight of the overlap's intervals in the window OCP's objective, -.
    rtol : float, optional
        The simulator's relative tolerance (default its own).
    progress : callable, optional
        ``progress(i, n, report)`` after each window.

    Returns
    -------
    NonCausalTankResult
        ``status`` "optimal" when every window's NLP converged; otherwise it names the
        windows that failed (they keep the start law).
    """
    from wave_actuator_ocp.models.hull import resolve_irregular
    from wave_actuator_ocp.simulation.consistent import RTOL
    from wave_actuator_ocp.simulation.irregular_tank import I_X, I_ZT, \
        simulate_irregular_tank

    from .noncausal import window_count
    wall = time.perf_counter()
    duration = float(getattr(sea, "duration_s", 1200.0) if duration is None else duration)
    _check(boat, duration, ramp_s, h, window_s, overlap_s, iterations, degree, pulse_steps,
           overlap_weight, max_iter)
    require_range("pilot_s", pilot_s, 0.0, MAX_DURATION_S, unit="s")
    t_pre = ramp_s + pilot_s  # the record's start on the run's clock
    rtol = RTOL if rtol is None else float(rtol)
    sea, _ = resolve_irregular(boat.hull, sea, speed, max_unresolved_energy)
    n_rec = int(round(duration / h))
    duration = n_rec * h
    causal = simulate_irregular_tank(boat, sea, start, speed=speed, duration=duration,
                                     ramp_s=ramp_s, pilot_s=pilot_s,
                                     sample_dt=min(0.1, duration), rtol=rtol)
    law_sched = _law_schedule(start, causal)
    tau = surge_time_constant(boat, max(causal.summary["mean_speed_m_s"], 0.05))
    win = _Window(boat, sea, h, degree, rtol, max_iter, tau, float(overlap_weight))
    wn = max(2, int(round(window_s / h)))
    on = int(round(overlap_s / h))
    z_causal_end = float(causal.end_state[I_ZT])
    X = np.array(causal.record_start_state, dtype=float)
    x_start = float(X[I_X])
    pieces = [_Piece(0.0, t_pre, law_sched)] if t_pre > 0 else []
    windows: list[TankWindowReport] = []
    ok, build, solve = True, 0.0, 0.0
    seen: set = set()
    relaxed_sum = 0.0
    k = 0
    n_windows = window_count(n_rec, wn)
    while k < n_rec:
        t_w = time.perf_counter()
        left = n_rec - k
        keep = wn if left >= wn + wn // 2 else left
        t_a = t_pre + k * h
        rep = TankWindowReport(t_a, keep, start_state=X.copy())
        ref_sched = start
        if start is not None and not _is_schedule(start):  # a law: replay its openings
            ref_sched = _law_schedule(start, _merged_law_run(win, start, X, keep + on))
        ref = win.run(ref_sched, X, keep, on, True)
        v_ref = win.value(ref.end)
        rep.reference_mean_thrust_N = float(ref.a.summary["means"]["thrust"])
        zt_path = ref.path["zt"][::2]
        caps = {keep: float(zt_path[keep])}
        if on:
            caps[keep + on] = float(zt_path[keep + on])
        if k + keep == n_rec:  # the record ends no emptier than the start law's record
            caps[keep] = min(caps[keep], z_causal_end)
        rep.reference_volume_ok = bool(ref.end[I_ZT] <= caps[keep] + ZT_TOL)
        best_v = v_ref if rep.reference_volume_ok else -math.inf
        best = (_Piece(t_a, t_a + keep * h, ref_sched), ref, None)
        path = ref.path
        first_relaxed = None
        caps_ocp = dict(caps)
        warm, last_modes = None, None
        for it in range(1, iterations + 1):
            sol = win.solve(X, t_a, path, caps_ocp, keep, warm)
            for a in sol.attempts:
                key = (keep + on, len(caps), a["barrier"], a["max_iter"])  # one solver each
                if key not in seen:
                    seen.add(key)
                    build += a["build_time_s"]
                solve += a["solve_time_s"]
            tr = {"try": it, "start": "warm" if warm is not None else "path",
                  "status": sol.status, "success": sol.success,
                  "iterations": sol.iterations,
                  "solve_time_s": sum(a["solve_time_s"] for a in sol.attempts),
                  "attempts": sol.attempts,
                  "variables": sol.variables, "ocp_objective_N": sol.objective_N,
                  "relaxed_kept_mean_thrust_N": float(np.mean(sol.thrust_N[:keep])),
                  "fractional_share": sol.fractional_share,
                  "closure_weight_max": float(np.max(sol.jumps)) if sol.jumps.size else 0.0,
                  "cap_m": caps_ocp[keep]}
            rep.tries.append(tr)
            if not sol.success:  # a later try's failure keeps what the earlier tries found
                if it == 1:
                    rep.failed, ok = True, False
                break
            if first_relaxed is None:
                first_relaxed = tr["relaxed_kept_mean_thrust_N"]
            modes = round_modes(sol.weights)
            if warm is not None and last_modes is not None and np.array_equal(modes,
                                                                              last_modes):
                tr["same_rounding"] = True  # the same schedule: nothing new to simulate
                break
            last_modes = modes
            grid = openings_of_modes(modes)
            sched = _grid_schedule(t_a, h, grid)
            cand = win.run(sched, X, keep, 0, True)  # the overlap when its path is needed
            v = win.value(cand.end)
            miss = float(cand.end[I_ZT] - caps[keep])
            vol_ok = bool(miss <= ZT_TOL)
            shift = float(np.max(np.abs(cand.path["x"] - path["x"][:2 * keep + 1])))
            tr.update(value_gain_m=float(v - v_ref), volume_ok=vol_ok,
                      resim_kept_mean_thrust_N=float(cand.a.summary["means"]["thrust"]),
                      switches=int(np.sum(np.abs(np.diff(grid[:keep], axis=0)))),
                      short_pulses=_short_pulses(grid[:keep], pulse_steps),
                      path_shift_m=shift)
            rounded = win.restricted(sol, modes) if refine else None
            if rounded is not None:
                solve += rounded.solve_time_s
                tr.update(rounded_status=rounded.status,
                          rounded_ocp_objective_N=rounded.objective_N,
                          rounded_solve_time_s=rounded.solve_time_s)
            gained = vol_ok and v > best_v
            if gained:
                best_v = v
                best = (_Piece(t_a, t_a + keep * h, grid=(h, grid[:keep])), cand, sol)
                rep.accepted = it
                rep.relaxed_mean_thrust_N = tr["relaxed_kept_mean_thrust_N"]
            # the next try: along the same path with the cap tightened by what the
            # re-simulation missed it by; warm from a point of the relaxed problem above its
            # optimum (a local one); along the new path (a fixed point on the path); or none
            if not vol_ok:
                caps_ocp[keep] -= miss + ZT_TOL
                warm = None
            elif rounded is not None and rounded.success \
                    and rounded.objective_N > sol.objective_N:
                warm = rounded
            elif gained and shift >= PATH_TOL and it < iterations:
                win.extend(cand, sched, on)
                path, warm = cand.path, None
            else:
                break
        if rep.accepted == 0 and first_relaxed is not None:
            rep.relaxed_mean_thrust_N = first_relaxed
        if polish and rep.accepted:
            best_v, best = _polish(win, rep, best, best_v, X, t_a, keep, caps[keep],
                                   pulse_steps, pieces)
        rep.value_gain_m = float(best_v - v_ref) if rep.accepted else 0.0
        relaxed_sum += keep * (rep.reference_mean_thrust_N
                               if math.isnan(rep.relaxed_mean_thrust_N)
                               else rep.relaxed_mean_thrust_N)
        pieces.append(best[0])
        X = np.array(best[1].end, dtype=float)
        k += keep
        rep.wall_time_s = time.perf_counter() - t_w
        windows.append(rep)
        if progress is not None:
            progress(len(windows), n_windows, rep)
    chain_speed = float((X[I_X] - x_start) / duration)
    short = max(0.0, float(X[I_ZT]) - z_causal_end) * boat.tank.plate_area
    schedule = _stitch(pieces)
    result = simulate_irregular_tank(boat, sea, schedule, speed=speed, duration=duration,
                                     ramp_s=ramp_s, pilot_s=pilot_s,
                                     sample_dt=min(0.1, duration), rtol=rtol)
    bad = [i for i, w in enumerate(windows) if w.failed]
    status = "optimal" if ok else (
        f"not converged: the window NLP failed in {len(bad)} of {len(windows)} windows (at "
        + ", ".join(f"{windows[i].start_s:g}" for i in bad) + " s); those windows keep the "
        "start law")
    return NonCausalTankResult(
        schedule, result, causal, windows, ok, status, wn, on, float(h),
        time.perf_counter() - wall, build, solve, chain_speed, relaxed_sum / n_rec, short,
        chatter(schedule, t_pre, t_pre + duration, pulse_steps * h), sea, int(degree))


def _is_schedule(law) -> bool:
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    return isinstance(law, TimeSchedule)


def _merged_law_run(win: _Window, law, X: np.ndarray, steps: int):
    """One run of a causal law over ``steps`` control steps from ``X`` (its realised
    openings are replayed as the reference)."""
    return win.simulate(law, X, steps, False)


def _short_pulses(grid: np.ndarray, min_steps: int) -> int:
    """Interior runs of either valve shorter than ``min_steps`` steps in ``grid`` (n, 2)."""
    n = 0
    for v in range(grid.shape[1]):
        runs = _runs(grid[:, v])
        n += sum(1 for a, b in runs[1:-1] if b - a < min_steps)
    return n


def _polish(win: _Window, rep: TankWindowReport, best, best_v: float, X: np.ndarray,
            t_a: float, keep: int, cap: float, pulse_steps: int, pieces: list):
    """Merge the kept window's short pulses (:func:`merge_pulses`), re-simulate the kept part
    and keep it where the value does not fall and the volume cap holds (module text)."""
    from wave_actuator_ocp.simulation.irregular_tank import I_ZT
    h, grid = best[0].grid
    before = _last_openings(pieces[-1], t_a) if pieces else None
    merged = merge_pulses(grid, pulse_steps, before)
    rep.polish = {"pulses_before": _short_pulses(grid, pulse_steps), "kept": False}
    if np.array_equal(merged, grid):
        return best_v, best
    run = win.run(_grid_schedule(t_a, h, merged), X, keep, 0, False)
    v = win.value(run.end)
    vol_ok = bool(run.end[I_ZT] <= cap + ZT_TOL)
    rep.polish.update(value_change_m=float(v - best_v), volume_ok=vol_ok,
                      pulses_after=_short_pulses(merged, pulse_steps))
    if vol_ok and v >= best_v:
        rep.polish["kept"] = True
        return v, (_Piece(t_a, t_a + keep * h, grid=(h, merged)), run, best[2])
    return best_v, best


def _last_openings(piece: _Piece, t: float) -> np.ndarray:
    """The openings ``piece`` commands just before ``t`` (s)."""
    ts, o, i = piece.rows()
    j = max(int(np.searchsorted(ts, t, side="left")) - 1, 0)
    return np.array([o[j], i[j]], dtype=float)

"""The whole tank in an irregular sea: event-driven simulation with water columns and surge.

The water-column form of the regular-wave simulator (:mod:`simulation.consistent`: columns in
nozzle and inlet, check valves, commanded closures under ``Tank.valve_closure``, plate mass,
tank water riding with the hull, stroke stops) met by an irregular sea. The integrator is the
regular one's (:class:`simulation.consistent._InertialIntegrator`, scipy DOP853 restarted at
every event); two things differ, both supplied here:

* the forcing source: zeta, zeta', zeta'', z, z', z'', F_w at the boat at time t and travelled
  distance x (a state), by superposition of the components and the hull's transfers at their
  encounter frequencies (:class:`simulation.irregular._Forcing`), entering the model's
  ``forced_inertial`` Function (:mod:`models.dynamics`) as its ``forcing`` input. The transfers
  are evaluated at the current speed and re-evaluated at a segment start once the speed has
  moved by more than :data:`SPEED_REFRESH` m/s since, at most every :data:`REFRESH_S` s (the
  speed changes over tens of seconds);
* the breakpoint source: the clock is time (the state slot that holds the wave phase theta in
  the regular form holds t here, theta' = 1), and the valves' breakpoints are the rows of a
  :class:`simulation.irregular.TimeSchedule` (piecewise constant openings in time) or none at
  all (check valves: both gates open, the check valves alone decide the flow).

The hull slots z, z' of the state carry the forcing's heave (their rates are its z', z''); the
distance x is integrated after the quadratures. Energy terms are quadrature states, so the
record's energy audit closes to the integrator's tolerance.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
from threadpoolctl import threadpool_limits

from wave_actuator_ocp.models import metrics
from wave_actuator_ocp.models.dynamics import (CONSISTENT_OUTPUTS, FORCED_COLUMNS,
                                               ConsistentModel, consistent_model,
                                               hydraulic_vector, tank_vector)
from wave_actuator_ocp.models.errors import InputError, require_range
from wave_actuator_ocp.models.layout import FORCING, HYD, OPENINGS, STATE_COLUMNS, TANK, Layout
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.waves import MAX_DURATION_S, Sea, check_speed

from .compiled import compile_function
from .consistent import (I_SPEED, I_THETA, I_V, I_Z, I_ZD, I_ZT, INERTIAL_QUADRATURES, INLET,
                         OUTLET, RTOL, _energies, _InertialIntegrator)
from .irregular import TimeSchedule, _Forcing, _ramp
from .laws import Measurements, Policy, ValveLaw
from .result import SimulationResult
from .sea_kernel import SeaPoint

#: Packed parameters of this simulator's compiled Functions (one call): openings, forcing at
#: the boat (:data:`models.layout.FORCING`), tank, hyd, blocked flag, surge switch.
FORCED_PARAMS = Layout("prm", (("u", OPENINGS.size), ("forcing", FORCING.size),
                               ("tank", TANK.size), ("hyd", HYD.size), ("blocked", 1),
                               ("surge", 1)))
#: Quadratures: those of the regular water-column form, then the distance run x (m).
QUADRATURES = INERTIAL_QUADRATURES
I_X = STATE_COLUMNS.size + len(QUADRATURES)  #: position of the distance x in the state
N_AUG = I_X + 1  #: size of the augmented state
#: Speed change (m/s) after which the hull's transfers are re-evaluated at a segment start,
#: at most every :data:`REFRESH_S` s (an evaluation of a BEM hull's transfers costs ~10 ms).
SPEED_REFRESH, REFRESH_S = 1e-3, 10.0
#: Largest start column velocity accepted, m/s.
MAX_COLUMN_SPEED = 50.0
#: A breakpoint beyond every record (the clock never reaches it), s.
NO_BREAK = 1e30
EVENT_KINDS = ("valve", "stop_top", "stop_bottom", "release", "turn", "check_close",
               "check_open", "closure")
_FORCING_SLICE = FORCED_PARAMS.slice("forcing")


def _forced_call(model: ConsistentModel, xa, prm):
    """``forced_inertial`` on the augmented state ``xa`` and packed parameters ``prm``."""
    a = FORCED_PARAMS.unpack(prm)
    xf = FORCED_COLUMNS.pack(zt=xa[I_ZT], speed=xa[I_SPEED], V_out=xa[I_V[0]], V_in=xa[I_V[1]])
    return model.forced_inertial(xf, a["u"], a["forcing"], a["tank"], a["hyd"], a["blocked"],
                                 a["surge"])


@lru_cache(maxsize=16)
def _compiled(model: ConsistentModel):
    """Compiled (augmented rhs, plate drive force, [p, V_out', V_in', kinetic + spring
    energy]) of (xa, packed :data:`FORCED_PARAMS`), the regular form's three callables."""
    xa, prm = ca.SX.sym("xa", N_AUG), FORCED_PARAMS.sym()
    xdot, y = _forced_call(model, xa, prm)
    fc = FORCING.unpack(FORCED_PARAMS.get(prm, "forcing"))
    c = FORCED_COLUMNS.unpack(xdot)
    ix = CONSISTENT_OUTPUTS.index
    xdot_a = ca.vertcat(
        STATE_COLUMNS.pack(z=fc["z_dot"], z_dot=fc["z_ddot"], zt=c["zt"], theta=1.0,
                           speed=c["speed"], V_out=c["V_out"], V_in=c["V_in"]),
        *[y[ix(n)] for n in QUADRATURES], xa[I_SPEED])
    f = ca.Function("irregular_tank_aug", [xa, prm], [xdot_a])
    fnet = ca.Function("irregular_tank_fnet", [xa, prm], [y[ix("F_net")]])
    aux = ca.Function("irregular_tank_aux", [xa, prm], [ca.vertcat(
        y[ix("p")], c["V_out"], c["V_in"], y[ix("kinetic_energy")] + y[ix("spring_energy")])])
    return tuple(compile_function(g) for g in (f, fnet, aux))


class _PointForcing(_Forcing):
    """:class:`simulation.irregular._Forcing` at one (t, x, U), times the start-up ramp.

    The forcing is linear in the components' sines and cosines and quadratic in U
    (:meth:`_Forcing.evaluate`); :meth:`set_speed` reads that map off ``evaluate`` once
    (F = (E0 + U E1 + U^2 E2) [W_s sin; W_c cos]), so a point costs two products."""

    def __init__(self, boat: Boat, sea: Sea, ramp_s: float) -> None:
        super().__init__(boat, sea.components)
        self.ramp_s = ramp_s
        #: (from time s, speed m/s, sine weights, cosine weights) of every evaluation
        self.refreshes: list[tuple[float, float, np.ndarray, np.ndarray]] = []

    def set_speed(self, speed: float) -> None:
        super().set_speed(speed)
        self.speed_ref = float(speed)
        ns, nc = self.ns, self.nc
        self._ws, self._wc = self.w_sin[:ns], self.w_cos[:nc]
        eye = np.eye(ns + nc)
        self.s0, self.c0 = eye[:ns], eye[ns:]
        self.ds, self.dc = np.zeros_like(self.s0), np.zeros_like(self.c0)
        self.x0 = np.zeros(ns + nc)
        f = [self.evaluate(self.x0, np.full(ns + nc, u)) for u in (0.0, 1.0, -1.0)]
        self._e0 = f[0]
        self._e1 = 0.5 * (f[1] - f[2])
        self._e2 = 0.5 * (f[1] + f[2]) - f[0]
        n = self.w.size
        self._wsc = np.zeros((ns + nc, 2 * n))  # [W_s 0; 0 W_c] on [sin; cos]
        self._wsc[:ns, :n], self._wsc[ns:, n:] = self._ws, self._wc
        self._phase = np.ascontiguousarray(np.column_stack([self.w, -self.kc, self.phi]))
        self._txo, self._trig = np.array([0.0, 0.0, 1.0]), np.empty(2 * n)
        self._kernel = None
        if SeaPoint.available():
            g = np.stack([e @ self._wsc for e in (self._e0, self._e1, self._e2)])  # (3, 7, 2n)
            self._kernel = SeaPoint(self.w, self.kc, self.phi, g[:, :, :n], g[:, :, n:])

    def refresh(self, t: float, speed: float) -> None:
        """Re-evaluate the transfers at ``speed`` (m/s) from time ``t`` (s)."""
        self.set_speed(speed)
        self.refreshes.append((float(t), float(speed), self.w_sin.copy(), self.w_cos.copy()))

    def point(self, t: float, x: float, u: float) -> np.ndarray:
        """The forcing (:data:`models.layout.FORCING`, 7 values) at t (s), x (m), U (m/s)."""
        if self._kernel is not None:
            ramp = 1.0 if t >= self.ramp_s else float(_ramp(np.array([t]), self.ramp_s)[0])
            return self._kernel(t, x, u, ramp)
        n = self.w.size
        self._txo[0], self._txo[1] = t, x
        th = self._phase @ self._txo  # omega t - k cos(beta) x + phi
        np.sin(th, out=self._trig[:n])
        np.cos(th, out=self._trig[n:])
        f = (self._e0 + u * (self._e1 + u * self._e2)) @ (self._wsc @ self._trig)
        if self.ramp_s > 0 and t < self.ramp_s:
            f = f * float(_ramp(np.array([t]), self.ramp_s)[0])
        return f

    def samples(self, t: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(7, n) forcing at sample times ``t`` with the transfers in force at each."""
        out = np.zeros((FORCING.size, t.size))
        keep = (self.w_sin, self.w_cos)
        marks = self.refreshes + [(math.inf, 0.0, None, None)]
        for (t0, _, ws, wc), (t1, _, _, _) in zip(marks[:-1], marks[1:]):
            m = (t >= t0) & (t < t1)
            if m.any():
                self.w_sin, self.w_cos = ws, wc
                out[:, m] = self(t[m], x[m], u[m]) * _ramp(t[m], self.ramp_s)
        self.w_sin, self.w_cos = keep
        return out


class _TimeBreaks:
    """The breakpoint source: a :class:`TimeSchedule`'s rows on the clock t (s), or none
    (``schedule`` None: both gates open, the check valves decide)."""

    def __init__(self, schedule: TimeSchedule | None) -> None:
        self.schedule = schedule

    def next_break(self, t: float) -> float:
        """The first row's time strictly after ``t`` (s), :data:`NO_BREAK` past the last."""
        if self.schedule is None:
            return NO_BREAK
        ts = self.schedule.time_s
        i = int(np.searchsorted(ts, t, side="right"))
        return float(ts[i]) if i < ts.size else NO_BREAK

    def at(self, t: float) -> tuple[float, float]:
        """Commanded (u_out, u_in) at ``t`` (s)."""
        if self.schedule is None:
            return 1.0, 1.0
        o, i = self.schedule.at(t)
        return float(o), float(i)


#: Surge inertia divisor of the pilot (:func:`simulate_irregular_tank`'s ``pilot_s``): the
#: surge time constant, ~400 s at 0.2 m/s for the default boat, becomes ~20 s, still several
#: wave periods.
PILOT_GAIN = 20.0
#: A causal law's control step, s (a valve actuator's response time is ~0.1 s; the check
#: valves themselves act at once, as events).
CONTROL_DT = 0.02
#: Control steps a segment is integrated at most before the law is asked
#: (:attr:`simulation.consistent._Integrator.max_span`).
LAW_SPAN_STEPS = 12


@lru_cache(maxsize=16)
def _measure_function(model: ConsistentModel):
    """Compiled (xa, prm :data:`FORCED_PARAMS`) -> [p (Pa), Q_out, Q_in (m^3/s)] of the
    water-column form at one point."""
    xa, prm = ca.SX.sym("xa", N_AUG), FORCED_PARAMS.sym()
    _, y = _forced_call(model, xa, prm)
    ix = CONSISTENT_OUTPUTS.index
    return compile_function(ca.Function("irregular_tank_measure", [xa, prm],
                                        [ca.vertcat(y[ix("p")], y[ix("Q_out")], y[ix("Q_in")])]))


@lru_cache(maxsize=32)
def _law_function(law: ValveLaw):
    """Compiled (measurements [6], u_prev [2], parameters [n]) -> openings [2] of a causal law
    (its :meth:`ValveLaw.openings`) at one control instant."""
    m = ca.SX.sym("m", len(Measurements._fields))
    u_prev, prm = ca.SX.sym("u_prev", OPENINGS.size), ca.SX.sym("prm", len(law.parameters))
    out = law.openings(Measurements(*[m[i] for i in range(m.numel())]), u_prev, prm)
    return compile_function(ca.Function(f"law_{law.name.replace('-', '_')}", [m, u_prev, prm],
                                        [ca.vertcat(out.outlet, out.inlet)]))


class _LawBreaks:
    """The breakpoint source of a causal law sampled every ``dt`` s (instants k dt on the
    clock): no breakpoints of its own (the integrator asks :meth:`decide` along each
    segment's dense output); the decisions in force and their record (the realised
    schedule)."""

    def __init__(self, policy: Policy, dt: float) -> None:
        self.policy, self.dt = policy, float(dt)
        self.fn = _law_function(policy.law)
        self.values = np.asarray(policy.values, dtype=float).reshape(-1, 1)
        self.u: tuple[float, float] = (0.0, 0.0)  # both gates shut before the first decision
        self.k_next = 0  # the first control instant not yet decided
        self.p_last: float | None = None
        self.rows: list[tuple[float, float, float]] = []

    def next_break(self, t: float) -> float:
        return NO_BREAK

    def at(self, t: float) -> tuple[float, float]:
        return self.u

    def instants(self, t_end: float) -> np.ndarray:
        """The undecided control instants up to ``t_end`` (s)."""
        k_end = int(math.floor(t_end / self.dt + 1e-9))
        return np.arange(self.k_next, k_end + 1) * self.dt

    def decide(self, times: np.ndarray, meas3: np.ndarray, zeta: np.ndarray,
               z_dot: np.ndarray) -> tuple[int, tuple[float, float]] | None:
        """Decide at ``times`` (measured p, Q_out, Q_in ``meas3`` (3, n), the elevation and the
        heave rate): (index of the first change, the new openings) or None; the instants up
        to it (or all) are consumed."""
        p, q_out, q_in = meas3
        first = p[:min(1, p.size)] if self.p_last is None else np.array([self.p_last])
        p_prev = np.concatenate([first, p[:-1]])
        m = np.vstack([p, (p - p_prev) / self.dt, zeta, z_dot, q_out, q_in])
        n = times.size
        u_prev, values = np.array(self.u), self.values[:, 0]
        dec = None
        for j in range(n):  # the law at each instant in turn, up to its first change
            d = self.fn(m[:, j], u_prev, values)
            if np.any(d != u_prev):
                dec = d
                break
        self.k_next += j + 1
        self.p_last = float(p[j])
        if dec is None:
            return None
        self.u = (float(dec[0]), float(dec[1]))
        self.rows.append((float(times[j]), *self.u))
        return j, self.u

    def start(self, t0: float, meas3: np.ndarray, zeta: float, z_dot: float) -> None:
        """The first decision, at the start ``t0`` (s) of the run; the next at the first
        control instant after it."""
        self.rows = [(0.0, *self.u)]
        self.k_next = 0
        self.decide(np.array([t0]), meas3, np.array([zeta]), np.array([z_dot]))
        self.k_next = int(math.floor(t0 / self.dt + 1e-9)) + 1

    def schedule(self) -> TimeSchedule:
        """The openings the law commanded, as a time schedule (rows at its changes)."""
        rows = {}
        for t, o, i in self.rows:
            rows[t] = (o, i)
        ts = np.array(sorted(rows))
        return TimeSchedule(ts, np.array([rows[t][0] for t in ts]),
                            np.array([rows[t][1] for t in ts]))


class _SeaClock:
    """What the integrator asks of its sea: a short encounter period (its probe step)."""

    def __init__(self, forcing: _Forcing) -> None:
        self.forcing = forcing

    def encounter_period(self, speed: float) -> float:
        we = np.abs(self.forcing.w - self.forcing.kc * speed)
        return 2.0 * math.pi / max(float(np.max(we)), 1e-6)


class _IrregularTankIntegrator(_InertialIntegrator):
    """The water-column integrator with the forcing of an irregular sea at (t, x) and the
    valves' breakpoints in time (module text); everything else is the regular form's."""

    def __init__(self, boat: Boat, sea: Sea, schedule: "TimeSchedule | Policy | None",
                 surge: bool, rtol: float, ramp_s: float, speed: float,
                 control_dt: float = 0.0) -> None:
        # the base initialisers build the regular wave's Functions: set their fields here
        self.boat, self.rtol = boat, rtol
        if isinstance(schedule, Policy):
            self.schedule = _LawBreaks(schedule, control_dt)
            self.sampled_law = True
            self.max_span = LAW_SPAN_STEPS * float(control_dt)
            self.measure = _measure_function(consistent_model(boat))
        else:
            self.schedule = _TimeBreaks(schedule)
        self.model = consistent_model(boat)
        self.forcing = _PointForcing(boat, sea, ramp_s)
        self.forcing.refresh(0.0, speed)
        self.sea = _SeaClock(self.forcing)
        self.tank_v = tank_vector(boat.tank)
        self.hyd_v = hydraulic_vector(boat.tank)
        self.surge = 1.0 if surge else 0.0
        self.stroke = boat.tank.stroke
        self.segments = []
        self.events = []
        self.last_open = [1.0, 1.0]
        self.p_tol = 1e-6 * boat.hull.mass * boat.water.gravity / boat.tank.plate_area
        self.i_impact = STATE_COLUMNS.size + QUADRATURES.index("impact_loss")
        self.i_closure = STATE_COLUMNS.size + QUADRATURES.index("closure_loss")
        self.instant_closure = boat.tank.closes_instantly
        f, fnet, aux = _compiled(self.model)
        point = self.forcing.point
        last = [None, None]  # the last (t, x, U, transfer speed) and the forcing there
        self.forcing_calls = 0

        def forcing_at(x):
            key = (x[I_THETA], x[I_X], x[I_SPEED], self.forcing.speed_ref)
            if key != last[0]:  # the step's last stage and the events share a point
                last[0], last[1] = key, point(x[I_THETA], x[I_X], x[I_SPEED])
                self.forcing_calls += 1
            return last[1]

        def at_boat(fn):
            def call(x, prm):
                p = prm.copy()
                p[_FORCING_SLICE] = forcing_at(x)
                return fn(x, p)
            return call
        self.f, self.fnet, self.aux = at_boat(f), at_boat(fnet), at_boat(aux)

    def _prm(self, u: tuple[float, float], blocked: float) -> np.ndarray:
        """Packed :data:`FORCED_PARAMS` (the forcing slot is filled at each call)."""
        return FORCED_PARAMS.pack(u=u, forcing=np.zeros(FORCING.size), tank=self.tank_v,
                                  hyd=self.hyd_v, blocked=blocked, surge=self.surge)

    def _measurements(self, times: np.ndarray, xa: np.ndarray, prm: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, Q_out, Q_in) (3, n), zeta and z' (n) at ``times`` (s) and states ``xa``
        (N_AUG, n) under a segment's packed parameters ``prm`` (openings in effect)."""
        n = times.size
        fc, meas, p = np.empty((FORCING.size, n)), np.empty((3, n)), prm.copy()
        point = self.forcing.point
        for j in range(n):
            fc[:, j] = p[_FORCING_SLICE] = point(times[j], xa[I_X, j], xa[I_SPEED, j])
            meas[:, j] = self.measure(xa[:, j], p)
        return meas, fc[FORCING.index("zeta")], fc[FORCING.index("z_dot")]

    def start_law(self, xa: np.ndarray, t0: float) -> None:
        """A causal law's first decision at the start state ``xa`` (both gates shut)."""
        src = self.schedule
        ue, _ = self._effective(xa, src.u)
        m, zeta, zd = self._measurements(np.array([t0]), xa[:, None], self._prm(ue, 0.0))
        src.start(t0, m, float(zeta[0]), float(zd[0]))

    def _law_decision(self, sol, t, t_new, u, prm):
        """The law's decisions at its control instants in (t, t_new] along the segment's
        dense output (:meth:`simulation.consistent._Integrator._law_decision`)."""
        src = self.schedule
        times = src.instants(t_new + 1e-12 * max(1.0, abs(t_new)))
        if not times.size:
            return None
        xs = np.atleast_2d(sol.sol(times)).reshape(N_AUG, -1)
        m, zeta, zd = self._measurements(times, xs, prm)
        got = src.decide(times, m, zeta, zd)
        if got is None:
            return None
        j, u_new = got
        cut = times[j] < t_new - 1e-9 * src.dt
        return float(times[j]), xs[:, j], u_new, bool(cut)

    def _start_segment(self, xa, u, t, hint, force):
        """The regular form's segment start, after re-evaluating the hull's transfers if the
        speed has moved by more than :data:`SPEED_REFRESH` since they were (at most every
        :data:`REFRESH_S` s)."""
        if self.surge and abs(xa[I_SPEED] - self.forcing.speed_ref) > SPEED_REFRESH \
                and t >= self.forcing.refreshes[-1][0] + REFRESH_S:
            self.forcing.refresh(t, xa[I_SPEED])
        return super()._start_segment(xa, u, t, hint, force)


@dataclass
class IrregularTankResult(SimulationResult):
    """Samples from the start (ramp included; states ``zt``, ``speed``, ``V_out``, ``V_in``,
    distance ``x``, the forcing's ``z``, ``z_dot``); ``summary['record_start_s']`` marks where
    the statistics begin. ``wall_time_s``: the run's wall-clock time, s."""

    wall_time_s: float = 0.0
    #: augmented states (:func:`initial_state`'s layout) at the record's start (after the
    #: ramp) and at its end: a later run started from ``end_state`` continues this one
    record_start_state: np.ndarray | None = None
    end_state: np.ndarray | None = None
    #: the commanded openings: the given schedule, or the ones a causal law decided (None:
    #: check valves alone)
    schedule: TimeSchedule | None = None


def _check_inputs(boat: Boat, sea: Sea, schedule, speed: float, duration: float,
                  ramp_s: float, sample_dt: float, zt0: float | None, rtol: float,
                  columns: tuple[float, float] = (0.0, 0.0),
                  start: np.ndarray | None = None) -> None:
    """Raise :class:`InputError` (one line: field, allowed range, value) on a bad input."""
    if not boat.tank.inertial:
        raise InputError("tank", "a tank with water columns for the whole-tank irregular "
                         "simulator (the quasi-steady tank: simulation/irregular.py)",
                         "quasi-steady")
    if not isinstance(sea, Sea) or sea.components.size == 0 \
            or not np.any(sea.components.amplitude_m > 0):
        raise InputError("sea", "a sea with at least one component of amplitude > 0",
                         type(sea).__name__)
    if schedule is not None and not isinstance(schedule, (TimeSchedule, Policy)):
        raise InputError("schedule", "a TimeSchedule, a causal law's Policy or None (check "
                         "valves)", type(schedule).__name__)
    check_speed("speed", speed)
    require_range("duration", duration, 0.0, MAX_DURATION_S, lo_open=True, unit="s")
    require_range("ramp_s", ramp_s, 0.0, MAX_DURATION_S, unit="s")
    require_range("sample_dt", sample_dt, 0.0, duration, lo_open=True, unit="s")
    require_range("rtol", rtol, 1e-13, 1e-3, unit="-")
    if zt0 is not None:
        require_range("zt0", zt0, 0.0, boat.tank.stroke, unit="m")
    for name, v in zip(("columns V_out", "columns V_in"), columns):
        require_range(name, v, 0.0, MAX_COLUMN_SPEED, unit="m/s")
    if start is not None:
        x = np.asarray(start, dtype=float)
        if x.shape != (N_AUG,) or not np.all(np.isfinite(x)):
            raise InputError("start", f"{N_AUG} finite values (an augmented state)",
                             getattr(x, "shape", start))


def initial_state(boat: Boat, speed: float, zt0: float | None = None,
                  columns: tuple[float, float] = (0.0, 0.0), t0: float = 0.0) -> np.ndarray:
    """Augmented start state: plate at ``zt0`` (m, default the spring's neutral position
    within the stroke), column velocities ``columns`` (m/s), speed (m/s), clock ``t0`` (s),
    quadratures and distance zero. The hull slots are filled from the forcing at the start."""
    xa = np.zeros(N_AUG)
    stroke = boat.tank.stroke
    xa[I_ZT] = min(max(boat.tank.spring_neutral, 0.0), stroke) if zt0 is None else float(zt0)
    xa[I_SPEED], xa[I_THETA] = float(speed), float(t0)
    xa[list(I_V)] = [float(v) for v in columns]
    return xa


def simulate_irregular_tank(boat: Boat, sea: Sea,
                            schedule: "TimeSchedule | Policy | None" = None,
                            speed: float = 0.5, duration: float = 60.0,
                            hold_speed: bool = False, ramp_s: float = 0.0,
                            sample_dt: float = 0.05, zt0: float | None = None,
                            columns: tuple[float, float] = (0.0, 0.0), rtol: float = RTOL,
                            start: np.ndarray | None = None,
                            control_dt: float = CONTROL_DT, pilot_s: float = 0.0,
                            pilot_gain: float = PILOT_GAIN) -> IrregularTankResult:
    """Simulate the whole tank in ``sea`` for ``ramp_s + duration`` s from ``speed`` (m/s).

    Parameters
    ----------
    boat : Boat
        A boat whose tank has water columns (``boat.tank.inertial``).
    sea : Sea
        Any sea (its components, :class:`models.waves.WaveComponents`).
    schedule : TimeSchedule, Policy or None
        Commanded openings in time (s from the start, ramp included); a causal law
        (:class:`simulation.laws.Policy`) deciding the gates every ``control_dt`` s from
        what is measured then (the realised openings are ``result.schedule``); None: both
        gates open, check valves alone.
    speed : float
        Start speed U0, m/s (held with ``hold_speed``).
    duration : float
        Record length after the ramp, s.
    ramp_s : float
        Half-cosine ramp of the forcing from 0, s (excluded from the statistics).
    sample_dt : float
        Sample spacing of the outputs, s.
    zt0, columns : float, (float, float)
        Plate start position (m) and column velocities (m/s).
    rtol : float
        DOP853 relative tolerance.
    start : ndarray, optional
        A full augmented start state (as :func:`initial_state`), overriding the above.
    control_dt : float
        A causal law's control step, s (its decisions at the instants k control_dt).
    pilot_s, pilot_gain : float
        After the ramp, ``pilot_s`` s (excluded from the statistics) with the surge inertia
        divided by ``pilot_gain``: the speed settles to the law's cruise in tau / gain
        instead of the surge time constant tau = M / R'(U) (hundreds of seconds at walking
        pace), so the record starts near it. The plate, columns and hull are unchanged.

    Returns
    -------
    IrregularTankResult
        Samples of every output of the consistent model and of the states; the summary holds
        the record's exact means, its energy audit, the mean speed (distance / duration),
        the events by kind and per second, and the wall time.
    """
    wall = _time.perf_counter()
    _check_inputs(boat, sea, schedule, speed, duration, ramp_s, sample_dt, zt0, rtol, columns,
                  start)
    require_range("control_dt", control_dt, 1e-4, 1.0, unit="s")
    require_range("pilot_s", pilot_s, 0.0, MAX_DURATION_S, unit="s")
    require_range("pilot_gain", pilot_gain, 1.0, 1000.0, unit="-")
    with threadpool_limits(1, user_api="blas"):  # small products: threads only contend
        result = _simulate(boat, sea, schedule, speed, duration, hold_speed, ramp_s,
                           sample_dt, zt0, columns, rtol, start, control_dt, pilot_s,
                           pilot_gain)
    wall = _time.perf_counter() - wall
    result.summary["wall_time_s"] = result.wall_time_s = wall
    return result


def _simulate(boat: Boat, sea: Sea, schedule: TimeSchedule | None, speed: float,
              duration: float, hold_speed: bool, ramp_s: float, sample_dt: float,
              zt0: float | None, columns: tuple[float, float], rtol: float,
              start: np.ndarray | None, control_dt: float = CONTROL_DT,
              pilot_s: float = 0.0, pilot_gain: float = PILOT_GAIN) -> IrregularTankResult:
    """:func:`simulate_irregular_tank` on checked inputs: the ramp, then the record."""
    integ = _IrregularTankIntegrator(boat, sea, schedule, not hold_speed, rtol, ramp_s, speed,
                                     control_dt)
    xa0 = initial_state(boat, speed, zt0, columns) if start is None else np.array(start, float)
    fc0 = integ.forcing.point(xa0[I_THETA], xa0[I_X], xa0[I_SPEED])
    xa0[I_Z], xa0[I_ZD] = fc0[FORCING.index("z")], fc0[FORCING.index("z_dot")]
    t0 = float(xa0[I_THETA])
    if integ.sampled_law:
        integ.start_law(xa0, t0)
    t_rec = t0 + ramp_s + pilot_s
    t_end = t_rec + duration
    n = int(math.floor((t_end - t0) / sample_dt + 1e-9))
    t_eval = t0 + np.arange(n + 1) * sample_dt
    samples = []
    xa_rec = xa0
    surge = integ.surge
    for a, b, gain in ((t0, t0 + ramp_s, 1.0), (t0 + ramp_s, t_rec, pilot_gain)):
        if b > a:
            integ.surge = surge * gain
            xa_rec, smp = integ.run(xa_rec, a, b, t_eval=t_eval)
            samples += smp
    integ.surge = surge
    xa_end, smp = integ.run(xa_rec, t_rec, t_end, t_eval=t_eval)
    samples += smp
    ts = np.concatenate([s[0] for s in samples])
    xs = np.hstack([s[1] for s in samples])
    ts, idx = np.unique(ts, return_index=True)
    out = _outputs(integ, ts, xs[:, idx])
    summary = _summary(integ, xa_rec, xa_end, duration, t_rec, out, ts)
    summary.update(_record_figures(boat, sea, schedule, integ, xa_rec, xa_end, duration,
                                   out, ts, t_rec, ramp_s, control_dt))
    summary.update(pilot_s=pilot_s, pilot_inertia_divisor=pilot_gain if pilot_s > 0 else 1.0)
    realised = integ.schedule.schedule() if integ.sampled_law else schedule
    return IrregularTankResult("consistent-irregular-tank", ts, out, list(integ.events),
                               summary, record_start_state=np.array(xa_rec, dtype=float),
                               end_state=np.array(xa_end, dtype=float), schedule=realised)


def _outputs(integ: _IrregularTankIntegrator, t: np.ndarray, xa: np.ndarray) -> dict:
    """Every output at the samples (states, :data:`CONSISTENT_OUTPUTS`, openings)."""
    uo, ui, bl = integ.openings_at(t)
    ue = integ.effective_openings_at(t)
    n = t.size
    fc = integ.forcing.samples(t, xa[I_X], xa[I_SPEED])
    xf = np.vstack([xa[I_ZT], xa[I_SPEED], xa[I_V[0]], xa[I_V[1]]])
    _, y = integ.model.forced_inertial.map(n)(
        xf, ue, fc, np.tile(integ.tank_v[:, None], n), np.tile(integ.hyd_v[:, None], n),
        bl[None, :], np.full((1, n), integ.surge))
    y = np.asarray(y)
    out = {name: y[i] for i, name in enumerate(CONSISTENT_OUTPUTS)}
    out.update(zt=xa[I_ZT], speed=xa[I_SPEED], V_out=xa[I_V[0]], V_in=xa[I_V[1]],
               x=xa[I_X], z=fc[FORCING.index("z")], z_dot=fc[FORCING.index("z_dot")])
    out.update(u_out=uo, u_in=ui, blocked=bl, u_out_eff=ue[OUTLET], u_in_eff=ue[INLET])
    return out


def record_means(xa_start: np.ndarray, xa_end: np.ndarray, duration: float) -> dict:
    """Exact means (W, N, m^3/s) of the quadratures between two augmented states."""
    d = (xa_end[STATE_COLUMNS.size:I_X] - xa_start[STATE_COLUMNS.size:I_X]) / duration
    return {name: float(d[i]) for i, name in enumerate(QUADRATURES)}


def record_audit(integ: _IrregularTankIntegrator, xa_start: np.ndarray, xa_end: np.ndarray,
                 duration: float) -> dict:
    """Energy audit of a record (:func:`models.metrics.consistent_energy_audit`): plate +
    inertia power = damper, jet, orifice, impact and closure losses + storage change."""
    stored = (_energies(integ, xa_end) - _energies(integ, xa_start)) / duration
    return metrics.consistent_energy_audit(record_means(xa_start, xa_end, duration), stored)


def _summary(integ: _IrregularTankIntegrator, xa_start: np.ndarray, xa_end: np.ndarray,
             duration: float, t_rec: float, out: dict, ts: np.ndarray) -> dict:
    """The record's figures: exact means and audit from its end states (``xa_start`` at
    ``t_rec`` s, ``xa_end``), mean speed (distance / ``duration``), events."""
    n_events = len([1 for t, _ in integ.events if t >= t_rec])
    rec = ts >= t_rec - 1e-12
    return {
        "model": "consistent (water columns, irregular sea)",
        "hold_speed": not integ.surge, "duration_s": duration, "record_start_s": t_rec,
        "initial_speed_m_s": float(xa_start[I_SPEED]),
        "final_speed_m_s": float(xa_end[I_SPEED]),
        "mean_speed_m_s": float((xa_end[I_X] - xa_start[I_X]) / duration),
        "distance_m": float(xa_end[I_X] - xa_start[I_X]),
        "means": record_means(xa_start, xa_end, duration),
        "energy_audit": record_audit(integ, xa_start, xa_end, duration),
        "zt_range_m": [float(out["zt"][rec].min()), float(out["zt"][rec].max())],
        "events": {k: sum(1 for t, e in integ.events if e == k and t >= t_rec)
                   for k in EVENT_KINDS},
        "events_per_s": n_events / duration,
        "segments": len(integ.segments),
        "transfer_refreshes": len(integ.forcing.refreshes),
        "forcing_evaluations": integ.forcing_calls,
    }


def _record_figures(boat: Boat, sea: Sea, schedule, integ: _IrregularTankIntegrator,
                    xa_start: np.ndarray, xa_end: np.ndarray, duration: float, out: dict,
                    ts: np.ndarray, t_rec: float, ramp_s: float, control_dt: float) -> dict:
    """The figures :func:`simulation.irregular.simulate_irregular` reports, for this record:
    the policy, the sea's figures, the mean speed's standard error (from the sampled speed's
    autocorrelation), the stored volume's change and the volume-balanced speed, the capture
    width (IEC TS 62600-100 names)."""
    from wave_actuator_ocp.models.hull import hydrodynamics_record

    from .irregular import _capture_width, _sea_figures, mean_and_stderr
    rec = ts >= t_rec - 1e-12
    speeds = out["speed"][rec]
    _, se, tau = mean_and_stderr(speeds)
    means = record_means(xa_start, xa_end, duration)
    mean_u = float((xa_end[I_X] - xa_start[I_X]) / duration)
    rho = boat.water.density
    area = boat.tank.plate_area
    dv = float((xa_start[I_ZT] - xa_end[I_ZT]) * area)  # m^3 the tank gave up
    q_out, thrust = means.get("Q_out", 0.0), means.get("thrust", 0.0)
    jet = (thrust + rho * float(np.mean(speeds)) * means.get("Q_in", 0.0))
    v_jet = jet / (rho * q_out) if q_out > 0 else 0.0
    volume_thrust = rho * v_jet * dv / duration
    # first order only: defined where the stored volume bought under half the thrust
    corr = math.sqrt((thrust - volume_thrust) / thrust) \
        if thrust > 0 and abs(volume_thrust) < 0.5 * thrust else math.nan
    sea_fig = _sea_figures(sea, boat)
    policy = ({"policy": "check-valve gates open"} if schedule is None else
              schedule.as_dict() if isinstance(schedule, Policy) else {"policy": "schedule"})
    uo = out["u_out"][rec]
    ui = out["u_in"][rec]
    return {
        "policy": policy, "sea_state": sea_fig,
        "hydrodynamics": hydrodynamics_record(boat.hull),
        "tank": "whole (water columns, check valves, plate mass, tank water)",
        "ramp_s": ramp_s, "dt_s": control_dt,
        "mean_speed_stderr_m_s": se,
        "speed_autocorrelation_time_s": tau * float(np.median(np.diff(ts))) if ts.size > 1
        else math.nan,
        "speed_std_m_s": float(np.std(speeds)),
        "zt_record_start_m": float(xa_start[I_ZT]), "zt_record_end_m": float(xa_end[I_ZT]),
        "stored_volume_change_m3": dv, "stored_volume_thrust_N": volume_thrust,
        "mean_speed_volume_balanced_m_s": mean_u * corr if integ.surge else math.nan,
        "valve_switches": int(np.sum(np.abs(np.diff(uo)) > 0.5)
                              + np.sum(np.abs(np.diff(ui)) > 0.5)),
        # the wave's work on the tank: on the plate and on the tank water it accelerates
        **_capture_width(means.get("plate_power", math.nan) + means.get("inertia_power", 0.0),
                         sea_fig, boat),
    }

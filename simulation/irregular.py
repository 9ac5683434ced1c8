"""Time-domain simulation of the ``consistent`` variant in an irregular sea, with surge.

The sea enters only through the forcing at the boat: for components a_i, omega_i, k_i,
beta_i, phi_i (:mod:`models.waves`) and the boat's travelled distance x(t) (a state),

    theta_i = omega_i t - k_i x cos(beta_i) + phi_i,         theta_i' = omega_e,i(U),
    zeta = sum a_i sin(theta_i),  z = sum a_i Im(H(omega_e,i) e^{i theta_i}),

with the hull's heave transfer H of :func:`models.hull.heave_transfer` at each component's
encounter frequency (the hull is linear and driven by the wave alone, so its response is the
superposition of its steady responses; H is re-evaluated at the current speed every chunk,
``CHUNK_S`` seconds: the speed changes over tens of seconds). zeta', zeta'', z', z'' follow
with theta_i' = omega_e,i (quasi-steady, as for the regular wave). The tank, valves and surge
are the model's ``forced`` Function (:mod:`models.dynamics`).

Integration: classical Runge-Kutta (RK4) with a fixed step dt (at least ``STEPS_PER_PERIOD``
steps per shortest encounter period), the model and the valve law compiled together into one
step that is repeated over a chunk in C (CasADi ``mapaccum``). The valve law is a sampled
controller: it decides the openings at the start of each step from the measurements then
(:mod:`simulation.laws`). The plate's stops: a plate on a stop whose valve would push it further
is held there (no flow) for the step; a step that overshoots a stop ends on it. Because the
phases depend on x(t), the forcing of a chunk is computed on a predicted path and the chunk
re-integrated on the path it produced until x changes by less than ``X_TOL`` m.

Start-up: the wave amplitudes rise with a half-cosine ramp over ``ramp_s``; a pilot of
``pilot_s`` seconds follows in which the surge inertia is divided by ``PILOT_GAIN`` and the
plate's volume rate multiplied by ``PILOT_PLATE_GAIN``, so that the speed and the stored volume
settle on their statistical equilibrium quickly (a law that lets out more than it takes in
drains the tank's 5 m^3 over tens of minutes; where the mean thrust equals the mean resistance
and where the plate's flows balance do not depend on either factor). The record then runs for
``duration`` s with the true dynamics. Ramp and pilot are excluded from every statistic; the
stored volume change over the record is reported (``stored_volume_change_m3``). The mean speed is the distance run over the record
divided by its duration; its standard error comes from the integrated autocorrelation time of
the speed samples (:func:`mean_and_stderr`).

:class:`SegmentSimulator` continues a run from any state it passed through (the non-causal
optimiser tries a window's schedule that way); cut at a chunk boundary, a run repeats the
uncut one exactly (the path iteration of a chunk converges on the steps it keeps).
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import casadi as ca
import numpy as np
from threadpoolctl import threadpool_limits

from wave_actuator_ocp.models import metrics
from wave_actuator_ocp.models.dynamics import (CONSISTENT_OUTPUTS, IRREGULAR_TANK,
                                               QUASI_STEADY_HYD,
                                               ConsistentModel, require_quasi_steady_tank,
                                               consistent_model, tank_vector)
from wave_actuator_ocp.models.errors import InputError, require_positive
from wave_actuator_ocp.models.hull import (DEFAULT_MAX_UNRESOLVED_ENERGY, heave_transfer,
                                           hydrodynamics_record, plate_force, plate_transfer,
                                           resolve_irregular, resolved_range_report)
from wave_actuator_ocp.models.layout import (FORCED_STATE, FORCING, OPENINGS, STEP_FORCING,
                                             STEP_GAINS, STEP_STAGE, STEP_STATE, TANK)
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.waves import Sea, WaveComponents

from .compiled import compile_function
from .consistent import QUADRATURES
from .laws import Measurements, Policy, ValveLaw
from .result import SimulationResult

STATE_NAMES = ("zt", "speed", "x", "u_out", "u_in", "p_prev") + QUADRATURES
assert len(STATE_NAMES) == STEP_STATE.size + len(QUADRATURES)
RECORD_NAMES = ("zeta", "z", "z_dot", "Fw", "p", "Q_out", "Q_in", "thrust", "resistance",
                "u_out", "u_in", "blocked")
#: Rows of the step's state (:data:`models.layout.STEP_STATE`; quadratures from I_Q on).
I_ZT, I_SPEED, I_X = (STEP_STATE.index(n) for n in ("zt", "speed", "x"))
I_Q = STEP_STATE.size
#: Rows of the openings in the step's records.
R_U_OUT, R_U_IN = RECORD_NAMES.index("u_out"), RECORD_NAMES.index("u_in")
R_OPENINGS = slice(R_U_OUT, R_U_IN + 1)  #: both openings, rows in OPENINGS order
assert R_OPENINGS.stop - R_OPENINGS.start == OPENINGS.size
R_THRUST = RECORD_NAMES.index("thrust")  #: row of the thrust in the records
STEPS_PER_PERIOD = 24
CHUNK_STEPS = 128
X_TOL = 1e-4  #: m, convergence of a chunk's path (phase error <= k_max X_TOL)
PHASE_TOL = 3e-2  #: rad, largest phase shift the first-order path correction may carry
MAX_PASSES = 6
PILOT_GAIN = 5.0
PILOT_PLATE_GAIN = 20.0
DEFAULT_RAMP_S = 60.0
DEFAULT_PILOT_S = 120.0
DEFAULT_SPEED_M_S = 0.5  #: start speed of a run (and of the non-causal optimum, the tuning)
#: The summary's keys on the range a BEM hull resolves (:func:`models.hull.
#: resolved_range_report`; absent for the paper's constants).
RESOLVED_KEYS = ("energy_fraction_cut", "resolved_speed_max_m_s", "left_resolved_range",
                 "resolved_range")
#: Those a causal law's policy.json and a non-causal schedule.json carry beside their figures.
RESOLVED_RECORD_KEYS = RESOLVED_KEYS[:3]


def resolved_record(summary: dict) -> dict:
    """:data:`RESOLVED_RECORD_KEYS` of a run's summary (none for the paper's constants)."""
    return {k: summary[k] for k in RESOLVED_RECORD_KEYS if k in summary}


@dataclass(frozen=True)
class TimeSchedule:
    """Openings (piecewise constant) as a time series: ``time_s[i]`` (s, increasing, the
    first 0) holds ``outlet[i]``, ``inlet[i]`` until the next row; the last row holds on."""

    time_s: np.ndarray
    outlet: np.ndarray
    inlet: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.time_s, dtype=float)
        o, i = np.asarray(self.outlet, dtype=float), np.asarray(self.inlet, dtype=float)
        if t.ndim != 1 or t.size == 0 or o.shape != t.shape or i.shape != t.shape:
            raise InputError("schedule", "time_s, outlet_open, inlet_open rows of equal length")
        if not np.all(np.isfinite(t)) or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise InputError("schedule time_s", "strictly increasing from 0")
        for name, v in (("outlet_open", o), ("inlet_open", i)):
            if not np.all(np.isfinite(v)) or v.min() < 0.0 or v.max() > 1.0:
                raise InputError(name, "in [0, 1]")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "outlet", o)
        object.__setattr__(self, "inlet", i)

    def at(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Openings in force at times ``t`` (s)."""
        idx = np.clip(np.searchsorted(self.time_s, np.asarray(t, dtype=float) + 1e-12,
                                      side="right") - 1, 0, self.time_s.size - 1)
        return self.outlet[idx], self.inlet[idx]


# --------------------------------------------------------------------------- compiled step
def _step_function(model: ConsistentModel, law: ValveLaw | None) -> ca.Function:
    """One RK4 step with the valve law (None: the openings ``sched`` of a time schedule):
    (X, F[21], sched[2], prm[law's parameters], dt, gain[2], tank) -> (X+, r);
    gain = [surge gain (0 holds the speed), plate gain (speeds the plate up in the pilot)]."""
    boat = model.boat
    nq = len(QUADRATURES)
    nx = STEP_STATE.size + nq
    X = ca.SX.sym("X", nx)
    F = STEP_FORCING.sym()
    sched = ca.SX.sym("sched", OPENINGS.size)
    prm = ca.SX.sym("prm", _n_parameters(law))
    dt, gain = ca.SX.sym("dt"), STEP_GAINS.sym()
    surge = STEP_GAINS.get(gain, "surge")
    design = ca.SX.sym("design", 5)
    st = STEP_STATE.unpack(X)
    zt, speed, u_prev, p_prev = st["zt"], st["speed"], st["u"], st["p_prev"]
    q0 = X[I_Q:]
    stroke, mass = boat.tank.stroke, boat.hull.mass
    ip = CONSISTENT_OUTPUTS.index
    qidx = [ip(n) for n in QUADRATURES]

    def blocked_for(u, forcing, z_t):
        fnet = forcing[FORCING.index("Fw")] - design[TANK.index("c_t")] * z_t
        top = ca.logic_and(ca.logic_and(z_t >= stroke * (1.0 - 1e-12), fnet > 0),
                           OPENINGS.get(u, "outlet") > 0)
        bottom = ca.logic_and(ca.logic_and(z_t <= stroke * 1e-12, fnet < 0),
                              OPENINGS.get(u, "inlet") > 0)
        return ca.if_else(ca.logic_or(top, bottom), 1.0, 0.0)

    f0 = STEP_FORCING.get(F, "start")
    fc0 = FORCING.unpack(f0)
    _, y_prev = model.forced(FORCED_STATE.pack(zt=zt, speed=speed), u_prev, f0, design,
                             QUASI_STEADY_HYD, blocked_for(u_prev, f0, zt), surge)
    p0 = y_prev[ip("p")]
    if law is None:
        u = sched
    else:
        meas = Measurements(p=p0, p_rate=(p0 - p_prev) / dt, zeta=fc0["zeta"], z_dot=fc0["z_dot"],
                            q_out=y_prev[ip("Q_out")], q_in=y_prev[ip("Q_in")])
        u = ca.vertcat(*law.openings(meas, u_prev, prm))
    blk = blocked_for(u, f0, zt)

    def g(s, forcing):
        c = STEP_STAGE.unpack(s)
        xdot, y = model.forced(FORCED_STATE.pack(zt=c["zt"], speed=c["speed"]), u, forcing, design,
                               QUASI_STEADY_HYD, blk, surge)
        stage = STEP_STAGE.pack(zt=STEP_GAINS.get(gain, "plate") * FORCED_STATE.get(xdot, "zt"),
                                speed=FORCED_STATE.get(xdot, "speed"), x=c["speed"])
        return ca.vertcat(stage, y[qidx]), y

    s0 = ca.vertcat(STEP_STAGE.pack(zt=zt, speed=speed, x=st["x"]), q0)
    f_mid = STEP_FORCING.get(F, "mid")
    k1, y0 = g(s0, f0)
    k2, _ = g(s0 + 0.5 * dt * k1, f_mid)
    k3, _ = g(s0 + 0.5 * dt * k2, f_mid)
    k4, _ = g(s0 + dt * k3, STEP_FORCING.get(F, "end"))
    s1 = s0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    c1 = STEP_STAGE.unpack(s1)
    zt1 = ca.fmin(ca.fmax(c1["zt"], 0.0), stroke)
    # a step that overshoots a stop: the flows stop at the contact, so the quadratures keep the
    # part of the step before it (linear in the plate's travel)
    travel = c1["zt"] - zt
    frac = ca.if_else(ca.fabs(travel) > 0, (zt1 - zt) / (travel + 1e-300), 1.0)
    q1 = q0 + frac * (s1[STEP_STAGE.size:] - q0)
    x_next = ca.vertcat(STEP_STATE.pack(zt=zt1, speed=c1["speed"], x=c1["x"], u=u, p_prev=p0),
                        q1)
    rec = ca.vertcat(fc0["zeta"], fc0["z"], fc0["z_dot"], fc0["Fw"], y0[ip("p")], y0[ip("Q_out")],
                     y0[ip("Q_in")], y0[ip("thrust")], y0[ip("resistance")], u, blk)
    return ca.Function("irregular_step", [X, F, sched, prm, dt, gain, design], [x_next, rec])


def _n_parameters(law: ValveLaw | None) -> int:
    return 0 if law is None else len(law.parameters)


def _compiled_law(policy: "Policy | TimeSchedule") -> tuple[ValveLaw | None, np.ndarray]:
    """The law compiled into the step (None for a time schedule) and its parameter vector."""
    if isinstance(policy, TimeSchedule):
        return None, np.zeros(0)
    return policy.law, np.asarray(policy.values, dtype=float)


@lru_cache(maxsize=16)
def _chunk(model: ConsistentModel, law: ValveLaw | None, m: int) -> Callable[..., np.ndarray]:
    """Compiled m steps: (X0, F[21 x m], sched[2 x m], prm, dt, gain, tank) ->
    [X_1..X_m ; r_0..r_{m-1}] ((nx + nr) x m, column-major)."""
    step = _step_function(model, law)
    acc = step.mapaccum("irregular_acc", m)
    nx = step.size1_in(0)
    X0 = ca.MX.sym("X0", nx)
    F = ca.MX.sym("F", STEP_FORCING.size, m)
    sched = ca.MX.sym("sched", OPENINGS.size, m)
    prm = ca.MX.sym("prm", _n_parameters(law))
    dt, gain = ca.MX.sym("dt"), STEP_GAINS.sym(ca.MX)
    design = ca.MX.sym("design", 5)
    xs, rs = acc(X0, F, sched, ca.repmat(prm, 1, m), ca.repmat(dt, 1, m),
                 ca.repmat(gain, 1, m), ca.repmat(design, 1, m))
    key = "schedule" if law is None else law.name.replace("-", "_")
    f = ca.Function(f"irregular_chunk_{key}_{m}",
                    [X0, F, sched, prm, dt, gain, design], [ca.vertcat(xs, rs)])
    return compile_function(f)


# --------------------------------------------------------------------------- forcing
class _Forcing:
    """zeta, zeta', zeta'', z, z', z'', F_w at the boat by superposition (module text).

    :meth:`prepare` evaluates the components' sines and cosines on a path x(t) (the costly
    part, N x len(t)); :meth:`evaluate` gives the forcing on a nearby path x + delta to first
    order in delta (the phases shift by -k cos(beta) delta): the re-integrations of a chunk
    reuse the sines. :attr:`max_kc` bounds the phase error per metre of delta.
    """

    def __init__(self, boat: Boat, comps: WaveComponents) -> None:
        keep = comps.amplitude_m > 0.0
        self.a = comps.amplitude_m[keep]
        self.w = comps.omega[keep]
        self.kc = (comps.wavenumber * comps.cos_direction)[keep]
        self.phi = comps.phase_rad[keep]
        self.cos = comps.cos_direction[keep]
        self.plate = (boat.tank.length, boat.tank.beam)
        self.water = boat.water
        self.max_kc = float(np.max(np.abs(self.kc))) if self.kc.size else 0.0
        self.hull = boat.hull
        self.set_speed(0.0)

    def set_speed(self, speed: float) -> None:
        """Evaluate the heave transfer at the encounter frequencies at ``speed`` (m/s)."""
        we = self.w - self.kc * speed
        h = heave_transfer(self.hull, we, self.w, self.cos)
        pt = self._plate(we)
        a, w, kc, hr, hi = self.a, self.w, self.kc, h.real, h.imag
        ws = np.vstack([a, a * w**2, a * w * kc, a * kc**2, a * hr, a * w * hi,
                        a * kc * hi, a * w**2 * hr, a * w * kc * hr, a * kc**2 * hr,
                        a * pt.real])
        wc = np.vstack([a * w, a * kc, a * hi, a * w * hr, a * kc * hr, a * w**2 * hi,
                        a * w * kc * hi, a * kc**2 * hi, a * pt.imag])
        # rows multiplying sin(theta) and cos(theta); d/dx sin = -kc cos, d/dx cos = kc sin
        self.w_sin = np.vstack([ws, wc * kc])
        self.w_cos = np.vstack([wc, -ws * kc])
        self.ns, self.nc = ws.shape[0], wc.shape[0]

    def prepare(self, t: np.ndarray, path: np.ndarray) -> None:
        """Sines and cosines of the phases at times t (s) on the path x = ``path`` (m)."""
        # phases relative to the path's start, reduced mod 2 pi there (small arguments keep
        # numpy's sine fast and exact)
        th0 = np.mod(self.w * t[0] - self.kc * path[0] + self.phi, 2.0 * math.pi)
        th = th0[:, None] + self.w[:, None] * (t - t[0])[None, :] \
            - self.kc[:, None] * (path - path[0])[None, :]
        a = self.w_sin @ np.sin(th)
        b = self.w_cos @ np.cos(th)
        ns, nc = self.ns, self.nc
        self.s0, self.c0 = a[:ns], b[:nc]
        self.ds, self.dc = b[nc:], a[ns:]  # d(rows)/dx: sin rows from cos, cos rows from sin
        self.x0 = path.copy()

    def evaluate(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(7, len(t)) forcing on the path ``x`` (m, near the prepared one) at speeds u (m/s)."""
        d = x - self.x0
        s = self.s0 + self.ds * d
        c = self.c0 + self.dc * d
        zeta = s[0]
        zeta_d = c[0] - u * c[1]
        zeta_dd = -(s[1] - 2.0 * u * s[2] + u**2 * s[3])
        z = s[4] + c[2]
        z_d = (c[3] - s[5]) - u * (c[4] - s[6])
        z_dd = -((s[7] + c[5]) - 2.0 * u * (s[8] + c[6]) + u**2 * (s[9] + c[7]))
        fw = s[10] + c[8]
        return np.vstack([zeta, zeta_d, zeta_dd, z, z_d, z_dd, fw])

    def _plate(self, we: np.ndarray) -> np.ndarray:
        """Plate force per unit amplitude (complex, N/m) at the encounter frequencies: the
        linear :func:`models.hull.plate_force` on the heave phasors (as ``plate_transfer``)."""
        h = heave_transfer(self.hull, we, self.w, self.cos)
        try:
            g = plate_force(self.hull, None, h, 1j * we * h, -(we**2) * h, np.ones_like(we),
                            1j * we, we, self.w, self.cos, self.plate[0], self.plate[1],
                            self.water)
            g = np.broadcast_to(np.asarray(g, dtype=complex), we.shape)
        except (TypeError, ValueError):  # a hull whose plate force takes scalars only
            g = np.array([plate_transfer(self.hull, None, float(e), float(o), float(c),
                                         self.plate[0], self.plate[1], self.water)
                          for e, o, c in zip(we, self.w, self.cos)])
        return g

    def __call__(self, t: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(7, len(t)) forcing at times t (s), distances x (m), speeds u (m/s)."""
        self.prepare(t, x)
        return self.evaluate(x, u)


def _ramp(t: np.ndarray, ramp_s: float) -> np.ndarray:
    if ramp_s <= 0:
        return np.ones_like(t)
    r = 0.5 * (1.0 - np.cos(np.pi * np.clip(t / ramp_s, 0.0, 1.0)))
    return r


# --------------------------------------------------------------------------- statistics
def mean_and_stderr(samples: np.ndarray, c: float = 5.0) -> tuple[float, float, float]:
    """(mean, standard error, integrated autocorrelation time in samples) of a correlated
    series: tau = 1 + 2 sum_k rho(k) summed up to the first window M >= c tau(M) (Sokal's
    automatic window); stderr = std sqrt(tau / n)."""
    x = np.asarray(samples, dtype=float)
    n = x.size
    if n < 4:
        return float(np.mean(x)), math.nan, math.nan
    d = x - x.mean()
    var = float(d @ d) / n
    if var == 0.0:
        return float(x.mean()), 0.0, 1.0
    nfft = 1 << int(math.ceil(math.log2(2 * n)))
    fx = np.fft.rfft(d, nfft)
    acf = np.fft.irfft(fx * np.conj(fx), nfft)[:n] / (var * n)
    taus = 2.0 * np.cumsum(acf) - 1.0
    window = np.arange(n)
    ok = window >= c * taus
    m = int(np.argmax(ok)) if ok.any() else n - 1
    tau = max(float(taus[m]), 1.0)
    return float(x.mean()), float(math.sqrt(var * tau / n)), tau


# --------------------------------------------------------------------------- simulation
@dataclass
class IrregularResult(SimulationResult):
    """Irregular-sea simulation: records every ``record_every`` steps (``t`` from the start,
    ramp included; ``summary['record_start_s']`` marks where the statistics begin)."""

    window: tuple[float, float] = (0.0, 0.0)
    speed_window: np.ndarray = field(default_factory=lambda: np.zeros(0))
    dt: float = 0.0
    sea: Sea | None = None  #: the sea as the hull met it (after the cut to its resolved range)


def default_step(comps: WaveComponents, speed_max: float = 2.5) -> float:
    """dt (s): ``STEPS_PER_PERIOD`` steps in the shortest encounter period up to speed_max."""
    keep = comps.amplitude_m > 0
    we = np.abs(comps.omega[keep] - comps.wavenumber[keep] * comps.cos_direction[keep]
                * speed_max)
    we = np.maximum(we, comps.omega[keep])
    return float(min(0.05, 2.0 * math.pi / (STEPS_PER_PERIOD * float(np.max(we)))))


def simulate_irregular(boat: Boat, sea: Sea, policy: Policy | TimeSchedule,
                       speed: float = DEFAULT_SPEED_M_S, duration: float | None = None,
                       hold_speed: bool = False, ramp_s: float = DEFAULT_RAMP_S,
                       pilot_s: float = DEFAULT_PILOT_S, dt: float | None = None,
                       zt0: float | None = None, record_every: int = 1,
                       max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY
                       ) -> IrregularResult:
    """Simulate ``duration`` s (default: the sea's ``duration_s``, else 1200 s) after the ramp
    (and, with surge, the pilot), from speed ``speed`` (m/s), under a causal ``policy`` or a
    time-series schedule (on the realisation's clock: t = 0 at the start of the simulation,
    ramp included; the non-causal optimum's is replayed with ``ramp_s = pilot_s = 0``).

    A BEM hull meets the sea cut to the frequencies it resolves at the start speed
    (:func:`models.hull.resolve_irregular`): components carrying at most
    ``max_unresolved_energy`` of the sea's m0 (a fraction in [0, 1)) are dropped, more is an
    :class:`InputError`. ``result.sea`` is the sea as met.

    Returns records of the states and :data:`RECORD_NAMES`, and a summary with
    ``mean_speed_m_s``, ``mean_speed_stderr_m_s``, exact window means of the energy terms, the
    energy audit, the sea's figures, the timing and (a BEM hull) :data:`RESOLVED_KEYS`: the
    energy fraction cut, and whether the mean speed took the boat past the speed up to which
    the kept components are met resolved (``left_resolved_range``).
    """
    require_quasi_steady_tank(boat.tank, "an irregular-sea simulation")
    sea, cut = resolve_irregular(boat.hull, sea, speed, max_unresolved_energy)
    with threadpool_limits(1, user_api="blas"):  # small products: threads only contend
        res = _simulate(boat, sea, policy, speed, duration, hold_speed, ramp_s, pilot_s, dt,
                        zt0, record_every)
    res.sea = sea
    res.summary.update(resolved_range_report(boat.hull, sea, cut,
                                             res.summary["mean_speed_m_s"]))
    return res


def _simulate(boat, sea, policy, speed, duration, hold_speed, ramp_s, pilot_s, dt, zt0,
              record_every) -> IrregularResult:
    wall = _time.perf_counter()
    comps = sea.components
    duration = float(getattr(sea, "duration_s", 1200.0) if duration is None else duration)
    require_positive("duration", duration)
    if not ramp_s >= 0 or not pilot_s >= 0:
        raise InputError("ramp", ">= 0 s", ramp_s)
    dt = default_step(comps) if dt is None else require_positive("dt", dt)
    model = consistent_model(boat)
    is_schedule = isinstance(policy, TimeSchedule)
    law, prm = _compiled_law(policy)
    run = _chunk(model, law, CHUNK_STEPS)
    forcing = _Forcing(boat, comps)
    design = tank_vector(boat.tank)
    stroke = boat.tank.stroke
    zt0 = 0.5 * stroke if zt0 is None else float(zt0)
    if not 0.0 <= zt0 <= stroke:
        raise InputError("zt0", f"in [0, {stroke:g}] m", zt0)

    t_start = ramp_s + pilot_s
    n_pre = int(round(t_start / dt))
    n_ramp = int(round(ramp_s / dt))
    n_rec = int(round(duration / dt))
    t_start = n_pre * dt
    n_total = n_pre + n_rec
    nx = len(STATE_NAMES)
    X = np.zeros(nx)
    X[I_ZT], X[I_SPEED] = zt0, speed
    stepper = _Stepper(run, forcing, prm, policy if is_schedule else None, dt, ramp_s, n_ramp,
                       n_pre, hold_speed, design)
    states, records, _, passes_total, unconverged = stepper.advance(X, 0, n_total, 0.0)
    wall = _time.perf_counter() - wall

    t = np.arange(n_total + 1) * dt
    a, b = n_pre, n_total
    speeds = states[I_SPEED, a:b + 1]
    mean_u = float((states[I_X, b] - states[I_X, a]) / (t[b] - t[a]))
    _, se, tau = mean_and_stderr(speeds)
    quad = {nm: float((states[I_Q + i, b] - states[I_Q + i, a]) / (t[b] - t[a]))
            for i, nm in enumerate(QUADRATURES)}
    spring = 0.5 * boat.tank.stiffness * (states[I_ZT, b]**2 - states[I_ZT, a]**2) / (t[b] - t[a])
    # thrust bought from the stored volume: the net outflow over the record at the mean jet
    # velocity (jet momentum = thrust + intake drag); removing it gives the volume-balanced
    # figure to first order (R ~ U^2: the speed scales with the square root of the thrust)
    rho = boat.water.density
    q_net = quad["Q_out"] - quad["Q_in"]
    mean_u_in = float(np.mean(speeds))
    jet_momentum = quad["thrust"] + rho * mean_u_in * quad["Q_in"]
    v_jet = jet_momentum / (rho * quad["Q_out"]) if quad["Q_out"] > 0 else 0.0
    volume_thrust = rho * v_jet * q_net
    t_mean = quad["thrust"]
    corr = math.sqrt(max(t_mean - volume_thrust, 0.0) / t_mean) if t_mean > 0 else math.nan
    sea_fig = _sea_figures(sea, boat)
    summary = {
        "model": "consistent", "sea": "irregular", "policy": (
            {"policy": "schedule"} if is_schedule else policy.as_dict()),
        "sea_state": sea_fig,
        "hydrodynamics": hydrodynamics_record(boat.hull), "tank": IRREGULAR_TANK,
        "initial_speed_m_s": speed, "hold_speed": hold_speed, "duration_s": n_rec * dt,
        "ramp_s": ramp_s, "pilot_s": pilot_s,
        "pilot_inertia_divisor": PILOT_GAIN, "pilot_plate_gain": PILOT_PLATE_GAIN,
        "record_start_s": t_start, "dt_s": dt,
        "zt_record_start_m": float(states[I_ZT, a]), "zt_record_end_m": float(states[I_ZT, b]),
        "stored_volume_change_m3": float((states[I_ZT, a] - states[I_ZT, b])
                                         * boat.tank.plate_area),
        "stored_volume_thrust_N": volume_thrust,
        "mean_speed_volume_balanced_m_s": mean_u * corr if not hold_speed else math.nan,
        "steps": n_total, "mean_speed_m_s": mean_u, "mean_speed_stderr_m_s": se,
        "speed_autocorrelation_time_s": tau * dt,
        "speed_std_m_s": float(np.std(speeds)),
        "final_speed_m_s": float(states[I_SPEED, b]),
        "means": quad,
        "energy_audit": metrics.consistent_energy_audit(quad, spring),
        **_capture_width(quad["plate_power"], sea_fig, boat),
        "zt_range_m": [float(states[I_ZT, a:].min()), float(states[I_ZT, a:].max())],
        "valve_switches": int(np.sum(np.abs(np.diff(records[R_U_OUT, a:])) > 0.5)
                              + np.sum(np.abs(np.diff(records[R_U_IN, a:])) > 0.5)),
        "chunk_passes_mean": passes_total / max(1, math.ceil(n_total / CHUNK_STEPS)),
        "chunks_not_converged": unconverged,
        "wall_time_s": wall,
    }
    idx = np.arange(0, n_total, max(1, int(record_every)))
    outputs = {nm: states[i, idx] for i, nm in enumerate(STATE_NAMES[:3])}
    outputs.update({nm: records[i, idx] for i, nm in enumerate(RECORD_NAMES)})
    return IrregularResult("consistent", t[idx], outputs, [], summary, (t[a], t[b]),
                           speeds, dt)


@dataclass
class _Stepper:
    """The chunked RK4 loop of :func:`simulate_irregular` (module text), restartable from any
    step k with the full state X and the previous chunk's mean acceleration (the path
    predictor): a run continued from a state it passed through repeats it exactly when the
    restart falls on a chunk boundary (multiples of ``CHUNK_STEPS`` after the ramp and pilot)."""

    run: Callable[..., np.ndarray]
    forcing: "_Forcing"
    prm: np.ndarray
    schedule: "TimeSchedule | None"
    dt: float
    ramp_s: float
    n_ramp: int
    n_pre: int
    hold_speed: bool
    design: np.ndarray

    def advance(self, X: np.ndarray, k0: int, k1: int, acc: float
                ) -> tuple[np.ndarray, np.ndarray, float, int, int]:
        """Steps k0..k1-1 from X at step k0: (states (nx, k1-k0+1), records (nr, k1-k0),
        mean acceleration of the last chunk (m/s^2), chunk passes, chunks not converged)."""
        dt, m, forcing = self.dt, CHUNK_STEPS, self.forcing
        nx = len(STATE_NAMES)
        X = np.array(X, dtype=float)
        states = np.empty((nx, k1 - k0 + 1))
        records = np.empty((len(RECORD_NAMES), k1 - k0))
        states[:, 0] = X
        passes_total, unconverged = 0, 0
        j = np.arange(2 * m + 1)
        k = k0
        while k < k1:
            t0 = k * dt
            pilot = self.n_ramp <= k < self.n_pre
            gain = STEP_GAINS.pack(
                surge=0.0 if self.hold_speed else (PILOT_GAIN if k < self.n_pre else 1.0),
                plate=PILOT_PLATE_GAIN if pilot else 1.0)
            forcing.set_speed(X[I_SPEED])
            tt = t0 + 0.5 * dt * j
            tau = tt - t0
            xp = X[I_X] + X[I_SPEED] * tau + 0.5 * acc * tau**2
            up = X[I_SPEED] + acc * tau
            if self.schedule is not None:
                so, si = self.schedule.at(t0 + dt * np.arange(m))  # the realisation's clock
                sched = np.vstack([so, si])
            else:
                sched = np.zeros((OPENINGS.size, m))
            ramp = _ramp(tt, self.ramp_s)
            # steps kept from this chunk; the path iteration converges on them only (what the
            # chunk computes beyond does not change them), so a run cut at a boundary repeats
            # the uncut one
            take = min(m, k1 - k, *[e - k for e in (self.n_ramp, self.n_pre) if e > k])
            used = slice(0, 2 * take + 1)
            forcing.prepare(tt, xp)
            for npass in range(MAX_PASSES):
                if forcing.max_kc * float(np.max(np.abs(xp[used] - forcing.x0[used]))) \
                        > PHASE_TOL:
                    forcing.prepare(tt, xp)
                fr = forcing.evaluate(xp, up) * ramp
                # STEP_FORCING per step: the forcing at its start, middle and end
                Fm = np.vstack([fr[:, 0:-1:2], fr[:, 1::2], fr[:, 2::2]])
                out = self.run(X, Fm.ravel(order="F"), sched.ravel(order="F"), self.prm, dt,
                               gain, self.design)
                out = out.reshape((nx + len(RECORD_NAMES), m), order="F")
                xs = out[:nx]
                x_full = np.concatenate([[X[I_X]], xs[I_X]])
                u_full = np.concatenate([[X[I_SPEED]], xs[I_SPEED]])
                x_new = np.empty(2 * m + 1)
                u_new = np.empty(2 * m + 1)
                x_new[0::2], u_new[0::2] = x_full, u_full
                x_new[1::2] = 0.5 * (x_full[:-1] + x_full[1:]) \
                    + dt / 8.0 * (u_full[:-1] - u_full[1:])
                u_new[1::2] = 0.5 * (u_full[:-1] + u_full[1:])
                change = float(np.max(np.abs(x_new[used] - xp[used])))
                xp, up = x_new, u_new
                passes_total += 1
                if change < X_TOL:
                    break
            else:
                unconverged += 1
            states[:, k - k0 + 1:k - k0 + 1 + take] = xs[:, :take]
            records[:, k - k0:k - k0 + take] = out[nx:, :take]
            # the chunk's mean acceleration
            acc = float((xs[I_SPEED, take - 1] - X[I_SPEED]) / (take * dt))
            X = xs[:, take - 1].copy()
            k += take
        return states, records, acc, passes_total, unconverged


@dataclass
class Segment:
    """A stretch of a run from step ``k0``: states at steps k0..k1 (``STATE_NAMES`` rows),
    records of steps k0..k1-1 (``RECORD_NAMES`` rows) and the path predictor at k1."""

    k0: int
    states: np.ndarray
    records: np.ndarray
    acc: float
    dt: float

    @property
    def end_state(self) -> np.ndarray:
        return self.states[:, -1].copy()


class SegmentSimulator:
    """Continue a run of :func:`simulate_irregular` from a state it passed through (the
    record's true dynamics, no ramp or pilot after ``ramp_s + pilot_s``): what the non-causal
    optimiser uses to try a window's schedule. Same settings as the run it continues."""

    def __init__(self, boat: Boat, sea: Sea, dt: float, ramp_s: float, pilot_s: float) -> None:
        require_quasi_steady_tank(boat.tank, "an irregular-sea simulation")
        self.boat, self.sea, self.dt, self.ramp_s = boat, sea, float(dt), float(ramp_s)
        self.n_ramp = int(round(ramp_s / dt))
        self.n_pre = int(round((ramp_s + pilot_s) / dt))
        self.model = consistent_model(boat)
        self.forcing = _Forcing(boat, sea.components)
        self.design = tank_vector(boat.tank)

    def initial_state(self, speed: float, zt0: float | None = None) -> np.ndarray:
        """The state a run starts from (speed m/s, plate at ``zt0`` m, default mid-stroke)."""
        X = np.zeros(len(STATE_NAMES))
        X[I_ZT] = 0.5 * self.boat.tank.stroke if zt0 is None else float(zt0)
        X[I_SPEED] = speed
        return X

    def run(self, policy: "Policy | TimeSchedule", state: np.ndarray, k0: int, steps: int,
            acc: float) -> Segment:
        """``steps`` steps from ``state`` at step ``k0`` under ``policy`` (a time schedule is
        on the realisation's clock)."""
        is_schedule = isinstance(policy, TimeSchedule)
        law, prm = _compiled_law(policy)
        st = _Stepper(_chunk(self.model, law, CHUNK_STEPS), self.forcing, prm,
                      policy if is_schedule else None, self.dt, self.ramp_s, self.n_ramp,
                      self.n_pre, False, self.design)
        with threadpool_limits(1, user_api="blas"):
            s, r, acc, _, _ = st.advance(state, k0, k0 + steps, acc)
        return Segment(k0, s, r, acc, self.dt)


def _sea_figures(sea: Sea, boat: Boat) -> dict:
    fig = getattr(sea, "figures", None)
    if fig is not None:
        return fig(boat.water.density)
    c = sea.components
    out = dict(sea.as_dict())
    m0 = float(np.sum(c.amplitude_m**2) / 2.0)
    cg = c.gravity / (2.0 * c.omega)
    out.update(hm0_m=4.0 * math.sqrt(m0),
               energy_flux_W_per_m=float(boat.water.density * c.gravity
                                         * np.sum(cg * c.amplitude_m**2 / 2.0)))
    return out


def _capture_width(absorbed_W: float, sea_fig: dict, boat: Boat) -> dict:
    """IEC TS 62600-100 / MHKiT names: capture width P / J (m) and its ratio to the hull's
    beam (the characteristic width), from the mean power the plate absorbs (W)."""
    j = float(sea_fig.get("energy_flux_W_per_m", math.nan))
    cw = absorbed_W / j if j > 0 else math.nan
    return {"absorbed_power_W": absorbed_W, "capture_width_m": cw,
            "capture_width_ratio": cw / boat.hull.beam, "characteristic_width_m": boat.hull.beam}

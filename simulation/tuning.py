"""Tuning a causal valve law's parameters for the mean speed in one sea state.

The objective is the mean speed with surge, averaged over a set of realisations of the sea
state (seeds ``seed, seed + 1, ...``, the same ones at every evaluation: common random numbers
make the objective a deterministic function of the parameters). With the quasi-steady tank the
thrust bought from the stored volume is removed first (``mean_speed_volume_balanced_m_s`` of
:mod:`simulation.irregular`); the whole tank's spring returns the plate to its neutral, so
there the mean speed itself is the objective (:data:`OBJECTIVE_TANK`). With the whole tank
the spring c_t is tuned with the law (:data:`C_T_RANGE`, from :func:`spring_start`). It is
searched by Nelder-Mead on the parameters scaled to [0, 1] within each law's ranges
(:mod:`simulation.laws`).

Why derivative-free: the laws switch on thresholds and the controller is sampled, so the mean
speed is piecewise smooth in the parameters with small steps where a switch moves from one
control step to the next; its gradient is zero or undefined almost everywhere. Collocating the
law inside IPOPT would need complementarity constraints for every switch of a 20-minute record.
A simplex search on a few (2-3) parameters needs a few dozen simulations of a few seconds each.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.models.waves import Sea

from .irregular import simulate_irregular
from .irregular_record import simulate_record
from .laws import Policy, law

#: The tuned figure: the mean speed with the thrust bought from the stored volume removed
#: (a law that drains the tank's 5 m^3 over a record is not faster for long).
OBJECTIVE = "mean_speed_volume_balanced_m_s"
#: The whole tank's: the mean speed itself. Its spring returns the plate to the neutral
#: position, so a law cannot buy thrust from the stored volume beyond the plate's excursion
#: (millimetres at the springs it is tuned to), and the first-order volume correction is
#: ill-conditioned where the thrust is small.
OBJECTIVE_TANK = "mean_speed_m_s"


#: The spring's search range when it is tuned with a law (the whole tank), N/m: the
#: periodic OCP's (:class:`ocp.config.OcpConfig`), from a stiffness where the plate still
#: follows the waves.
C_T_RANGE = (1.0e5, 5.0e7)
#: Name of the spring in a tuning record and its search (log10 c_t scaled to [0, 1]).
C_T_NAME = "c_t_N_per_m"


@dataclass
class TuningResult:
    """Best parameters, the mean speed over the tuning realisations and the search record.

    ``c_t`` (N/m) is the spring the law was tuned with (the whole tank tunes it as one more
    parameter; the quasi-steady tank keeps the boat's); :meth:`boat_for` applies it."""

    policy: Policy
    mean_speed_m_s: float  #: mean over the realisations of the objective (module text)
    stderr_m_s: float  #: standard error of that mean (from the realisations' own errors)
    speeds_m_s: list[float]
    default_speed_m_s: float  #: the law's default parameters, same realisations
    evaluations: int
    wall_time_s: float
    seeds: list[int]
    history: list[tuple[list[float], float]] = field(default_factory=list)
    c_t: float | None = None
    c_t_start: float | None = None  #: N/m, where the spring's search began
    tuned_c_t: bool = False

    def boat_for(self, boat: Boat) -> Boat:
        """``boat`` with the tuned spring (unchanged when the spring was not tuned)."""
        return boat.with_tank(stiffness=self.c_t) if self.tuned_c_t else boat

    def as_dict(self) -> dict:
        out = {**self.policy.as_dict(), "cruise_speed_m_s": self.mean_speed_m_s,
               "cruise_speed_stderr_m_s": self.stderr_m_s,
               "realisation_speeds_m_s": self.speeds_m_s,
               "default_parameters_speed_m_s": self.default_speed_m_s,
               "tuning": {"method": "Nelder-Mead on parameters scaled to [0, 1]"
                          + (" (the spring as log10 c_t)" if self.tuned_c_t else ""),
                          "evaluations": self.evaluations, "seeds": self.seeds,
                          "wall_time_s": self.wall_time_s}}
        if self.c_t is not None:
            out[C_T_NAME] = self.c_t
            out["tuning"]["c_t_tuned"] = self.tuned_c_t
            out["tuning"]["c_t_start_N_per_m"] = self.c_t_start
        return out


def realisations(sea: Sea, count: int, duration_s: float | None) -> list[Sea]:
    """``count`` realisations of a spectral sea (seeds seed..seed+count-1, each of
    ``duration_s``); a sea that is not spectral is its own (only) realisation."""
    if not isinstance(sea, SpectralSea):
        return [sea]
    d = sea.duration_s if duration_s is None else duration_s
    return [replace(sea, seed=int(sea.seed) + i, duration_s=d) for i in range(count)]


def evaluate(boat: Boat, seas: list[Sea], policy: Policy, speed: float, **sim) -> list:
    """Summaries of ``policy`` over ``seas`` (either tank: :func:`simulate_record`)."""
    return [simulate_record(boat, s, policy, speed=speed, **sim).summary for s in seas]


def spring_start(boat: Boat, sea: Sea) -> float:
    """Where the spring's search starts, N/m: the check valves' best spring in the sea's
    energy-equivalent regular wave (H = H_m0 / sqrt 2, T = T_e: the same energy flux;
    :func:`ocp.seed.check_valve_seed`), the geometric middle of :data:`C_T_RANGE` where that
    finds no orbit or the sea has no spectral figures."""
    from wave_actuator_ocp.models.waves import RegularWave
    from wave_actuator_ocp.ocp.seed import check_valve_seed
    fallback = math.sqrt(C_T_RANGE[0] * C_T_RANGE[1])
    fig = sea.figures(boat.water.density) if hasattr(sea, "figures") else {}
    h, te = fig.get("hm0_m"), fig.get("te_s")
    if not h or not te:
        return fallback
    try:
        reg = RegularWave(float(h) / math.sqrt(2.0), 1.0 / float(te))
        seed = check_valve_seed(boat, reg, C_T_RANGE)
    except (InputError, RuntimeError, ValueError):
        return fallback
    return fallback if seed is None else float(min(max(seed.c_t, C_T_RANGE[0]), C_T_RANGE[1]))


def tune_policy(boat: Boat, sea: Sea, name: str, count: int = 2,
                duration_s: float | None = 300.0, max_evals: int = 30, speed: float = 0.5,
                start: dict | None = None, tune_c_t: bool | None = None,
                c_t_start: float | None = None, progress=None, **sim) -> TuningResult:
    """Tune law ``name`` for the mean speed over ``count`` realisations of ``sea``.

    With the whole tank (``boat.tank.inertial``; or ``tune_c_t``) the spring c_t is tuned with
    the law's parameters (log10 c_t over :data:`C_T_RANGE`, from ``c_t_start`` N/m or
    :func:`spring_start`); a law without parameters then tunes the spring alone.
    ``progress(n, max_evals, value, best, parameters)`` is called after each new simulation
    set (values in m/s)."""
    wall = time.perf_counter()
    lw = law(name)
    tune_c_t = bool(boat.tank.inertial) if tune_c_t is None else bool(tune_c_t)
    if not lw.parameters and not tune_c_t:
        raise InputError("policy", f"a law with parameters to tune ({name} has none)", name)
    if max_evals < 1:
        raise InputError("max_evals", ">= 1", max_evals)
    seas = realisations(sea, count, duration_s)
    lo = np.array([p.lower for p in lw.parameters])
    hi = np.array([p.upper for p in lw.parameters])
    x0 = (np.array(Policy.make(name, start).values) - lo) / (hi - lo)
    c0 = None
    if tune_c_t:
        c0 = spring_start(boat, sea) if c_t_start is None else float(c_t_start)
        if not C_T_RANGE[0] <= c0 <= C_T_RANGE[1]:
            raise InputError("c_t_start", f"in [{C_T_RANGE[0]:g}, {C_T_RANGE[1]:g}] N/m", c0)
        lc = np.log10(C_T_RANGE)
        x0 = np.append(x0, (math.log10(c0) - lc[0]) / (lc[1] - lc[0]))
    n_law = len(lw.parameters)
    objective = OBJECTIVE_TANK if boat.tank.inertial else OBJECTIVE
    cache: dict[tuple, tuple[float, list]] = {}
    history: list[tuple[list[float], float]] = []

    def decode(x: np.ndarray) -> tuple[Policy, float | None]:
        x = np.clip(x, 0.0, 1.0)
        v = lo + x[:n_law] * (hi - lo)
        pol = Policy.make(name, {p.name: float(val) for p, val in zip(lw.parameters, v)})
        if not tune_c_t:
            return pol, None
        lc = np.log10(C_T_RANGE)
        return pol, float(10.0 ** (lc[0] + x[n_law] * (lc[1] - lc[0])))

    def run(x: np.ndarray) -> tuple[float, list]:
        pol, c_t = decode(x)
        key = (pol.values, c_t)
        if key not in cache:
            b = boat if c_t is None else boat.with_tank(stiffness=c_t)
            sums = evaluate(b, seas, pol, speed, **sim)
            cache[key] = (float(np.mean([s[objective] for s in sums])), sums)
            history.append((list(pol.values) + ([] if c_t is None else [c_t]), cache[key][0]))
            if progress is not None:
                prm = {**pol.as_dict()["parameters"], **({} if c_t is None else
                                                          {C_T_NAME: c_t})}
                progress(len(cache), max_evals, cache[key][0],
                         max(v for v, _ in cache.values()), prm)
        return cache[key]

    default_speed = run(x0)[0]
    if max_evals > 1:
        step = 0.15
        simplex = [x0] + [np.clip(x0 + step * e, 0.0, 1.0) if x0 @ e + step <= 1.0
                          else np.clip(x0 - step * e, 0.0, 1.0) for e in np.eye(len(x0))]
        minimize(lambda x: -run(x)[0], x0, method="Nelder-Mead",
                 bounds=[(0.0, 1.0)] * len(x0),
                 options={"maxfev": max_evals - 1, "initial_simplex": np.array(simplex),
                          "xatol": 1e-3, "fatol": 1e-5})
    best_key = max(cache, key=lambda k: cache[k][0])
    best, sums = cache[best_key]
    errs = [s["mean_speed_stderr_m_s"] for s in sums]
    se = math.sqrt(sum(e * e for e in errs if math.isfinite(e))) / len(errs)
    pol = Policy(name, best_key[0])
    c_t = best_key[1] if tune_c_t else float(boat.tank.stiffness)
    return TuningResult(pol, best, se, [s[objective] for s in sums], default_speed,
                        len(cache), time.perf_counter() - wall,
                        [int(getattr(s, "seed", 0)) for s in seas], history, c_t, c0,
                        tune_c_t)


def held_speed_cruise(boat: Boat, sea: Sea, policy, duration: float,
                      bracket: tuple[float, float] = (0.3, 3.0), xtol: float = 1e-3,
                      volume_balanced: bool = True, **sim) -> tuple[float, float]:
    """(U, mean thrust) where the mean thrust of ``policy`` at the held speed U equals R(U)
    (quasi-steady surge, the picture of :func:`ocp.horizon.horizon_cruise_speed`; with
    ``volume_balanced`` the thrust bought from the stored volume is removed to first order,
    which over-credits a law that drains the tank: not a figure to compare laws by, which is
    the mean speed with surge of :func:`simulate_irregular`); Brent's method on
    sgn(T) sqrt|T| - sqrt(R) over ``bracket`` (m/s)."""
    from scipy.optimize import brentq

    from wave_actuator_ocp.models.resistance import resistance
    cache: dict[float, float] = {}

    def fn(u: float) -> float:
        if u not in cache:
            r = simulate_irregular(boat, sea, policy, speed=u, hold_speed=True,
                                   duration=duration, **sim)
            cache[u] = r.summary["means"]["thrust"] - (
                r.summary["stored_volume_thrust_N"] if volume_balanced else 0.0)
        t, r = cache[u], float(resistance(boat, u))
        return math.copysign(math.sqrt(abs(t)), t) - math.sqrt(max(r, 0.0))

    lo, hi = bracket
    if fn(lo) <= 0:
        return 0.0, cache[lo]
    while fn(hi) > 0:
        lo, hi = hi, 1.5 * hi
    u = float(brentq(fn, lo, hi, xtol=xtol))
    fn(u)
    return u, cache[u]

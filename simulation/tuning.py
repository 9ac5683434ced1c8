"""Tuning a causal valve law's parameters for the mean speed in one sea state.

The objective is the mean speed, with the thrust bought from the stored volume removed
(``mean_speed_volume_balanced_m_s`` of :mod:`simulation.irregular`), averaged over a set of
realisations of the sea state (seeds
``seed, seed + 1, ...``, the same ones at every evaluation: common random numbers make the
objective a deterministic function of the parameters). It is searched by Nelder-Mead on the
parameters scaled to [0, 1] within each law's ranges (:mod:`simulation.laws`).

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
from .laws import Policy, law

#: The tuned figure: the mean speed with the thrust bought from the stored volume removed
#: (a law that drains the tank's 5 m^3 over a record is not faster for long).
OBJECTIVE = "mean_speed_volume_balanced_m_s"


@dataclass
class TuningResult:
    """Best parameters, the mean speed over the tuning realisations and the search record."""

    policy: Policy
    mean_speed_m_s: float  #: mean over the realisations of their volume-balanced mean speeds
    stderr_m_s: float  #: standard error of that mean (from the realisations' own errors)
    speeds_m_s: list[float]
    default_speed_m_s: float  #: the law's default parameters, same realisations
    evaluations: int
    wall_time_s: float
    seeds: list[int]
    history: list[tuple[list[float], float]] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {**self.policy.as_dict(), "cruise_speed_m_s": self.mean_speed_m_s,
                "cruise_speed_stderr_m_s": self.stderr_m_s,
                "realisation_speeds_m_s": self.speeds_m_s,
                "default_parameters_speed_m_s": self.default_speed_m_s,
                "tuning": {"method": "Nelder-Mead on parameters scaled to [0, 1]",
                           "evaluations": self.evaluations, "seeds": self.seeds,
                           "wall_time_s": self.wall_time_s}}


def realisations(sea: Sea, count: int, duration_s: float | None) -> list[Sea]:
    """``count`` realisations of a spectral sea (seeds seed..seed+count-1, each of
    ``duration_s``); a sea that is not spectral is its own (only) realisation."""
    if not isinstance(sea, SpectralSea):
        return [sea]
    d = sea.duration_s if duration_s is None else duration_s
    return [replace(sea, seed=int(sea.seed) + i, duration_s=d) for i in range(count)]


def evaluate(boat: Boat, seas: list[Sea], policy: Policy, speed: float, **sim) -> list:
    """Summaries of ``policy`` over ``seas``."""
    return [simulate_irregular(boat, s, policy, speed=speed, **sim).summary for s in seas]


def tune_policy(boat: Boat, sea: Sea, name: str, count: int = 2,
                duration_s: float | None = 300.0, max_evals: int = 30, speed: float = 0.5,
                start: dict | None = None, **sim) -> TuningResult:
    """Tune law ``name`` for the mean speed over ``count`` realisations of ``sea``."""
    wall = time.perf_counter()
    lw = law(name)
    if not lw.parameters:
        raise InputError("policy", f"a law with parameters to tune ({name} has none)", name)
    if max_evals < 1:
        raise InputError("max_evals", ">= 1", max_evals)
    seas = realisations(sea, count, duration_s)
    lo = np.array([p.lower for p in lw.parameters])
    hi = np.array([p.upper for p in lw.parameters])
    x0 = (np.array(Policy.make(name, start).values) - lo) / (hi - lo)
    cache: dict[tuple, tuple[float, list]] = {}
    history: list[tuple[list[float], float]] = []

    def policy_of(x: np.ndarray) -> Policy:
        v = lo + np.clip(x, 0.0, 1.0) * (hi - lo)
        return Policy.make(name, {p.name: float(val) for p, val in zip(lw.parameters, v)})

    def run(x: np.ndarray) -> tuple[float, list]:
        pol = policy_of(x)
        key = pol.values
        if key not in cache:
            sums = evaluate(boat, seas, pol, speed, **sim)
            cache[key] = (float(np.mean([s[OBJECTIVE] for s in sums])), sums)
            history.append((list(pol.values), cache[key][0]))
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
    pol = Policy(name, best_key)
    return TuningResult(pol, best, se, [s[OBJECTIVE] for s in sums], default_speed,
                        len(cache), time.perf_counter() - wall,
                        [int(getattr(s, "seed", 0)) for s in seas], history)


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

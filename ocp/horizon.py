"""The horizon OCP at a held speed over a realisation of an irregular sea (the quasi-steady
picture; the non-causal optimum with surge, the reported figure, is :mod:`ocp.noncausal`,
which solves :mod:`ocp.horizon_window` along the boat's path).

At a fixed speed U the boat meets every component at its encounter frequency, so the forcing
at the boat over the horizon [0, T] is known in advance (superposition, as in
:mod:`simulation.irregular`; the hull is on its steady response throughout, so no ramp is
needed). The valve openings u_out(t), u_in(t) in [0, 1] are free, piecewise constant on N
intervals of equal length h = T / N (relaxed; the optimum is bang-bang where it matters); the
plate z_t follows the model's smooth forced form (:mod:`models.dynamics`) by Radau collocation
of degree d with the orifice velocity w algebraic at the collocation points; 0 <= z_t <= H_t;
the stored volume is balanced, z_t(T) = z_t(0). The objective is the mean thrust over the
horizon. Each interval couples only to its neighbours (and the last to the first through the
volume balance), so the KKT matrix is banded: IPOPT's sparse factorisation costs O(N).

:func:`horizon_cruise_speed` is the U at which this optimal mean thrust equals R(U) (Brent's
method on the optimal net thrust): surge fluctuations are not in it, and its schedule, timed
for x = U t, loses its timing when re-simulated with surge; it is kept for the scaling
benchmark and as the reference the window NLP is tested against.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from wave_actuator_ocp.models.dynamics import consistent_model, require_quasi_steady_tank, \
    tank_vector
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import DEFAULT_MAX_UNRESOLVED_ENERGY, resolve_irregular
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.models.waves import Sea

from .collocation import collocation
from .horizon_nlp import EPS, RESID_SCALE, THRUST_SCALE, BandedSolve, banded_nlp, \
    create_solver, initial_guess, interval_layout, pack_parameters, solve_banded, \
    variable_bounds

__all__ = ["EPS", "RESID_SCALE", "THRUST_SCALE", "BandedSolve", "HorizonCruise",
           "HorizonSolution", "horizon_cruise_speed", "solve_banded", "solve_horizon"]


@dataclass
class HorizonSolution:
    """One solve at fixed speed: the openings per interval and the figures."""

    speed: float  #: m/s
    horizon_s: float
    intervals: int
    degree: int
    mean_thrust_N: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    build_time_s: float
    variables: int
    time_s: np.ndarray  #: interval starts, s
    outlet: np.ndarray
    inlet: np.ndarray
    zt: np.ndarray  #: z_t at the interval starts (and the end), m
    extra: dict = field(default_factory=dict)


def _forcing(boat: Boat, sea: Sea, speed: float, t: np.ndarray) -> np.ndarray:
    from wave_actuator_ocp.simulation.irregular import _Forcing
    f = _Forcing(boat, sea.components)
    f.set_speed(speed)
    out = np.empty((7, t.size))
    for sl in np.array_split(np.arange(t.size), max(1, t.size // 2000)):
        out[:, sl] = f(t[sl], speed * t[sl], np.full(sl.size, speed))
    return out


@lru_cache(maxsize=4)
def _solver(model, tank: tuple, stroke: float, n: int, d: int, h: float, fixed_ends: bool,
            max_iter: int, tol: float, print_level: int) -> ca.Function:
    """The NLP of one structure; parameters p = [U, forcing (7 x n d), z_t(0), z_t(T)]
    (:func:`ocp.horizon_nlp.banded_nlp`, one U for the horizon)."""
    nlp = banded_nlp(model, tank, n, d, h, False, 2, "interval")
    Z0, z_end_all = nlp.z_start, nlp.z_end
    if not fixed_ends:  # continuity; the last row closes the volume balance
        cont = ca.horzcat(Z0[1:], Z0[0]) - z_end_all
        g = ca.vec(ca.vertcat(nlp.rows, cont))
    else:
        cont = ca.horzcat(Z0[1:], nlp.end(1)) - z_end_all
        g = ca.vertcat(ca.vec(ca.vertcat(nlp.rows, cont)), Z0[0] - nlp.end(0))
    return create_solver("horizon", nlp, g, max_iter, tol, print_level)


def solve_horizon(boat: Boat, sea: Sea, speed: float, horizon_s: float, intervals: int,
                  degree: int = 3, max_iter: int = 500, tol: float = 1e-8,
                  guess: HorizonSolution | None = None, print_level: int = 0,
                  zt_ends: tuple[float, float] | None = None, t0_s: float = 0.0,
                  max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY
                  ) -> HorizonSolution:
    """Maximise the mean thrust over [t0, t0 + horizon_s] at fixed ``speed`` (m/s), the boat
    at x = U t (``t0_s`` > 0 takes the window a simulation's record covers after its start-up).

    ``zt_ends`` = (z_t(0), z_t(T)) fixes both ends instead of the volume balance (m), e.g. to
    compare with a causal run that starts and ends there. A BEM hull meets the sea cut to the
    frequencies it resolves at ``speed`` (:func:`models.hull.resolve_irregular`, at most
    ``max_unresolved_energy`` of its m0; ``extra['energy_fraction_cut']``).
    """
    require_quasi_steady_tank(boat.tank, "the horizon OCP")
    sea, cut = resolve_irregular(boat.hull, sea, speed, max_unresolved_energy)
    if intervals < 2:
        raise InputError("intervals", ">= 2", intervals)
    if not horizon_s > 0:
        raise InputError("horizon", "> 0 s", horizon_s)
    t0 = time.perf_counter()
    col = collocation(degree, "radau")
    d, n = degree, intervals
    h = horizon_s / n
    tc = ((np.arange(n)[:, None] + col.tau[1:][None, :]) * h).ravel()  # collocation times
    F = _forcing(boat, sea, speed, t0_s + tc).reshape(7, n, d)
    stroke, a1 = boat.tank.stroke, boat.tank.plate_area
    solver = _solver(consistent_model(boat), tuple(tank_vector(boat.tank)), stroke, n, d, h,
                     zt_ends is not None, max_iter, tol, print_level)
    nv = interval_layout(d).size
    ends = (0.0, 0.0) if zt_ends is None else zt_ends
    prm = pack_parameters(speed, F, ends)
    lbx, ubx = variable_bounds(n, d, stroke)
    build = time.perf_counter() - t0

    # initial guess: check valves (outlet while the plate force pushes, inlet while it pulls)
    z_start, openings = 0.5 * stroke, None
    if guess is not None and guess.intervals == n:
        z_start, openings = guess.zt[:-1], np.column_stack([guess.outlet, guess.inlet])
    x0 = initial_guess(F, boat.water.density, a1, z_start, 0.5 * stroke, openings)
    ng = solver.size1_out("g")
    out = solve_banded(solver, x0, prm, lbx, ubx, np.zeros(ng), np.zeros(ng), n, d)
    z0 = interval_layout(d).index("z0")
    zt = np.append(out.x[z0], out.x[z0, 0] if zt_ends is None else zt_ends[1])
    extra = {} if cut is None else {"energy_fraction_cut": cut.energy_fraction_cut}
    return HorizonSolution(speed, horizon_s, n, d, out.mean_thrust_N, out.status, out.success,
                           out.iterations, out.solve_time_s, build, nv * n, np.arange(n) * h,
                           out.outlet, out.inlet, zt, extra)


@dataclass
class HorizonCruise:
    """The non-causal mean speed: the U where the optimal mean thrust equals R(U)."""

    speed: float
    solution: HorizonSolution
    solves: list[HorizonSolution]
    success: bool


def horizon_cruise_speed(boat: Boat, sea: Sea, horizon_s: float, intervals: int,
                         degree: int = 3, bracket: tuple[float, float] = (0.3, 3.0),
                         xtol: float = 1e-3, **kw) -> HorizonCruise:
    """Brent's method on sgn(T) sqrt|T| - sqrt(R) over ``bracket`` (m/s); keyword arguments
    go to :func:`solve_horizon` (``t0_s``, ``zt_ends``, ...)."""
    solves: list[HorizonSolution] = []
    cache: dict[float, HorizonSolution] = {}

    def fn(u: float) -> float:
        if u not in cache:
            prev = solves[-1] if solves else None
            cache[u] = solve_horizon(boat, sea, u, horizon_s, intervals, degree, guess=prev, **kw)
            solves.append(cache[u])
        s = cache[u]
        if not s.success:
            raise RuntimeError(f"horizon OCP not converged at U = {u:.4g} m/s: {s.status}")
        t, r = s.mean_thrust_N, float(resistance(boat, u))
        return math.copysign(math.sqrt(abs(t)), t) - math.sqrt(max(r, 0.0))

    lo, hi = bracket
    while fn(lo) <= 0:  # slower than the bracket: search down, then report no speed
        if lo < 0.02:
            return HorizonCruise(0.0, cache[lo], solves, all(s.success for s in solves))
        lo, hi = 0.25 * lo, lo
    while fn(hi) > 0:
        lo, hi = hi, 1.5 * hi
        if hi > 20:
            raise RuntimeError("no non-causal cruise speed below 20 m/s")
    u = float(brentq(fn, lo, hi, xtol=xtol))
    best = cache.get(u) or cache[min(cache, key=lambda v: abs(v - u))]
    return HorizonCruise(u, best, solves, all(s.success for s in solves))

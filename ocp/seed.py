"""The check-valve seed of the whole-tank OCP: the passive orbit, and the spring that suits it.

With the water columns, the plate mass and the tank water, the plate, the spring and the
columns form an oscillator; pure check valves (both gates always open: the outlet passes
flow while the tank pressure is above the sea's, the inlet while it is below, each closing
when its column comes to rest) are then a passive valve law that already reaches most of the
optimum (docs/model.md §5). :func:`check_valve_seed` finds, by a bounded 1-D search in
log c_t, the spring at which the check valves' cruise speed (speed objective) or objective
value at the fixed speed is highest, and returns that periodic orbit with the valve timing
it actually has. The switching-time polish (:func:`ocp.polish.polish_from_seed`) starts
from it, with c_t and U free: the seed is a feasible point of the polish NLP, so a
converged polish that ends below it is a defect, not an answer.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.waves import Sea
from wave_actuator_ocp.simulation.valves import PhaseSchedule

from . import bangbang as bb
from .columns_guess import EFFECTIVE_SAMPLES, timing_in_effect, tuned_stiffness
from .objectives import get_objective, simulated_figures

if TYPE_CHECKING:
    from wave_actuator_ocp.simulation.consistent import OrbitGuesses

#: Both gates always open: each valve is its check valve alone.
CHECK_VALVES = PhaseSchedule((0.0,), (1.0,), (1.0,))
#: The search spans this factor either side of the tuned spring (within the c_t bounds).
SEARCH_SPAN = 10.0
#: Tolerance of the search in log10 c_t (0.04: about 10 % in c_t; the polish then frees c_t).
SEARCH_XATOL = 0.04
#: The first round's tolerance (log10 c_t) over its wide span; later rounds refine to
#: :data:`SEARCH_XATOL` around its spring.
FIRST_XATOL = 0.1
#: Brent tolerance (m/s) of each check-valve cruise speed in the search.
SEARCH_SPEED_XTOL = 1e-4
#: The seed's objective is recomputed at the chosen spring to this tolerance (m/s).
FINAL_SPEED_XTOL = 1e-6


@dataclass
class CheckValveSeed:
    """The check-valve orbit at the searched spring.

    ``objective`` is in the objective's units (the cruise speed in m/s for ``speed``);
    ``speed_m_s`` the speed of the orbit; ``c_t`` (N/m) the spring; ``state`` the periodic
    steady state (:class:`simulation.consistent.PeriodicState`) sampled finely, ``timing``
    the valve timing in effect there (each valve open while it passes flow); ``scanned`` the
    (c_t, objective) pairs evaluated; ``seconds`` the wall time spent.
    """

    c_t: float
    speed_m_s: float
    objective: float
    state: Any
    timing: bb.Timing
    scanned: list[tuple[float, float]] = field(default_factory=list)
    seconds: float = 0.0

    def record(self) -> dict:
        """JSON form (without the orbit)."""
        return {"c_t_N_per_m": float(self.c_t), "speed_m_s": float(self.speed_m_s),
                "objective": float(self.objective),
                "evaluations": len(self.scanned), "seconds": round(self.seconds, 3),
                "scanned": [[float(c), float(v)] for c, v in self.scanned]}


#: Integrator tolerance (relative) of the search's orbits; the seed itself is then
#: recomputed at the simulator's own tolerance.
SEARCH_RTOL = 1e-6


def _orbit(boat: Boat, sea: Sea, c_t: float, speed: float, samples: int = 0,
           rtol: float = SEARCH_RTOL, guesses: OrbitGuesses | None = None):
    """The check valves' periodic orbit at spring ``c_t`` (N/m) and ``speed`` (m/s), or None
    where the simulator finds none; started from the nearest orbit of ``guesses``
    (:class:`simulation.consistent.OrbitGuesses`, which then keeps this one) if given."""
    from wave_actuator_ocp.simulation.consistent import RTOL, periodic_steady_state
    guess = None if guesses is None else guesses.nearest(float(c_t), speed)
    try:
        st = periodic_steady_state(boat.with_tank(stiffness=float(c_t)), sea, speed,
                                   CHECK_VALVES, samples=samples, rtol=rtol or RTOL,
                                   guess=guess)
    except RuntimeError:
        return None
    if guesses is not None:
        guesses.add(float(c_t), speed, st)
    return st


def _value_at(boat: Boat, sea: Sea, c_t: float, objective: str, speed: float,
              guesses: OrbitGuesses | None = None) -> float:
    """A fixed-speed objective's value at (c_t, speed); -inf where no orbit is found."""
    st = _orbit(boat, sea, c_t, speed, guesses=guesses)
    if st is None:
        return -math.inf
    return float(get_objective(objective).value("consistent", simulated_figures(st.means, speed)))


def _cruise_near(boat: Boat, sea: Sea, c_t: float, hint: float,
                 guesses: OrbitGuesses | None = None) -> float:
    """The check valves' cruise speed (m/s) at spring ``c_t`` next to ``hint`` (m/s): the
    root of sgn(T) sqrt|T| - sqrt(R) (as :func:`simulation.consistent.cruise_speed`)
    bracketed by steps of 20 % from the hint, refined to :data:`SEARCH_SPEED_XTOL`; 0 when
    there is no net thrust even at rest, -inf where an orbit is not found."""
    cache: dict[float, float] = {}

    def root_fn(u: float) -> float:
        if u in cache:  # brentq evaluates the bracket's ends again
            return cache[u]
        cache[u] = _root_value(boat, sea, c_t, u, guesses)
        return cache[u]

    return _bracketed_root(root_fn, hint)


def _root_value(boat: Boat, sea: Sea, c_t: float, u: float,
                guesses: OrbitGuesses | None = None) -> float:
    """sgn(T) sqrt|T| - sqrt(R) (sqrt N) of the check valves at (c_t, u); RuntimeError where
    no orbit is found."""
    st = _orbit(boat, sea, c_t, u, guesses=guesses)
    if st is None:
        raise RuntimeError("no orbit")
    t, r = st.means["thrust"], max(st.means["resistance"], 0.0)
    return math.copysign(math.sqrt(abs(t)), t) - math.sqrt(r)


def _bracketed_root(root_fn, hint: float) -> float:
    """The root of ``root_fn`` next to ``hint`` (m/s), bracketed by steps of 20 %; 0 when it
    is negative down to 1e-4 m/s, -inf where an orbit is not found or no root lies below
    30 m/s."""
    try:
        lo, hi = max(0.9 * hint, 1e-4), 1.1 * max(hint, 1e-4)
        f_lo, f_hi = root_fn(lo), root_fn(hi)
        while f_lo <= 0.0:
            if lo <= 1e-4:
                return 0.0
            hi, f_hi, lo = lo, f_lo, max(lo / 1.2, 1e-4)
            f_lo = root_fn(lo)
        while f_hi > 0.0:
            lo, f_lo, hi = hi, f_hi, 1.2 * hi
            if hi > 30.0:
                return -math.inf
            f_hi = root_fn(hi)
        return float(brentq(root_fn, lo, hi, xtol=SEARCH_SPEED_XTOL, rtol=1e-10))
    except RuntimeError:
        return -math.inf


def search_bounds(boat: Boat, sea: Sea, speed: float, c_t_bounds: tuple[float, float]
                  ) -> tuple[float, float]:
    """The c_t interval (N/m) searched: :data:`SEARCH_SPAN` either side of the spring that
    tunes the plate-column oscillator at ``speed`` (:func:`ocp.columns_guess.tuned_stiffness`),
    inside ``c_t_bounds`` (a lower bound of 0 counts as 1 N/m in the log search)."""
    tuned = tuned_stiffness(boat, sea.encounter_frequency(max(speed, 1e-4)))
    lo = max(c_t_bounds[0], 1.0, tuned / SEARCH_SPAN)
    hi = min(c_t_bounds[1], tuned * SEARCH_SPAN)
    if lo >= hi:  # the bounds lie outside the span: search the bounds themselves
        lo, hi = max(c_t_bounds[0], 1.0), max(c_t_bounds[1], 1.0)
    return lo, hi


#: Seeds kept per process (:func:`check_valve_seed`): the same boat, sea and settings give
#: the same seed, which is a pure function of them.
SEED_CACHE_SIZE = 32
_SEEDS: dict[tuple, "CheckValveSeed | None"] = {}


def check_valve_seed(boat: Boat, sea: Sea, c_t_bounds: tuple[float, float],
                     objective: str = "speed", speed: float | None = None,
                     speed_guess: float = 0.4) -> CheckValveSeed | None:
    """The check-valve orbit at the best spring in ``c_t_bounds`` (N/m; equal bounds fix it).

    The last :data:`SEED_CACHE_SIZE` seeds are kept in this process: a seed asked for again
    with equal arguments (frozen boat and sea) is the same object, found without simulating.

    Parameters
    ----------
    boat : Boat
        A tank with water columns (``boat.tank.inertial``).
    sea : Sea
        A regular wave.
    c_t_bounds : (float, float)
        Spring range, N/m.
    objective : str
        The OCP's objective: ``speed`` maximises the check valves' cruise speed; a
        fixed-speed objective its value at ``speed`` (m/s).
    speed : float, optional
        The fixed speed, m/s (fixed-speed objectives).
    speed_guess : float
        A speed (m/s) at which the tuned spring centres the search (speed objective).

    Returns
    -------
    CheckValveSeed or None
        None if no spring gives a periodic orbit (every simulation failed).
    """
    key = (boat, sea, tuple(float(c) for c in c_t_bounds), objective, speed, speed_guess)
    try:
        if key in _SEEDS:
            return _SEEDS[key]
    except TypeError:  # an unhashable hull model: no cache
        return _search_seed(boat, sea, c_t_bounds, objective, speed, speed_guess)
    seed = _search_seed(boat, sea, c_t_bounds, objective, speed, speed_guess)
    if len(_SEEDS) >= SEED_CACHE_SIZE:
        _SEEDS.pop(next(iter(_SEEDS)))
    _SEEDS[key] = seed
    return seed


def _search_seed(boat: Boat, sea: Sea, c_t_bounds: tuple[float, float], objective: str,
                 speed: float | None, speed_guess: float) -> CheckValveSeed | None:
    """:func:`check_valve_seed` without the cache.

    Every orbit starts from its nearest computed neighbour (one
    :class:`simulation.consistent.OrbitGuesses` for the search, the seed's cruise speed and
    its orbit): the same orbits, in fewer periods. Case 2 with the whole tank: 34 orbits
    (26 in the search at the search's tolerance, 7 for the seed's cruise speed and the
    seed's sampled orbit) in 115 period maps, about 600 when each orbit started cold. The
    search itself (its springs and speeds) is unchanged: the seed's spring is the paper-rule
    baseline's, so a search that found another spring within its tolerance would move that
    figure too."""
    from wave_actuator_ocp.simulation.consistent import OrbitGuesses
    t0 = time.perf_counter()
    bank = OrbitGuesses()
    fixed = get_objective(objective).fixed_speed
    obj = get_objective(objective if fixed else "thrust")
    scanned: list[tuple[float, float]] = []  # (c_t, the seed's objective: U or the value)

    def at_speed(c_t: float, u: float) -> float:
        """The fixed-speed figure of merit at (c_t, u): the objective (fixed speed) or the
        net thrust T - R(u) (speed objective), -inf where the orbit is not found."""
        v = _value_at(boat, sea, c_t, obj.name, u, bank)
        if fixed:
            scanned.append((float(c_t), v))
        return v

    def cruise(c_t: float, hint: float) -> float:
        v = _cruise_near(boat, sea, c_t, hint, bank)
        scanned.append((float(c_t), v))
        return v

    lo, hi = c_t_bounds
    if fixed:
        if lo == hi:
            best = float(lo)
        else:
            a, b = search_bounds(boat, sea, speed, c_t_bounds)
            _log_search(lambda c: at_speed(c, speed), a, b)
            best = max(scanned, key=lambda cv: cv[1])[0]
        st = _orbit(boat, sea, best, speed, EFFECTIVE_SAMPLES, rtol=0.0, guesses=bank)
        u = speed
        v = float(obj.value("consistent", simulated_figures(st.means, speed))) if st else -math.inf
    else:
        if lo == hi:
            best = float(lo)
        else:
            best = _cruise_search(boat, sea, c_t_bounds, speed_guess, at_speed, cruise,
                                  scanned)
        from wave_actuator_ocp.simulation.consistent import cruise_speed
        try:  # the seed's cruise speed as the simulator defines it (the lowest root)
            u = float(cruise_speed(boat.with_tank(stiffness=best), sea, CHECK_VALVES,
                                   xtol=FINAL_SPEED_XTOL, samples=0, guesses=bank).speed)
        except RuntimeError:
            u = -math.inf
        st = _orbit(boat, sea, best, u, EFFECTIVE_SAMPLES, rtol=0.0, guesses=bank) \
            if u > 0.0 else None
        v = u
    if st is None or not np.isfinite(v):
        return None
    timing = timing_in_effect(st)
    return CheckValveSeed(best, u, v, st, timing, scanned, time.perf_counter() - t0)


#: Rounds of the cruise-speed search (a search at a fixed speed, then the cruise speed there).
CRUISE_ROUNDS = 4
#: Later rounds search this factor either side of the last spring.
REFINE_SPAN = 2.0
#: A cruise speed that differs from the speed searched at by more than this (relative) makes
#: the next round search the whole span again.
FAR_SPEED = 0.25
#: The rounds stop when the cruise speed changes by less than this (relative).
CRUISE_RTOL = 0.01


def _cruise_search(boat: Boat, sea: Sea, c_t_bounds, speed_guess: float, at_speed, cruise,
                   scanned) -> float:
    """The spring (N/m) of the highest check-valve cruise speed.

    The cruise speed U*(c_t) solves T(U*, c_t) = R(U*), so dU*/dc_t = 0 where dT/dc_t = 0 at
    U = U*: the best spring maximises the mean thrust at its own cruise speed. Each round
    maximises T(U, c_t) - R(U) over c_t at the last cruise speed U (one periodic orbit per
    spring, :func:`_log_search`) and then finds the cruise speed there (a few orbits), until
    U changes by less than :data:`CRUISE_RTOL`; the spring of the highest cruise speed found
    is returned. Cheaper than searching the cruise speed itself (about 6 orbits a spring)."""
    u, span, c = speed_guess, None, 0.0
    for _ in range(CRUISE_ROUNDS):
        if span is None:  # first round: around the tuned spring
            a, b = search_bounds(boat, sea, u, c_t_bounds)
        else:  # later rounds: around the last spring
            a = max(c_t_bounds[0], 1.0, c / REFINE_SPAN)
            b = min(c_t_bounds[1], c * REFINE_SPAN)
        c = _log_search(lambda ct: at_speed(ct, u), a, b,
                        SEARCH_XATOL if span is not None else FIRST_XATOL)
        u_new = cruise(c, u)
        done = np.isfinite(u_new) and abs(u_new - u) <= CRUISE_RTOL * max(u, 1e-9)
        if not (np.isfinite(u_new) and u_new > 0.0):
            break
        # a speed far from the one searched at: search the whole span again
        span = REFINE_SPAN if abs(u_new - u) <= FAR_SPEED * max(u, u_new) else None
        u = u_new
        if done:
            break
    return max(scanned, key=lambda cv: cv[1])[0]


def _log_search(fn, a: float, b: float, xatol: float = SEARCH_XATOL) -> float:
    """The c_t in [a, b] (N/m) maximising ``fn`` by scipy's bounded Brent search in log10 c_t
    (:data:`SEARCH_XATOL`); a failed simulation counts as -inf."""
    def neg(lc: float) -> float:
        v = fn(10.0 ** lc)
        return -v if np.isfinite(v) else 1e30
    res = minimize_scalar(neg, bounds=(math.log10(a), math.log10(b)), method="bounded",
                          options={"xatol": xatol})
    return float(10.0 ** res.x)

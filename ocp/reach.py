"""Is a periodic optimum a cruise speed? One definition for the optimiser, verify and sweeps.

A periodic equilibrium U* (mean thrust T(U*) = R(U*) of the schedule's periodic steady state)
is a **cruise speed** only if

1. it is **stable**: dT/dU < dR/dU at U* (a little faster and the boat slows down, a little
   slower and it speeds up), and
2. it is **reached from the stated start** U0 (rest, 0 m/s, unless a start speed is given) by
   the surge equation under that schedule.

The surge equation here is the period-averaged one, M dU/dt = T(U) - R(U) (M = m (1 + a11/m)),
which the time-domain surge simulation follows while the speed changes over many periods (it
does: tens to hundreds of periods). Its trajectory from U0 is monotone and ends at the first
equilibrium in the direction of T(U0) - R(U0): accelerating, the first U > U0 with T <= R;
decelerating, the highest U < U0 with T >= R (or rest). :func:`assess_reach` finds that speed
by scanning T - R on :data:`SCAN_POINTS` speeds between U0 and U* (a dip of T - R below zero
narrower than one scan step is not resolved) and refining the first sign change with Brent's
method. ``wave-ocp verify`` also runs the time-domain surge simulation from U0 and compares.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.simulation.valves import PhaseSchedule

from .objectives import get_objective

if TYPE_CHECKING:
    from wave_actuator_ocp.simulation.consistent import OrbitGuesses

SCAN_POINTS = 24  #: speeds scanned between the start and the periodic optimum
STABILITY_STEP = 1e-3  #: relative speed step of the stability test at U*, -
REACH_RTOL = 1e-3  #: the reached speed must equal U* to this relative tolerance, -
ROOT_XTOL = 1e-6  #: m/s, Brent tolerance of the reached speed
MIN_SPEED = 1e-4  #: m/s, the slowest speed a periodic state is computed at ("rest")
#: A cruise speed below the check-valve seed's (both simulated, :mod:`ocp.seed`) by more than
#: this (relative; the two roots are found to 1e-6 m/s) is a local optimum: ``local``.
SEED_RTOL = 1e-4


@dataclass(frozen=True)
class Reach:
    """Outcome of :func:`assess_reach` (speeds in m/s)."""

    periodic_speed_m_s: float  #: the periodic equilibrium U* being judged
    start_speed_m_s: float  #: U0 (0 = rest)
    reached_speed_m_s: float  #: where the averaged surge from U0 ends
    stable: bool  #: dT/dU < dR/dU at U*
    reachable: bool  #: stable and reached (|U_reached - U*| <= REACH_RTOL U*)
    evaluations: int  #: periodic steady states computed

    @property
    def status(self) -> str:
        """``cruise`` if reachable, else ``unstable`` or ``unreachable``."""
        if self.reachable:
            return "cruise"
        return "unstable" if not self.stable else "unreachable"

    def describe(self) -> str:
        """One line for the terminal."""
        start = "rest" if self.start_speed_m_s == 0.0 else f"{self.start_speed_m_s:.4g} m/s"
        if self.reachable:
            return (f"stable and reached from {start} (surge ends at "
                    f"{self.reached_speed_m_s:.6g} m/s)")
        why = "unstable (dT/dU >= dR/dU) and " if not self.stable else ""
        return (f"{why}not reached from {start}: the surge under this schedule ends at "
                f"{self.reached_speed_m_s:.6g} m/s")

    def as_dict(self) -> dict:
        """JSON form (plus ``status``)."""
        return {**asdict(self), "status": self.status}


#: Periodicity tolerance of the scan's periodic states (the sign of T - R away from a root;
#: any sign change found with it is confirmed at the simulator's full tolerance).
SCAN_TOL = 1e-4
#: Integrator tolerance (relative) of the scan's periodic states (same reason; fewer steps
#: than the simulator's own 1e-9, about 3/4 of its time per period).
SCAN_RTOL = 1e-6


def _net_fn(boat: Boat, sea: SeaState, schedule: PhaseSchedule, tol: float | None = None,
            guesses: OrbitGuesses | None = None, rtol: float | None = None):
    """(net(u), its cache): each periodic state started from the nearest one computed before
    (``guesses``, :class:`simulation.consistent.OrbitGuesses`, shared by the scan and the
    confirmations)."""
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    cache: dict[float, float] = {}
    kw = {} if tol is None else {"tol": tol}
    if rtol is not None:
        kw["rtol"] = rtol
    c_t = boat.tank.stiffness

    def net(u: float) -> float:
        """sgn(T) sqrt|T| - sqrt(R): the sign of T - R, nearly linear in U."""
        if u not in cache:
            guess = None if guesses is None else guesses.nearest(c_t, u)
            st = periodic_steady_state(boat, sea, u, schedule, samples=0, guess=guess, **kw)
            if guesses is not None:
                guesses.add(c_t, u, st)
            t, r = st.means["thrust"], max(float(resistance(boat, u)), 0.0)
            cache[u] = math.copysign(math.sqrt(abs(t)), t) - math.sqrt(r)
        return cache[u]
    return net, cache


def _root(net, a: float, b: float) -> float:
    from scipy.optimize import brentq
    if net(a) == 0.0:
        return a
    if net(b) == 0.0:
        return b
    return float(brentq(net, a, b, xtol=ROOT_XTOL, rtol=1e-10))


def surge_end(net, start: float, toward: float, points: int = SCAN_POINTS,
              coarse=None) -> float:
    """Where the averaged surge from ``start`` (m/s) ends: scan the sign of T - R in the
    direction the boat moves, on ``points`` speeds up to ``toward`` (m/s) if that lies in that
    direction (else up to twice the start, or down to rest), and refine the first sign change
    with Brent's method on ``net``. ``coarse`` (default ``net``) is a cheaper estimate used
    for the scan; a sign change it shows is confirmed with ``net`` before it counts."""
    coarse = coarse or net
    s0 = net(start)
    if s0 == 0.0:
        return start
    up = s0 > 0.0
    if up:
        end = toward if toward > start else 2.0 * max(start, 0.5)
    else:
        end = toward if toward < start else 0.0

    def stops(v: float) -> bool:
        return v <= 0.0 if up else v >= 0.0
    prev = start
    for u in np.linspace(start, end, points + 1)[1:]:
        u = float(u)
        if stops(coarse(u)) and stops(net(u)):
            if not stops(net(prev)):
                return _root(net, min(prev, u), max(prev, u))
            return prev  # pragma: no cover - the coarse scan missed an earlier change
        prev = u
    return 0.0 if end == 0.0 else float(end)


def assess_reach(boat: Boat, sea: SeaState, schedule: PhaseSchedule, periodic_speed: float,
                 start_speed: float = 0.0, points: int = SCAN_POINTS) -> Reach:
    """Judge the periodic equilibrium ``periodic_speed`` (m/s) of ``schedule``: stable, and
    reached by the averaged surge from ``start_speed`` (m/s, 0 = rest)? See the module text.

    Every periodic state starts from its nearest computed neighbour (one
    :class:`simulation.consistent.OrbitGuesses` for the stability test, the scan and the
    root; the scan's next speed predicted along the speeds scanned), and the scan's states
    are integrated to :data:`SCAN_RTOL`: Case 2 with the whole tank from 2.06 m/s, 31 states
    in 60 period maps (174 before), the same verdict and reached speed."""
    from wave_actuator_ocp.simulation.consistent import OrbitGuesses
    bank = OrbitGuesses()
    net, cache = _net_fn(boat, sea, schedule, guesses=bank)
    coarse, coarse_cache = _net_fn(boat, sea, schedule, SCAN_TOL, guesses=bank,
                                   rtol=SCAN_RTOL)
    u_star, u0 = float(periodic_speed), max(float(start_speed), 0.0)
    if not u_star > 0.0:  # no positive equilibrium: reached only by a boat at rest
        return Reach(u_star, u0, 0.0, True, u0 == 0.0, 0)
    h = STABILITY_STEP * u_star
    stable = net(u_star + h) < 0.0 and (u_star - h <= MIN_SPEED or net(u_star - h) > 0.0)
    start = max(u0, MIN_SPEED)  # the periodic state at exactly 0 m/s is the same as here
    if abs(start - u_star) <= h:
        reached = u_star if stable else start
    else:
        past = u_star + h if start < u_star else u_star - h
        reached = surge_end(net, start, past, points, coarse)
        if reached < MIN_SPEED * 1.0001:
            reached = 0.0
    ok = stable and abs(reached - u_star) <= REACH_RTOL * u_star
    return Reach(u_star, u0, float(reached), bool(stable), bool(ok),
                 len(cache) + len(coarse_cache))


#: A collocated plate within this share of the stroke of a stop rides on it.
STOP_TOUCH = 1e-6


def orbit_start_zt(metrics: dict, stroke: float) -> float | None:
    """The plate position (m) the simulator searches an optimum's periodic orbit from: the
    middle of the collocated orbit's z_t range (``metrics['zt_min_m']``, ``['zt_max_m']``),
    within the stroke, or the stop the range touches (within :data:`STOP_TOUCH` of the
    stroke); None without them.

    With a stiff spring the orbit is unique and this only shortens the search. With a weak
    one (the paper's 20 N/m) the plate holds any mean position for hundreds of periods; the
    orbit the optimum claims (e.g. riding on the top stop) is then found only from there,
    while a search from mid-stroke finds another, slowly drifting one."""
    lo, hi = metrics.get("zt_min_m"), metrics.get("zt_max_m")
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        return None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return None
    touch = STOP_TOUCH * stroke
    if lo <= touch:  # an orbit on a stop is searched from the stop itself
        return 0.0
    if hi >= stroke - touch:
        return float(stroke)
    return float(min(max(0.5 * (lo + hi), 0.0), stroke))


def judge_result(result, start_speed: float = 0.0) -> Reach | None:
    """Judge a converged consistent-variant, speed-objective optimisation (an
    :class:`ocp.optimize.OptimizationResult`) from ``start_speed`` (m/s, 0 = rest) and store
    the verdict in ``result.metrics['reach']``; None (nothing stored) for other results."""
    if not (result.success and result.schedule is not None and result.variant == "consistent"
            and not get_objective(result.objective).fixed_speed):
        return None
    r = assess_reach(result.boat, result.sea, result.schedule, result.cruise_speed_m_s,
                     start_speed)
    result.metrics["reach"] = r.as_dict()
    seed = result.metrics.get("check_valve_seed")
    if seed is not None and r.reachable:  # simulated against simulated
        result.metrics["below_seed"] = bool(
            r.reached_speed_m_s < seed["speed_m_s"] * (1.0 - SEED_RTOL))
    return r


def outcome_status(result) -> str:
    """The one status word of an optimisation: the solver's status if it failed, else
    ``optimal``, ``unreachable`` / ``unstable`` when the periodic optimum is not a cruise
    speed (:func:`judge_result`), ``capped``: a cruise speed found with the speed bound
    lowered because the uncapped optimum is not one (:func:`search_reachable`), or ``local``:
    a cruise speed below the paper rule's, which the NLP could have taken, or below the
    check-valve seed's (a local optimum, ``metrics['below_paper_rule']`` /
    ``metrics['below_seed']``)."""
    if not result.success or result.schedule is None:
        return str(result.status)
    reach = result.metrics.get("reach")
    if reach and not reach.get("reachable", True):
        return str(reach["status"])
    if result.metrics.get("speed_cap"):
        return "capped"
    if result.metrics.get("below_paper_rule") or result.metrics.get("below_seed"):
        return "local"
    return "optimal"


#: Bisection steps on the speed cap when the periodic optimum is not a cruise speed.
CAP_STEPS = 5


def search_reachable(optimize, boat: Boat, sea: SeaState, config, first,
                     start_speed: float = 0.0, steps: int = CAP_STEPS):
    """The best cruise speed found below an unreachable (or unstable) periodic optimum.

    The speed objective's upper speed bound is bisected between 0 and the unreachable U*
    (``steps`` solves with ``optimize(boat, sea, config, warm_start=first)``, i.e.
    :func:`ocp.optimize.optimize`): a capped optimum that is a cruise
    speed (:func:`judge_result` from ``start_speed``, m/s) raises the lower end, one that is not
    lowers the upper end. Returns the best such result (its ``metrics['speed_cap']`` names the
    cap and the uncapped optimum; :func:`outcome_status` calls it ``capped``), or None. The
    search is a bisection, not a proof: a higher cruise speed between the caps tried may exist.
    """
    lo, hi = config.speed_bounds[0], float(first.cruise_speed_m_s)
    best = None
    for _ in range(steps):
        cap = 0.5 * (lo + hi)
        if cap <= config.speed_bounds[0]:
            break
        res = optimize(boat, sea, config.with_(speed_bounds=(config.speed_bounds[0], cap)),
                       warm_start=first)
        res.initial_speed = start_speed
        verdict = judge_result(res, start_speed)
        if verdict is not None and verdict.reachable:
            if best is None or res.cruise_speed_m_s > best.cruise_speed_m_s:
                best = res
            lo = cap
        else:
            hi = cap
    if best is not None:
        best.metrics["speed_cap"] = {
            "cap_m_s": float(best.config.speed_bounds[1]), "steps": steps,
            "uncapped_periodic_speed_m_s": float(first.cruise_speed_m_s),
            "uncapped_reach": first.metrics.get("reach")}
    return best

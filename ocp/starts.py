"""The whole-tank OCP from several starts (water columns, plate mass, tank water).

The relaxed collocation of the whole tank is slow and lands on poor local optima from a
cold start; the check-valve orbit (:mod:`ocp.seed`) is a good start: its effective valve
timing and orbit seed the switching-time polish directly, with c_t and U free
(:func:`ocp.polish.polish_from_seed`). :func:`optimize_whole_tank` solves

1. ``warm``: with a solved neighbour on the same NLP (a sweep), its polish re-solved for
   this sea from its solution and multipliers; the check-valve seed is still computed (the
   measure of a defect), and only where the warm polish ends below it is the seed's polish
   solved too;
2. ``seed``: the check-valve seed, then its polish (with ``starts = "relaxed"`` the seed
   only, as the relaxed start's guess);
3. ``relaxed``: the outer-convexified relaxed collocation (:mod:`ocp.convexified`: the four
   valve modes' laws in convex combination), its sum-up rounding and the polish of the
   rounded mode sequence, when the seed's polish failed or ended below the seed
   (``starts = "auto"``), always (``all``), alone (``relaxed``: from the check-valve orbit,
   or the trough rule's where there is none) or never (``seed``); where its relaxed optimum
   is an upper bound (:func:`ocp.convexified.bound_status`: of the schedules switching on
   its grid) it is recorded as one in ``metrics['convexified_bound']``, with the rounding
   gap and the share of fractional intervals; if the convexified problem does not converge, the
   fractional-opening relaxed start (:func:`ocp.relaxed_start.optimize_relaxed`) is solved in
   its place (recorded as ``fallback``);

and keeps the converged start with the highest objective that is not below the seed's (a
converged polish below the seed, a feasible point of its NLP, is a local optimum and is
recorded as ``below_seed``). Every start is recorded in ``solver['starts']`` (and so in
``schedule.json``), the seed in ``metrics['check_valve_seed']``.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.waves import Sea

from .baseline import paper_rule_baseline
from .config import OcpConfig, free_c_t_bounds
from .convexified import ConvexifiedStart, convexified_start, resolve_from_polish
from .objectives import get_objective
from .points import point_model
from .relaxed_start import consistent_result, optimize_relaxed
from .polish import (WARM_POLISH_MAX_ITER, Polished, follow_stiffness, guess_from_state,
                     polish_from_seed, resolve_bounds, scalar_values, schedule_from_timing)
from .result import OcpWarmStart, OptimizationResult
from .seed import check_valve_seed
from .solve import analytic_guess, nlp_parameters, run, scalar_decisions
from .transcription import CT_UNIT, get_polish_nlp

#: A start whose collocated objective is below the seed's simulated one by more than this
#: (relative: the collocation error of a 40-100 interval mesh, ~0.1 %, with a margin) is below
#: it, and the relaxed start is tried (``starts = "auto"``). The cruise speed kept is compared
#: with the seed's again after simulation (:func:`ocp.reach.judge_result`).
BELOW_SEED_RTOL = 5e-3


def _record(name: str, final: Polished | None, seconds: float, note: str = "") -> dict:
    """One start's line in ``solver['starts']``."""
    rec: dict = {"start": name, "seconds": round(seconds, 3)}
    if final is None:
        rec.update({"status": "not_run", "note": note})
        return rec
    every = [*final.sols, *final.discarded]
    xs = scalar_values(final.nlp, final.sol.x)
    rec.update({"status": final.sol.status, "converged": bool(final.sol.success),
                "objective": float(final.ev["objective"]), "speed_m_s": float(xs[0]),
                "c_t_N_per_m": float(xs[1] * CT_UNIT), "nozzle_radius_m": float(xs[2]),
                "iterations": int(sum(s.iterations for s in every)),
                "ipopt_s": round(float(sum(s.solve_time_s for s in every)), 3)})
    if note:
        rec["note"] = note
    return rec


def _warm_polish(model, warm_start: OptimizationResult | None, p, decisions, config,
                 thrust_lb) -> Polished | None:
    """The neighbour's polish re-solved for this sea (same NLP: same stage openings and
    mesh), warm from its solution and multipliers within :data:`WARM_POLISH_MAX_ITER`
    iterations; None if there is none to start from."""
    if warm_start is None or warm_start.warm.polish is None:
        return None
    wnlp, wsol = warm_start.warm.polish_nlp, warm_start.warm.polish
    if get_polish_nlp(model, wnlp.stages, config.degree, config.scheme,
                      config.objective, fraction=0.0) is not wnlp:
        return None  # another boat or transcription: not this NLP
    pb, _ = resolve_bounds(model, wnlp, wsol.x, p, decisions)
    cap = min(WARM_POLISH_MAX_ITER, config.max_iter)
    sol = run(wnlp, p, pb, config.with_(max_iter=cap), thrust_lb,
              replace(wsol, x=pb[2], extra={}), fill=False)
    pev = wnlp.evaluate(sol.x, p)
    from . import bangbang as bb
    return Polished(wnlp, sol, pev, [sol], [],
                    bb.timing_from_stages(wnlp.stages, pev["durations"]))


def _seed_start(model, seed, p, decisions, config, thrust_lb, records: list[dict],
                candidates: list, t0: float, note: str = "") -> Polished | None:
    """The seed's polish as a start (recorded; a candidate when it converged); None without
    a seed."""
    if seed is None:
        records.append(_record("seed", None, time.perf_counter() - t0,
                               "no periodic check-valve orbit at any spring searched"))
        return None
    final = polish_from_seed(model, seed, p, decisions, config, thrust_lb)
    records.append(_record("seed", final, time.perf_counter() - t0, note))
    if final.sol.success:
        candidates.append(("seed", final))
    return final


def optimize_whole_tank(boat: Boat, sea: Sea, config: OcpConfig,
                        warm_start: OptimizationResult | None = None) -> OptimizationResult:
    """The whole-tank OCP from its starts (module text); the result of the start kept.

    Parameters
    ----------
    boat : Boat
        A boat whose tank has water columns (``boat.tank.inertial``).
    sea : Sea
        A regular wave.
    config : OcpConfig
        ``config.starts`` chooses the starts (:data:`ocp.config.STARTS`).
    warm_start : OptimizationResult, optional
        A neighbouring sea state's result (its polish is tried first).

    Returns
    -------
    OptimizationResult
        ``solver['starts']`` lists every start (status, objective, c_t, U, iterations, IPOPT
        and wall seconds, which was kept); ``metrics['check_valve_seed']`` the seed (c_t in
        N/m, its cruise speed in m/s or objective value, the springs scanned).
    """
    model = point_model(boat, "consistent")
    objective = get_objective(config.objective)
    fixed = objective.fixed_speed
    thrust_lb = -np.inf if fixed else 0.0
    p = nlp_parameters(boat, sea, config)
    speed0 = config.fixed_speed_m_s if fixed else 0.3
    decisions = scalar_decisions(boat, sea, config, speed0, fixed)
    records: list[dict] = []
    candidates: list[tuple[str, Polished | OptimizationResult]] = []
    last: Polished | None = None  # the last polish solved (reported if nothing converged)

    t0 = time.perf_counter()
    warm = _warm_polish(model, warm_start, p, decisions, config, thrust_lb) \
        if config.starts != "relaxed" else None  # the relaxed start alone: no other
    if warm is not None:
        last = warm
        records.append(_record("warm", warm, time.perf_counter() - t0))
        if warm.sol.success:
            candidates.append(("warm", warm))
    seed = None
    free_seed = None  # a fixed spring: the free-c_t seed its continuation starts from
    lo, hi = decisions.c_t_bounds
    if not candidates and config.starts != "relaxed":
        t0 = time.perf_counter()
        if lo == hi:  # a fixed spring: free c_t first, then follow c_t to the fixed value
            final, free_seed = _fixed_spring(model, boat, sea, p, decisions, config,
                                             thrust_lb)
            if final is not None:
                last = final
                records.append(_record("seed", final, time.perf_counter() - t0,
                                       "free-c_t seed and polish, then c_t followed to "
                                       f"{lo:g} N/m"))
                if final.sol.success:
                    candidates.append(("seed", final))
            else:
                records.append(_record("seed", None, time.perf_counter() - t0,
                                       "the free-c_t seed's polish did not converge"))
        else:
            seed = check_valve_seed(boat, sea, decisions.c_t_bounds, config.objective,
                                    config.fixed_speed_m_s if fixed else None)
            final = _seed_start(model, seed, p, decisions, config, thrust_lb, records,
                                candidates, t0)
            last = final if final is not None else last
    elif candidates and lo < hi and config.starts != "relaxed":
        # a warm start converged: the seed is still the measure of a defect (a neighbour's
        # polish can land on a poorer local optimum); below it, the seed's polish is solved too
        t0 = time.perf_counter()
        seed = check_valve_seed(boat, sea, decisions.c_t_bounds, config.objective,
                                config.fixed_speed_m_s if fixed else None)
        if seed is not None and _value(warm) < seed.objective - BELOW_SEED_RTOL * abs(
                seed.objective):
            _seed_start(model, seed, p, decisions, config, thrust_lb, records, candidates,
                        t0, "the neighbour's polish ended below the check-valve seed")
    if not candidates and config.starts == "relaxed":
        # the relaxed start alone: the check-valve orbit is its guess (not polished)
        found = check_valve_seed(boat, sea, decisions.c_t_bounds if lo < hi else
                                 free_c_t_bounds(lo), config.objective,
                                 config.fixed_speed_m_s if fixed else None)
        seed, free_seed = (found, None) if lo < hi else (None, found)
    seed_value = seed.objective if seed is not None else -math.inf
    # the paper rule as the baseline, with the seed's spring (the boat's own c_t, e.g. the
    # paper's 20 N/m, leaves the plate on its stops, where the periodic orbit is slow to find
    # and says nothing; the neighbour's spring on a warm start)
    cold = None  # the trough rule's tuned spring and orbit: the relaxed start alone
    if seed is None and free_seed is None and not candidates:
        from .columns_guess import column_guess_state
        cold = column_guess_state(boat, sea, decisions.speed, (lo, hi),
                                  lo if lo == hi else None)
    base_c_t = seed.c_t if seed is not None else lo if lo == hi else \
        cold[0] if cold is not None else _start_c_t(candidates, boat)
    base = paper_rule_baseline(boat.with_tank(stiffness=base_c_t), sea, config, warm=True)
    good = [c for c in candidates if _value(c[1]) >= seed_value - BELOW_SEED_RTOL * abs(
        seed_value)]
    relaxed: OptimizationResult | None = None
    cvx: ConvexifiedStart | None = None
    if config.starts in ("all", "relaxed") or (config.starts == "auto" and not good):
        t0 = time.perf_counter()
        known = [c for _, c in candidates if isinstance(c, Polished)]
        cvx, final = _convexified(model, boat, sea, p, decisions, config, thrust_lb,
                                  seed or free_seed, cold, known)
        if cvx.relaxed.success:
            if final is not None:
                last = final
            rec = _record("relaxed", final, time.perf_counter() - t0)
            rec.update(cvx.record())
            records.append(rec)
            if final is not None and final.sol.success:
                candidates.append(("relaxed", final))
        else:  # the fractional-opening relaxed start in its place (recorded)
            # c_t free: its start value (and its paper-rule baseline) the seed's
            start_boat = boat.with_tank(stiffness=base_c_t) if lo < hi else boat
            relaxed = optimize_relaxed(start_boat, sea, config)
            rec = _relaxed_record(relaxed, time.perf_counter() - t0)
            rec["convexified"] = cvx.record()
            rec["fallback"] = ("the convexified relaxed problem did not converge "
                               f"({cvx.relaxed.status}): the fractional-opening relaxed "
                               "start solved instead (not a bound)")
            rec["bound"] = False
            records.append(rec)
            if relaxed.success:
                candidates.append(("relaxed", relaxed))
    if not candidates:  # nothing converged: report the last attempt, failed
        if relaxed is None and last is not None:
            res = consistent_result(boat, sea, config, decisions, base, last.nlp,
                                    math.nan, last, OcpWarmStart(all_sols=[
                                        *last.sols, *last.discarded]))
        else:
            res = relaxed if relaxed is not None else optimize_relaxed(boat, sea, config)
        res.metrics["paper_rule_c_t_N_per_m"] = base_c_t
        return _annotate(res, records, seed, None)
    name, best = max(candidates, key=lambda c: _value(c[1]))
    if isinstance(best, OptimizationResult):
        res = best
    else:
        warm_out = OcpWarmStart(polish_nlp=best.nlp, polish=best.sol,
                                all_sols=[*best.sols, *best.discarded])
        rel = cvx.relaxed_objective if name == "relaxed" and cvx is not None else math.nan
        res = consistent_result(boat, sea, config, decisions, base, best.nlp, rel, best,
                                warm_out)
    res.metrics["paper_rule_c_t_N_per_m"] = base_c_t
    _bound_metrics(res, cvx, config)
    for rec in records:
        rec["kept"] = rec["start"] == name
        if seed is not None and rec.get("converged") and \
                rec["objective"] < seed_value - BELOW_SEED_RTOL * abs(seed_value):
            rec["below_seed"] = True
    if free_seed is not None:
        res.metrics["check_valve_seed_free_c_t"] = free_seed.record()
    return _annotate(res, records, seed, name)


def _convexified(model, boat: Boat, sea: Sea, p, decisions, config: OcpConfig,
                 thrust_lb: float, seed, cold, known: list[Polished]
                 ) -> tuple[ConvexifiedStart, Polished | None]:
    """The convexified start (:func:`ocp.convexified.convexified_start`) from the seed's orbit
    (its spring and speed as start values) or, without a seed, from ``cold`` (the trough
    rule's (c_t, orbit), :func:`ocp.columns_guess.column_guess_state`); with a fixed spring
    it is solved with c_t free and its polish followed to the fixed value (the free problem
    contains the fixed one: a bound stays one). Returns (the start, its final polish or
    None). The converged polishes ``known`` (the seed's) are schedules of the same problem:
    one above the relaxed optimum makes it solved again from there
    (:func:`ocp.convexified.resolve_from_polish`) and, if still above, no bound. The
    relaxed and rounded solves lead the polish's solves (counted in the totals; a solve that
    failed or was replaced among the discarded)."""
    lo, hi = decisions.c_t_bounds
    dec = replace(decisions, c_t_bounds=free_c_t_bounds(lo)) if lo == hi else \
        replace(decisions)
    if seed is not None:
        guess = guess_from_state(seed.state, schedule_from_timing(seed.timing, 2))
        dec.c_t = seed.c_t
        if seed.speed_m_s == seed.speed_m_s:
            dec.speed = seed.speed_m_s
    elif cold is not None and cold[1] is not None:
        from .columns_guess import trough_rule
        guess, dec.c_t = guess_from_state(cold[1], trough_rule()), cold[0]
    else:
        from .columns_guess import trough_rule
        guess = analytic_guess(boat, sea, dec.speed, cold[0] if cold else boat.tank.stiffness,
                               boat.tank.nozzle_radius, trough_rule())
    dec.__post_init__()
    cvx = convexified_start(boat, p, dec, config, thrust_lb, guess, sea)
    for other in known:
        if other.sol.success:
            cvx.note_schedule(other.ev["objective"])
            resolve_from_polish(cvx, other, p, dec, config, thrust_lb)
    final = cvx.polished
    if final is None:
        return cvx, None
    kept = [s for s in (cvx.relaxed, cvx.rounded) if s is not None and s.success]
    final.sols[:0] = kept
    final.discarded[:0] = [s for s in cvx.solves() if not any(s is k for k in kept)]
    if lo == hi and final.sol.success:
        final = follow_stiffness(model, final, p, dec, config, thrust_lb, lo)
    return cvx, final


def _bound_metrics(res: OptimizationResult, cvx: ConvexifiedStart | None,
                   config: OcpConfig) -> None:
    """``metrics['convexified_bound']``: the convexified relaxed optimum where it is an upper
    bound (:func:`ocp.convexified.bound_status`), with what it bounds."""
    if cvx is None or not cvx.is_bound():
        return
    xs = scalar_values(cvx.nlp, cvx.relaxed.x)
    res.metrics["convexified_bound"] = {
        "objective": cvx.relaxed_objective, "speed_m_s": float(xs[0]),
        "objective_name": config.objective, "intervals": config.intervals,
        "fractional_share": cvx.fractional, "note": cvx.bound_note_now()}


def _fixed_spring(model, boat: Boat, sea: Sea, p, decisions, config: OcpConfig,
                  thrust_lb: float):
    """(polish at the fixed c_t or None, the free-c_t seed or None): the check-valve seed
    and its polish with c_t free over the default bounds (a soft spring's check-valve orbit
    is slow to find and a poor start), then :func:`ocp.polish.follow_stiffness` to the fixed
    value."""
    target = decisions.c_t_bounds[0]
    free = replace(decisions, c_t_bounds=free_c_t_bounds(target))
    seed = check_valve_seed(boat, sea, free.c_t_bounds, config.objective,
                            config.fixed_speed_m_s if get_objective(
                                config.objective).fixed_speed else None)
    if seed is None:
        return None, None
    start = polish_from_seed(model, seed, p, free, config, thrust_lb)
    if not start.sol.success:
        return start, seed
    return follow_stiffness(model, start, p, free, config, thrust_lb, target), seed


def _start_c_t(candidates, boat: Boat) -> float:
    """c_t (N/m) of the first candidate (the warm start), else the boat's."""
    for _, c in candidates:
        if isinstance(c, Polished):
            return float(scalar_values(c.nlp, c.sol.x)[1] * CT_UNIT)
    return float(boat.tank.stiffness)


def _value(c) -> float:
    """The objective value of a candidate (a polish or a relaxed-start result)."""
    if isinstance(c, OptimizationResult):
        return float(c.bangbang_objective)
    return float(c.ev["objective"])


def _relaxed_record(res: OptimizationResult, seconds: float) -> dict:
    """The relaxed start's line in ``solver['starts']``."""
    return {"start": "relaxed", "seconds": round(seconds, 3), "status": res.status,
            "converged": bool(res.success), "objective": float(res.bangbang_objective),
            "relaxed_objective": float(res.relaxed_objective),
            "speed_m_s": float(res.cruise_speed_m_s), "c_t_N_per_m": float(res.c_t),
            "nozzle_radius_m": float(res.nozzle_radius_m),
            "iterations": int(res.iterations), "ipopt_s": round(float(res.solve_time_s), 3)}


def _annotate(res: OptimizationResult, records: list[dict], seed, kept: str | None
              ) -> OptimizationResult:
    """The starts and the seed recorded on the result kept."""
    res.solver["starts"] = records
    res.solver["start_kept"] = kept
    res.metrics["check_valve_seed"] = seed.record() if seed is not None else None
    return res

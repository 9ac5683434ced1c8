"""The whole-tank OCP from several starts (water columns, plate mass, tank water).

The relaxed collocation of the whole tank is slow and lands on poor local optima from a
cold start; the check-valve orbit (:mod:`ocp.seed`) is a good start: its effective valve
timing and orbit seed the switching-time polish directly, with c_t and U free
(:func:`ocp.polish.polish_from_seed`). :func:`optimize_whole_tank` solves

1. ``warm``: with a solved neighbour on the same NLP (a sweep), its polish re-solved for
   this sea from its solution and multipliers; if that converges, the result (no seed);
2. ``seed``: the check-valve seed, then its polish;
3. ``relaxed``: the relaxed collocation, its bang-bang timing and polish
   (:func:`ocp.optimize.optimize_relaxed`), when the seed's polish failed or ended below the
   seed (``starts = "auto"``), always (``all``) or never (``seed``);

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
from .objectives import get_objective
from .points import point_model
from .relaxed_start import consistent_result, optimize_relaxed
from .polish import (WARM_POLISH_MAX_ITER, Polished, follow_stiffness, guess_from_eval,
                     polish_from_seed, scalar_values)
from .result import OcpWarmStart, OptimizationResult
from .seed import check_valve_seed
from .solve import bounds_and_guess, nlp_parameters, run, scalar_decisions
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
    ev = wnlp.evaluate(wsol.x, p)
    xs = scalar_values(wnlp, wsol.x)
    dec = replace(decisions, speed=float(xs[0]), c_t=float(xs[1] * CT_UNIT),
                  radius=float(xs[2]))
    dec.__post_init__()
    gfn = guess_from_eval(ev, model.state_names, True, model.alg_names)
    pb = bounds_and_guess(wnlp, dec, gfn, ev["durations"], duration_window=1.0)
    cap = min(WARM_POLISH_MAX_ITER, config.max_iter)
    sol = run(wnlp, p, pb, config.with_(max_iter=cap), thrust_lb,
              replace(wsol, x=pb[2], extra={}), fill=False)
    pev = wnlp.evaluate(sol.x, p)
    from . import bangbang as bb
    return Polished(wnlp, sol, pev, [sol], [],
                    bb.timing_from_stages(wnlp.stages, pev["durations"]))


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
    warm = _warm_polish(model, warm_start, p, decisions, config, thrust_lb)
    if warm is not None:
        last = warm
        records.append(_record("warm", warm, time.perf_counter() - t0))
        if warm.sol.success:
            candidates.append(("warm", warm))
    seed = None
    free_seed = None  # a fixed spring: the free-c_t seed its continuation starts from
    lo, hi = decisions.c_t_bounds
    if not candidates:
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
            if seed is not None:
                final = last = polish_from_seed(model, seed, p, decisions, config,
                                                thrust_lb)
                records.append(_record("seed", final, time.perf_counter() - t0))
                if final.sol.success:
                    candidates.append(("seed", final))
            else:
                records.append(_record("seed", None, time.perf_counter() - t0,
                                       "no periodic check-valve orbit at any spring "
                                       "searched"))
    seed_value = seed.objective if seed is not None else -math.inf
    # the paper rule as the baseline, with the seed's spring (the boat's own c_t, e.g. the
    # paper's 20 N/m, leaves the plate on its stops, where the periodic orbit is slow to find
    # and says nothing; the neighbour's spring on a warm start)
    base_c_t = seed.c_t if seed is not None else lo if lo == hi else \
        _start_c_t(candidates, boat)
    base = paper_rule_baseline(boat.with_tank(stiffness=base_c_t), sea, config, warm=True)
    good = [c for c in candidates if _value(c[1]) >= seed_value - BELOW_SEED_RTOL * abs(
        seed_value)]
    relaxed: OptimizationResult | None = None
    if config.starts == "all" or (config.starts == "auto" and not good):
        t0 = time.perf_counter()
        # c_t free: its start value (and the relaxed start's paper-rule baseline) the seed's
        start_boat = boat.with_tank(stiffness=base_c_t) if lo < hi else boat
        relaxed = optimize_relaxed(start_boat, sea, config)
        records.append(_relaxed_record(relaxed, time.perf_counter() - t0))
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
        res = consistent_result(boat, sea, config, decisions, base, best.nlp, math.nan,
                                best, warm_out)
    res.metrics["paper_rule_c_t_N_per_m"] = base_c_t
    for rec in records:
        rec["kept"] = rec["start"] == name
        if seed is not None and rec.get("converged") and \
                rec["objective"] < seed_value - BELOW_SEED_RTOL * abs(seed_value):
            rec["below_seed"] = True
    if free_seed is not None:
        res.metrics["check_valve_seed_free_c_t"] = free_seed.record()
    return _annotate(res, records, seed, name)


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

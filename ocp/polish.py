"""The switching-time polish of the consistent variant: from the relaxed optimum's bang-bang
timing to stages with free durations, solved warm from the relaxed optimum's multipliers and
re-centred while a switch sits on the edge of its window."""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from wave_actuator_ocp.simulation.valves import TWO_PI, PhaseSchedule

from . import bangbang as bb
from .config import OcpConfig
from .points import PRESSURE_UNIT, PointModel
from .solve import GuessFn, ScalarDecisions, bounds_and_guess, grid_tau, run
from .transcription import CT_UNIT, PeriodicNlp, Solution, get_polish_nlp

POLISH_WINDOW = 2.0  #: a switch may move this many relaxed intervals per polish round
POLISH_ROUNDS = 4
#: Iteration limit of a polish solve warm-started with another solve's multipliers; beyond
#: it the attempt is given up and the polish is solved cold (the attempt still counts).
WARM_POLISH_MAX_ITER = 40
#: Continuation in c_t (a fixed spring with water columns): steps from the free-c_t polish,
#: how often a failed step is halved, the iteration limit of one step, and the duration (tau)
#: below which a stage counts as vanished and is removed from the sequence.
CT_STEPS = 4
CT_HALVINGS = 3
CT_STEP_MAX_ITER = 150
VANISHED_STAGE = 1e-3


@dataclass
class Polished:
    """The last polish solve, its NLP and evaluation, every solve made, the given-up warm
    attempts and the final timing."""

    nlp: PeriodicNlp
    sol: Solution
    ev: dict
    sols: list[Solution] = field(default_factory=list)
    discarded: list[Solution] = field(default_factory=list)
    timing: bb.Timing | None = None
    continued_from_c_t: float | None = None  #: N/m, the free-c_t polish a continuation left


def periodic_interp(tau_pts: np.ndarray, values: np.ndarray):
    """Periodic linear interpolant in tau of samples at ``tau_pts``."""
    order = np.argsort(tau_pts)
    tp, vp = tau_pts[order] % 1.0, values[order]
    return lambda tau: np.interp(np.mod(tau, 1.0), tp, vp, period=1.0)


def guess_from_eval(ev: dict, names: tuple[str, ...], has_w: bool,
                    alg_names: tuple[str, ...] = ("w",)) -> GuessFn:
    """A guess function from an NLP evaluation (states and, with ``has_w``, the algebraic
    variables ``alg_names``)."""
    fns = {k: periodic_interp(ev["tau"], ev["x"][i]) for i, k in enumerate(names)}
    if has_w:
        for i, k in enumerate(alg_names):
            unit = PRESSURE_UNIT if k == "p" else 1.0  # the NLP holds p in kPa
            fns[k] = periodic_interp(ev["tau"], ev["z"][i] * unit)

    def fn(tau):
        return {k: f(tau) for k, f in fns.items()}
    return fn


def guess_from_state(state, schedule: PhaseSchedule) -> GuessFn:
    """A guess function from a simulated periodic steady state under ``schedule``."""
    tau = state.t / state.period_s
    fns = {k: periodic_interp(tau, state.outputs[k]) for k in
           ("z", "z_dot", "zt", "w", "p", "V_out", "V_in", "a_out", "a_in")}
    eff = {k: periodic_interp(tau, state.outputs[k + "_eff"]) for k in ("u_out", "u_in")
           if k + "_eff" in state.outputs}

    def fn(t):
        out = {k: f(t) for k, f in fns.items()}
        out["u_out"], out["u_in"] = schedule.sample(TWO_PI * np.asarray(t))
        for k, f in eff.items():  # where a closing valve still flows, it is open
            out[k] = np.maximum(out[k], np.round(f(t)))
        out["gate"] = out["u_out"]
        return out
    return fn


def schedule_from_timing(timing: bb.Timing, n_valves: int) -> PhaseSchedule:
    """The phase schedule of a bang-bang timing (one valve: the inlet is its complement)."""
    raw = sorted({0.0, *[t % 1.0 for ev in timing.events for t, _ in ev]})
    cuts: list[float] = []
    for c in raw:  # switches closer than rounding are one switch
        if c < 1.0 - 1e-12 and (not cuts or c - cuts[-1] > 1e-12):
            cuts.append(c)
    states = [timing.state_at(c) for c in cuts]
    outlet = [float(s[0]) for s in states]
    inlet = [float(s[1]) if n_valves > 1 else 1.0 - float(s[0] > 0.5) for s in states]
    return PhaseSchedule.from_arrays([TWO_PI * c for c in cuts], outlet, inlet)


def scalar_values(nlp: PeriodicNlp, x: np.ndarray) -> np.ndarray:
    """(speed m/s, c_t kN/m, radius m) of a solution vector."""
    return x[[nlp.index(g)[0, 0] for g in ("speed", "ct", "radius")]]


def at_window(durs: np.ndarray, bnds, nlp: PeriodicNlp) -> bool:
    """True if a stage duration sits on a window edge that is not 0 or 1."""
    idx = nlp.index("dur")[0]
    lo, hi = bnds[0][idx], bnds[1][idx]
    tol = 1e-7
    return bool(np.any(((durs - lo < tol) & (lo > tol)) | ((hi - durs < tol) & (hi < 1 - tol))))


def interval_map(nlp: PeriodicNlp, pnlp: PeriodicNlp, durations: np.ndarray) -> np.ndarray:
    """For each interval of the polish mesh (stage durations ``durations``), the interval of
    the uniform relaxed mesh that contains its midpoint."""
    starts, _ = grid_tau(pnlp, durations)
    ends = np.append(starts[1:], 1.0)
    n = sum(k for k, _ in nlp.stages)
    return np.clip(np.floor(0.5 * (starts + ends) * n).astype(int), 0, n - 1)


def mapped_duals(nlp: PeriodicNlp, sol: Solution, pnlp: PeriodicNlp, durations: np.ndarray
                 ) -> Solution:
    """The relaxed optimum's multipliers carried onto the polish NLP interval by interval
    (the two share every constraint but the openings, which the polish fixes); the stage
    durations and their sum get zero multipliers."""
    jmap = interval_map(nlp, pnlp, durations)
    d = nlp.degree
    pmap = (jmap[:, None] * d + np.arange(d)[None, :]).ravel()  # collocation points
    lam_x = np.zeros(pnlp.n_x)
    for grp, rows in (("X", jmap), ("Xc", pmap), ("Z", pmap), ("S", jmap)):
        dst, src = pnlp.index(grp), nlp.index(grp)
        if dst.size:
            lam_x[dst] = sol.lam_x[src[rows]]
    for grp in ("speed", "ct", "radius"):
        lam_x[pnlp.index(grp)] = sol.lam_x[nlp.index(grp)]
    lam_g = np.zeros(pnlp.n_g)
    for grp, rows in (("col", pmap), ("sum", jmap)):
        lam_g[pnlp.g_index(grp)] = sol.lam_g[nlp.g_index(grp)[rows]]
    cont_src = np.maximum(jmap[1:] - 1, 0)  # continuity into interval j is block j - 1
    lam_g[pnlp.g_index("cont")] = sol.lam_g[nlp.g_index("cont")[cont_src]]
    lam_g[pnlp.g_index("per")] = sol.lam_g[nlp.g_index("per")]
    lam_g[pnlp.thrust_constraint_row] = sol.lam_g[nlp.thrust_constraint_row]
    return replace(sol, lam_x=lam_x, lam_g=lam_g, extra={})


def polish_solve(pnlp: PeriodicNlp, p: np.ndarray, bounds, config: OcpConfig,
                 thrust_lb: float, duals: Solution | None,
                 discarded: list[Solution]) -> Solution:
    """One switching-time solve from the primal guess in ``bounds``. With ``duals`` (the
    relaxed optimum's multipliers mapped onto this mesh, :func:`mapped_duals`, or the previous
    window's polish) IPOPT starts warm from that guess and those multipliers, within
    :data:`WARM_POLISH_MAX_ITER` iterations; if that does not converge (appended to
    ``discarded``) or there are no duals, it solves cold."""
    if duals is not None and duals.lam_x.shape == bounds[2].shape:
        cap = min(WARM_POLISH_MAX_ITER, config.max_iter)
        seed = replace(duals, x=bounds[2], extra={})
        trial = run(pnlp, p, bounds, config.with_(max_iter=cap), thrust_lb, seed, fill=False)
        if trial.success:
            return trial
        discarded.append(trial)
    return run(pnlp, p, bounds, config, thrust_lb, None, fill=False)


def resolve_bounds(model: PointModel, nlp: PeriodicNlp, x: np.ndarray, p: np.ndarray,
                   decisions: ScalarDecisions
                   ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dict]:
    """((lbx, ubx, x0), the evaluation of ``x``) of solving the switching-time NLP ``nlp``
    again from its solution ``x`` with the parameters ``p``: U, c_t and the radius start at
    ``x``'s, bounded by ``decisions``' bounds (equal bounds fix one), every stage duration
    free over the whole period, the primal guess ``x``'s orbit. A neighbour's polish
    re-solved for another sea (:mod:`ocp.starts`) and a sea bin of the site's multi-scenario
    NLP (:mod:`studies.site_nlp`) start so."""
    ev = nlp.evaluate(x, p)
    xs = scalar_values(nlp, x)
    dec = replace(decisions, speed=float(xs[0]), c_t=float(xs[1] * CT_UNIT),
                  radius=float(xs[2]))
    dec.__post_init__()
    gfn = guess_from_eval(ev, model.state_names, True, model.alg_names)
    return bounds_and_guess(nlp, dec, gfn, ev["durations"], duration_window=1.0), ev


def _decisions_at(nlp: PeriodicNlp, x: np.ndarray, like: ScalarDecisions) -> ScalarDecisions:
    xs = scalar_values(nlp, x)
    return ScalarDecisions(float(xs[0]), float(xs[1] * CT_UNIT), float(xs[2]),
                           like.speed_bounds, like.c_t_bounds, like.radius_bounds)


def _continuation_solve(pnlp: PeriodicNlp, p: np.ndarray, pdec: ScalarDecisions, gfn: GuessFn,
                        durs: np.ndarray, config: OcpConfig, thrust_lb: float,
                        seed: Solution | None) -> tuple[Solution, dict]:
    """One continuation step: durations free over the whole period, warm from ``seed`` (same
    NLP) or cold from the guess, at most :data:`CT_STEP_MAX_ITER` iterations."""
    pb = bounds_and_guess(pnlp, pdec, gfn, durs, duration_window=1.0)
    cfg = config.with_(max_iter=min(CT_STEP_MAX_ITER, config.max_iter))
    if seed is not None:
        sol = run(pnlp, p, pb, cfg, thrust_lb, replace(seed, x=pb[2], extra={}), fill=False)
    else:
        sol = run(pnlp, p, pb, cfg, thrust_lb, None, fill=False)
    return sol, pnlp.evaluate(sol.x, p)


def follow_stiffness(model: PointModel, start: Polished, p: np.ndarray,
                     decisions: ScalarDecisions, config: OcpConfig, thrust_lb: float,
                     target: float) -> Polished:
    """The polish at a fixed c_t = ``target`` (N/m), reached from the converged free-c_t
    polish ``start`` by continuation: :data:`CT_STEPS` equal steps in c_t, each warm from the
    previous step. A stage that vanishes on the way (shorter than :data:`VANISHED_STAGE`) is
    removed and the sequence re-solved without it (a switch may so cross tau = 0,
    :func:`bangbang.without_vanished_stages`); a step that fails is halved, up to
    :data:`CT_HALVINGS` times. Failed steps are kept in ``discarded`` (counted in the
    iteration totals); the result fails if the last step does."""
    nlp, sol, ev = start.nlp, start.sol, start.ev
    sols, discarded = list(start.sols), list(start.discarded)
    c_last = c_free = _decisions_at(nlp, sol.x, decisions).c_t
    path = list(np.linspace(c_last, target, CT_STEPS + 1)[1:])
    halvings = 0
    while path:
        c = float(path[0])
        pdec = replace(_decisions_at(nlp, sol.x, decisions), c_t=c, c_t_bounds=(c, c))
        gfn = guess_from_eval(ev, model.state_names, True, model.alg_names)
        trial, tev = _continuation_solve(nlp, p, pdec, gfn, ev["durations"], config, thrust_lb,
                                         sol)
        seq = bb.without_vanished_stages(nlp.stages, tev["durations"], VANISHED_STAGE)
        if seq is not None:  # re-solve without the vanished stage, from the best orbit known
            stages, durs = bb.stages_from_sequence(seq, config.intervals)
            rnlp = get_polish_nlp(model, stages, config.degree, config.scheme, config.objective)
            src = tev if trial.success else ev
            rgfn = guess_from_eval(src, model.state_names, True, model.alg_names)
            rsol, rev = _continuation_solve(rnlp, p, pdec, rgfn, durs, config, thrust_lb, None)
            if rsol.success:
                (sols if trial.success else discarded).append(trial)
                trial, tev, nlp = rsol, rev, rnlp
            else:
                discarded.append(rsol)
        if trial.success:
            sols.append(trial)
            sol, ev, c_last = trial, tev, c
            path.pop(0)
            continue
        discarded.append(trial)
        if halvings >= CT_HALVINGS:
            sols.append(trial)  # the step that could not be made: the result fails
            return Polished(nlp, trial, tev, sols, discarded,
                            bb.timing_from_stages(nlp.stages, tev["durations"]), c_free)
        halvings += 1
        path.insert(0, 0.5 * (c_last + c))
    return Polished(nlp, sol, ev, sols, discarded,
                    bb.timing_from_stages(nlp.stages, ev["durations"]), c_free)


def polish(model: PointModel, nlp: PeriodicNlp, sol: Solution, ev: dict, p: np.ndarray,
           decisions: ScalarDecisions, config: OcpConfig, thrust_lb: float,
           sea=None) -> Polished:
    """Bang-bang timing of the relaxed optimum ``sol``, polished by the switching-time NLP:
    up to :data:`POLISH_ROUNDS` solves, each switch free within :data:`POLISH_WINDOW` relaxed
    intervals of the previous round's."""
    timing = bb.timing_from_relaxed(ev["start_u"].T)
    gfn = guess_from_eval(ev, model.state_names, True, model.alg_names)
    pdec = _decisions_at(nlp, sol.x, decisions)
    if model.inertial and sea is not None:  # the timing in effect (check valves, closures)
        from .columns_guess import effective_timing
        eff = effective_timing(model.boat.with_tank(stiffness=pdec.c_t,
                                                    nozzle_radius=pdec.radius),
                               sea, pdec.speed,
                               schedule_from_timing(timing, 2))
        if eff is not None:
            timing, est = eff
            gfn = guess_from_state(est, schedule_from_timing(timing, 2))
    stages, durs = bb.stages_from_timing(timing, config.intervals)
    if model.inertial:  # vanished stages removed (a switch may then cross tau = 0)
        seq = bb.without_vanished_stages(stages, durs, VANISHED_STAGE)
        if seq is not None:
            stages, durs = bb.stages_from_sequence(seq, config.intervals)
    pnlp = get_polish_nlp(model, stages, config.degree, config.scheme, config.objective)
    stages = pnlp.stages  # a cached mesh of the same stage sequence may be reused
    # the relaxed optimum's own multipliers, carried onto the polish mesh (fewer
    # iterations than a neighbour's polish multipliers, and available for every NLP)
    duals = mapped_duals(nlp, sol, pnlp, durs)
    window = POLISH_WINDOW / config.intervals
    sols: list[Solution] = []
    discarded: list[Solution] = []  # warm polish attempts given up (counted in the totals)
    for _ in range(POLISH_ROUNDS):
        pb = bounds_and_guess(pnlp, pdec, gfn, durs, duration_window=window)
        psol = polish_solve(pnlp, p, pb, config, thrust_lb, duals, discarded)
        sols.append(psol)
        pev = pnlp.evaluate(psol.x, p)
        new = pev["durations"]
        if not psol.success or not at_window(new, pb, pnlp):
            break
        # a switch hit the edge of its window: re-centre there and solve again
        durs, duals = new, psol
        gfn = guess_from_eval(pev, model.state_names, True, model.alg_names)
        pdec = _decisions_at(pnlp, psol.x, decisions)
    return Polished(pnlp, psol, pev, sols, discarded,
                    bb.timing_from_stages(stages, pev["durations"]))


def from_closures_at_rest(model: PointModel, rest_nlp: PeriodicNlp, rest_sol: Solution,
                          p: np.ndarray, decisions: ScalarDecisions, config: OcpConfig,
                          thrust_lb: float) -> Polished:
    """The instant-closure polish started from the polished optimum of the closure-at-rest
    law (``rest_nlp``, ``rest_sol``: same stages, so the same variable layout). That optimum
    shuts every valve at rest, so it is a feasible point of the instant problem, which can
    then only improve on it; the solve is warm from its multipliers (within the warm limit,
    else cold)."""
    pnlp = get_polish_nlp(model, rest_nlp.stages, config.degree, config.scheme,
                          config.objective)
    rev = rest_nlp.evaluate(rest_sol.x, p)
    gfn = guess_from_eval(rev, model.state_names, True, model.alg_names)
    pdec = _decisions_at(rest_nlp, rest_sol.x, decisions)
    pb = bounds_and_guess(pnlp, pdec, gfn, rev["durations"],
                          duration_window=POLISH_WINDOW / config.intervals)
    discarded: list[Solution] = []
    sol = polish_solve(pnlp, p, pb, config, thrust_lb, rest_sol, discarded)
    ev = pnlp.evaluate(sol.x, p)
    return Polished(pnlp, sol, ev, [sol], discarded,
                    bb.timing_from_stages(pnlp.stages, ev["durations"]))


def polish_from_seed(model: PointModel, seed, p: np.ndarray, decisions: ScalarDecisions,
                     config: OcpConfig, thrust_lb: float) -> Polished:
    """The switching-time polish started from the check-valve seed (:mod:`ocp.seed`): its
    effective stage sequence (each valve open while it passes flow; vanished stages removed)
    and its orbit as the primal guess, the switching instants free over the whole period,
    c_t (and U, the nozzle radius, where free) starting at the seed's. The solve is cold
    (no multipliers to carry); a switch that ends on a window edge cannot happen (the window
    is the period)."""
    stages, durs = bb.stages_from_timing(seed.timing, config.intervals)
    seq = bb.without_vanished_stages(stages, durs, VANISHED_STAGE)
    if seq is not None:
        stages, durs = bb.stages_from_sequence(seq, config.intervals)
    pnlp = get_polish_nlp(model, stages, config.degree, config.scheme, config.objective)
    gfn = guess_from_state(seed.state, schedule_from_timing(seed.timing, 2))
    pdec = replace(decisions, c_t=seed.c_t,
                   speed=seed.speed_m_s if seed.speed_m_s == seed.speed_m_s
                   else decisions.speed)
    pdec.__post_init__()  # start values inside their bounds
    pb = bounds_and_guess(pnlp, pdec, gfn, durs, duration_window=1.0)
    sol = run(pnlp, p, pb, config, thrust_lb, None)
    ev = pnlp.evaluate(sol.x, p)
    return Polished(pnlp, sol, ev, [sol], [],
                    bb.timing_from_stages(pnlp.stages, ev["durations"]))

"""The relaxed start of the consistent variant: the paper rule's baseline, the relaxed
collocated OCP, its bang-bang timing and the switching-time polish, and the result of a
polished (or relaxed) solve (:func:`consistent_result`, shared with :mod:`ocp.starts`)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from wave_actuator_ocp.models import Boat, Sea
from wave_actuator_ocp.models.dynamics import CONSISTENT_OUTPUTS
from wave_actuator_ocp.models.metrics import consistent_energy_audit, wave_power_figures
from wave_actuator_ocp.simulation.valves import TWO_PI, PhaseSchedule

from . import bangbang as bb
from .baseline import Baseline, paper_rule_baseline
from .config import OcpConfig, free_c_t_bounds
from .objectives import get_objective
from .points import point_model
from .polish import Polished, follow_stiffness, guess_from_state, polish, scalar_values, \
    schedule_from_timing
from .result import OcpWarmStart, OptimizationResult, solver_summary, timing_dicts
from .solve import analytic_guess, bounds_and_guess, nlp_parameters, run, scalar_decisions
from .transcription import CT_UNIT, PeriodicNlp, Solution, get_nlp


def optimize_relaxed(boat: Boat, sea: Sea, config: OcpConfig,
                     warm_start: OptimizationResult | None = None) -> OptimizationResult:
    """The relaxed start: baseline, relaxed OCP, bang-bang polish, result."""
    model = point_model(boat, "consistent")
    nlp = get_nlp(model, ((config.intervals, None),), config.degree, config.scheme,
                  config.objective, False)
    warm = _warm_relaxed(warm_start, nlp)
    base = paper_rule_baseline(boat, sea, config, warm=warm is not None)
    objective = get_objective(config.objective)
    speed0 = config.fixed_speed_m_s if objective.fixed_speed \
        else max(base.speed_m_s if base.speed_m_s == base.speed_m_s else 0.0, 0.3)
    decisions = scalar_decisions(boat, sea, config, speed0, objective.fixed_speed)
    p = nlp_parameters(boat, sea, config)
    thrust_lb = -np.inf if objective.fixed_speed else 0.0
    rule = PhaseSchedule.paper_rule()
    guess_state = base.state
    fixed_c_t = _continued_stiffness(model, config, decisions, warm)
    if model.inertial and warm is None:  # water columns: the trough rule, a tuned spring
        from .columns_guess import column_guess_state, trough_rule
        lo, hi = decisions.c_t_bounds
        ct0, st0 = column_guess_state(boat, sea, speed0, (lo, hi), lo if lo == hi else None)
        if st0 is not None:
            guess_state, rule, decisions.c_t = st0, trough_rule(), ct0
    guess = guess_from_state(guess_state, rule) if guess_state is not None else \
        analytic_guess(boat, sea, speed0, boat.tank.stiffness, boat.tank.nozzle_radius, rule)
    sol = run(nlp, p, bounds_and_guess(nlp, decisions, guess), config, thrust_lb, warm)
    failed_relaxed: list[Solution] = []
    relaxed_at_rest = False
    if not sol.success and boat.tank.closes_instantly:
        rnlp, rsol = _relaxed_with_closures_at_rest(boat, config, decisions, guess, p,
                                                    thrust_lb)
        failed_relaxed = [sol] if rsol.success else [rsol]
        if rsol.success:
            nlp, sol, relaxed_at_rest = rnlp, rsol, True
    ev = nlp.evaluate(sol.x, p)
    warm_out = OcpWarmStart(relaxed_nlp=nlp, relaxed=sol)
    if sol.success and config.bangbang:
        final = polish(model, nlp, sol, ev, p, decisions, config, thrust_lb, sea)
        final.sols.insert(0, sol)
        if fixed_c_t is not None and final.sol.success:
            final = follow_stiffness(model, final, p, decisions, config, thrust_lb, fixed_c_t)
        if fixed_c_t is not None and boat.tank.closes_instantly:
            final = _better_from_closures_at_rest(boat, sea, config, model, final, p,
                                                  decisions, thrust_lb, fixed_c_t)
        warm_out.polish_nlp, warm_out.polish = final.nlp, final.sol
    else:
        final = Polished(nlp, sol, ev, [sol], [],
                         bb.timing_from_relaxed(ev["start_u"].T) if sol.success else None)
    if fixed_c_t is not None:
        decisions.c_t_bounds = (fixed_c_t, fixed_c_t)
    final.discarded.extend(failed_relaxed)
    warm_out.all_sols = [*final.sols, *final.discarded]  # every solve, for the accounts
    res = consistent_result(boat, sea, config, decisions, base, nlp, ev["objective"], final,
                             warm_out)
    if relaxed_at_rest:
        res.solver["relaxed_with_closures_at_rest"] = True
    return res


def _relaxed_with_closures_at_rest(boat: Boat, config: OcpConfig, decisions, guess, p,
                                   thrust_lb: float):
    """(NLP, solution) of the relaxed problem under the at-rest closure law (its rows
    V <= 10 m/s u at interval starts), for when the instant law's relaxed problem does not
    converge (measured: paper Case 2, 0.5 m columns, 160 intervals: 1000 iterations). The
    relaxed optimum only suggests the switching structure; the polish that follows is the
    instant law's."""
    rmodel = point_model(boat.with_tank(valve_closure="at_rest"), "consistent")
    rnlp = get_nlp(rmodel, ((config.intervals, None),), config.degree, config.scheme,
                   config.objective, False)
    return rnlp, run(rnlp, p, bounds_and_guess(rnlp, decisions, guess), config, thrust_lb)


def _better_from_closures_at_rest(boat: Boat, sea: Sea, config: OcpConfig, model, final,
                                  p, decisions, thrust_lb: float, fixed_c_t: float):
    """With instant closures and a fixed c_t, the continuation can end on a local optimum
    slower than the closure-at-rest law's, a point the instant problem also admits (measured:
    paper Case 2, c_t = 0, 40 intervals, 0.4826 against 0.4945 m/s). So the at-rest problem is
    solved too and the instant polish restarted from its optimum; the faster converged one is
    kept, every solve counted."""
    from .polish import from_closures_at_rest
    rest = optimize_relaxed(boat.with_tank(valve_closure="at_rest"), sea, config)
    if not (rest.success and rest.warm.polish is not None):
        final.discarded.extend(rest.warm.all_sols)
        return final
    d = replace(decisions, c_t=fixed_c_t, c_t_bounds=(fixed_c_t, fixed_c_t))
    alt = from_closures_at_rest(model, rest.warm.polish_nlp, rest.warm.polish, p, d,
                                config, thrust_lb)
    spent = rest.warm.all_sols + alt.discarded
    if alt.sol.success and (not final.sol.success
                            or alt.ev["objective"] > final.ev["objective"]):
        alt.sols = [final.sols[0], *alt.sols]  # the relaxed solve stays first
        alt.discarded = [*final.sols[1:], *final.discarded, *spent]
        alt.continued_from_c_t = final.continued_from_c_t
        return alt
    final.discarded.extend([*spent, *alt.sols])
    return final


def _continued_stiffness(model, config: OcpConfig, decisions, warm) -> float | None:
    """With water columns and a fixed c_t, the fixed value (N/m), after freeing c_t in
    ``decisions`` over the default bounds: the relaxed problem and the first polish are then
    solved with c_t free, and the polish follows c_t to the fixed value
    (:func:`ocp.polish.follow_stiffness`). A polish straight at a soft spring does not
    converge (ocp/README.md). None otherwise."""
    lo, hi = decisions.c_t_bounds
    if not (model.inertial and config.bangbang and lo == hi and warm is None):
        return None
    decisions.c_t_bounds = free_c_t_bounds(lo)
    return lo


def _warm_relaxed(warm_start: OptimizationResult | None, nlp: PeriodicNlp) -> Solution | None:
    """The relaxed solution of ``warm_start`` if it was solved on this very NLP."""
    return warm_start.warm.relaxed_for(nlp) if warm_start is not None else None


def _trajectory(nlp: PeriodicNlp, ev: dict) -> dict[str, np.ndarray]:
    """Every state, opening and output at the collocation points, sorted by time."""
    order = np.argsort(ev["tau"], kind="stable")
    tau = ev["tau"][order]
    out = {"time_s": tau * ev["period"], "phase_deg": np.degrees(TWO_PI * tau)}
    for i, k in enumerate(nlp.model.state_names):
        out[k] = ev["x"][i][order]
    cn = ("u_out", "u_in") if nlp.model.variant == "consistent" else ("gate",)
    for i, k in enumerate(cn):
        out[k] = ev["u"][i][order]
    for i, k in enumerate(nlp.model.outputs):
        out[k] = ev["y"][i][order]
    return out


def _consistent_metrics(boat: Boat, sea: Sea, ev: dict, traj: dict) -> dict:
    means = dict(zip(CONSISTENT_OUTPUTS, ev["means"]))
    audit = consistent_energy_audit(means)
    m = {f"{k}_W": means[k] for k in ("plate_power", "hydraulic_power", "jet_power",
                                     "damper_loss", "outlet_loss", "inlet_loss",
                                     "closure_loss", "spring_power", "thrust_power")}
    m.update({"mean_thrust_N": means["thrust"], "resistance_N": ev["resistance"],
              "mean_Q_out_m3_s": means["Q_out"], "mean_Q_in_m3_s": means["Q_in"],
              "zt_min_m": float(traj["zt"].min()), "zt_max_m": float(traj["zt"].max()),
              "p_min_Pa": float(traj["p"].min()), "p_max_Pa": float(traj["p"].max()),
              "jet_speed_max_m_s": float(traj["V_j"].max()),
              "energy_balance_error_rel": audit["balance_error_rel"],
              "thrust_power_over_plate_power": means["thrust_power"] / means["plate_power"]
              if means["plate_power"] > 0 else float("nan")})
    m.update(wave_power_figures(boat, sea))
    return m


def _baseline_trajectory(base: Baseline) -> dict:
    if base.state is None:
        return {}
    st = base.state
    return {"time_s": st.t, **{k: st.outputs[k] for k in ("zt", "p", "thrust", "u_out", "u_in")},
            "period_s": st.period_s}


#: Relative margin by which the paper rule must beat the polished optimum to call it local.
BELOW_RULE_RTOL = 1e-6


def paper_rule_comparison(config: OcpConfig, c_t_bounds: tuple[float, float], base: Baseline,
                          boat: Boat, speed: float) -> dict[str, bool]:
    """Is the optimum (``speed``, m/s; speed objective) slower than the paper rule?

    ``below_paper_rule``: yes, and the paper rule is a point of the NLP's feasible set (its
    c_t, ``boat.tank.stiffness``, inside ``c_t_bounds`` and its orbit off the stroke stops),
    so the optimum found is only a local one. ``paper_rule_on_stops``: the paper rule's
    plate rests on a stroke stop, which the OCP's orbits exclude (then a faster paper rule
    says nothing about the optimum)."""
    out = {"below_paper_rule": False, "paper_rule_on_stops": False}
    if get_objective(config.objective).fixed_speed or base.state is None:
        return out
    blocked = base.state.outputs.get("blocked")
    out["paper_rule_on_stops"] = bool(blocked is not None and np.size(blocked)
                                      and float(np.max(blocked)) > 0.0)
    faster = base.speed_m_s > speed * (1.0 + BELOW_RULE_RTOL)
    lo, hi = c_t_bounds
    out["below_paper_rule"] = bool(faster and lo <= boat.tank.stiffness <= hi
                                   and not out["paper_rule_on_stops"])
    return out


def consistent_result(boat: Boat, sea: Sea, config: OcpConfig, decisions, base: Baseline,
                       relaxed_nlp: PeriodicNlp, relaxed_objective: float, final: Polished,
                       warm_out: OcpWarmStart) -> OptimizationResult:
    """The result from the final (polished or relaxed) solve."""
    solver = solver_summary(final.sols, final.discarded)
    if final.continued_from_c_t is not None:  # the relaxed problem had c_t free
        solver["c_t_continued_from_N_per_m"] = final.continued_from_c_t
    success = all(s.success for s in final.sols)
    res_nlp, res_ev = final.nlp, final.ev
    xs = scalar_values(res_nlp, final.sol.x)
    speed = float(xs[0])
    c_t = float(np.clip(xs[1] * CT_UNIT, *decisions.c_t_bounds))
    radius = float(np.clip(xs[2], *decisions.radius_bounds))
    opt_boat = boat.with_tank(stiffness=c_t, nozzle_radius=radius)
    traj = _trajectory(res_nlp, res_ev)
    schedule = schedule_from_timing(final.timing, 2) if final.timing is not None else None
    period = res_ev["period"]
    metrics = _consistent_metrics(opt_boat, sea, res_ev, traj)
    metrics["gain_over_paper_rule"] = res_ev["objective"] - base.objective  # objective units
    metrics.update(paper_rule_comparison(config, decisions.c_t_bounds, base, boat, speed))
    build = relaxed_nlp.build_time_s + (res_nlp.build_time_s if res_nlp is not relaxed_nlp
                                        else 0.0)
    return OptimizationResult(
        status=solver["status"], success=success, variant="consistent",
        objective=config.objective, cruise_speed_m_s=speed, c_t=c_t, nozzle_radius_m=radius,
        mean_thrust_N=res_ev["mean_thrust"], resistance_N=res_ev["resistance"],
        absorbed_power_W=res_ev["power"], iterations=solver["iterations"],
        solve_time_s=solver["solve_time_s"],
        max_constraint_violation=solver["max_constraint_violation"],
        relaxed_objective=relaxed_objective, bangbang_objective=res_ev["objective"],
        baseline_speed_m_s=base.speed_m_s, baseline_objective=base.objective,
        period_s=period, schedule=schedule,
        timing=timing_dicts(schedule, period) if schedule else [],
        metrics=metrics, sea=sea, boat=opt_boat, config=config, solver=solver,
        trajectory=traj, baseline_trajectory=_baseline_trajectory(base), build_time_s=build,
        warm=warm_out)

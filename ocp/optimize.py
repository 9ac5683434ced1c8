"""Periodic optimal valve timing, spring and nozzle for one sea state (spec section 5).

:func:`optimize` runs: the paper rule's baseline (forward simulation), the relaxed collocated
OCP, its bang-bang timing and the polish; :func:`write_outputs` writes the result files.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models import Boat, Sea, SeaState, regular_wave
from wave_actuator_ocp.models.dynamics import CONSISTENT_OUTPUTS
from wave_actuator_ocp.models.metrics import consistent_energy_audit, wave_power_figures
from wave_actuator_ocp.simulation.valves import TWO_PI, PhaseSchedule

from . import bangbang as bb
from .config import OcpConfig
from .points import PRESSURE_UNIT, point_model
from .solve import Design, GuessFn, analytic_guess, bounds_and_guess, max_head_speed, \
    nlp_parameters, run
from .transcription import CT_UNIT, PeriodicNlp, Solution, get_nlp, get_polish_nlp

OBJ_SCALE = {("consistent", "speed"): 1.0, ("consistent", "thrust"): 10.0,
             ("consistent", "power"): 100.0, ("paper", "speed"): 1.0,
             ("paper", "thrust"): 1e4}
OBJ_UNITS = {"speed": "m/s", "thrust": "N", "power": "W"}
DEFAULT_PAPER_SPEED = 2.0577777777777777  #: 4 kn, m/s


@dataclass
class OptimizationResult:
    """Outcome of one optimisation (SI units). ``success`` is False unless every IPOPT solve
    that produced the optimum converged; ``schedule`` is then the polished bang-bang timing."""

    status: str
    success: bool
    variant: str
    objective: str
    cruise_speed: float  #: m/s (the fixed speed for the thrust/power objectives)
    c_t: float  #: N/m
    nozzle_radius: float  #: m
    mean_thrust_N: float
    resistance_N: float
    absorbed_power_W: float
    iterations: int
    solve_time_s: float
    max_constraint_violation: float
    relaxed_objective: float
    bangbang_objective: float
    baseline_speed: float  #: cruise speed of the paper rule, same variant, m/s
    baseline_objective: float
    period_s: float
    schedule: PhaseSchedule | None
    timing: list[dict]
    metrics: dict
    sea: SeaState
    boat: Boat  #: the boat with the optimised c_t and nozzle
    config: OcpConfig
    solver: dict = field(default_factory=dict)
    trajectory: dict = field(default_factory=dict)  #: over one period, sorted by time
    baseline_trajectory: dict = field(default_factory=dict)
    build_time_s: float = 0.0
    initial_speed: float | None = None  #: start of verify's surge run (the case's), m/s
    warm: dict = field(default_factory=dict, repr=False)  #: solutions for a warm re-solve

    def to_json_dict(self) -> dict:
        """JSON-ready summary of plain Python types (no arrays)."""
        t = self.boat.tank
        return _plain({
            "model": self.variant, "objective": self.objective, "status": self.status,
            "success": self.success, "sea_state": self.sea.as_dict(),
            "cruise_speed_m_s": self.cruise_speed, "period_s": self.period_s,
            "c_t": self.c_t, "nozzle_radius_m": self.nozzle_radius,
            "mean_thrust_N": self.mean_thrust_N, "resistance_N": self.resistance_N,
            "absorbed_power_W": self.absorbed_power_W,
            "relaxed_objective": self.relaxed_objective,
            "bangbang_objective": self.bangbang_objective,
            "objective_units": OBJ_UNITS[self.objective],
            "baseline_speed_m_s": self.baseline_speed,
            "baseline_objective": self.baseline_objective,
            "timing": self.timing, "metrics": self.metrics, "solver": self.solver,
            "tank": {"b_t": t.damping, "c_t": t.stiffness, "nozzle_radius_m": t.nozzle_radius},
            "config": self.config.as_dict(), "build_time_s": self.build_time_s,
            "initial_speed_m_s": self.initial_speed,
        })


def _plain(o):
    """Nested dicts/lists with numpy scalars and arrays turned into Python numbers/lists."""
    if isinstance(o, dict):
        return {str(k): _plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_plain(v) for v in o]
    if isinstance(o, np.ndarray):
        return _plain(o.tolist())
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    return o


POLISH_WINDOW = 2.0  #: a switch may move this many relaxed intervals per polish round
POLISH_ROUNDS = 4


# -- helpers -------------------------------------------------------------------------------
def _at_window(durs: np.ndarray, bnds, nlp: PeriodicNlp) -> bool:
    """True if a stage duration sits on a window edge that is not 0 or 1."""
    idx = nlp.index("dur")[0]
    lo, hi = bnds[0][idx], bnds[1][idx]
    tol = 1e-7
    return bool(np.any(((durs - lo < tol) & (lo > tol)) | ((hi - durs < tol) & (hi < 1 - tol))))


def _periodic_interp(tau_pts: np.ndarray, values: np.ndarray) -> callable:
    order = np.argsort(tau_pts)
    tp, vp = tau_pts[order] % 1.0, values[order]
    return lambda tau: np.interp(np.mod(tau, 1.0), tp, vp, period=1.0)


def _guess_from_eval(ev: dict, names: tuple[str, ...], has_w: bool,
                     alg_names: tuple[str, ...] = ("w",)) -> GuessFn:
    fns = {k: _periodic_interp(ev["tau"], ev["x"][i]) for i, k in enumerate(names)}
    if has_w:
        for i, k in enumerate(alg_names):
            unit = PRESSURE_UNIT if k == "p" else 1.0  # the NLP holds p in kPa
            fns[k] = _periodic_interp(ev["tau"], ev["z"][i] * unit)

    def fn(tau):
        return {k: f(tau) for k, f in fns.items()}
    return fn


def _guess_from_state(state, schedule: PhaseSchedule) -> GuessFn:
    tau = state.t / state.period_s
    fns = {k: _periodic_interp(tau, state.outputs[k]) for k in
           ("z", "z_dot", "zt", "w", "p", "V_out", "V_in", "a_out", "a_in")}

    eff = {k: _periodic_interp(tau, state.outputs[k + "_eff"]) for k in ("u_out", "u_in")
           if k + "_eff" in state.outputs}

    def fn(t):
        out = {k: f(t) for k, f in fns.items()}
        out["u_out"], out["u_in"] = schedule.sample(TWO_PI * np.asarray(t))
        for k, f in eff.items():  # where a closing valve still flows, it is open
            out[k] = np.maximum(out[k], np.round(f(t)))
        out["gate"] = out["u_out"]
        return out
    return fn


def _schedule_from_timing(timing: bb.Timing, n_valves: int) -> PhaseSchedule:
    cuts = sorted({0.0, *[t for ev in timing.events for t, _ in ev]})
    cuts = [c for c in cuts if c < 1.0 - 1e-12]
    states = [timing.state_at(c) for c in cuts]
    outlet = [float(s[0]) for s in states]
    inlet = [float(s[1]) if n_valves > 1 else 1.0 - float(s[0] > 0.5) for s in states]
    return PhaseSchedule.from_arrays([TWO_PI * c for c in cuts], outlet, inlet)


def open_arcs(schedule: PhaseSchedule, valve: str) -> list[tuple[float, float]]:
    """Open arcs (open, close) in rad of one valve; close < open wraps through 0."""
    vals = schedule.outlet if valve == "outlet" else schedule.inlet
    ends = list(schedule.start[1:]) + [TWO_PI]
    segs: list[list[float]] = []
    for s0, e0, v in zip(schedule.start, ends, vals):
        if v > 0.5:
            if segs and abs(segs[-1][1] - s0) < 1e-12:
                segs[-1][1] = e0
            else:
                segs.append([s0, e0])
    if len(segs) > 1 and segs[0][0] == 0.0 and segs[-1][1] == TWO_PI:
        segs[0][0] = segs.pop()[0]
    return [(float(a), float(b)) for a, b in segs]


def timing_dicts(schedule: PhaseSchedule, period_s: float) -> list[dict]:
    """Open/close instants of each valve (deg of wave phase and s from theta = 0)."""
    out = []
    for valve in ("outlet", "inlet"):
        for o, c in open_arcs(schedule, valve):
            out.append({"valve": valve, "open_deg": math.degrees(o),
                        "close_deg": math.degrees(c), "open_s": o / TWO_PI * period_s,
                        "close_s": c / TWO_PI * period_s})
    return out


def _trajectory(nlp: PeriodicNlp, ev: dict) -> dict[str, np.ndarray]:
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


def _merge_solver(sols: list[Solution], discarded: list[Solution] = ()) -> dict:
    """Status of the last solve; iterations and IPOPT time of every solve, including warm
    polish attempts that were given up for a cold solve (``discarded`` stages)."""
    last = sols[-1]
    every = list(sols) + list(discarded)
    stages = [{"status": s.status, "iterations": s.iterations,
               "solve_time_s": s.solve_time_s} for s in sols]
    stages += [{"status": s.status, "iterations": s.iterations, "solve_time_s": s.solve_time_s,
                "discarded": True} for s in discarded]
    return {"status": last.status, "iterations": int(sum(s.iterations for s in every)),
            "solve_time_s": float(sum(s.solve_time_s for s in every)),
            "max_constraint_violation": float(max(s.max_constraint_violation for s in sols)),
            "stages": stages}


#: Iteration limit of a polish solve warm-started with another solve's multipliers; beyond
#: it the attempt is given up and the polish is solved cold (the attempt still counts).
WARM_POLISH_MAX_ITER = 40


def _polish_solve(pnlp: PeriodicNlp, p: np.ndarray, bounds, config: OcpConfig,
                  thrust_lb: float, duals: Solution | None,
                  discarded: list[Solution]) -> Solution:
    """One switching-time solve from the primal guess in ``bounds``. With ``duals`` (the
    relaxed optimum's multipliers mapped onto this mesh, :func:`_mapped_duals`, or the previous
    window's polish) IPOPT starts warm from that guess and those multipliers, within
    :data:`WARM_POLISH_MAX_ITER` iterations; if that does not converge (appended to
    ``discarded``) or there are no duals, it solves cold."""
    if duals is not None and duals.lam_x.shape == bounds[2].shape:
        from dataclasses import replace
        cap = min(WARM_POLISH_MAX_ITER, config.max_iter)
        seed = replace(duals, x=bounds[2], extra={})
        trial = run(pnlp, p, bounds, config.with_(max_iter=cap), thrust_lb, seed, fill=False)
        if trial.success:
            return trial
        discarded.append(trial)
    return run(pnlp, p, bounds, config, thrust_lb, None, fill=False)


def _interval_map(nlp: PeriodicNlp, pnlp: PeriodicNlp, durations: np.ndarray) -> np.ndarray:
    """For each interval of the polish mesh (stage durations ``durations``), the interval of
    the uniform relaxed mesh that contains its midpoint."""
    from .solve import grid_tau
    starts, _ = grid_tau(pnlp, durations)
    ends = np.append(starts[1:], 1.0)
    n = sum(k for k, _ in nlp.stages)
    return np.clip(np.floor(0.5 * (starts + ends) * n).astype(int), 0, n - 1)


def _mapped_duals(nlp: PeriodicNlp, sol: Solution, pnlp: PeriodicNlp, durations: np.ndarray
                  ) -> Solution:
    """The relaxed optimum's multipliers carried onto the polish NLP interval by interval
    (the two share every constraint but the openings, which the polish fixes); the stage
    durations and their sum get zero multipliers."""
    from dataclasses import replace
    jmap = _interval_map(nlp, pnlp, durations)
    d = nlp.degree
    pmap = (jmap[:, None] * d + np.arange(d)[None, :]).ravel()  # collocation points
    lam_x = np.zeros(pnlp.n_x)
    for grp, rows in (("X", jmap), ("Xc", pmap), ("Z", pmap), ("S", jmap)):
        dst, src = pnlp.index(grp), nlp.index(grp)
        if dst.size:
            lam_x[dst] = sol.lam_x[src[rows]]
    for grp in ("speed", "ct", "radius"):
        lam_x[pnlp.index(grp)] = sol.lam_x[nlp.index(grp)]
    lam_g = np.zeros(len(pnlp._lbg))
    for grp, rows in (("col", pmap), ("sum", jmap)):
        lam_g[pnlp.g_index(grp)] = sol.lam_g[nlp.g_index(grp)[rows]]
    cont_src = np.maximum(jmap[1:] - 1, 0)  # continuity into interval j is block j - 1
    lam_g[pnlp.g_index("cont")] = sol.lam_g[nlp.g_index("cont")[cont_src]]
    lam_g[pnlp.g_index("per")] = sol.lam_g[nlp.g_index("per")]
    lam_g[pnlp.thrust_constraint_row] = sol.lam_g[nlp.thrust_constraint_row]
    return replace(sol, lam_x=lam_x, lam_g=lam_g, extra={})


def _design(boat: Boat, sea: Sea, config: OcpConfig, speed: float, fixed_speed: bool
            ) -> Design:
    r = boat.tank.nozzle_radius
    rb = config.nozzle_bounds if config.optimize_nozzle and config.variant == "consistent" \
        else (r, r)
    if fixed_speed:
        sb = (speed, speed)
    else:
        sb = (config.speed_bounds[0], min(config.speed_bounds[1], max_head_speed(sea)))
    return Design(speed, boat.tank.stiffness, r, sb, config.c_t_bounds, rb)


# -- consistent variant --------------------------------------------------------------------
def _baseline_collocated(boat: Boat, sea: Sea, config: OcpConfig):
    """Paper rule through the collocation NLP (valves fixed): the fallback baseline when the
    forward simulation fails. Returns (cruise speed, objective value, None)."""
    half = config.intervals // 2
    stages = ((half, (1.0, 0.0)), (half, (0.0, 1.0)))
    model = point_model(boat, "consistent")
    nlp = get_nlp(model, stages, config.degree, config.scheme, config.objective, False)
    fixed = config.objective != "speed"
    u0 = (DEFAULT_PAPER_SPEED if config.speed is None else config.speed) if fixed else 0.1
    design = _design(boat, sea, config, u0, fixed)
    design.c_t_bounds = (boat.tank.stiffness,) * 2
    guess = analytic_guess(boat, sea, u0, boat.tank.stiffness, boat.tank.nozzle_radius,
                           PhaseSchedule.paper_rule())
    p = nlp_parameters(boat, sea, config, OBJ_SCALE[("consistent", config.objective)])
    sol = run(nlp, p, bounds_and_guess(nlp, design, guess), config,
              -np.inf if fixed else 0.0)
    ev = nlp.evaluate(sol.x, p)
    speed = float(sol.x[nlp.index("speed")[0, 0]]) if sol.success else float("nan")
    return speed, ev["objective"] if sol.success else float("nan"), None


#: Samples per period of the paper rule's periodic states when the optimisation is warm-started
#: (the state is then not the initial guess; it is only the paper-rule curve of solution.png).
WARM_BASELINE_SAMPLES = 32


def rule_cruise_speed(boat: Boat, sea: Sea, schedule: PhaseSchedule,
                      xtol: float = 1e-6, max_speed: float = 30.0, samples: int = 400):
    """(cruise speed, periodic state there) of ``schedule`` by forward simulation
    (:func:`simulation.consistent.cruise_speed`)."""
    from wave_actuator_ocp.simulation.consistent import cruise_speed
    cr = cruise_speed(boat, sea, schedule, xtol=xtol, max_speed=max_speed, samples=samples)
    return cr.speed, cr.state


def _baseline_consistent(boat: Boat, sea: Sea, config: OcpConfig, warm: bool = False):
    """Paper rule: cruise speed and the periodic state used as the initial guess (the
    forward simulation; the collocated paper rule if that fails). With ``warm`` the state is
    not the guess, and is sampled coarsely (:data:`WARM_BASELINE_SAMPLES`)."""
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    rule = PhaseSchedule.paper_rule()
    try:
        cr_speed, cr_state = rule_cruise_speed(
            boat, sea, rule, samples=WARM_BASELINE_SAMPLES if warm else 400)
    except RuntimeError:
        return _baseline_collocated(boat, sea, config)
    if config.objective == "speed":
        return cr_speed, cr_speed, cr_state
    u = DEFAULT_PAPER_SPEED if config.speed is None else config.speed
    try:
        st = periodic_steady_state(boat, sea, u, rule)
    except RuntimeError:
        return _baseline_collocated(boat, sea, config)
    val = st.means["thrust"] - st.means["resistance"] if config.objective == "thrust" \
        else st.means["plate_power"]
    return cr_speed, val, st


def _consistent_metrics(boat: Boat, sea: Sea, ev: dict, traj: dict) -> dict:
    means = dict(zip(CONSISTENT_OUTPUTS, ev["means"]))
    audit = consistent_energy_audit(means)
    m = {f"{k}_W": means[k] for k in ("plate_power", "hydraulic_power", "jet_power",
                                     "damper_loss", "outlet_loss", "inlet_loss",
                                     "spring_power", "thrust_power")}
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


def optimize(boat: Boat, sea: Sea, config: OcpConfig,
             warm_start: OptimizationResult | None = None) -> OptimizationResult:
    """Optimise the valve timing (and c_t, optionally the nozzle) for ``sea`` (a one-component
    sea: the periodic OCP is phase-locked to one wave)."""
    sea = regular_wave(sea)
    if config.variant == "paper":
        from .paper_ocp import optimize_paper
        return optimize_paper(boat, sea, config, warm_start)
    model = point_model(boat, "consistent")
    nlp = get_nlp(model, ((config.intervals, None),), config.degree, config.scheme,
                  config.objective, False)
    warm = None
    if warm_start is not None and warm_start.warm.get("relaxed_nlp") is nlp:
        warm = warm_start.warm["relaxed"]
    base_speed, base_obj, base_state = _baseline_consistent(boat, sea, config,
                                                            warm=warm is not None)
    fixed = config.objective != "speed"
    speed0 = (DEFAULT_PAPER_SPEED if config.speed is None else config.speed) if fixed \
        else max(base_speed if base_speed == base_speed else 0.0, 0.3)
    design = _design(boat, sea, config, speed0, fixed)
    p = nlp_parameters(boat, sea, config, OBJ_SCALE[("consistent", config.objective)])
    thrust_lb = 0.0 if config.objective == "speed" else -np.inf
    rule = PhaseSchedule.paper_rule()
    guess_state = base_state
    if model.inertial and warm is None:  # the trough rule with a tuned spring
        from .columns_guess import column_guess_state, trough_rule
        fixed_ct = design.c_t_bounds[0] == design.c_t_bounds[1]
        ct0, st0 = column_guess_state(boat, sea, speed0, design.c_t_bounds,
                                      design.c_t_bounds[0] if fixed_ct else None)
        if st0 is not None:
            guess_state, rule, design.c_t = st0, trough_rule(), ct0
    guess = _guess_from_state(guess_state, rule) if guess_state is not None else \
        analytic_guess(boat, sea, speed0, boat.tank.stiffness, boat.tank.nozzle_radius, rule)
    bnds = bounds_and_guess(nlp, design, guess)
    sol = run(nlp, p, bnds, config, thrust_lb, warm)
    sols = [sol]
    discarded: list[Solution] = []  # warm polish attempts given up (counted in the totals)
    ev = nlp.evaluate(sol.x, p)
    relaxed_obj = ev["objective"]
    res_nlp, res_sol, res_ev = nlp, sol, ev
    warm_out = {"relaxed_nlp": nlp, "relaxed": sol}
    if sol.success and config.bangbang:
        timing = bb.timing_from_relaxed(ev["start_u"].T)
        x_sp = sol.x[[nlp.index(g)[0, 0] for g in ("speed", "ct", "radius")]]
        gfn = _guess_from_eval(ev, model.state_names, True, model.alg_names)
        if model.inertial:  # the timing in effect once closures wait for the flow to stop
            from .columns_guess import effective_timing
            eff = effective_timing(boat.with_tank(stiffness=float(x_sp[1] * CT_UNIT),
                                                  nozzle_radius=float(x_sp[2])),
                                   sea, float(x_sp[0]),
                                   _schedule_from_timing(timing, 2))
            if eff is not None:
                timing, est = eff
                gfn = _guess_from_state(est, _schedule_from_timing(timing, 2))
        stages, durs = bb.stages_from_timing(timing, config.intervals)
        pnlp = get_polish_nlp(model, stages, config.degree, config.scheme, config.objective)
        stages = pnlp.stages  # a cached mesh of the same stage sequence may be reused
        pdesign = Design(float(x_sp[0]), float(x_sp[1] * CT_UNIT), float(x_sp[2]),
                         design.speed_bounds, design.c_t_bounds, design.radius_bounds)
        # the relaxed optimum's own multipliers, carried onto the polish mesh (fewer
        # iterations than a neighbour's polish multipliers, and available for every NLP)
        duals = _mapped_duals(nlp, sol, pnlp, durs)
        window = POLISH_WINDOW / config.intervals
        for _ in range(POLISH_ROUNDS):
            pb = bounds_and_guess(pnlp, pdesign, gfn, durs, duration_window=window)
            psol = _polish_solve(pnlp, p, pb, config, thrust_lb, duals, discarded)
            sols.append(psol)
            pev = pnlp.evaluate(psol.x, p)
            new = pev["durations"]
            if not psol.success or not _at_window(new, pb, pnlp):
                break
            # a switch hit the edge of its window: re-centre there and solve again
            durs, duals = new, psol
            gfn = _guess_from_eval(pev, model.state_names, True, model.alg_names)
            xs_ = psol.x[[pnlp.index(g)[0, 0] for g in ("speed", "ct", "radius")]]
            pdesign = Design(float(xs_[0]), float(xs_[1] * CT_UNIT), float(xs_[2]),
                             design.speed_bounds, design.c_t_bounds, design.radius_bounds)
        res_nlp, res_sol, res_ev = pnlp, psol, pev
        warm_out.update(polish_nlp=pnlp, polish=psol)
        final_timing = bb.timing_from_stages(stages, res_ev["durations"])
    elif sol.success:
        final_timing = bb.timing_from_relaxed(ev["start_u"].T)
    else:
        final_timing = None
    solver = _merge_solver(sols, discarded)
    success = all(s.success for s in sols)
    xs = res_sol.x[[res_nlp.index(g)[0, 0] for g in ("speed", "ct", "radius")]]
    speed = float(xs[0])
    c_t = float(np.clip(xs[1] * CT_UNIT, *design.c_t_bounds))
    radius = float(np.clip(xs[2], *design.radius_bounds))
    opt_boat = boat.with_tank(stiffness=c_t, nozzle_radius=radius)
    traj = _trajectory(res_nlp, res_ev)
    schedule = _schedule_from_timing(final_timing, 2) if final_timing is not None else None
    period = res_ev["period"]
    metrics = _consistent_metrics(opt_boat, sea, res_ev, traj)
    metrics["gain_over_paper_rule"] = res_ev["objective"] - base_obj  # objective units
    base_traj = {}
    if base_state is not None:
        base_traj = {"time_s": base_state.t, **{k: base_state.outputs[k]
                     for k in ("zt", "p", "thrust", "u_out", "u_in")},
                     "period_s": base_state.period_s}
    return OptimizationResult(
        status=solver["status"], success=success, variant="consistent",
        objective=config.objective, cruise_speed=speed, c_t=c_t, nozzle_radius=radius,
        mean_thrust_N=res_ev["mean_thrust"], resistance_N=res_ev["resistance"],
        absorbed_power_W=res_ev["power"], iterations=solver["iterations"],
        solve_time_s=solver["solve_time_s"],
        max_constraint_violation=solver["max_constraint_violation"],
        relaxed_objective=relaxed_obj, bangbang_objective=res_ev["objective"],
        baseline_speed=base_speed, baseline_objective=base_obj, period_s=period,
        schedule=schedule, timing=timing_dicts(schedule, period) if schedule else [],
        metrics=metrics, sea=sea, boat=opt_boat, config=config, solver=solver,
        trajectory=traj, baseline_trajectory=base_traj,
        build_time_s=nlp.build_time_s + (res_nlp.build_time_s if res_nlp is not nlp else 0.0),
        warm=warm_out)


def write_outputs(result: OptimizationResult, out_dir: str | Path, plot: bool = True
                  ) -> list[Path]:
    """schedule.csv, schedule.json, solution.csv and (with ``plot``) solution.png in
    ``out_dir``; a failed optimisation writes only ``failed.json`` (never an optimal
    schedule). Sweeps pass ``plot=False``: their report draws the heat maps instead."""
    from .report import write_result_files
    return write_result_files(result, Path(out_dir), plot=plot)

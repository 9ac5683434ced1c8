"""One design for a site as one multi-scenario NLP: the sea bins' polished periodic OCPs
stacked, the spring c_t (and optionally the nozzle radius) shared, the valve timing free per
bin, the occurrence-weighted mean speed maximised (docs/model.md, "One design for a site").

Each counted sea bin k of a site (probability p_k, :mod:`studies.site`) has its
switching-time NLP (:class:`ocp.transcription.PeriodicNlp`, the polish of its stage
sequence: free stage durations, U, c_t and the radius as scalar variables), its parameter
vector (the bin's sea state) and its converged solution x_k at a common start design. The
stacked NLP is

    min  sum_k w_k f_k(x_k)          w_k = p_k / P,  P = sum_k p_k  (the sea bins' share)
    s.t. each bin's own rows g_k(x_k) in [lbg_k, ubg_k] and bounds, unchanged
         (the mean-thrust row T_k >= R(U_k): the speed objective's),
         c_t,k - c_t,1 = 0 (k = 2..K), and radius_k - radius_1 = 0 when the nozzle is
         designed (linking rows; otherwise each radius stays fixed at the start's).

f_k is the bin's own cost, -U_k / s + its small regularisation (the open-time penalty
u_reg and the mid-stroke preference of z_t, :meth:`ocp.transcription.PeriodicNlp._cost`),
with s the speed objective's scale, the same for every bin; so sum_k w_k f_k is
-(sum_k p_k U_k) / (s P) plus the weighted regularisations: its minimum is the maximum of the
site mean speed sum_k p_k U_k (calms at U = 0; the weights sum to 1 only so that its size is
one bin's). With c_t fixed, the stacked NLP falls apart into the bins' own problems, so at
its optimum every bin's timing is that bin's optimum at the shared design: the outer search
over the design (:func:`studies.site.run_site_study`) and this NLP have the same
stationary points. What it finds is a local optimum of the stacked problem, on each bin's
stage sequence of the start (a stage may shrink to zero; none is added), at the OCP's
collocation mesh; the outer search's inner solves restart every bin at every design, so
the two may land on different local optima.

With the nozzle designed, the water columns' lengths of the default nozzle follow the
shared radius in the OCP itself (:func:`ocp.points.column_lengths_of`), as the inlet area
does (``inlet_tied``).

Solved warm (:func:`solve_site_nlp`): x the bins' solutions, every multiplier scaled by
w_k, the multiplier of a bin's fixed c_t (its bound's: how much that bin wants the spring
to move) carried onto its linking row; the first bin's c_t is free, so the residual it
leaves is the site objective's gradient in c_t, which moves the design. A warm solve that
does not converge is solved again cold from the same point; a result that did not converge
says so (``success`` False, IPOPT's status). Each bin's schedule at the shared design is then
checked by the simulator, as every sweep's solve is (:func:`verify_bins`).

The spring's neutral is not designed: with the default hull (the BEM body built for the
tank's water at the spring's neutral, ``default_tank``) another neutral changes the tank
water, which that hull refuses (:meth:`models.hull.BemHull.check_tank`).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi as ca
import numpy as np

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.ipopt_stop import nlpsol
from wave_actuator_ocp.ocp.objectives import get_objective
from wave_actuator_ocp.ocp.polish import resolve_bounds, scalar_values
from wave_actuator_ocp.ocp.solve import ScalarDecisions, nlp_parameters, scalar_decisions
from wave_actuator_ocp.ocp.solver_options import ipopt_options
from wave_actuator_ocp.ocp.transcription import CT_UNIT, PeriodicNlp, Solution, ipopt_settings

#: The bins of a stack must share their start design to this relative tolerance (c_t and the
#: radius): a start off the linking rows is not the per-bin solutions.
COMMON_START_RTOL = 1e-6
#: The first warm solve's iteration limit (a start next to the optimum: 11-42 iterations for
#: the spring of 2-34 bins); beyond it the stack is solved cold from the same point within the
#: configuration's limit (a design far from the start, e.g. the nozzle's, converges so).
WARM_MAX_ITER = 100
#: A bin's speed in the stack differing from its speed re-solved alone at the stack's design
#: (from the stack's point) by more than this (relative) means the stacked optimum is not that
#: bin's own optimum there (a check, reported: ``stack_is_own_optimum``).
ALONE_RTOL = 1e-5


@dataclass
class BinProblem:
    """One sea bin's polished periodic OCP, ready to stack.

    ``probability`` is the bin's p_k (-); ``nlp`` its switching-time NLP, ``p`` its parameters
    (the bin's sea state); ``lbx``, ``ubx`` its variable bounds with c_t and the radius at
    the design bounds; ``lbg``, ``ubg`` its rows' bounds (the mean-thrust row's included);
    ``sol`` its converged solution at the start design (x and multipliers);
    ``thrust_lb`` the mean-thrust row's lower bound (0 for the speed objective).
    """

    key: str
    probability: float
    boat: Boat
    sea: SeaState
    config: OcpConfig
    nlp: PeriodicNlp
    p: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    sol: Solution
    decisions: ScalarDecisions
    thrust_lb: float = 0.0

    def index(self, group: str) -> int:
        """Index of the scalar variable ``group`` (``speed``, ``ct``, ``radius``) in x."""
        return int(self.nlp.index(group)[0, 0])

    def design(self, x: np.ndarray | None = None) -> tuple[float, float, float]:
        """(U m/s, c_t N/m, radius m) of ``x`` (default: the start solution)."""
        xs = scalar_values(self.nlp, self.sol.x if x is None else x)
        return float(xs[0]), float(xs[1] * CT_UNIT), float(xs[2])

    def params(self, radius: float | None = None) -> np.ndarray:
        """The NLP parameters of the boat with the nozzle radius ``radius`` (m; None: the
        start's, :attr:`p`)."""
        if radius is None:
            return self.p
        return nlp_parameters(self.boat.with_tank(nozzle_radius=float(radius)), self.sea,
                              self.config)


def bin_problem(key: str, probability: float, boat: Boat, sea: SeaState, config: OcpConfig,
                nlp: PeriodicNlp, sol: Solution, c_t_bounds: tuple[float, float],
                radius_bounds: tuple[float, float] | None = None) -> BinProblem:
    """A sea bin's problem from its converged polish ``sol`` of ``nlp`` (the boat, the bin's
    regular wave ``sea`` and the OCP configuration it was solved with; the speed objective).

    ``c_t_bounds`` (N/m) bound the shared spring; ``radius_bounds`` (m) the shared nozzle
    radius (None: fixed at the solution's). The parameters are rebuilt from ``boat``,
    ``sea`` and ``config`` (:func:`ocp.solve.nlp_parameters`), the bounds as a re-solve of a
    polish from its solution (:func:`ocp.polish.resolve_bounds`: the stage durations free
    over the period); the rows' bounds are the NLP's own
    (:meth:`~ocp.transcription.PeriodicNlp.constraint_bounds`)."""
    objective = get_objective(config.objective)
    if objective.fixed_speed or config.variant != "consistent":
        raise InputError("objective", "the speed objective of the consistent variant (a site "
                         "mean of cruise speeds)", f"{config.variant}/{config.objective}")
    if not math.isfinite(probability) or probability <= 0.0:
        raise InputError(f"{key} probability", "a number > 0", probability)
    if np.size(sol.x) != nlp.n_x or np.size(sol.lam_x) != nlp.n_x \
            or np.size(sol.lam_g) != nlp.n_g:
        raise InputError(f"{key} solution", f"the sizes of its NLP ({nlp.n_x} variables, "
                         f"{nlp.n_g} rows)", f"{np.size(sol.x)} values")
    r = float(scalar_values(nlp, sol.x)[2])
    boat = boat.with_tank(nozzle_radius=r)  # the columns' lengths of the solution's nozzle
    p = nlp_parameters(boat, sea, config)
    dec = scalar_decisions(boat, sea, config, 0.3, False)
    dec = replace(dec, c_t_bounds=tuple(float(c) for c in c_t_bounds),
                  radius_bounds=(r, r) if radius_bounds is None else
                  tuple(float(v) for v in radius_bounds))
    (lbx, ubx, _), _ = resolve_bounds(nlp.model, nlp, sol.x, p, dec)
    thrust_lb = 0.0
    lbg, ubg = nlp.constraint_bounds(thrust_lb)
    return BinProblem(key, float(probability), boat, sea, config, nlp, p, lbx, ubx, lbg, ubg,
                      sol, dec, thrust_lb)


def solve_bin(problem: BinProblem, c_t: float | None, radius: float | None = None,
              warm: Solution | None = None, cold: bool = True,
              max_iter: int = WARM_MAX_ITER) -> Solution:
    """The bin alone at a fixed design (c_t N/m, ``radius`` m; None: the start's), warm from
    ``warm`` (default: the bin's start solution), again cold from it if the warm solve does
    not converge: the inner solve of an outer search over the design on this bin's NLP.
    ``c_t`` None leaves the spring free in the problem's bounds (the bin's own spring);
    ``cold`` False returns the warm solve's outcome (a continuation halves its step instead,
    :mod:`studies.site_continuation`); ``max_iter`` limits the warm solve."""
    start = problem.sol if warm is None else warm
    lbx, ubx = problem.lbx.copy(), problem.ubx.copy()
    ic, ir = problem.index("ct"), problem.index("radius")
    if c_t is not None:
        lbx[ic] = ubx[ic] = c_t / CT_UNIT
    lbx[ir] = ubx[ir] = problem.design()[2] if radius is None else radius
    p = problem.params(radius)
    x0 = np.clip(start.x, lbx, ubx)
    cfg = problem.config
    sol = problem.nlp.solve(p, lbx, ubx, x0, problem.thrust_lb, start.lam_x,
                            start.lam_g, min(max_iter, cfg.max_iter), cfg.tol,
                            cfg.print_level, cfg.solver_options)
    if not sol.success and cold:
        sol = problem.nlp.solve(p, lbx, ubx, x0, problem.thrust_lb,
                                max_iter=cfg.max_iter, tol=cfg.tol,
                                print_level=cfg.print_level,
                                solver_options=cfg.solver_options)
    return sol


@dataclass
class SiteNlpResult:
    """The multi-scenario NLP's outcome.

    ``c_t_N_m`` and ``nozzle_radius_m`` the shared design; ``speeds`` each bin's collocated
    cruise speed U_k (m/s); ``site_mean_m_s`` sum_k p_k U_k (calms at 0); the ``start_*``
    figures the same at the start design; ``solutions`` each bin's part of the solution (x,
    multipliers); ``alone`` each bin's speed re-solved alone at the shared design (m/s;
    :data:`ALONE_RTOL`), the check that the stack's timing is every bin's own optimum there;
    ``status`` IPOPT's, ``success`` whether it converged; ``attempts`` the solves made
    (``warm``, then ``cold`` where the warm one failed)."""

    keys: list[str]
    probabilities: dict[str, float]
    design_nozzle: bool
    c_t_N_m: float
    nozzle_radius_m: float
    speeds: dict[str, float]
    site_mean_m_s: float
    start_c_t_N_m: float
    start_nozzle_radius_m: float
    start_speeds: dict[str, float]
    start_site_mean_m_s: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    build_time_s: float
    max_constraint_violation: float
    solutions: dict[str, Solution] = field(default_factory=dict)
    attempts: list[dict] = field(default_factory=list)
    alone: dict[str, float] = field(default_factory=dict)
    #: per bin, the simulator's verdict at the shared design (:func:`verify_bins`)
    verified: dict[str, dict] = field(default_factory=dict)
    #: per bin, its valve timing at the shared design: each valve's open arcs (deg of wave
    #: phase and s from theta = 0, :func:`simulation.valves.timing_dicts`)
    timings: dict[str, list[dict]] = field(default_factory=dict)
    #: the design variables that ended on a bound of theirs ("lower" / "upper")
    at_bound: dict[str, str] = field(default_factory=dict)

    def record(self) -> dict:
        """JSON form (design.json's ``design_nlp``)."""
        def num(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None
        alone_ok = {k: bool(math.isfinite(u) and abs(self.speeds[k] - u)
                            <= ALONE_RTOL * abs(u) + 1e-9) for k, u in self.alone.items()}
        return {
            "status": self.status, "converged": self.success,
            "design_variables": ["c_t"] + (["nozzle_radius"] if self.design_nozzle else []),
            "c_t_N_m": num(self.c_t_N_m), "nozzle_radius_m": num(self.nozzle_radius_m),
            "on_bound": dict(self.at_bound),
            "site_mean_speed_m_s": num(self.site_mean_m_s),
            "range_km_per_day": num(self.site_mean_m_s * 86.4),
            "start": {"c_t_N_m": num(self.start_c_t_N_m),
                      "nozzle_radius_m": num(self.start_nozzle_radius_m),
                      "site_mean_speed_m_s": num(self.start_site_mean_m_s)},
            "bins": {k: {"probability": self.probabilities[k],
                         "U_m_s": num(self.speeds[k]),
                         "U_start_m_s": num(self.start_speeds[k]),
                         "U_alone_m_s": num(self.alone.get(k, math.nan)),
                         "stack_is_own_optimum": alone_ok.get(k),
                         "timing": self.timings.get(k, []),
                         **({"verification": self.verified[k]} if k in self.verified else {})}
                     for k in self.keys},
            "iterations": self.iterations, "ipopt_s": round(self.solve_time_s, 3),
            "build_s": round(self.build_time_s, 3),
            "max_constraint_violation": self.max_constraint_violation,
            "attempts": self.attempts,
            "note": "one NLP of every sea bin's polished OCP: c_t"
                    + (" and the nozzle radius" if self.design_nozzle else "")
                    + " shared by linking rows, the valve timing free per bin, sum p_k U_k "
                    "maximised; a local optimum on each bin's stage sequence of the start "
                    "(the outer search's site design); the spring's neutral is the boat's",
        }


def _site_mean(problems: list[BinProblem], speeds: dict[str, float]) -> float:
    return float(sum(pb.probability * speeds[pb.key] for pb in problems))


def _check_common(problems: list[BinProblem]) -> tuple[float, float]:
    """(c_t N/m, radius m) the bins' start solutions share; InputError otherwise."""
    _, c0, r0 = problems[0].design()
    for pb in problems[1:]:
        _, c, r = pb.design()
        if abs(c - c0) > COMMON_START_RTOL * max(abs(c0), 1.0) \
                or abs(r - r0) > COMMON_START_RTOL * max(abs(r0), 1e-3):
            raise InputError("start design", f"one c_t and radius for every bin "
                             f"({problems[0].key}: {c0:.6g} N/m, {r0:.6g} m)",
                             f"{pb.key}: {c:.6g} N/m, {r:.6g} m")
    return c0, r0


@dataclass
class _Stack:
    """The stacked NLP: the dict, bounds, warm start and where each bin's x and rows are."""

    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    lam_x0: np.ndarray
    lam_g0: np.ndarray
    x_at: list[slice]
    g_at: list[slice]
    build_time_s: float


def _stack(problems: list[BinProblem], design_nozzle: bool) -> _Stack:
    """Every bin's NLP, one after the other, and the linking rows (module text); the warm
    start is the bins' solutions with their multipliers scaled by w_k."""
    t0 = time.perf_counter()
    total = sum(pb.probability for pb in problems)
    fns: dict[int, ca.Function] = {}
    xs, f, gs, x_at, g_at = [], 0.0, [], [], []
    lbx, ubx, lbg, ubg, x0, lx, lg = [], [], [], [], [], [], []
    nx = ng = 0
    linked = ["ct"] + (["radius"] if design_nozzle else [])
    mu = []  # linking rows' starting multipliers
    for k, pb in enumerate(problems):
        w = pb.probability / total
        key = id(pb.nlp)
        if key not in fns:  # bins on one cached NLP share its Function
            prob = pb.nlp.problem
            fns[key] = ca.Function("bin", [prob["x"], prob["p"]], [prob["f"], prob["g"]])
        xk = ca.SX.sym(f"x{k}", pb.nlp.n_x)
        pk = ca.DM(pb.p)  # the columns' lengths follow a designed radius in the OCP itself
        fk, gk = fns[key](xk, pk)
        xs.append(xk)
        f = f + w * fk
        gs.append(gk)
        x_at.append(slice(nx, nx + pb.nlp.n_x))
        g_at.append(slice(ng, ng + pb.nlp.n_g))
        nx += pb.nlp.n_x
        ng += pb.nlp.n_g
        lo, hi = pb.lbx.copy(), pb.ubx.copy()
        if not design_nozzle:  # each radius stays the start's
            ir = pb.index("radius")
            lo[ir] = hi[ir] = pb.sol.x[ir]
        lam_x = w * pb.sol.lam_x
        for grp in linked:
            i = pb.index(grp)
            if k > 0:
                mu.append(lam_x[i])  # the fixed variable's bound multiplier, now its row's
            lam_x[i] = 0.0
        lbx.append(lo)
        ubx.append(hi)
        x0.append(pb.sol.x)
        lx.append(lam_x)
        lg.append(w * pb.sol.lam_g)
        lbg.append(pb.lbg)
        ubg.append(pb.ubg)
    links = []
    for k in range(1, len(problems)):
        for grp in linked:
            links.append(xs[k][problems[k].index(grp)] - xs[0][problems[0].index(grp)])
    # the start's multipliers in the order the rows are built (per bin, c_t then radius)
    mu_rows = np.array(mu, dtype=float)
    g = ca.vertcat(*gs, *links) if links else ca.vertcat(*gs)
    nl = len(links)
    return _Stack({"x": ca.vertcat(*xs), "f": f, "g": g},
                  np.concatenate(lbx), np.concatenate(ubx),
                  np.concatenate([*lbg, np.zeros(nl)]), np.concatenate([*ubg, np.zeros(nl)]),
                  np.concatenate(x0), np.concatenate(lx), np.concatenate([*lg, mu_rows]),
                  x_at, g_at, time.perf_counter() - t0)


def _solve_stack(st: _Stack, config: OcpConfig, warm: bool, x0: np.ndarray) -> dict:
    """One IPOPT solve of the stack (warm from its multipliers, or cold from ``x0``)."""
    max_iter = min(WARM_MAX_ITER, config.max_iter) if warm else config.max_iter
    opts = ipopt_options(config.solver_options,
                         **ipopt_settings(warm, max_iter, config.tol, config.print_level,
                                          True))
    t0 = time.perf_counter()
    solver = nlpsol("site", st.nlp, opts)
    build = time.perf_counter() - t0
    args = {"x0": x0, "lbx": st.lbx, "ubx": st.ubx, "lbg": st.lbg, "ubg": st.ubg}
    if warm:
        args.update(lam_x0=st.lam_x0, lam_g0=st.lam_g0)
    from wave_actuator_ocp import limits  # noqa: PLC0415
    limits.check()
    t0 = time.perf_counter()
    out = solver(**args)
    wall = time.perf_counter() - t0
    limits.check()
    stats = solver.stats()
    x = np.asarray(out["x"]).ravel()
    gv = np.asarray(out["g"]).ravel()
    viol = float(max(np.max(np.maximum(st.lbg - gv, 0.0), initial=0.0),
                     np.max(np.maximum(gv - st.ubg, 0.0), initial=0.0),
                     np.max(np.maximum(st.lbx - x, 0.0), initial=0.0),
                     np.max(np.maximum(x - st.ubx, 0.0), initial=0.0)))
    status = str(stats.get("return_status", "unknown"))
    return {"x": x, "lam_x": np.asarray(out["lam_x"]).ravel(),
            "lam_g": np.asarray(out["lam_g"]).ravel(), "f": float(out["f"]),
            "status": status, "success": bool(stats.get("success", False)) and status in
            ("Solve_Succeeded", "Solved_To_Acceptable_Level"),
            "iterations": int(stats.get("iter_count", -1)),
            "seconds": float(stats.get("t_wall_total", wall)), "build_s": build,
            "violation": viol, "start": "warm" if warm else "cold"}


def solve_site_nlp(problems: list[BinProblem], design_nozzle: bool = False,
                   check_alone: bool = True) -> SiteNlpResult:
    """The multi-scenario NLP of ``problems`` (module text), warm from their solutions.

    Parameters
    ----------
    problems : list of BinProblem
        The sea bins, each solved at one common start design (c_t, radius; else
        :class:`InputError`): e.g. the outer search's site design, or the best single
        bin's spring applied to every bin (:func:`solve_bin`).
    design_nozzle : bool
        The nozzle radius is shared and free within each problem's radius bounds (it needs
        them wider than a point: :func:`bin_problem`'s ``radius_bounds``); else each bin's
        radius stays the start's.
    check_alone : bool
        Re-solve each bin alone at the shared design (:func:`solve_bin`, warm from its part
        of the solution): ``SiteNlpResult.alone``.

    Returns
    -------
    SiteNlpResult
        The shared design, each bin's U_k, the site mean; ``success`` False (IPOPT's status
        kept) when neither the warm nor the cold solve converged.
    """
    if not problems:
        raise InputError("bins", "at least one sea bin", 0)
    keys = [pb.key for pb in problems]
    if len(set(keys)) != len(keys):
        raise InputError("bins", "distinct keys", keys)
    config = problems[0].config
    c0, r0 = _check_common(problems)
    if design_nozzle and not all(pb.decisions.radius_bounds[0] < pb.decisions.radius_bounds[1]
                                 for pb in problems):
        raise InputError("design_nozzle", "radius bounds wider than a point in every bin",
                         [pb.decisions.radius_bounds for pb in problems])
    st = _stack(problems, design_nozzle)
    runs = [_solve_stack(st, config, True, st.x0)]
    if not runs[-1]["success"]:
        runs.append(_solve_stack(st, config, False, st.x0))
    last = runs[-1]
    sols = {}
    for k, pb in enumerate(problems):
        x = last["x"][st.x_at[k]]
        sols[pb.key] = Solution(x=x, lam_x=last["lam_x"][st.x_at[k]],
                                lam_g=last["lam_g"][st.g_at[k]], f=math.nan,
                                status=last["status"], success=last["success"],
                                iterations=last["iterations"], solve_time_s=last["seconds"],
                                max_constraint_violation=last["violation"],
                                p=pb.params(pb.design(x)[2] if design_nozzle else None))
    designs = {pb.key: pb.design(sols[pb.key].x) for pb in problems}
    timings = {pb.key: bin_timing(pb, sols[pb.key]) for pb in problems}
    speeds = {k: d[0] for k, d in designs.items()}
    start_speeds = {pb.key: pb.design()[0] for pb in problems}
    c, r = designs[keys[0]][1], designs[keys[0]][2]
    # IPOPT may end its bounds' relaxation (1e-8 relative) outside them: the design is
    # clipped to its bounds, and a design variable on its bound is named
    dec = problems[0].decisions
    at_bound = {}
    for name, lo_hi, val in (("c_t", dec.c_t_bounds, c), ("nozzle_radius", dec.radius_bounds, r)):
        if name == "nozzle_radius" and not design_nozzle:
            continue
        lo, hi = (float(v) for v in lo_hi)
        clipped = min(max(val, lo), hi)
        tol = 1e-6 * max(abs(hi), 1e-12)
        if clipped - lo <= tol or hi - clipped <= tol:
            at_bound[name] = "lower" if clipped - lo <= tol else "upper"
        if name == "c_t":
            c = clipped
        else:
            r = clipped
    res = SiteNlpResult(
        keys, {pb.key: pb.probability for pb in problems}, design_nozzle, c, r, speeds,
        _site_mean(problems, speeds), c0, r0, start_speeds, _site_mean(problems, start_speeds),
        last["status"], last["success"], int(sum(x["iterations"] for x in runs)),
        float(sum(x["seconds"] for x in runs)),
        st.build_time_s + float(sum(x["build_s"] for x in runs)), last["violation"], sols,
        [{k: v for k, v in x.items() if k in ("start", "status", "success", "iterations",
                                              "seconds")} for x in runs], timings=timings,
        at_bound=at_bound)
    if check_alone and res.success:
        for pb in problems:
            alone = solve_bin(pb, c, r if design_nozzle else None, sols[pb.key])
            res.alone[pb.key] = pb.design(alone.x)[0] if alone.success else math.nan
    return res


def bin_timing(problem: BinProblem, sol: Solution) -> list[dict]:
    """The bang-bang valve timing of a bin's solution ``sol`` (its x at its parameters
    ``sol.p``): each valve's open arcs (deg of wave phase, s from theta = 0 of its
    encounter period)."""
    from wave_actuator_ocp.ocp import bangbang as bb  # noqa: PLC0415
    from wave_actuator_ocp.ocp.polish import schedule_from_timing  # noqa: PLC0415
    from wave_actuator_ocp.simulation.valves import timing_dicts  # noqa: PLC0415
    ev = problem.nlp.evaluate(sol.x, sol.p)
    timing = bb.timing_from_stages(problem.nlp.stages, ev["durations"])
    return timing_dicts(schedule_from_timing(timing, 2), ev["period"])


# ------------------------------------------------------------------------- verification
def bin_result(problem: BinProblem, sol: Solution):
    """The :class:`ocp.result.OptimizationResult` of a bin's part ``sol`` of the stacked
    solution: its boat with the shared design, its polished schedule, the paper rule's
    baseline at that design; as a sweep's solve writes it (:func:`ocp.optimize.write_outputs`),
    so that the simulator can check it (:func:`verify_bins`)."""
    from wave_actuator_ocp.ocp import bangbang as bb  # noqa: PLC0415
    from wave_actuator_ocp.ocp.baseline import paper_rule_baseline  # noqa: PLC0415
    from wave_actuator_ocp.ocp.polish import Polished  # noqa: PLC0415
    from wave_actuator_ocp.ocp.relaxed_start import consistent_result  # noqa: PLC0415
    from wave_actuator_ocp.ocp.result import OcpWarmStart  # noqa: PLC0415
    _, c, r = problem.design(sol.x)
    c = max(c, 0.0)
    config = problem.config.with_(c_t_bounds=(c, c), optimize_nozzle=False)
    dec = replace(problem.decisions, c_t=c, radius=r, c_t_bounds=(c, c), radius_bounds=(r, r))
    boat = problem.boat.with_tank(nozzle_radius=r)
    base = paper_rule_baseline(boat.with_tank(stiffness=c), problem.sea, config, warm=True)
    nlp = problem.nlp
    ev = nlp.evaluate(sol.x, sol.p)
    final = Polished(nlp, sol, ev, [sol], [], bb.timing_from_stages(nlp.stages,
                                                                     ev["durations"]))
    return consistent_result(boat, problem.sea, config, dec, base, nlp, math.nan, final,
                             OcpWarmStart(polish_nlp=nlp, polish=sol, all_sols=[sol]))


def verify_bins(problems: list[BinProblem], res: SiteNlpResult, out: str | Path,
                tolerance: float) -> dict[str, dict]:
    """Each bin's schedule at the shared design written to ``out/<key>/`` (schedule.csv,
    schedule.json, ...) and checked by the simulator (:func:`ocp.verify.verify`, the sweep's
    verdict :func:`studies.solver._verdict`: ``optimal`` when every check passed and the
    cruise speed is reached from rest); stored in ``res.verified`` and returned."""
    from wave_actuator_ocp.ocp.optimize import write_outputs  # noqa: PLC0415
    from wave_actuator_ocp.ocp.verify import verify  # noqa: PLC0415

    from .solver import _verdict  # noqa: PLC0415
    out = Path(out)
    for pb in problems:
        d = out / pb.key
        d.mkdir(parents=True, exist_ok=True)
        result = bin_result(pb, res.solutions[pb.key])
        write_outputs(result, d, plot=False)
        if not result.success:
            res.verified[pb.key] = {"status": result.status, "verified": False}
            continue
        rep = verify(d, tolerance, surge=False, plot=False)
        res.verified[pb.key] = {k: _plain(x) for k, x in _verdict(rep).items()}
    return res.verified


def _plain(x):
    """A verdict's value as JSON takes it (a non-finite float: None)."""
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


# ------------------------------------------------------------------ the site study's NLP
#: Folder of a site study (under its ``out``) holding each bin's schedule at the NLP's design
#: (``<key>/``, as a sweep's sea state) and the record (:data:`NLP_RECORD`).
NLP_FOLDER = "design_nlp"
NLP_RECORD = "design_nlp.json"


def _not_run(why: str, design_nozzle: bool) -> dict:
    return {"status": "not run", "converged": False,
            "design_variables": ["c_t"] + (["nozzle_radius"] if design_nozzle else []),
            "note": why}


def folder_problems(diagram, study, folder: Path, design_nozzle: bool
                    ) -> tuple[list[BinProblem], list[str]]:
    """(the sea bins' problems, the bins missing) from a site study's sweep of one design
    (its ``folder``, :func:`studies.site.design_folder`): each bin's polish stored there
    (``warm_start.npz``, :mod:`studies.warm`) on its polish NLP (rebuilt from its stage
    sequence, :func:`ocp.transcription.get_polish_nlp`), with the boats, sea states and OCP
    configuration of ``study`` (the site's bins with the spring free,
    :func:`studies.site.bin_study`): the spring free in its c_t bounds, the radius in the
    OCP's nozzle bounds when designed."""
    from wave_actuator_ocp.ocp.points import point_model  # noqa: PLC0415
    from wave_actuator_ocp.ocp.transcription import get_polish_nlp  # noqa: PLC0415

    from .site_bins import sea_bins  # noqa: PLC0415
    from .solver import boat_for  # noqa: PLC0415
    from .warm import NPZ_FILE, decode  # noqa: PLC0415
    config = study.config
    folder = Path(folder)
    problems, missing = [], []
    for pt, b in zip(study.sea_points, sea_bins(diagram)):
        f = folder / pt.key / NPZ_FILE
        warm = decode(NPZ_FILE, f.read_bytes(), str(f)) if f.is_file() else None
        if warm is None or getattr(warm, "polish", None) is None:
            missing.append(pt.key)
            continue
        boat = boat_for(pt, study)
        sea = SeaState(pt.height_m, pt.frequency_hz, pt.heading_deg)
        model = point_model(boat, config.variant)
        nlp = get_polish_nlp(model, warm.polish_stages, config.degree, config.scheme,
                             config.objective, fraction=0.0)
        try:
            problems.append(bin_problem(pt.key, b.probability, boat, sea, config, nlp,
                                        warm.polish, config.c_t_bounds,
                                        config.nozzle_bounds if design_nozzle else None))
        except InputError:
            missing.append(pt.key)
    return problems, missing


def site_design_nlp(diagram, study, out: str | Path, c_t: float | None,
                    folder: Path | None, design_nozzle: bool, progress: bool = True,
                    starts: tuple[list[BinProblem], list[str]] | None = None) -> dict:
    """The site study's multi-scenario NLP (``--design-nlp``; ``--design-nozzle`` adds the
    nozzle radius): started from the outer search's site design ``c_t`` (N/m; None: there
    is none) whose sweep is ``folder``, the bins those of ``study`` (the spring free), each
    bin's schedule at the NLP's design verified (the study's tolerance) and written under
    ``out/design_nlp/<key>/``; ``starts`` (the bins' problems at ``c_t``, the bins missing)
    replaces the polishes stored in ``folder`` (a continued design,
    :mod:`studies.site_continuation`). Returns design.json's ``design_nlp``: the record of
    :meth:`SiteNlpResult.record`, or ``status`` ``not run`` with the reason."""
    import json  # noqa: PLC0415

    from wave_actuator_ocp.result_dir import atomic_write  # noqa: PLC0415
    nozzle = bool(design_nozzle)
    if c_t is None or folder is None:
        return _not_run("no design was solved in every bin: no start", nozzle)
    out = Path(out)
    problems, missing = folder_problems(diagram, study, folder, nozzle) if starts is None \
        else starts
    if missing:
        what = "no stored polish" if starts is None else "no continued solution"
        return _not_run(f"{what} at the site design c_t = {c_t:.3g} N/m for "
                        f"{', '.join(missing)}", nozzle)
    if progress:
        print(f"site: multi-scenario NLP of {len(problems)} bins from c_t = {c_t:.3g} N/m "
              f"({'c_t and the nozzle radius' if nozzle else 'c_t'} shared)", flush=True)
    t0 = time.perf_counter()
    res = solve_site_nlp(problems, design_nozzle=nozzle)
    dest = out / NLP_FOLDER
    if dest.is_dir():  # the previous run's schedules: replaced, none kept beside new ones
        import shutil  # noqa: PLC0415
        if not (dest / NLP_RECORD).is_file():  # not ours: left alone
            return _not_run(f"{dest} exists without {NLP_RECORD}: not a folder this study "
                            "wrote, left as it is", nozzle)
        try:
            before = json.loads((dest / NLP_RECORD).read_text(encoding="utf-8"))
            was = " and ".join(before.get("design_variables") or ["an unfinished run"])
        except (OSError, ValueError):
            was = "an unreadable record"
        if progress:
            print(f"site: replacing {dest} (the design NLP of {was}) with this run's "
                  f"({'c_t and the nozzle radius' if nozzle else 'c_t'})", flush=True)
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    # marked as this study's at once: a run stopped while verifying is replaced next time
    atomic_write(dest / NLP_RECORD, json.dumps({"status": "unfinished", "design_variables":
                                                ["c_t"] + (["nozzle_radius"] if nozzle
                                                           else [])}) + "\n")
    if res.success:
        verify_bins(problems, res, dest, study.tolerance)
    rec = res.record()
    rec["start"]["from"] = "the outer search's site design"
    rec["verified_bins"] = sum(bool(v.get("verified")) and v.get("status") == "optimal"
                               for v in res.verified.values())
    rec["wall_time_s"] = round(time.perf_counter() - t0, 3)
    if not res.success:
        rec["note"] += "; did not converge: not verified, no design"
    atomic_write(dest / NLP_RECORD, json.dumps(rec, indent=1, allow_nan=False) + "\n")
    if progress:
        print(f"site: multi-scenario NLP {res.status}: c_t = {res.c_t_N_m:.4g} N/m, radius "
              f"{res.nozzle_radius_m:.4g} m, site mean {res.site_mean_m_s:.5f} m/s (start "
              f"{res.start_site_mean_m_s:.5f}), {rec['verified_bins']}/{len(problems)} bins "
              "verified", flush=True)
    return rec


__all__ = ["BinProblem", "SiteNlpResult", "bin_problem", "solve_bin", "solve_site_nlp",
           "bin_result", "bin_timing", "verify_bins", "folder_problems", "site_design_nlp",
           "ALONE_RTOL", "NLP_FOLDER"]

"""Direct collocation of the periodic OCP over one encounter period (docs/model.md §5).

Time is scaled to tau in [0, 1]: theta = 2 pi tau, t = T_e tau, T_e = 2 pi / omega_e(U), so
dx/dtau = T_e xdot and the period moves with the speed U when U is free. The period is split
into *stages*; stage s covers ``intervals`` collocation intervals of equal length and lasts
Delta_s in tau (decision variables summing to 1 for the switching-time polish, else fixed in
proportion to the interval counts: a uniform mesh, e.g. 1 for the single-stage relaxed
problem). Each interval carries the states at its start and at the ``degree`` collocation
points, the algebraic orifice velocity w at the collocation points and,
on stages with free controls, piecewise-constant openings. The state at the end of the last
interval equals the first (periodicity, which for z_t is the volume balance). With water
columns and instant closures, a stage boundary (or tau = 0) that shuts a valve carries the
closure jump instead of continuity for the columns (:class:`_ClosureJump`), and the kinetic
energy it destroys enters the period means as ``closure_loss``. The period-mean
thrust enters through a running sum S_k of its quadrature per interval, so no constraint row
is dense and the Jacobian is cheap to build; the last S is the mean thrust (x 1/100 N).

Decision variables (besides those): U (m/s), c_t (kN/m) and the nozzle radius (m); any of them
is fixed by equal bounds, so one NLP serves fixed and free designs alike. Sea state, fixed
tank data, smoothing and penalty weights are NLP parameters (:data:`ocp.points.PARAM_NAMES`):
the NLP is built once per structure, in SX, and re-solved for any sea state.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import casadi as ca
import numpy as np

from wave_actuator_ocp import limits
from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.models.tank import closure_jump, kinetic_energy

from .collocation import collocation
from .ipopt_stop import nlpsol
from .objectives import get_objective
from .points import (PARAM_NAMES, PointModel, column_lengths_of, omega_e_of, param_index,
                     tank_vector_of)
from .solver_options import ipopt_options, options_key

THRUST_SCALE = 1e-2  #: scaling of the mean-thrust constraint, 1/N
#: Column speed (m/s) per unit opening allowed at an interval start of the relaxed problem.
COLUMN_SPEED_MAX = 10.0
CT_UNIT = 1e7  #: c_t decision variable unit, N/m (the default bounds [0, 5e7] read [0, 5])

#: One stage: (number of intervals, fixed openings or None for free per-interval openings).
Stage = tuple[int, tuple[float, ...] | None]


@dataclass
class Solution:
    """Raw result of one NLP solve."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    f: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    max_constraint_violation: float
    p: np.ndarray
    extra: dict = field(default_factory=dict)


def ipopt_settings(warm: bool, max_iter: int, tol: float, print_level: int,
                   free_durations: bool) -> dict[str, Any]:
    """The package's IPOPT options of a solve of this transcription (the user's options go
    over them, :func:`ocp.solver_options.ipopt_options`). A ``warm`` solve starts at the
    given point and multipliers with mu = 1e-6 and bound pushes of 1e-9; with
    ``free_durations`` (a switching-time polish, or NLPs stacked from polishes) it never
    switches to the monotone mu mode."""
    site: dict[str, Any] = {"print_level": print_level, "max_iter": max_iter, "tol": tol,
                            "acceptable_iter": 0}
    if warm:
        push = 1e-9
        site.update({"warm_start_init_point": "yes", "mu_init": 1e-6,
                     "warm_start_bound_push": push, "warm_start_bound_frac": push,
                     "warm_start_slack_bound_push": push, "warm_start_slack_bound_frac": push,
                     "warm_start_mult_bound_push": push})
        if free_durations:
            # a polish starts next to its optimum (the relaxed one's multipliers): no switch
            # to the monotone mu mode, which was seen to stall there
            site["adaptive_mu_globalization"] = "never-monotone-mode"
    return site


class PeriodicNlp:
    """The collocated periodic OCP of one structure; build once, solve many times.

    Built in named steps: :meth:`_declare_scalars` (U, c_t, radius, stage durations),
    :meth:`_collocate` (states, openings, collocation and continuity rows, running thrust
    sums), :meth:`_close_period` (periodicity), :meth:`_period_figures` (period means and the
    objective of :mod:`ocp.objectives`), :meth:`_add_thrust_row`, :meth:`_cost` and
    :meth:`_assemble` (the NLP and the evaluation Function).
    """

    def __init__(self, model: PointModel, stages: tuple[Stage, ...], degree: int, scheme: str,
                 objective: str, free_durations: bool) -> None:
        t0 = time.perf_counter()
        self.model, self.stages, self.degree, self.scheme = model, stages, degree, scheme
        self.objective, self.free_durations = objective, free_durations
        self.col = collocation(degree, scheme)
        self.boat: Boat = model.boat
        self._groups: dict[str, list[np.ndarray]] = {}
        self._g_groups: dict[str, list[np.ndarray]] = {}
        self._syms: list[ca.SX] = []
        self._n = 0
        self._g: list = []
        self._lbg_rows: list[float] = []
        self._ubg_rows: list[float] = []
        p = ca.SX.sym("p", len(PARAM_NAMES))
        self._p = p
        self.n_p = p.shape[0]
        speed, ct, radius, dur = self._declare_scalars()
        self._radius = radius
        period = 2.0 * math.pi / omega_e_of(p, speed)
        pts = self._collocate(speed, ct, radius, dur, period, p)
        self._close_period(pts, dur)
        figures, obj_value = self._period_figures(pts, speed)
        self._add_thrust_row(pts.s_last, figures["resistance"])
        self._f = self._cost(obj_value, p, dur, pts)
        self._assemble(p, pts, obj_value, figures, period, dur)
        self.build_time_s = time.perf_counter() - t0

    # -- building steps -------------------------------------------------------------------
    def _declare_scalars(self):
        """U (m/s), c_t (N/m, scaled by :data:`CT_UNIT`), radius (m) and the stage durations
        (free for the switching-time polish, else fixed in proportion to the counts)."""
        speed = self._add("speed", 1)
        ct = self._add("ct", 1) * CT_UNIT
        radius = self._add("radius", 1)
        n_all = sum(n for n, _ in self.stages)
        dur = self._add("dur", len(self.stages)) if self.free_durations else \
            ca.DM([n / n_all for n, _ in self.stages])  # fixed: a uniform mesh
        return speed, ct, radius, dur

    def _rows(self, expr, n: int, lo: float = 0.0, hi: float = 0.0) -> None:
        """Append constraint rows ``lo <= expr <= hi`` (``n`` rows)."""
        self._g.append(expr)
        self._lbg_rows += [lo] * n
        self._ubg_rows += [hi] * n

    def _collocate(self, speed, ct, radius, dur, period, p) -> "_Points":
        """Every interval of every stage: its variables, collocation equations, continuity
        with the previous interval and the running sum of the thrust quadrature."""
        model, col, degree = self.model, self.col, self.degree
        nx, nz = model.n_x, model.n_z
        pts = _Points()
        x_prev_end = None
        s_prev = 0.0
        i_thrust = model.outputs.index(model.thrust_output)
        tau0 = 0.0
        instant = model.inertial and model.boat.tank.closes_instantly
        self._jump = _ClosureJump(model, radius, p) if instant else None
        pts.closure_energy = 0.0
        for s, (n_int, fixed_u) in enumerate(self.stages):
            h = dur[s] / n_int
            for i in range(n_int):
                xk = self._add("X", nx)
                if pts.x_first is None:
                    pts.x_first = xk
                else:
                    x_in = x_prev_end
                    if instant and i == 0:  # a valve shut by this stage stops its column
                        x_in, lost = self._jump(x_prev_end, self.stages[s - 1][1], fixed_u)
                        pts.closure_energy = pts.closure_energy + lost
                    x_in = self._boundary_jump(x_in, radius, p, pts)
                    self._grow("cont", len(self._lbg_rows), nx)
                    self._rows(x_in - xk, nx)
                uk = self._add("U", model.n_u) if fixed_u is None else ca.DM(fixed_u)
                if fixed_u is None and hasattr(model, "control_rows"):
                    # rows on one interval's controls (the outer convexification's
                    # sum of mode weights = 1, ocp/convexified.py)
                    expr, lo_c, hi_c = model.control_rows(uk)
                    self._grow("ctrl", len(self._lbg_rows), expr.shape[0])
                    self._rows(expr, expr.shape[0], lo_c, hi_c)
                if fixed_u is None and model.inertial and not instant:
                    # a valve closes only once its column has stopped: V <= V_max u at the
                    # start of every interval (u = 0 forces the flow to have stopped)
                    iv = [model.state_names.index(n) for n in ("V_out", "V_in")]
                    self._grow("rest", len(self._lbg_rows), 2)
                    self._rows(ca.vertcat(*[xk[i] for i in iv]) - COLUMN_SPEED_MAX * uk, 2,
                               -np.inf, 0.0)
                tau_k = tau0 + i * h
                pts.starts_tau.append(tau_k)
                pts.starts_u.append(uk)
                xc = [self._add("Xc", nx) for _ in range(degree)]
                zc = [self._add("Z", nz) for _ in range(degree)] if nz \
                    else [ca.DM.zeros(0)] * degree
                xs = [xk] + xc
                x_end = col.D[0] * xk
                for j in range(1, degree + 1):
                    tau_j = tau_k + col.tau[j] * h
                    xdot, res, y = model.evaluate(xs[j], zc[j - 1], 2.0 * math.pi * tau_j,
                                                  speed, uk, ct, radius, p)
                    xp = sum(col.C[r, j] * xs[r] for r in range(degree + 1))
                    self._grow("col", len(self._lbg_rows), nx + nz)
                    self._rows(xp - h * period * xdot, nx)
                    if nz:
                        self._rows(res, nz)
                    x_end = x_end + col.D[j] * xs[j]
                    pts.tau.append(tau_j)
                    pts.x.append(xs[j])
                    pts.z.append(zc[j - 1])
                    pts.u.append(uk)
                    pts.y.append(y)
                    pts.w.append(h * col.B[j])
                x_prev_end = x_end
                # running sum of the thrust integral: keeps the Jacobian banded (no dense row)
                sk = self._add("S", 1)
                thrust_k = sum(pts.w[-degree + j] * pts.y[-degree + j][i_thrust]
                               for j in range(degree))
                self._grow("sum", len(self._lbg_rows), 1)
                self._rows(sk - s_prev - thrust_k * THRUST_SCALE, 1)
                s_prev = sk
            tau0 = tau0 + dur[s]
        pts.x_last, pts.s_last = x_prev_end, s_prev
        return pts

    def _boundary_jump(self, x_in, radius, p, pts: "_Points"):
        """The state entering an interval after the model's own jump at the boundary, if it
        has one (``model.boundary_jump(nlp, x, radius, p) -> (x, energy lost J)``: the
        outer convexification's closure impulses, ocp/convexified.py), else ``x_in``."""
        if not hasattr(self.model, "boundary_jump"):
            return x_in
        x_out, lost = self.model.boundary_jump(self, x_in, radius, p)
        pts.closure_energy = pts.closure_energy + lost
        self._booked_jumps = True
        return x_out

    def _close_period(self, pts: "_Points", dur) -> None:
        """Periodicity (the end of the last interval is the first state) and, with free
        durations, their sum = 1."""
        nx = self.model.n_x
        x_in = pts.x_last
        if self._jump is not None:  # the closures at tau = 0
            x_in, lost = self._jump(pts.x_last, self.stages[-1][1], self.stages[0][1])
            pts.closure_energy = pts.closure_energy + lost
        x_in = self._boundary_jump(x_in, radius=self._radius, p=self._p, pts=pts)
        self._grow("per", len(self._lbg_rows), nx)
        self._rows(x_in - pts.x_first, nx)
        if self.free_durations:
            self._rows(ca.sum1(dur) - 1.0, 1)

    def _period_figures(self, pts: "_Points", speed):
        """Period means of every output, the named figures of :mod:`ocp.objectives` and the
        objective's value."""
        model = self.model
        pts.y_mat = ca.horzcat(*pts.y)
        pts.wq = ca.vertcat(*pts.w)
        pts.means = means = ca.mtimes(pts.y_mat, pts.wq)  # period means of every output
        names = model.outputs
        if self._jump is not None or getattr(self, "_booked_jumps", False):
            # the kinetic energy the closures destroy, per period
            k = names.index("closure_loss")
            means[k] = means[k] + pts.closure_energy * omega_e_of(self._p, speed) / (2 * math.pi)
        drag = resistance(self.boat, speed)
        if model.variant == "consistent":
            mean_thrust = means[names.index("thrust")]
            figures = {"speed": speed, "mean_thrust": mean_thrust, "resistance": drag,
                       "plate_power": means[names.index("plate_power")]}
        else:
            mean_thrust = means[names.index("F_r")]
            figures = {"mean_thrust": mean_thrust, "resistance": drag,
                       "plate_power": ca.SX(0.0),
                       "crest_drag_speed": 2.0 * means[names.index("V_drag")],
                       "crest_jet_force": 2.0 * mean_thrust}
        return figures, get_objective(self.objective).value(model.variant, figures)

    def _add_thrust_row(self, s_last, drag) -> None:
        """mean thrust >= R(U) (the speed objective of the consistent variant; else inactive:
        :meth:`solve` sets its lower bound)."""
        self._g_thrust = len(self._lbg_rows)
        self._rows(s_last - drag * THRUST_SCALE, 1, -np.inf, np.inf)

    def _cost(self, obj_value, p, dur, pts: "_Points"):
        """-objective / scale, the open-time penalty and the mid-stroke preference of z_t."""
        stages, model = self.stages, self.model
        f = -obj_value / p[param_index("obj_scale")]
        free = [(dur[st] / stages[st][0], u) for u, st in zip(pts.starts_u,
                                                               self._interval_stage())
                if stages[st][1] is None]
        if free:
            f = f + p[param_index("u_reg")] * sum(h_ * ca.sum1(u) for h_, u in free)
        if self.free_durations:  # the same open-time penalty on the polished stages
            f = f + p[param_index("u_reg")] * sum(dur[s] * float(sum(fu)) for s, (_, fu) in
                                                  enumerate(stages) if fu is not None)
        if model.variant == "consistent":
            # separable (sparse Hessian) mid-stroke preference of z_t
            dev = (ca.horzcat(*pts.x)[2, :].T - 0.5 * model.stroke) / model.stroke
            f = f + p[param_index("zt_reg")] * ca.dot(pts.wq, dev * dev)
        return f

    def _assemble(self, p, pts: "_Points", obj_value, figures: dict, period, dur) -> None:
        """The NLP dict for IPOPT and the Function :meth:`evaluate` reads."""
        v = ca.vertcat(*self._syms)
        self.n_x = self._n
        self._lbg = np.array(self._lbg_rows, dtype=float)
        self._ubg = np.array(self._ubg_rows, dtype=float)
        self._nlp = {"x": v, "p": p, "f": self._f, "g": ca.vertcat(*self._g)}
        self.points = ca.Function(
            "points", [v, p],
            [ca.horzcat(*pts.tau), ca.horzcat(*pts.x), ca.horzcat(*pts.z) if self.model.n_z
             else ca.DM.zeros(0, len(pts.tau)), ca.horzcat(*pts.u), pts.y_mat, pts.wq.T,
             pts.means, ca.horzcat(*pts.starts_tau), ca.horzcat(*pts.starts_u), obj_value,
             figures["resistance"], period, dur, figures["mean_thrust"],
             figures["plate_power"]])
        self._solvers: dict[tuple, ca.Function] = {}

    # -- layout -------------------------------------------------------------------------
    def _add(self, group: str, size: int) -> ca.SX:
        sym = ca.SX.sym(group, size)
        self._groups.setdefault(group, []).append(np.arange(self._n, self._n + size))
        self._syms.append(sym)
        self._n += size
        return sym

    def _grow(self, group: str, start: int, size: int) -> None:
        self._g_groups.setdefault(group, []).append(np.arange(start, start + size))

    def g_index(self, group: str) -> np.ndarray:
        """Constraint rows of a group, one row per block: 'cont' (continuity, intervals 2..n),
        'col' (collocation equations and algebraic residuals per collocation point), 'sum'
        (running thrust sum per interval), 'per' (periodicity)."""
        blocks = self._g_groups.get(group, [])
        return np.array(blocks, dtype=int) if blocks else np.zeros((0, 0), dtype=int)

    @property
    def n_g(self) -> int:
        """Number of constraint rows."""
        return len(self._lbg)

    def _interval_stage(self) -> list[int]:
        return [s for s, (n, _) in enumerate(self.stages) for _ in range(n)]

    def index(self, group: str) -> np.ndarray:
        """Indices of a variable group, one row per block ('X', 'Xc', 'Z', 'U', ...)."""
        blocks = self._groups.get(group, [])
        return np.array(blocks, dtype=int) if blocks else np.zeros((0, 0), dtype=int)

    @property
    def problem(self) -> dict:
        """The NLP as CasADi's ``nlpsol`` takes it: ``{"x", "p", "f", "g"}`` (SX; ``f`` the
        cost of :meth:`_cost`, ``g`` every row, bounded by :meth:`constraint_bounds`). A copy
        of the dict: what a multi-scenario NLP stacks (:mod:`studies.site_nlp`)."""
        return dict(self._nlp)

    def constraint_bounds(self, thrust_lb: float = -np.inf) -> tuple[np.ndarray, np.ndarray]:
        """(lbg, ubg) of every row, the mean-thrust row's lower bound ``thrust_lb`` (0 for
        the speed objective: mean T >= R(U); -inf leaves it inactive), as :meth:`solve`
        uses them (copies)."""
        lbg, ubg = self._lbg.copy(), self._ubg.copy()
        lbg[self._g_thrust] = thrust_lb
        return lbg, ubg

    @property
    def thrust_constraint_row(self) -> int:
        """Row of the scaled mean-thrust constraint (mean T - R(U)) / 100 N (the paper variant:
    mean F_r, inactive)."""
        return self._g_thrust

    # -- solving ------------------------------------------------------------------------
    def solver(self, warm: bool, max_iter: int, tol: float, print_level: int = 0,
               solver_options: Mapping[str, Any] | None = None) -> ca.Function:
        """IPOPT on this NLP (created once per option set; ``solver_options``: the user's,
        :func:`ocp.solver_options.ipopt_options`)."""
        key = (warm, max_iter, tol, print_level, options_key(solver_options))
        if key not in self._solvers:
            site = ipopt_settings(warm, max_iter, tol, print_level, self.free_durations)
            opts = ipopt_options(solver_options, **site)
            self._solvers[key] = nlpsol("ocp", self._nlp, opts)
        return self._solvers[key]

    def solve(self, p: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, x0: np.ndarray,
              thrust_lb: float = -np.inf, lam_x0: np.ndarray | None = None,
              lam_g0: np.ndarray | None = None, max_iter: int = 500, tol: float = 1e-8,
              print_level: int = 0, solver_options: Mapping[str, Any] | None = None
              ) -> Solution:
        """Solve from ``x0`` (warm, with multipliers, when they are given; IPOPT options
        ``solver_options`` over the defaults, :mod:`ocp.solver_options`).

        Raises :class:`wave_actuator_ocp.limits.TaskTimeout` (or the interrupt) when the
        task's time limit passed before or during the solve (IPOPT stops itself then,
        :mod:`ocp.ipopt_stop`)."""
        limits.check()
        warm = lam_x0 is not None and lam_g0 is not None
        lbg, ubg = self.constraint_bounds(thrust_lb)
        solver = self.solver(warm, max_iter, tol, print_level, solver_options)
        args = {"x0": x0, "p": p, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        if warm:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        t0 = time.perf_counter()
        out = solver(**args)
        limits.check()  # a limit or an interrupt that stopped IPOPT: raised here
        wall = time.perf_counter() - t0
        st = solver.stats()
        x = np.asarray(out["x"]).ravel()
        gval = np.asarray(out["g"]).ravel()
        viol = float(max(np.max(np.maximum(lbg - gval, 0.0), initial=0.0),
                         np.max(np.maximum(gval - ubg, 0.0), initial=0.0),
                         np.max(np.maximum(lbx - x, 0.0), initial=0.0),
                         np.max(np.maximum(x - ubx, 0.0), initial=0.0)))
        status = str(st.get("return_status", "unknown"))
        return Solution(x=x, lam_x=np.asarray(out["lam_x"]).ravel(),
                        lam_g=np.asarray(out["lam_g"]).ravel(), f=float(out["f"]),
                        status=status, success=bool(st.get("success", False))
                        and status in ("Solve_Succeeded", "Solved_To_Acceptable_Level"),
                        iterations=int(st.get("iter_count", -1)),
                        solve_time_s=float(st.get("t_wall_total", wall)),
                        max_constraint_violation=viol, p=np.asarray(p, dtype=float))

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> dict:
        """Trajectories at the collocation points and the period figures of a solution."""
        out = [np.asarray(o) for o in self.points(x, p)]
        keys = ("tau", "x", "z", "u", "y", "weights", "means", "start_tau", "start_u",
                "objective", "resistance", "period", "durations", "mean_thrust", "power")
        res = dict(zip(keys, out))
        for k in ("tau", "weights", "start_tau", "means", "durations"):
            res[k] = res[k].ravel()
        for k in ("objective", "resistance", "period", "mean_thrust", "power"):
            res[k] = float(res[k].ravel()[0])
        return res


@dataclass
class _Points:
    """What the collocation loop collects per collocation point and interval start."""

    tau: list = field(default_factory=list)
    x: list = field(default_factory=list)
    z: list = field(default_factory=list)
    u: list = field(default_factory=list)
    y: list = field(default_factory=list)
    w: list = field(default_factory=list)
    starts_tau: list = field(default_factory=list)
    starts_u: list = field(default_factory=list)
    x_first: object = None
    x_last: object = None
    s_last: object = 0.0
    y_mat: object = None
    wq: object = None
    means: object = None
    closure_energy: object = 0.0  #: J per period destroyed by instant closures


_CACHE: dict["NlpKey", PeriodicNlp] = {}

#: A cached switching-time NLP is reused for a new timing with the same sequence of stage
#: openings when no stage's interval count differs by more than this fraction (at least one
#: interval) from the count the new timing would get: building it and creating IPOPT cost ~1 s,
#: the mesh difference is far below the collocation error of the polish.
MESH_REUSE_FRACTION = 0.2


class _ClosureJump:
    """The instantaneous commanded closure at a stage boundary of the water-column OCP
    (:func:`models.tank.closure_jump`): the state entering a stage whose openings shut a
    valve the previous stage had open, and the kinetic energy (J) the closure destroys."""

    def __init__(self, model: PointModel, radius, p) -> None:
        tk, rho = model.boat.tank, model.boat.water.density
        self.names = model.state_names
        tv = tank_vector_of(0.0, radius, p)
        self.a2, self.a_in = tv[2], tv[3]
        self.m_p = p[param_index("m_p")]
        self.l_out, self.l_in = column_lengths_of(radius, p)
        self.a1, self.rho = tk.plate_area, rho

    def energy(self, v_out, v_in):
        """Kinetic energy (J) of the two columns and the plate."""
        return kinetic_energy(self.rho, self.m_p, self.l_out, self.l_in, self.a2, self.a_in,
                              v_out, v_in, (self.a2 * v_out - self.a_in * v_in) / self.a1)

    def __call__(self, x_end, before, after):
        io, ii = self.names.index("V_out"), self.names.index("V_in")
        if after is None:
            return x_end, 0.0
        close = [after[j] == 0.0 and (before is None or before[j] != 0.0) for j in (0, 1)]
        if not any(close):
            return x_end, 0.0
        vo, vi = x_end[io], x_end[ii]
        vo2, vi2 = closure_jump(self.m_p, self.a1, self.rho, self.l_out, self.l_in, self.a2,
                                self.a_in, vo, vi, close[0], close[1])
        x_in = ca.vertcat(*[vo2 if r == io else vi2 if r == ii else x_end[r]
                            for r in range(x_end.shape[0])])
        return x_in, self.energy(vo, vi) - self.energy(vo2, vi2)


@dataclass(frozen=True)
class NlpKey:
    """What identifies a built NLP in the cache: the boat's fixed parts (those baked into the
    model Functions), the variant, the stage structure and the transcription."""

    water: object  #: models.parameters.Water
    hull: object  #: the hull model (models/hull.py protocol)
    resistance: object  #: models.parameters.Resistance
    plate_area: float  #: m^2
    stroke: float  #: m
    variant: str  #: e.g. ``consistent``, ``consistent/columns/instant``
    stages: tuple[Stage, ...]  #: (intervals, openings) per stage
    degree: int
    scheme: str
    objective: str
    free_durations: bool

    def same_but_stages(self, other: "NlpKey") -> bool:
        """True if ``other`` differs from this key at most in its stages."""
        return replace(self, stages=()) == replace(other, stages=())


def _key(model: PointModel, stages, degree, scheme, objective, free_durations) -> NlpKey:
    b = model.boat
    variant = model.variant + ("/columns/" + b.tank.valve_closure if model.inertial else "")
    return NlpKey(b.water, b.hull, b.resistance, b.tank.plate_area, b.tank.stroke, variant,
                  stages, degree, scheme, objective, free_durations)


def get_nlp(model: PointModel, stages: tuple[Stage, ...], degree: int, scheme: str,
            objective: str, free_durations: bool) -> PeriodicNlp:
    """The NLP of this structure, built on first use and cached."""
    key = _key(model, stages, degree, scheme, objective, free_durations)
    if key not in _CACHE:
        limits.check()  # a passed time limit: no build (seconds) to throw away
        _CACHE[key] = PeriodicNlp(model, stages, degree, scheme, objective, free_durations)
    return _CACHE[key]


def cached_nlp(model: PointModel, stages: tuple[Stage, ...], degree: int, scheme: str,
               objective: str, free_durations: bool) -> PeriodicNlp | None:
    """The NLP of this structure if it has been built in this process, else None."""
    return _CACHE.get(_key(model, stages, degree, scheme, objective, free_durations))


def get_polish_nlp(model: PointModel, stages: tuple[Stage, ...], degree: int, scheme: str,
                   objective: str, fraction: float = MESH_REUSE_FRACTION) -> PeriodicNlp:
    """The switching-time NLP (free stage durations) for ``stages``: the cached one with the
    same openings per stage whose interval counts are closest to ``stages``' (each within
    ``fraction`` of the wanted count, at least one interval; ``fraction`` 0: the same counts,
    the NLP of exactly ``stages``), else a new one."""
    exact = _key(model, stages, degree, scheme, objective, True)
    if exact in _CACHE:
        return _CACHE[exact]
    want = [n for n, _ in stages]
    pattern = tuple(u for _, u in stages)
    best, best_dev = None, math.inf
    for key, nlp in _CACHE.items():
        if not key.same_but_stages(exact) or len(key.stages) != len(stages) \
                or tuple(u for _, u in key.stages) != pattern:
            continue
        have = [n for n, _ in key.stages]
        if fraction > 0.0 and all(abs(h - w) <= max(1.0, fraction * w)
                                  for h, w in zip(have, want)):
            dev = sum(abs(h - w) for h, w in zip(have, want))
            if dev < best_dev:
                best, best_dev = nlp, dev
    return best if best is not None else get_nlp(model, stages, degree, scheme, objective,
                                                 True)

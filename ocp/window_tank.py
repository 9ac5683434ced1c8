"""One window of the non-causal optimum with the whole tank: the outer-convexified OCP along a
given path of the boat (docs/model.md §13b).

The boat's path x(t) and speed U(t) over the window [t_a, t_a + n h] are given (the path the
boat ran under the current schedule, with surge), and with them the forcing at the boat at
the collocation points (:func:`ocp.horizon_window.forcing_on_path`: the wave, the hull's heave
z, z', z'' and the plate force F_w, :data:`models.layout.FORCING`). The state is the tank's,
x = [z_t, V_out, V_in] (the hull's z, z' are the forcing's). The four valve modes m = (outlet
open/shut, inlet open/shut) of :data:`models.dynamics.COLUMN_MODES` are combined as in the
periodic outer convexification (:mod:`ocp.convexified`):

    x' = sum_m w_m f_m(x, z_m, forcing, U),   sum_m w_m = 1,   w_m in [0, 1],

with the weights w constant on each of the n control intervals (length h), f_m the forced
mode's law (:func:`models.dynamics.forced_column_modes`: an open valve's orifice law at
u = 1, a shut valve's closing law rho L V' = -rho L V / tau_c, the plate's force balance with
the mode's own pressure) and every output, the thrust among them, the same combination of
the modes' outputs. Each mode's algebraic variables z_m = (p_m, V_out'_m, V_in'_m) enter its
residuals linearly, so they are eliminated exactly (z_m = -J_m^-1 r_m(x, 0), J_m the
residuals' constant Jacobian in z_m): the NLP carries the states only. The columns cannot
reverse (V_out, V_in >= 0: the check valves; an open mode that would reverse a column is
infeasible there, so the weights shut it), 0 <= z_t <= H_t.

Instant closures (``Tank.valve_closure = "instant"``, the default; with closures at rest
there are no jumps) are convexified at every interval start as in
:class:`ocp.convexified.ConvexifiedJumpModel`: v+ = v + sum_c lambda_c D_c(v),
v = (V_out, V_in), D_c the instant closure of the outlet, the inlet or both
(:func:`models.tank.closure_jump`), lambda_c >= 0, sum_c lambda_c <= 1 (the window's first
interval too: a schedule may shut a flowing column at the window's start).

The start state (z_t, V_out, V_in) is fixed; z_t is capped at given boundaries (``caps``:
z_t at most the reference run's, i.e. the stored volume at least its); the objective is the
intervals' weighted mean thrust (``interval_weights``, default equal; with U(t) given,
R(U(t)) is fixed). Each interval couples to its neighbours only: the KKT matrix is banded and
the cost of a solve is linear in n. IPOPT runs a monotone barrier from mu = 1e-3
(:data:`IPOPT_OPTIONS`); ``warm`` starts a solve at another solve's primal-dual point
(:data:`WARM_OPTIONS`). The NLP is not convex: its optimum is a local one.

``fixed_modes`` (one mode index per interval, the rounded schedule's gates) restricts the
same NLP: the weights may use only the modes whose open valves the interval's gates open (an
open gate's column may rest part of the interval, as its check valve lets it), and the
closures are the gates' (a shut gate stops its column at the interval's start, as the
simulator's instant closure does). It is a subset of the relaxed problem, so its global
optimum is at most the relaxed one (:attr:`TankWindowSolution.objective_N`); IPOPT's
optima are local, and where the restricted one ends above the relaxed one, the relaxed
problem solved ``warm`` from it ends at or above it (tests/test_noncausal_tank.py).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from wave_actuator_ocp import limits
from wave_actuator_ocp.models.dynamics import (COLUMN_MODES, CONSISTENT_OUTPUTS,
                                               FORCED_MODE_STATE, forced_column_modes,
                                               hydraulic_vector, tank_vector)
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.layout import COLUMN_ALGEBRAIC, FORCING, Layout
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.tank import closure_jump

from .collocation import collocation
from .convexified import CLOSING_TIME_S, CLOSURES, mode_index
from .ipopt_stop import nlpsol
from .solver_options import ipopt_options

N_MODES = len(COLUMN_MODES)
N_CLOSURES = len(CLOSURES)
NX = FORCED_MODE_STATE.size  #: tank state per point: z_t (m), V_out, V_in (m/s)
NF = FORCING.size
THRUST_SCALE = 1e-2  #: objective scaling, 1/N
EPS = 1e-3  #: smoothing width of |V| in the orifice law, m/s
V_MAX = 50.0  #: bound on the column velocities, m/s
#: Row scaling of the collocation rows, per state (1 / a typical rate: z_t' ~ 0.1 m/s,
#: V' ~ 10 m/s^2), s/m and s^2/m.
ROW_SCALE = np.array([10.0, 0.1, 0.1])
MAX_ITER = 500
#: IPOPT's barrier strategy: monotone from mu = 1e-3 (fewer iterations than the adaptive
#: default on the windows measured: 305 against 460, 125 against 230, 172 against 180)
IPOPT_OPTIONS = {"mu_strategy": "monotone", "mu_init": 1e-3}
#: The barrier routes a cold solve can take (:func:`solve_tank_window` ``barrier``):
#: "monotone" (:data:`IPOPT_OPTIONS`), or "adaptive" from mu = 0.1, another sequence of
#: barrier problems, the non-causal driver's fallback where the monotone one fails.
BARRIERS = {"monotone": IPOPT_OPTIONS, "adaptive": {"mu_strategy": "adaptive", "mu_init": 0.1}}
#: A warm solve (:func:`solve_tank_window` ``warm``) starts at the given primal-dual point:
#: the barrier small and the bounds not pushed, so it stays where it starts unless it gains
WARM_OPTIONS = {"mu_init": 1e-7, "warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                "warm_start_bound_frac": 1e-9, "warm_start_slack_bound_push": 1e-9,
                "warm_start_slack_bound_frac": 1e-9, "warm_start_mult_bound_push": 1e-9}
TOL = 1e-8


@lru_cache(maxsize=8)
def interval_layout(d: int) -> Layout:
    """The variables of one interval of degree ``d``: the closure weights at its start
    (outlet, inlet, both; -), the state after them (m, m/s, m/s), the states at the d
    collocation points, the four mode weights (-)."""
    return Layout("interval", (("lam", N_CLOSURES), ("x0", NX), ("xc", NX * d),
                               ("w", N_MODES)))


def _eliminated_modes(boat: Boat, tank: np.ndarray, hyd: np.ndarray, eps: float,
                      tau_c: float) -> list[ca.Function]:
    """Per mode, (x, U, forcing) -> (xdot, y) with the mode's algebraic variables eliminated
    (module text: its residuals are linear in them)."""
    out = []
    x, us, fc = FORCED_MODE_STATE.sym(), ca.SX.sym("U"), FORCING.sym()
    zs = COLUMN_ALGEBRAIC.sym()
    for fn in forced_column_modes(boat):
        xdot, res, y = fn(x, zs, us, fc, ca.DM(tank), ca.DM(hyd), eps, tau_c)
        jac = ca.jacobian(res, zs)
        r0 = ca.substitute(res, zs, ca.DM.zeros(zs.shape))
        zstar = -ca.solve(jac, r0)
        xdot, y = ca.substitute([xdot, y], [zs], [zstar])
        out.append(ca.Function(f"{fn.name()}_elim", [x, us, fc], [xdot, y]))
    return out


def _jump(boat: Boat, v_out, v_in, lam):
    """(V_out, V_in) after the convexified instant closures of weights ``lam``."""
    tk = boat.tank
    dvo, dvi = 0.0, 0.0
    for k, (c_out, c_in) in enumerate(CLOSURES):
        vo2, vi2 = closure_jump(tk.plate_mass_kg, tk.plate_area, boat.water.density,
                                tk.nozzle_column_length, tk.inlet_column_length,
                                tk.nozzle_area, tk.inlet_area_m2, v_out, v_in, c_out, c_in)
        dvo, dvi = dvo + lam[k] * (vo2 - v_out), dvi + lam[k] * (vi2 - v_in)
    return v_out + dvo, v_in + dvi


def interval_function(boat: Boat, d: int, h: float, eps: float = EPS,
                      tau_c: float = CLOSING_TIME_S) -> ca.Function:
    """One interval: (x_prev[3], v[interval_layout], forcing[7 x d], U[d]) ->
    (rows, x_end[3], thrust, closure_loss).

    ``x_prev`` is the state before the interval's start (the previous interval's end, or the
    window's start state); the rows are the closure jump (3), the collocation equations
    (3 d, scaled by :data:`ROW_SCALE` / h) and the mode weights' sum minus 1; thrust and
    closure_loss are the quadrature means over the interval (N, W)."""
    col = collocation(d, "radau")
    lay = interval_layout(d)
    modes = _eliminated_modes(boat, tank_vector(boat.tank), hydraulic_vector(boat.tank),
                              eps, tau_c)
    it, il = CONSISTENT_OUTPUTS.index("thrust"), CONSISTENT_OUTPUTS.index("closure_loss")
    xp = ca.SX.sym("x_prev", NX)
    v = ca.SX.sym("v", lay.size)
    fk = ca.SX.sym("f", NF, d)
    us = ca.SX.sym("U", d)
    lam, x0 = lay.get(v, "lam"), lay.get(v, "x0")
    xc = ca.reshape(lay.get(v, "xc"), NX, d)
    w = lay.get(v, "w")
    vo, vi = _jump(boat, xp[1], xp[2], lam)
    rows = [x0 - ca.vertcat(xp[0], vo, vi)]
    xs = ca.horzcat(x0, xc)
    thrust, loss = 0, 0
    scale = ca.DM(ROW_SCALE)
    for j in range(1, d + 1):
        xj = xc[:, j - 1]
        dx = sum(col.C[r, j] * xs[:, r] for r in range(d + 1))
        terms = [fn(xj, us[j - 1], fk[:, j - 1]) for fn in modes]
        xdot = sum(w[m] * terms[m][0] for m in range(N_MODES))
        rows.append(scale * (dx - h * xdot) / h)
        thrust += col.B[j] * sum(w[m] * terms[m][1][it] for m in range(N_MODES))
        loss += col.B[j] * sum(w[m] * terms[m][1][il] for m in range(N_MODES))
    rows.append(ca.sum1(w) - 1.0)
    x_end = sum(col.D[r] * xs[:, r] for r in range(d + 1))
    return ca.Function("tank_window_interval", [xp, v, fk, us],
                       [ca.vertcat(*rows), x_end, thrust, loss])


@dataclass(frozen=True)
class _Solver:
    """A created window NLP: the solver, its row counts and the mapped evaluation."""

    solver: ca.Function
    evaluate: ca.Function  #: (V, P) -> (x_end (3 x n), thrust (1 x n), closure loss (1 x n))
    n: int
    d: int
    n_caps: int
    build_time_s: float


def _solver_key(boat: Boat) -> tuple:
    t = boat.tank
    return (boat.water, boat.hull, boat.resistance, t)


@lru_cache(maxsize=6)
def _window_solver(key: tuple, n: int, d: int, h: float, n_caps: int, cap_at: tuple,
                   max_iter: int, tol: float, warm: bool = False,
                   barrier: str = "monotone") -> _Solver:
    """The window NLP of ``n`` intervals (module text); P = [U (d n), forcing (7 d n),
    x_start (3), cap values, the intervals' objective weights (n)]; ``warm``: the solver of
    warm starts (:data:`WARM_OPTIONS`); ``barrier``: one of :data:`BARRIERS`."""
    water, hull, resistance, tank = key
    t0 = time.perf_counter()
    boat = Boat(water=water, hull=hull, resistance=resistance, tank=tank)
    lay = interval_layout(d)
    f = interval_function(boat, d, h).map(n)
    V = ca.MX.sym("V", lay.size * n)
    P = ca.MX.sym("P", d * n + NF * d * n + NX + n_caps + n)
    Vm = ca.reshape(V, lay.size, n)
    Us = ca.reshape(P[:d * n], d, n)
    Fp = ca.reshape(P[d * n:d * n + NF * d * n], NF, n * d)
    xs = P[d * n + NF * d * n:d * n + NF * d * n + NX]
    caps = P[d * n + NF * d * n + NX:d * n + NF * d * n + NX + n_caps]
    weights = P[d * n + NF * d * n + NX + n_caps:].T  # the intervals' objective weights
    # x_prev of interval k is the end of interval k - 1: the last collocation state (Radau)
    xc_last = Vm[lay.slice("xc").start + NX * (d - 1):lay.slice("xc").stop, :]
    x_prev = ca.horzcat(xs, xc_last[:, :n - 1])
    rows, x_end, thr, loss = f(x_prev, Vm, Fp, Us)
    lam_sum = ca.sum1(Vm[lay.slice("lam"), :])
    i_zt = FORCED_MODE_STATE.index("zt")
    cap_rows = [x_end[i_zt, c - 1] - caps[i] for i, c in enumerate(cap_at)]
    g = ca.vertcat(ca.vec(rows), ca.vec(lam_sum), *cap_rows)
    obj = -THRUST_SCALE * ca.sum2(weights * thr) / n
    opts = {**BARRIERS[barrier], **(WARM_OPTIONS if warm else {})}
    solver = nlpsol("tank_window", {"x": V, "p": P, "f": obj, "g": g},
                    ipopt_options(expand=True, print_level=0, max_iter=max_iter, tol=tol,
                                  **opts))
    evaluate = ca.Function("tank_window_eval", [V, P], [x_end, thr, loss])
    return _Solver(solver, evaluate, n, d, n_caps, time.perf_counter() - t0)


@dataclass
class TankWindowSolution:
    """One window's optimum: mode weights and closure weights per interval, the states."""

    t0_s: float
    h_s: float
    intervals: int
    degree: int
    mean_thrust_N: float  #: mean thrust over the window (and overlap), N
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    build_time_s: float
    variables: int
    weights: np.ndarray  #: (n, 4) mode weights, :data:`models.dynamics.COLUMN_MODES` order
    jumps: np.ndarray  #: (n, 3) closure weights at the interval starts (outlet, inlet, both)
    x: np.ndarray  #: (3, n + 1) z_t (m), V_out, V_in (m/s) at the boundaries (before jumps)
    thrust_N: np.ndarray  #: (n,) mean thrust per interval, N
    closure_loss_W: np.ndarray  #: (n,) mean closure loss per interval, W
    raw: np.ndarray = field(repr=False, default=None)  #: the variable vector (a warm start)
    fixed_modes: np.ndarray | None = None
    lam_x: np.ndarray = field(repr=False, default=None)  #: bound multipliers (a warm start)
    lam_g: np.ndarray = field(repr=False, default=None)  #: row multipliers (a warm start)
    objective_N: float = math.nan  #: the objective: the intervals' weighted mean thrust, N

    @property
    def fractional_share(self) -> float:
        """Share of intervals whose largest mode weight is below 1 - 1e-3, -."""
        from .convexified import fractional_share
        return fractional_share(self.weights)


def gate_weight_bounds(modes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) bounds (n, 4) of the mode weights under the gates of ``modes`` (one
    mode index per interval): a mode is allowed where every valve it opens the gates open
    (an open gate's column may rest, its check valve shut)."""
    table = np.array(COLUMN_MODES, dtype=bool)  # (4, 2): opens outlet, opens inlet
    gates = table[np.asarray(modes, dtype=int)]  # (n, 2)
    allowed = np.all(~table[None, :, :] | gates[:, None, :], axis=2)  # (n, 4)
    return np.zeros(allowed.shape), allowed.astype(float)


def gate_closures(modes: np.ndarray) -> np.ndarray:
    """(n, 3) closure weights of the gates of ``modes``: a shut gate stops its column at the
    interval's start (both shut: the closure of both)."""
    table = np.array(COLUMN_MODES, dtype=bool)
    gates = table[np.asarray(modes, dtype=int)]
    lam = np.zeros((gates.shape[0], N_CLOSURES))
    for k, (c_out, c_in) in enumerate(CLOSURES):
        lam[:, k] = (~gates[:, 0] == c_out) & (~gates[:, 1] == c_in)
    return lam


def initial_guess(n: int, d: int, x_bounds: np.ndarray | None, openings: np.ndarray | None,
                  x_start: np.ndarray) -> np.ndarray:
    """The start point (variables per interval, n): states at the boundaries ``x_bounds``
    (3, n + 1; linear between them at the collocation points; default the start state), mode
    weights one-hot from ``openings`` (n, 2: the openings in effect, 0/1; default both
    open), no closures."""
    lay = interval_layout(d)
    tau = collocation(d, "radau").tau[1:]
    xb = np.tile(np.asarray(x_start, float)[:, None], (1, n + 1)) if x_bounds is None \
        else np.asarray(x_bounds, dtype=float)
    x0 = np.zeros((lay.size, n))
    x0[lay.slice("x0")] = xb[:, :-1]
    pts = xb[:, :-1, None] + (xb[:, 1:] - xb[:, :-1])[:, :, None] * tau[None, None, :]
    x0[lay.slice("xc")] = pts.transpose(2, 0, 1).reshape(d * NX, n)  # [x_1; ...; x_d]
    o = np.ones((n, 2)) if openings is None else np.asarray(openings, dtype=float)
    modes = mode_index(o[:, 0], o[:, 1])
    x0[lay.slice("w")] = np.eye(N_MODES)[modes].T
    return x0


def solve_tank_window(boat: Boat, forcing: np.ndarray, speeds: np.ndarray, h: float,
                      x_start: np.ndarray, caps: dict[int, float] | None = None,
                      t0_s: float = 0.0, degree: int = 3, guess: np.ndarray | None = None,
                      guess_x: np.ndarray | None = None,
                      guess_openings: np.ndarray | None = None,
                      fixed_modes: np.ndarray | None = None,
                      warm: "TankWindowSolution | None" = None,
                      interval_weights: np.ndarray | None = None,
                      max_iter: int = MAX_ITER, tol: float = TOL,
                      barrier: str = "monotone") -> TankWindowSolution:
    """Maximise the mean thrust over one window of the whole tank (module text).

    Parameters
    ----------
    boat : Boat
        A boat whose tank has water columns.
    forcing : (7, n, d) array
        :data:`models.layout.FORCING` at the collocation points (m, m/s, m/s^2, N).
    speeds : (n, d) array
        The boat's speed at the collocation points, m/s.
    h : float
        Interval length, s.
    x_start : (3,) array
        z_t (m), V_out, V_in (m/s) at the window's start.
    caps : dict
        Boundary index (1..n) -> upper bound on z_t there, m.
    guess : array, optional
        A variable vector to start from (a previous solve's ``raw``); else ``guess_x``
        (3, n + 1) and ``guess_openings`` (n, 2), see :func:`initial_guess`.
    fixed_modes : (n,) int array, optional
        The gates of a rounded schedule (module text): the restricted problem.
    warm : TankWindowSolution, optional
        A solve of the same window (its variables and multipliers) to start from, with the
        barrier small and the bounds not pushed (:data:`WARM_OPTIONS`): it moves from that
        point only where it gains (the relaxed problem solved again from a point of it).
    interval_weights : (n,) array, optional
        Weights (>= 0, not all 0) of the intervals' mean thrust in the objective (default
        equal): the objective is their weighted mean (``objective_N``).
    max_iter : int
        IPOPT's iteration limit.
    tol : float
        IPOPT's tolerance.
    barrier : str
        The barrier route of the solve, one of :data:`BARRIERS` (a ``warm`` solve keeps its
        small barrier, :data:`WARM_OPTIONS`).
    """
    if not boat.tank.inertial:
        raise InputError("tank", "a tank with water columns for the whole-tank window OCP "
                         "(the quasi-steady tank: ocp/horizon_window.py)", "quasi-steady")
    F = np.asarray(forcing, dtype=float)
    if F.ndim != 3 or F.shape[0] != NF or F.shape[2] != degree:
        raise InputError("forcing", f"an array (7, n, {degree})", F.shape)
    n, d = F.shape[1], degree
    if n < 2:
        raise InputError("intervals", ">= 2", n)
    if not h > 0:
        raise InputError("h", "> 0 s", h)
    xs = np.asarray(x_start, dtype=float).ravel()
    if xs.shape != (NX,) or not np.all(np.isfinite(xs)):
        raise InputError("x_start", "3 finite values (z_t m, V_out, V_in m/s)", xs.shape)
    caps = dict(caps or {})
    keys = tuple(sorted(caps))
    if any(not 1 <= c <= n for c in keys):
        raise InputError("caps", f"boundary indices in [1, {n}]", keys)
    if barrier not in BARRIERS:
        raise InputError("barrier", f"one of {', '.join(BARRIERS)}", barrier)
    stroke = boat.tank.stroke
    slv = _window_solver(_solver_key(boat), n, d, float(h), len(keys), keys, int(max_iter),
                         float(tol), warm is not None, barrier)
    U = np.asarray(speeds, dtype=float).reshape(n, d)
    om = np.ones(n) if interval_weights is None else np.asarray(interval_weights, float)
    if om.shape != (n,) or not np.all(np.isfinite(om)) or om.min() < 0 or om.sum() <= 0:
        raise InputError("interval_weights", f"{n} finite weights >= 0, not all 0", om.shape)
    prm = np.concatenate([U.T.ravel(order="F"), F.reshape(NF, n * d).ravel(order="F"),
                          xs, [caps[c] for c in keys], om / om.mean()])
    lay = interval_layout(d)
    lbx, ubx = np.zeros((lay.size, n)), np.zeros((lay.size, n))
    for part, reps in (("x0", 1), ("xc", d)):
        sl = lay.slice(part)
        lbx[sl] = np.tile([0.0, 0.0, 0.0], reps)[:, None]
        ubx[sl] = np.tile([stroke, V_MAX, V_MAX], reps)[:, None]
    sl, sw = lay.slice("lam"), lay.slice("w")
    lbx[sl], ubx[sl] = 0.0, 1.0 if boat.tank.closes_instantly else 0.0  # at rest: no jumps
    lbx[sw], ubx[sw] = 0.0, 1.0
    if fixed_modes is not None:
        fm = np.asarray(fixed_modes, dtype=int).ravel()
        if fm.shape != (n,) or fm.min() < 0 or fm.max() >= N_MODES:
            raise InputError("fixed_modes", f"{n} mode indices in [0, {N_MODES - 1}]",
                             fm.shape)
        lo, hi = gate_weight_bounds(fm)
        lbx[sw], ubx[sw] = lo.T, hi.T
        lam = gate_closures(fm) if boat.tank.closes_instantly else np.zeros((n, N_CLOSURES))
        lbx[sl], ubx[sl] = lam.T, lam.T
    if warm is not None:
        guess = warm.raw
    if guess is not None:
        x0 = np.asarray(guess, dtype=float).reshape(lay.size, n, order="F").copy()
    else:
        x0 = initial_guess(n, d, guess_x, guess_openings, xs)
    if fixed_modes is not None:  # the guess's weights within the gates, summing to 1
        x0[sl] = lbx[sl]
        w0 = np.clip(x0[sw], lbx[sw], ubx[sw])
        total = w0.sum(axis=0)
        empty = total < 1e-9
        w0[:, empty] = np.eye(N_MODES)[fm[empty]].T
        x0[sw] = w0 / np.where(empty, 1.0, total)
    x0 = np.clip(x0, lbx, ubx)
    n_rows = slv.solver.size1_out("g")
    lbg, ubg = np.zeros(n_rows), np.zeros(n_rows)
    n_int = n * (NX + NX * d + 1)
    lbg[n_int:n_int + n], ubg[n_int:n_int + n] = -np.inf, 1.0  # sum of closure weights
    lbg[n_int + n:] = -np.inf  # caps: z_t - cap <= 0
    t1 = time.perf_counter()
    limits.check()
    duals = {} if warm is None else {"lam_x0": warm.lam_x, "lam_g0": warm.lam_g}
    sol = slv.solver(x0=x0.ravel(order="F"), p=prm, lbx=lbx.ravel(order="F"),
                     ubx=ubx.ravel(order="F"), lbg=lbg, ubg=ubg, **duals)
    limits.check()  # IPOPT stopped by a time limit or an interrupt: raised here
    solve_s = time.perf_counter() - t1
    stats = slv.solver.stats()
    status = str(stats.get("return_status"))
    success = bool(stats.get("success")) and status in ("Solve_Succeeded",
                                                         "Solved_To_Acceptable_Level")
    v = np.asarray(sol["x"]).ravel()
    vm = v.reshape(lay.size, n, order="F")
    x_end, thr, loss = (np.asarray(a) for a in slv.evaluate(v, prm))
    xb = np.hstack([xs[:, None], x_end])
    return TankWindowSolution(
        t0_s, float(h), n, d, float(np.mean(thr)), status, success,
        int(stats.get("iter_count", -1)), solve_s, slv.build_time_s, lay.size * n,
        np.clip(vm[sw], 0.0, 1.0).T, np.clip(vm[sl], 0.0, 1.0).T, xb, thr.ravel(),
        loss.ravel(), v, None if fixed_modes is None else np.asarray(fixed_modes, int),
        np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel(),
        float(-sol["f"]) / THRUST_SCALE)

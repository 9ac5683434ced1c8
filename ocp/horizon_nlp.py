"""The interval builder of the horizon and window NLPs (:mod:`ocp.horizon`,
:mod:`ocp.horizon_window`): one place for what the two share.

Both NLPs cut a horizon into n intervals of length h with the openings u_out, u_in piecewise
constant; on each interval the plate z_t follows the model's ``forced_smooth`` form by Radau
collocation of degree d with the orifice velocity w algebraic at the collocation points. The
variables of one interval are :func:`interval_layout` (z_t at its start, z_t and w at its d
collocation points, the two openings), the variable vector V is the n intervals one after
the other, and the parameter vector is ``[speeds, forcing (7 x d n), ends]``
(:func:`pack_parameters`): the speed once for the whole horizon (:mod:`ocp.horizon`, held
speed) or at every collocation point (:mod:`ocp.horizon_window`, the boat's path), the
forcing at the collocation points interval by interval, and the values the module's own
closing rows read (:meth:`BandedNLP.end`). What differs between the two, the rows that join
the intervals and close the horizon (volume balance, fixed ends, start state, caps), each
module builds from the pieces :func:`banded_nlp` returns and hands to :func:`create_solver`.

The objective is the mean thrust over the horizon (scaled by :data:`THRUST_SCALE`),
:func:`solve_banded` runs one solve and reads the variables back per interval.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from wave_actuator_ocp import limits
from wave_actuator_ocp.models.dynamics import CONSISTENT_OUTPUTS, QUASI_STEADY_HYD
from wave_actuator_ocp.models.layout import FORCING, OPENINGS, Layout

from .collocation import collocation
from .ipopt_stop import nlpsol
from .solver_options import ipopt_options

THRUST_SCALE = 1e-2  #: objective scaling, 1/N
RESID_SCALE = 1e-3  #: force-balance row scaling, 1/N
EPS = 1e-3  #: smoothing width of max(w, 0) and |w|, m/s
W_BOUND = 50.0  #: bound on the orifice velocity w, m/s
NF = FORCING.size  #: forcing entries per collocation point


@lru_cache(maxsize=8)
def interval_layout(d: int) -> Layout:
    """The variables of one interval of degree ``d``: z_t at its start (m), z_t at the
    collocation points (m), w at them (m/s), the openings u_out, u_in (-)."""
    return Layout("interval", (("z0", 1), ("zc", d), ("wc", d), ("u", OPENINGS.size)))


@lru_cache(maxsize=32)
def parameter_layout(n: int, d: int, speed_points: bool, n_ends: int) -> Layout:
    """The parameter vector P of :func:`banded_nlp`: the speeds (one, or d per interval, m/s),
    the forcing (:data:`models.layout.FORCING` at each collocation point, interval by
    interval) and the ``n_ends`` values the closing rows read (:meth:`BandedNLP.end`)."""
    return Layout("P", (("speeds", d * n if speed_points else 1), ("forcing", NF * n * d),
                        ("ends", n_ends)))


def interval_function(model, tank: tuple, d: int, h: float, speed_points: bool,
                      name: str) -> ca.Function:
    """One interval: (z0, zc[d], wc[d], u[2], forcing[7 x d], U) -> (rows[2d], z_end, thrust).

    Parameters
    ----------
    model : consistent model (:func:`models.dynamics.consistent_model`)
    tank : tuple
        The tank vector (:func:`models.dynamics.tank_vector`).
    d : int
        Radau degree.
    h : float
        Interval length, s.
    speed_points : bool
        U at every collocation point (a vector of d, m/s) instead of one U (m/s).
    name : str
        Name of the Function.

    The rows are the collocation equations (scaled by 1 / (h 1e-2)) and the force balances
    (scaled by :data:`RESID_SCALE`) point by point; z_end is z_t at the interval's end (m);
    thrust is the quadrature weight sum of the thrust over the interval (N, mean = / 1).
    """
    col = collocation(d, "radau")
    it = CONSISTENT_OUTPUTS.index("thrust")
    design = ca.DM(list(tank))
    z0 = ca.SX.sym("z0")
    zc = ca.SX.sym("zc", d)
    wc = ca.SX.sym("wc", d)
    uk = OPENINGS.sym()
    fk = ca.SX.sym("f", NF, d)
    us = ca.SX.sym("U", d) if speed_points else ca.SX.sym("U")
    zs = ca.vertcat(z0, zc)
    rows, thrust = [], 0
    for j in range(1, d + 1):
        dz = sum(col.C[r, j] * zs[r] for r in range(d + 1))
        uj = us[j - 1] if speed_points else us
        xdot, res, y = model.forced_smooth(zc[j - 1], wc[j - 1], uj, uk, fk[:, j - 1],
                                           design, QUASI_STEADY_HYD, EPS)
        rows += [(dz - h * xdot) / (h * 1e-2), RESID_SCALE * res]
        thrust += col.B[j] * y[it]
    z_end = sum(col.D[r] * zs[r] for r in range(d + 1))
    return ca.Function(name, [z0, zc, wc, uk, fk, us], [ca.vertcat(*rows), z_end, thrust])


@dataclass(frozen=True)
class BandedNLP:
    """The symbols of one horizon or window NLP of ``n`` intervals of degree ``d``: the
    variables V and parameters P, z_t at the interval starts and ends (1 x n), the
    collocation and force-balance rows (2d x n) and the objective (the scaled, negated mean
    thrust). The module's closing rows read the parameters after the forcing by
    :meth:`end`."""

    n: int
    d: int
    V: ca.MX
    P: ca.MX
    z_start: ca.MX
    z_end: ca.MX
    rows: ca.MX
    objective: ca.MX
    ends_offset: int

    def end(self, i: int) -> ca.MX:
        """Parameter ``i`` after the speeds and the forcing (negative: from P's end)."""
        return self.P[i] if i < 0 else self.P[self.ends_offset + i]


def banded_nlp(model, tank: tuple, n: int, d: int, h: float, speed_points: bool,
               n_ends: int, name: str) -> BandedNLP:
    """The intervals of a horizon/window NLP mapped over ``n`` (module text); ``n_ends``
    parameters follow the speeds and the forcing in P."""
    mapped = interval_function(model, tank, d, h, speed_points, name).map(n)
    lay = interval_layout(d)
    V = ca.MX.sym("V", lay.size * n)
    pl = parameter_layout(n, d, speed_points, n_ends)
    P = pl.sym(ca.MX)
    Vm = ca.reshape(V, lay.size, n)
    Z0, ZC = Vm[lay.slice("z0"), :], Vm[lay.slice("zc"), :]
    WC, UU = Vm[lay.slice("wc"), :], Vm[lay.slice("u"), :]
    speeds = P[pl.slice("speeds")]
    Us = ca.reshape(speeds, d, n) if speed_points else ca.repmat(pl.get(P, "speeds"), 1, n)
    Fp = ca.reshape(P[pl.slice("forcing")], NF, n * d)  # [f_0 (7 x d), f_1, ...]
    g_rows, z_end_all, thr = mapped(Z0, ZC, WC, UU, Fp, Us)
    f_obj = -THRUST_SCALE * ca.sum2(thr) / n
    return BandedNLP(n, d, V, P, Z0, z_end_all, g_rows, f_obj, pl.slice("ends").start)


def create_solver(name: str, nlp: BandedNLP, g: ca.MX, max_iter: int, tol: float,
                  print_level: int = 0) -> ca.Function:
    """The IPOPT solver of ``nlp`` with constraints ``g`` (:func:`ocp.ipopt_stop.nlpsol`:
    it stops on the task's time limit or an interrupt; options by
    :func:`ocp.solver_options.ipopt_options`)."""
    return nlpsol(name, {"x": nlp.V, "p": nlp.P, "f": nlp.objective, "g": g},
                  ipopt_options(expand=True, print_level=print_level, max_iter=max_iter,
                                tol=tol))


def pack_parameters(speeds, forcing: np.ndarray, ends) -> np.ndarray:
    """P of :func:`banded_nlp`: ``speeds`` (one m/s, or (n, d) m/s), ``forcing``
    (7, n, d) at the collocation points, then ``ends``."""
    F = np.asarray(forcing, dtype=float)
    n, d = F.shape[1], F.shape[2]
    return np.concatenate([np.ravel(speeds), F.reshape(NF, n * d).ravel(order="F"),
                           np.asarray(ends, dtype=float).ravel()])


def variable_bounds(n: int, d: int, stroke: float,
                    fixed_openings: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(lbx, ubx): 0 <= z_t <= ``stroke`` (m), |w| <= :data:`W_BOUND`, openings in [0, 1]
    or, given ``fixed_openings`` (n, 2), fixed to them."""
    lbx = np.tile(np.concatenate([[0.0], np.zeros(d), -W_BOUND * np.ones(d), [0.0, 0.0]]), n)
    ubx = np.tile(np.concatenate([[stroke], stroke * np.ones(d), W_BOUND * np.ones(d),
                                  [1.0, 1.0]]), n)
    if fixed_openings is not None:
        fo = np.asarray(fixed_openings, dtype=float).reshape(n, OPENINGS.size)
        su = interval_layout(d).slice("u")
        lbx, ubx = lbx.reshape(n, -1), ubx.reshape(n, -1)
        lbx[:, su], ubx[:, su] = fo, fo
        lbx, ubx = lbx.ravel(), ubx.ravel()
    return lbx, ubx


def initial_guess(forcing: np.ndarray, density: float, plate_area: float, z_start,
                  z_points, openings: np.ndarray | None = None) -> np.ndarray:
    """The start point, (variables per interval, n): z_t at the interval starts
    (``z_start``, broadcast to n, m) and at the collocation points (``z_points``, to (d, n),
    m); w from the plate force, sgn(F_w) sqrt(2 |F_w| / (rho A1)) (m/s); the openings
    ``openings`` (n, 2) or, without them, check valves (outlet open on an interval where the
    plate force pushes on average, inlet where it pulls)."""
    F = np.asarray(forcing, dtype=float)
    n, d = F.shape[1], F.shape[2]
    lay = interval_layout(d)
    fw = F[FORCING.index("Fw")]  # plate force, n x d
    x0 = np.empty((lay.size, n))
    x0[lay.index("z0")] = z_start
    x0[lay.slice("zc")] = z_points
    x0[lay.slice("wc")] = (np.sign(fw) * np.sqrt(2.0 * np.abs(fw) / (density * plate_area))).T
    su = lay.slice("u")
    if openings is not None:
        x0[su] = np.asarray(openings, dtype=float).reshape(n, OPENINGS.size).T
    else:
        push = (fw.mean(axis=1) > 0).astype(float)
        x0[su] = push, 1.0 - push
    return x0


@dataclass
class BandedSolve:
    """What one solve of a horizon or window NLP gives: the variables per interval (rows:
    :func:`interval_layout`), the constraint values and IPOPT's figures."""

    x: np.ndarray
    g: np.ndarray
    mean_thrust_N: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    outlet: np.ndarray
    inlet: np.ndarray


def solve_banded(solver, x0: np.ndarray, prm, lbx, ubx, lbg, ubg, n: int, d: int
                 ) -> BandedSolve:
    """One IPOPT solve of a horizon/window NLP with ``n`` intervals of degree ``d``
    (a time limit or an interrupt that stopped IPOPT is raised here)."""
    lay = interval_layout(d)
    t1 = time.perf_counter()
    limits.check()
    sol = solver(x0=x0.ravel(order="F"), p=prm, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    limits.check()  # IPOPT stopped by a time limit or an interrupt: raised here
    solve_s = time.perf_counter() - t1
    stats = solver.stats()
    x = np.asarray(sol["x"]).ravel().reshape((lay.size, n), order="F")
    status = str(stats.get("return_status"))
    success = bool(stats.get("success")) and status in ("Solve_Succeeded",
                                                         "Solved_To_Acceptable_Level")
    u = np.clip(x[lay.slice("u")], 0, 1)
    return BandedSolve(x, np.asarray(sol["g"]).ravel(), float(-sol["f"]) / THRUST_SCALE,
                       status, success, int(stats.get("iter_count", -1)), solve_s,
                       OPENINGS.get(u, "outlet"), OPENINGS.get(u, "inlet"))

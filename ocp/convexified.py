"""The outer-convexified relaxed start of the whole-tank OCP (docs/model.md §5b).

The water-column tank has four valve modes m = (outlet open/shut, inlet open/shut). The
outer convexification collocates the periodic OCP with the state derivative a convex
combination of the four modes' own laws,

    x' = sum_m w_m f_m(x, z_m),   sum_m w_m = 1,   w_m in [0, 1] constant per interval,

each mode with its own algebraic variables z_m = (p_m, V_out'_m, V_in'_m) that satisfy that
mode's algebraic equations (:func:`models.dynamics.column_modes`: an open valve's orifice law
at u = 1, a shut valve's closing law rho L V' = -rho L V / tau_c with tau_c
:data:`CLOSING_TIME_S`, the plate's force balance with its own pressure); every output, the
thrust among them, is the same combination of the modes' outputs. With instant closures
(the default tank) every interval boundary also carries the convexified closure jumps
(:class:`ConvexifiedJumpModel`: v+ = v + sum_c lambda_c D_c(v) over the closures c of the
outlet, the inlet or both, :func:`models.tank.closure_jump`).

A schedule of whole modes switching on the grid is then a point of this problem with each
mode's exact law and each closure's exact jump (a shut column at rest stays at rest under
the closing law), so the relaxed optimum bounds every such schedule of the tank's own
closure law (:func:`bound_status`); without the jumps it bounds only valves closing at rest.

The weights are rounded by sum-up rounding (:func:`sum_up_rounding`; where that leaves no
feasible orbit on the grid, :func:`shut_where_partial`) to one mode per interval; the
rounded schedule is solved on the same grid with its weights fixed (a restriction of the
relaxed problem: its objective is at most the relaxed one), and its mode sequence with the
rounded orbit as the primal guess starts the switching-time polish of :mod:`ocp.polish`
(the tank's own closure law, c_t and U free).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Callable

import casadi as ca
import numpy as np

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.dynamics import CONSISTENT_OUTPUTS, COLUMN_MODES, column_modes
from wave_actuator_ocp.models.layout import COLLOCATED_COLUMNS, COLUMN_ALGEBRAIC
from wave_actuator_ocp.models.tank import closure_jump

from . import bangbang as bb
from .config import OcpConfig
from .points import (COLUMN_RESIDUAL_SCALE, PRESSURE_UNIT, hyd_of, param_index, point_model,
                     sea_of, tank_vector_of)
from .polish import (VANISHED_STAGE, Polished, guess_from_eval, scalar_values)
from .solve import GuessFn, ScalarDecisions, bounds_and_guess, run
from .transcription import (CT_UNIT, NlpKey, PeriodicNlp, Solution, _ClosureJump,
                            get_polish_nlp)

#: tau_c (s): the closing time of an actuated valve in the closing law
#: rho L V' = -rho L V / tau_c of a shut valve's column in the convexified problem (an
#: actuated valve closes in ~0.1 s). Only the relaxation uses it; the polish closes valves by
#: the tank's own law (instant or at rest).
CLOSING_TIME_S = 0.1
#: An interval whose largest mode weight is below 1 - this is fractional, -.
FRACTIONAL_TOL = 1e-3
N_MODES = len(COLUMN_MODES)
#: Relative margin by which a schedule may exceed the relaxed optimum that still counts as
#: its bound: the polish's collocation on its own mesh and its switches off the relaxed grid
#: (a 0.1 % error of 40-100 intervals, :data:`ocp.starts.BELOW_SEED_RTOL`'s basis).
BOUND_RTOL = 1e-3
#: The instant closures (outlet, inlet) of :class:`ConvexifiedJumpModel`'s boundary jumps.
CLOSURES = ((True, False), (False, True), (True, True))
#: Iteration limit of the sum-up rounding's solve (warm from the relaxed optimum, which it
#: differs from on the fractional intervals only) where another rounding can replace it.
ROUNDED_TRIAL_MAX_ITER = 60


@dataclass(frozen=True)
class ConvexifiedModel:
    """The point model (:class:`ocp.points.PointModel`'s interface) of the outer
    convexification: x = [z, z', z_t, V_out, V_in], controls the four mode weights,
    algebraic variables z = [p_m (kPa), V_out'_m, V_in'_m] for every mode m of
    :data:`models.dynamics.COLUMN_MODES`. ``inertial`` is False for the transcription: no
    closure jumps or at-rest rows (the closing law is in the modes' dynamics)."""

    boat: Boat
    tau_c: float  #: s, :data:`CLOSING_TIME_S`
    variant: str = "consistent"
    n_x: int = COLLOCATED_COLUMNS.size
    n_z: int = N_MODES * COLUMN_ALGEBRAIC.size
    n_u: int = N_MODES
    outputs: tuple[str, ...] = CONSISTENT_OUTPUTS
    state_names: tuple[str, ...] = COLLOCATED_COLUMNS.names
    thrust_output: str = "thrust"
    inertial: bool = False
    alg_names: tuple[str, ...] = COLUMN_ALGEBRAIC.names * N_MODES

    @property
    def stroke(self) -> float:
        """H_t, m."""
        return self.boat.tank.stroke

    def mode_terms(self, x, z, theta, speed, c_t, radius, p) -> list[tuple]:
        """(xdot, scaled residual, y) of every mode at one point."""
        out = []
        nza = COLUMN_ALGEBRAIC.size
        for m, fn in enumerate(column_modes(self.boat)):
            zm = z[m * nza:(m + 1) * nza]
            zs = ca.vertcat(zm[0] * PRESSURE_UNIT, zm[1], zm[2])
            xdot, res, y = fn(x, zs, theta, speed, sea_of(p), tank_vector_of(c_t, radius, p),
                              hyd_of(p, radius), p[param_index("eps")], self.tau_c)
            out.append((xdot, res * ca.DM(COLUMN_RESIDUAL_SCALE), y))
        return out

    def evaluate(self, x, z, theta, speed, u, c_t, radius, p):
        """(sum_m w_m xdot_m, every mode's residuals, sum_m w_m y_m) at one point."""
        terms = self.mode_terms(x, z, theta, speed, c_t, radius, p)
        xdot = sum(u[m] * t[0] for m, t in enumerate(terms))
        y = sum(u[m] * t[2] for m, t in enumerate(terms))
        return xdot, ca.vertcat(*[t[1] for t in terms]), y

    @staticmethod
    def control_rows(uk):
        """sum_m w_m = 1 on every interval: (expression, lower, upper)."""
        return ca.sum1(uk), 1.0, 1.0


@dataclass(frozen=True)
class ConvexifiedJumpModel(ConvexifiedModel):
    """:class:`ConvexifiedModel` with the closures' jumps convexified at every interval
    boundary: the relaxation of instant closures. An instant closure of the outlet, the
    inlet or both maps the columns' velocities v = (V_out, V_in) to v + D_c(v)
    (:func:`models.tank.closure_jump`: the closing column stops, the other keeps its
    conjugate momentum); here every boundary has v+ = v + sum_c lambda_c D_c(v) with
    lambda_c >= 0, sum_c lambda_c <= 1 (the rest: no closure), the same outer convexification
    as the modes'. Each D_c loses kinetic energy and the energy is convex in v, so every
    such jump is dissipative; the energy it destroys is booked as ``closure_loss``."""

    def boundary_jump(self, nlp: PeriodicNlp, x, radius, p):
        """(state after the boundary's convexified closures, kinetic energy lost J); adds the
        closure weights ``J`` (outlet, inlet, both) and the row sum <= 1 to ``nlp``."""
        lam = nlp._add("J", len(CLOSURES))
        nlp._grow("jump", len(nlp._lbg_rows), 1)
        nlp._rows(ca.sum1(lam), 1, -np.inf, 1.0)
        cj = _ClosureJump(self, radius, p)
        io, ii = self.state_names.index("V_out"), self.state_names.index("V_in")
        vo, vi = x[io], x[ii]
        dvo, dvi = 0.0, 0.0
        for k, (c_out, c_in) in enumerate(CLOSURES):
            vo2, vi2 = closure_jump(cj.m_p, cj.a1, cj.rho, cj.l_out, cj.l_in, cj.a2, cj.a_in,
                                    vo, vi, c_out, c_in)
            dvo, dvi = dvo + lam[k] * (vo2 - vo), dvi + lam[k] * (vi2 - vi)
        x_out = ca.vertcat(*[vo + dvo if r == io else vi + dvi if r == ii else x[r]
                             for r in range(x.shape[0])])
        return x_out, cj.energy(vo, vi) - cj.energy(vo + dvo, vi + dvi)


_CACHE: dict[tuple, PeriodicNlp] = {}


def convexified_nlp(boat: Boat, config: OcpConfig, tau_c: float = CLOSING_TIME_S,
                    jumps: bool | None = None) -> PeriodicNlp:
    """The convexified periodic NLP (one stage of ``config.intervals`` intervals with free
    mode weights), built on first use and cached per boat structure and transcription.
    ``jumps`` (default: where the tank closes its valves instantly) adds the closure
    impulses of :class:`ConvexifiedJumpModel`."""
    jumps = boat.tank.closes_instantly if jumps is None else bool(jumps)
    model = (ConvexifiedJumpModel if jumps else ConvexifiedModel)(boat, float(tau_c))
    b = boat
    key = (NlpKey(b.water, b.hull, b.resistance, b.tank.plate_area, b.tank.stroke,
                  f"consistent/convexified/tau_c={tau_c!r}/jumps={jumps}",
                  ((config.intervals, None),), config.degree, config.scheme,
                  config.objective, False),)
    if key not in _CACHE:
        _CACHE[key] = PeriodicNlp(model, ((config.intervals, None),), config.degree,
                                  config.scheme, config.objective, False)
    return _CACHE[key]


def mode_index(outlet, inlet) -> np.ndarray:
    """Index in :data:`COLUMN_MODES` of each pair of (0/1) openings."""
    o, i = np.asarray(outlet) >= 0.5, np.asarray(inlet) >= 0.5
    return np.where(o, np.where(i, 0, 1), np.where(i, 2, 3)).astype(int)


def weights_of_modes(modes: np.ndarray) -> np.ndarray:
    """One-hot weights (n, 4) of mode indices (n,)."""
    w = np.zeros((len(modes), N_MODES))
    w[np.arange(len(modes)), modes] = 1.0
    return w


def relaxed_bounds(nlp: PeriodicNlp, decisions: ScalarDecisions, guess: GuessFn,
                   weights: np.ndarray | None = None):
    """(lbx, ubx, x0) of the convexified NLP: states and scalars as
    :func:`ocp.solve.bounds_and_guess`, every mode's algebraic variables unbounded (an
    inactive mode's pressure must not restrict the relaxation), the weights in [0, 1] (or
    fixed to ``weights``, (n, 4)) from the guess's openings."""
    lbx, ubx, x0 = bounds_and_guess(nlp, decisions, guess)
    iz = nlp.index("Z")
    lbx[iz], ubx[iz] = -np.inf, np.inf
    iu = nlp.index("U")
    starts = np.arange(iu.shape[0]) / iu.shape[0]
    centres = starts + 0.5 / iu.shape[0]
    g = guess(centres)
    w0 = weights_of_modes(mode_index(g["u_out"], g["u_in"]))
    ij = nlp.index("J")
    if ij.size:  # the closure weights at the boundaries (free, also when rounded: fixing
        # them to the rounded modes' instant closures can leave no feasible orbit on the
        # grid, as the other column may not reverse), none guessed
        lbx[ij], ubx[ij], x0[ij] = 0.0, 1.0, 0.0
    if weights is None:
        lbx[iu], ubx[iu], x0[iu] = 0.0, 1.0, w0
    else:  # the inactive modes fixed at 0, the active one in [0, 1]: the sum row sets it
        lbx[iu] = ubx[iu] = x0[iu] = weights
        ubx[iu[weights > 0.5]] = 1.0
        lbx[iu[weights > 0.5]] = 0.0
    return lbx, ubx, x0


def sum_up_rounding(weights: np.ndarray) -> np.ndarray:
    """Sum-up rounding of per-interval mode weights (n, 4) on a uniform periodic grid: the
    mode of interval k is the one whose accumulated relaxed time exceeds its accumulated
    rounded time most; started at the interval whose weights are closest to binary (the
    rounding of a periodic sequence is cyclic). Returns the mode index per interval (n,)."""
    w = np.clip(np.asarray(weights, dtype=float), 0.0, 1.0)
    n = w.shape[0]
    start = int(np.argmax(w.max(axis=1)))
    order = (start + np.arange(n)) % n
    modes = np.zeros(n, dtype=int)
    acc = np.zeros(w.shape[1])
    for k in order:
        acc = acc + w[k]
        m = int(np.argmax(acc))
        modes[k] = m
        acc[m] -= 1.0
    return modes


def shut_where_partial(weights: np.ndarray, modes: np.ndarray,
                       tol: float = FRACTIONAL_TOL) -> np.ndarray:
    """``modes`` with every fractional interval (largest weight below 1 - ``tol``) given the
    mode that opens a valve only where every mode of weight above ``tol`` opens it. On a fixed
    grid an open column may not reach its rest inside an interval (V >= 0: the valve would
    have to close mid-interval); a shut valve's closing law stops any flow, so this rounding
    stays feasible where sum-up rounding may not."""
    w = np.asarray(weights, dtype=float)
    out = np.array(modes, dtype=int)
    table = np.array(COLUMN_MODES, dtype=bool)
    for k in np.flatnonzero(w.max(axis=1) < 1.0 - tol):
        opened = table[w[k] > tol].all(axis=0)  # open only where every mode used opens it
        out[k] = int(mode_index(opened[0], opened[1]))
    return out


def fractional_share(weights: np.ndarray, tol: float = FRACTIONAL_TOL) -> float:
    """Share of intervals whose largest mode weight is below 1 - ``tol``, -."""
    w = np.asarray(weights, dtype=float)
    return float(np.mean(w.max(axis=1) < 1.0 - tol))


def timing_of_modes(modes: np.ndarray) -> bb.Timing:
    """The valve timing (:class:`ocp.bangbang.Timing`) of one mode per interval."""
    ctrl = np.array([[float(COLUMN_MODES[m][0]), float(COLUMN_MODES[m][1])] for m in modes])
    return bb.timing_from_relaxed(ctrl)


def bound_status(boat: Boat, jumps: bool | None = None) -> tuple[bool, str]:
    """(is the relaxed optimum an upper bound of the problem the polish solves, why), for the
    convexified NLP with (``jumps``, default as :func:`convexified_nlp`) or without the
    closure impulses."""
    jumps = boat.tank.closes_instantly if jumps is None else bool(jumps)
    grid = ("; the polish moves switches off the grid, by which (and the collocation error) "
            "it may still pass the bound; the NLP is not convex, so IPOPT's relaxed optimum "
            "is a bound where it is the global one (checked against the rounded schedule "
            "and the polish: relaxed_ge_*)")
    if boat.tank.closes_instantly and not jumps:
        return False, ("not a bound: the polish closes valves instantly (a jump V -> 0), "
                       "which no point of the relaxation without closure impulses "
                       f"reproduces (its closing law stops a column over tau_c = "
                       f"{CLOSING_TIME_S:g} s); it bounds the at-rest closure law's "
                       "schedules, which the instant law's optimum can exceed")
    if boat.tank.closes_instantly:
        return True, ("upper bound of every schedule of whole valve modes switching on the "
                      "grid with instant closures (the polish's law): each mode's exact law, "
                      "each instant closure a vertex of its convexified jump" + grid)
    return True, ("upper bound of every schedule of whole valve modes switching on the grid "
                  "with valves closing at rest (the polish's law): each mode's exact law"
                  + grid)


@dataclass
class ConvexifiedStart:
    """What the convexified start did: the relaxed and rounded solves (on the same grid),
    the polish, the share of fractional intervals, the rounding gap and the bound status."""

    relaxed: Solution
    relaxed_ev: dict
    rounded: Solution | None
    rounded_ev: dict | None
    polished: Polished | None
    fractional: float
    modes: np.ndarray
    bound: bool
    bound_note: str
    nlp: PeriodicNlp
    seconds: dict = field(default_factory=dict)
    rounding: str = "sum-up"  #: the rounding whose schedule was solved and polished
    failed_rounding: Solution | None = None  #: the sum-up rounding's solve, if infeasible
    #: the other relaxed solves: where the rounded schedule beat the relaxed optimum (a local
    #: one), the relaxed problem is solved again from it; the first solve if the new one is
    #: kept, else the new one
    earlier_relaxed: list = field(default_factory=list)
    #: None, or how the last relaxed re-solve ended (from the rounded schedule or a polish)
    resolved: str | None = None
    #: objectives of other schedules found (:meth:`note_schedule`)
    others: list = field(default_factory=list)

    @property
    def relaxed_objective(self) -> float:
        """The relaxed optimum's objective (NaN if it did not converge)."""
        return float(self.relaxed_ev["objective"]) if self.relaxed.success else math.nan

    @property
    def rounded_objective(self) -> float:
        """The rounded schedule's objective on the relaxed grid (NaN if not converged)."""
        ok = self.rounded is not None and self.rounded.success
        return float(self.rounded_ev["objective"]) if ok else math.nan

    def best_schedule(self) -> float:
        """The highest objective of a schedule found (the rounded one, the polish, and
        any other polish given to :meth:`note_schedule`), -inf if none."""
        vals = [self.rounded_objective, *self.others]
        if self.polished is not None and self.polished.sol.success:
            vals.append(float(self.polished.ev["objective"]))
        vals = [v for v in vals if v == v]
        return max(vals) if vals else -math.inf

    def note_schedule(self, objective: float) -> None:
        """Another schedule of the problem the polish solves (e.g. the seed's polish)."""
        self.others.append(float(objective))

    def is_bound(self) -> bool:
        """The relaxation is exact for the tank's closure law (:func:`bound_status`), its
        solve converged and its optimum is not below a schedule found (else that optimum
        is local, not the bound), to :data:`BOUND_RTOL`."""
        rel = self.relaxed_objective
        return bool(self.bound and self.relaxed.success and rel >= self.best_schedule() - (
            BOUND_RTOL * abs(rel)))

    def bound_note_now(self) -> str:
        """:func:`bound_status`'s note, or why the exact relaxation's optimum is no bound."""
        if self.bound and self.relaxed.success and not self.is_bound():
            return (f"not a bound: the relaxed optimum {self.relaxed_objective:.6g} is below "
                    f"a schedule found, {self.best_schedule():.6g} (a local optimum of the "
                    "non-convex relaxed NLP); " + self.bound_note)
        return self.bound_note

    def jump_weight_max(self) -> float | None:
        """The largest closure weight of the relaxed optimum's boundaries (None without
        closure jumps): 0 where its closures are all by the closing law."""
        ij = self.nlp.index("J")
        return float(np.max(self.relaxed.x[ij])) if ij.size else None

    def solves(self) -> list[Solution]:
        """Every NLP solve made before the polish."""
        return [s for s in (*self.earlier_relaxed, self.relaxed, self.failed_rounding,
                            self.rounded) if s is not None]

    def record(self) -> dict:
        """The convexified part of the start's line in ``solver['starts']``."""
        rel, rnd = self.relaxed_objective, self.rounded_objective
        xs = scalar_values(self.nlp, self.relaxed.x)
        rec = {"form": "outer convexification", "closing_time_s": CLOSING_TIME_S,
               "relaxed_status": self.relaxed.status,
               "relaxed_converged": bool(self.relaxed.success),
               "relaxed_objective": rel, "relaxed_speed_m_s": float(xs[0]),
               "relaxed_c_t_N_per_m": float(xs[1] * CT_UNIT),
               "relaxed_iterations": int(self.relaxed.iterations),
               "relaxed_resolved": self.resolved,
               "bound": self.is_bound(), "bound_note": self.bound_note_now(),
               "fractional_share": self.fractional, "rounding": self.rounding,
               "closure_jump_weight_max": self.jump_weight_max(),
               "rounded_status": self.rounded.status if self.rounded is not None else "not_run",
               "rounded_objective": rnd, "rounding_gap": rel - rnd,
               "rounding_gap_rel": (rel - rnd) / abs(rel) if rel == rel and rel else math.nan,
               "rounded_iterations": int(self.rounded.iterations) if self.rounded else 0,
               "mode_switches": int(np.count_nonzero(self.modes != np.roll(self.modes, 1))),
               "phase_seconds": {k: round(v, 3) for k, v in self.seconds.items()}}
        if self.polished is not None and self.polished.sol.success:
            pol = float(self.polished.ev["objective"])
            rec["relaxed_ge_rounded"] = bool(rel >= rnd) if rnd == rnd else None
            rec["rounded_ge_polished"] = bool(rnd >= pol) if rnd == rnd else None
            rec["relaxed_ge_polished"] = bool(rel >= pol) if rel == rel else None
        return rec


def _point_guess(ev: dict, weights_pts: np.ndarray) -> dict:
    """An evaluation-like dict (tau, x, z) whose z is the active mode's algebraic variables
    (weights at the points (4, n_pts))."""
    nza = COLUMN_ALGEBRAIC.size
    z = np.asarray(ev["z"])
    za = sum(weights_pts[m] * z[m * nza:(m + 1) * nza] for m in range(N_MODES))
    return {"tau": ev["tau"], "x": ev["x"], "z": za}


#: A polish whose solution leaves a stage shorter than :data:`ocp.polish.VANISHED_STAGE` is
#: re-solved without it (from that solution) up to this many times.
VANISHED_RESOLVES = 2


def _polish_timing(model, timing: bb.Timing, gfn: GuessFn, pdec: ScalarDecisions,
                   p: np.ndarray, config: OcpConfig, thrust_lb: float) -> Polished:
    """A cold switching-time solve of ``timing`` (vanished stages removed) from the guess
    ``gfn``, switching instants free over the whole period; a stage that vanishes in the
    solution is removed and the sequence re-solved from it (a switch may so cross tau = 0,
    :func:`ocp.bangbang.without_vanished_stages`), the better converged solve kept."""
    stages, durs = bb.stages_from_timing(timing, config.intervals)
    seq = bb.without_vanished_stages(stages, durs, VANISHED_STAGE)
    sols: list[Solution] = []
    best = None
    for _ in range(VANISHED_RESOLVES + 1):
        if seq is not None:
            stages, durs = bb.stages_from_sequence(seq, config.intervals)
        pnlp = get_polish_nlp(model, stages, config.degree, config.scheme, config.objective)
        pb = bounds_and_guess(pnlp, pdec, gfn, durs, duration_window=1.0)
        sol = run(pnlp, p, pb, config, thrust_lb, None)
        pev = pnlp.evaluate(sol.x, p)
        sols.append(sol)
        if best is None or (sol.success and (not best[1].success
                                             or pev["objective"] > best[2]["objective"])):
            best = (pnlp, sol, pev)
        seq = bb.without_vanished_stages(pnlp.stages, pev["durations"], VANISHED_STAGE)
        if not sol.success or seq is None:
            break
        gfn = guess_from_eval(pev, model.state_names, True, model.alg_names)
        xs = scalar_values(pnlp, sol.x)
        pdec = replace(pdec, speed=float(xs[0]), c_t=float(xs[1] * CT_UNIT),
                       radius=float(xs[2]))
    pnlp, sol, pev = best
    return Polished(pnlp, sol, pev, [sol], [s for s in sols if s is not sol],
                    bb.timing_from_stages(pnlp.stages, pev["durations"]))


def polish_from_modes(boat: Boat, modes: np.ndarray, ev: dict, nlp: PeriodicNlp,
                      x: np.ndarray, p: np.ndarray, decisions: ScalarDecisions,
                      config: OcpConfig, thrust_lb: float, sea=None) -> Polished:
    """The switching-time polish (:mod:`ocp.polish`, the tank's own closure law) of the mode
    sequence ``modes`` (one per interval), from the orbit ``ev`` of the convexified NLP
    ``nlp`` (solution ``x``): switching instants free over the whole period, c_t and U (and
    the nozzle radius where free) from that solution's. With ``sea`` it is also solved from
    the timing in effect when the simulator runs that schedule (its closures and check
    valves, :func:`ocp.columns_guess.effective_timing`) and that orbit, as the relaxed
    start's polish does (:func:`ocp.polish.polish`); the better converged polish is kept,
    the other solve discarded (counted)."""
    from .columns_guess import effective_timing
    from .polish import guess_from_state, schedule_from_timing
    model = point_model(boat, "consistent")
    timing = timing_of_modes(modes)
    gfn = guess_from_eval(_point_guess(ev, np.asarray(ev["u"])), model.state_names, True,
                          model.alg_names)
    xs = scalar_values(nlp, x)
    pdec = ScalarDecisions(float(xs[0]), float(xs[1] * CT_UNIT), float(xs[2]),
                           decisions.speed_bounds, decisions.c_t_bounds,
                           decisions.radius_bounds)
    best = _polish_timing(model, timing, gfn, pdec, p, config, thrust_lb)
    if sea is None:
        return best
    eff = effective_timing(boat.with_tank(stiffness=pdec.c_t, nozzle_radius=pdec.radius),
                           sea, pdec.speed, schedule_from_timing(timing, 2))
    if eff is None:
        return best
    alt = _polish_timing(model, eff[0], guess_from_state(eff[1], schedule_from_timing(
        eff[0], 2)), pdec, p, config, thrust_lb)
    if alt.sol.success and (not best.sol.success
                            or alt.ev["objective"] > best.ev["objective"]):
        best, alt = alt, best
    best.discarded.extend([*alt.sols, *alt.discarded])
    return best


def convexified_start(boat: Boat, p: np.ndarray, decisions: ScalarDecisions,
                      config: OcpConfig, thrust_lb: float, guess: GuessFn, sea=None,
                      clock: Callable[[], float] = time.perf_counter) -> ConvexifiedStart:
    """The relaxed convexified solve from ``guess`` (states, algebraic variables and 0/1
    openings at phases 2 pi tau; ``decisions`` the scalar start values and bounds), its
    sum-up rounding, the rounded schedule's solve on the same grid and the polish of its mode
    sequence (:func:`polish_from_modes`, also from the simulated timing in effect when the
    ``sea`` is given). The rounding and polish are skipped if the relaxed solve does not
    converge."""
    secs: dict[str, float] = {}
    t0 = clock()
    nlp = convexified_nlp(boat, config)
    secs["build"] = clock() - t0
    t0 = clock()
    sol = run(nlp, p, relaxed_bounds(nlp, decisions, guess), config, thrust_lb)
    ev = nlp.evaluate(sol.x, p)
    secs["relaxed"] = clock() - t0
    w = np.asarray(ev["start_u"]).T  # (n, 4)
    modes = sum_up_rounding(w)
    ok, note = bound_status(boat)
    out = ConvexifiedStart(sol, ev, None, None, None, fractional_share(w), modes, ok, note,
                           nlp, secs)
    if not sol.success:
        return out
    t0 = clock()
    alt = shut_where_partial(w, modes)
    other = bool(np.any(alt != modes))
    rsol = _rounded_solve(nlp, sol, modes, p, decisions, config, thrust_lb, guess,
                          ROUNDED_TRIAL_MAX_ITER if other else None)
    if not rsol.success and other:  # sum-up rounding infeasible: shut where partly shut
        out.failed_rounding = rsol
        modes = out.modes = alt
        out.rounding = "shut where partly shut (sum-up rounding infeasible on the grid)"
        rsol = _rounded_solve(nlp, sol, modes, p, decisions, config, thrust_lb, guess)
    out.rounded, out.rounded_ev = rsol, nlp.evaluate(rsol.x, p)
    secs["rounded"] = clock() - t0
    if rsol.success and out.rounded_ev["objective"] > ev["objective"]:
        # the relaxed NLP is not convex: its optimum was local, below a point of it (the
        # rounded schedule); the relaxed problem is solved again from there
        t0 = clock()
        again = run(nlp, p, relaxed_bounds(nlp, decisions, guess), config, thrust_lb,
                    replace(rsol, extra={}), fill=False)
        again_ev = nlp.evaluate(again.x, p)
        if again.success and again_ev["objective"] >= out.rounded_ev["objective"]:
            out.earlier_relaxed.append(out.relaxed)
            out.relaxed, out.relaxed_ev = again, again_ev
            out.fractional = fractional_share(np.asarray(again_ev["start_u"]).T)
            out.resolved = "kept (from the rounded schedule above it)"
        else:  # counted, not kept
            out.earlier_relaxed.append(again)
            out.resolved = "not better (from the rounded schedule above it)"
        secs["relaxed_again"] = clock() - t0
    t0 = clock()
    src_ev, src_x = (out.rounded_ev, rsol.x) if rsol.success else (ev, sol.x)
    if not rsol.success:  # the relaxed orbit, its weights read as the rounded modes
        src_ev = dict(ev, u=_mode_weights_at_points(nlp, modes))
    out.polished = polish_from_modes(boat, modes, src_ev, nlp, src_x, p, decisions, config,
                                     thrust_lb, sea)
    secs["polish"] = clock() - t0
    resolve_from_polish(out, out.polished, p, decisions, config, thrust_lb, clock)
    return out


def _guess_of_polish(final: Polished) -> GuessFn:
    """A guess (states, the tank's algebraic variables, 0/1 openings) from a polish."""
    from .polish import schedule_from_timing
    model = final.nlp.model
    base = guess_from_eval(final.ev, model.state_names, True, model.alg_names)
    schedule = schedule_from_timing(final.timing, 2)

    def fn(tau):
        out = base(tau)
        out["u_out"], out["u_in"] = schedule.sample(2.0 * math.pi * np.asarray(tau))
        return out
    return fn


def resolve_from_polish(out: ConvexifiedStart, final: Polished | None, p: np.ndarray,
                        decisions: ScalarDecisions, config: OcpConfig, thrust_lb: float,
                        clock: Callable[[], float] = time.perf_counter) -> None:
    """Where a converged polish ``final`` (a schedule the relaxation contains, up to its
    switches off the grid) beats the relaxed optimum, that optimum was a local one: the
    relaxed problem is solved again from the polish's orbit and timing, and kept if it ends
    at or above the polish. ``out`` is updated (the solves counted, ``resolved`` says how it
    ended)."""
    if final is None or not final.sol.success or not out.relaxed.success \
            or final.ev["objective"] <= out.relaxed_objective:
        return
    t0 = clock()
    guess = _guess_of_polish(final)
    xs = scalar_values(final.nlp, final.sol.x)
    dec = ScalarDecisions(float(xs[0]), float(xs[1] * CT_UNIT), float(xs[2]),
                          decisions.speed_bounds, decisions.c_t_bounds, decisions.radius_bounds)
    again = run(out.nlp, p, relaxed_bounds(out.nlp, dec, guess), config, thrust_lb)
    again_ev = out.nlp.evaluate(again.x, p)
    if again.success and again_ev["objective"] >= final.ev["objective"]:
        out.earlier_relaxed.append(out.relaxed)
        out.relaxed, out.relaxed_ev = again, again_ev
        out.fractional = fractional_share(np.asarray(again_ev["start_u"]).T)
        out.resolved = "kept (from a polish above it)"
    else:
        out.earlier_relaxed.append(again)
        out.resolved = "not better (from a polish above it)"
    out.seconds["relaxed_from_polish"] = out.seconds.get("relaxed_from_polish", 0.0) + \
        clock() - t0


def _rounded_solve(nlp: PeriodicNlp, sol: Solution, modes: np.ndarray, p: np.ndarray,
                   decisions: ScalarDecisions, config: OcpConfig, thrust_lb: float,
                   guess: GuessFn, trial_cap: int | None = None) -> Solution:
    """The convexified NLP with the weights fixed to ``modes``, from the relaxed optimum
    ``sol``: warm from its multipliers (the same rows), else cold; with ``trial_cap`` only
    the warm solve, within that many iterations (a trial another rounding may replace)."""
    w = weights_of_modes(modes)
    lbx, ubx, _ = relaxed_bounds(nlp, decisions, guess, w)
    x0 = sol.x.copy()
    x0[nlp.index("U")] = w
    cfg = config if trial_cap is None else config.with_(max_iter=min(trial_cap,
                                                                     config.max_iter))
    rsol = run(nlp, p, (lbx, ubx, x0), cfg, thrust_lb, replace(sol, x=x0, extra={}),
               fill=False)
    if rsol.success or trial_cap is not None:
        return rsol
    return run(nlp, p, (lbx, ubx, x0), config, thrust_lb, None, fill=False)


def _mode_weights_at_points(nlp: PeriodicNlp, modes: np.ndarray) -> np.ndarray:
    """One-hot weights (4, n_points) of one mode per interval at the collocation points."""
    return np.repeat(weights_of_modes(modes), nlp.degree, axis=0).T

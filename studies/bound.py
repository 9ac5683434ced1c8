r"""Convex upper bound on the OCP's optimum (consistent variant), solved as an LP with cvxpy.

Derivation (docs/model.md §4b; every step only *enlarges* the feasible set or the objective):

1. The hull is driven by the wave alone (one-way coupling), so at speed U the plate force
   F_w(θ) = B sin(θ + ψ) (``hull``: m z''; ``pressure``: the plate's pressure integral, both
   linear in the wave; models/hull.py ``plate_transfer``) is known in closed form,
   independent of the valves, the spring and the nozzle.
2. Force balance p A1 = F_w − c_t z_t − b_t z_t'. While fluid leaves (Q_out > 0, p > 0):
   z_t' ≥ 0, c_t ≥ 0, z_t ≥ 0, hence **p ≤ F_w⁺ / A1**. While fluid enters (p < 0):
   z_t' ≤ 0, c_t z_t ≤ c_max H_t, hence **−p ≤ (c_max H_t − F_w)⁺ / A1**.
3. Orifice law with u ∈ [0, 1] (valves relaxed), A2 ≤ A2,max (nozzle bound), A_in likewise:
   **Q_out ≤ A2,max C_dis √(2p/ρ) ≤ A2,max V̂(θ)**, with V̂ = C_dis √(2 F_w⁺/(ρ A1)) and
   **Q_in ≤ A_in,max C_dis √(2 (c_max H_t − F_w)⁺/(ρ A1))**.
4. Thrust T = ρ Q_out V_j − ρ Q_in U with V_j = C_dis √(2p/ρ) ≤ V̂: **T ≤ ρ V̂ Q_out − ρ U Q_in**,
   linear in the flows (the jet-thrust term ρ A2 C_dis² 2p/ρ · u, relaxed).
5. Volume: z_t periodic ⇒ ∫Q_out = ∫Q_in over a period. Stroke: F_w is a single harmonic, so
   g = F_w − c_t z_t can turn positive only while F_w rises and negative only while it falls
   (z_t grows only where g > 0); there is one outflow and one inflow interval per period, and
   z_t ∈ [0, H_t] gives **∫Q_out dt ≤ A1 H_t** (the stroke volume).
6. Discretise the period into N phase cells; the LP's variables are cell-mean flows. Caps are
   bounded by means of sub-cell maxima, the thrust of a cell by min(ρ V̂_max q, off + ρ V̂_min q)
   (the second is exact for a fully open cell, see :func:`_coefficients`); extrema of a
   sinusoid over an interval are closed-form. Cell averages of any feasible policy satisfy
   every constraint, so the LP optimum bounds the continuous relaxation from above.

For the ``speed`` objective the LP gives T̄_ub(U) ≥ max mean T(U); the bound on the cruise
speed is the largest U in the OCP's speed bounds with T̄_ub(U) ≥ R(U): a stacked LP over 32
speeds brackets the last crossing, bisection with single-speed LPs narrows it to 0.5 mm/s, and
the bracket's right (infeasible) end is reported (between the 32 grid speeds smoothness of
T̄_ub − R in U is assumed). The ``power`` objective bounds the mean plate power F_w z_t'.

Which bound an objective gets is the objective's own choice (``Objective.bound``, a name of
:data:`BOUNDS`; :func:`bound_for`): an objective without one gets none, never another's.

When it is tight: with c_t → 0 and b_t small (20 N s/m against F_w ~ 10⁴ N) the pressure really
is F_w/A1 on the crest and the jet really leaves at V̂, so the only slack is in step 2's inflow
side and in the valve timing freedom; see :func:`diagnose` (stroke utilisation).
"""
from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import cvxpy as cp
import numpy as np

from wave_actuator_ocp.models.hull import plate_transfer
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.waves import Sea, regular_wave
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.ocp.objectives import Objective

N_CELLS = 60  #: phase cells per period (6 deg)
SUB_CELLS = 16  #: sub-cells per cell for the cell means of caps
N_SPEEDS = 32  #: speeds of the stacked LP that brackets the crossings
BISECT_TOL = 5e-4  #: width of the final bracket of a crossing, m/s


@dataclass(frozen=True)
class BoundResult:
    """Upper bounds for one sea state (NaN where not applicable).

    ``thrust_N`` is T̄_ub at ``speed_m_s`` (the speed bound, or the fixed speed);
    ``stroke_use`` the LP's outflow volume over A1 H_t at that speed (1 = stroke binds).
    """

    kind: str  #: what was bounded: ``speed`` or the LP integrand (``thrust``, ``power``)
    speed_m_s: float  #: m/s
    thrust_N: float  #: N
    power_W: float  #: W (power integrand only)
    stroke_use: float  #: -
    lp_solves: int
    branch_speed_m_s: float = math.nan  #: end of the first feasible speed interval, m/s


@dataclass(frozen=True)
class BoundSettings:
    """Design bounds of the OCP that the relaxation must cover."""

    c_t_max: float = 5000.0  #: N/m
    nozzle_radius_max: float = 0.1  #: m (the fixed radius unless the nozzle is optimised)
    speed_bounds: tuple[float, float] = (0.0, 6.0)  #: m/s


def sin_extrema(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(max, min) of sin over each interval [a, b] (rad), exactly."""
    hi = np.maximum(np.sin(a), np.sin(b))
    lo = np.minimum(np.sin(a), np.sin(b))
    peak = np.floor((b - math.pi / 2) / (2 * math.pi)) >= np.ceil((a - math.pi / 2) / (2 * math.pi))
    trough = np.floor((b + math.pi / 2) / (2 * math.pi)) >= np.ceil((a + math.pi / 2) / (2 * math.pi))
    return np.where(peak, 1.0, hi), np.where(trough, -1.0, lo)


def plate_force_extrema(boat: Boat, sea: Sea, speed: float, n: int = N_CELLS
                        ) -> tuple[np.ndarray, np.ndarray, float]:
    """(max F_w, min F_w) per phase cell (N) and the encounter period (s) at ``speed`` (m/s)."""
    sea = regular_wave(sea)
    we = sea.encounter_frequency(speed)
    c = sea.amplitude * plate_transfer(boat.hull, None, we, sea.omega, sea.cos_heading,
                                       boat.tank.length, boat.tank.beam, boat.water)
    amp, psi = abs(c), math.atan2(c.imag, c.real)
    edges = 2 * math.pi * np.arange(n + 1) / n + psi
    hi, lo = sin_extrema(edges[:-1], edges[1:])
    return amp * hi, amp * lo, 2 * math.pi / we


@dataclass(frozen=True)
class LpIntegrand:
    """What the LP maximises per cell: t_j (bounded by w(F_w) q_j, out-flow) less c_in r_j
    (in-flow), the period mean of a quantity that grows with F_w (:func:`_coefficients`)."""

    name: str
    field: str  #: attribute of :class:`BoundResult` that holds the LP's optimum
    #: w from (F_w (N), V_hat(F_w) (m/s), rho (kg/m^3), A1 (m^2)), per unit out-flow
    outflow_weight: Callable[[np.ndarray, np.ndarray, float, float], np.ndarray]
    #: c_in per cell from (min F_w per cell (N), rho, A1, U (m/s)), per unit in-flow
    inflow_cost: Callable[[np.ndarray, float, float, float], np.ndarray]


#: The LP's integrands by name: mean jet thrust T (N) and mean plate power F_w z_t' (W).
INTEGRANDS: dict[str, LpIntegrand] = {i.name: i for i in (
    LpIntegrand("thrust", "thrust_N", lambda f, v, rho, a1: rho * v,
                lambda f_lo, rho, a1, u: np.full(len(f_lo), rho * u)),
    LpIntegrand("power", "power_W", lambda f, v, rho, a1: np.maximum(f, 0.0) / a1,
                lambda f_lo, rho, a1, u: -np.maximum(-f_lo, 0.0) / a1),
)}


def _integrand(name: str | LpIntegrand) -> LpIntegrand:
    if isinstance(name, LpIntegrand):
        return name
    if name not in INTEGRANDS:
        raise ValueError(f"bound LP integrand {name!r}: one of {', '.join(INTEGRANDS)}")
    return INTEGRANDS[name]


def _coefficients(boat: Boat, sea: Sea, speed: float, st: BoundSettings,
                  integrand: LpIntegrand, n: int) -> dict[str, np.ndarray | float]:
    """LP data at one speed (SI units; sums over cells are divided by n = period means).

    Outflow cell j, flow q_j (cell mean, m^3/s), objective t_j bounded twice (w from the
    ``integrand``: rho V_hat for thrust, F_w/A1 for power; both grow with F_w):
    t_j <= w_max q_j   and   t_j <= off_j + w_min q_j,  off_j >= mean((w - w_min) A2 V_hat),
    the second from int w q = int w A2 V_hat - int w (A2 V_hat - q) (exact where fully open).
    Cell means are bounded by means of sub-cell maxima (:data:`SUB_CELLS` per cell).
    """
    tank, rho = boat.tank, boat.water.density
    a1, cd = tank.plate_area, tank.discharge_coefficient
    a2 = math.pi * st.nozzle_radius_max**2
    a_in = a2 if tank.inlet_area is None else tank.inlet_area
    f_hi, f_lo, period = plate_force_extrema(boat, sea, speed, n)
    fs_hi, fs_lo, _ = plate_force_extrema(boat, sea, speed, n * SUB_CELLS)
    fs_hi, fs_lo = fs_hi.reshape(n, SUB_CELLS), fs_lo.reshape(n, SUB_CELLS)

    def v_hat(f):
        return cd * np.sqrt(2 * np.maximum(f, 0.0) / (rho * a1))

    def weight(f):
        return integrand.outflow_weight(f, v_hat(f), rho, a1)

    w_max, w_min = weight(f_hi), weight(f_lo)
    cap_out = (a2 * v_hat(fs_hi)).mean(axis=1)
    off = ((weight(fs_hi) - w_min[:, None]) * a2 * v_hat(fs_hi)).mean(axis=1)
    head = np.maximum(st.c_t_max * tank.stroke - fs_lo, 0.0)
    cap_in = (a_in * cd * np.sqrt(2 * head / (rho * a1))).mean(axis=1)
    c_in = integrand.inflow_cost(f_lo, rho, a1, speed)
    return {"w_max": w_max / n, "w_min": w_min / n, "off": off / n, "c_in": c_in / n,
            "cap_out": cap_out, "cap_in": cap_in,
            "vol": n * a1 * tank.stroke / period}  # sum_j q_j <= A1 H_t / dt


_MATRIX_PRM = ("w_max", "w_min", "off", "c_in", "cap_out", "cap_in")


@lru_cache(maxsize=8)
def _problem(k: int, n: int) -> tuple[cp.Problem, dict]:
    """Stacked LP for k speeds x n cells, parameters filled per call (DPP, compiled once)."""
    q, r = cp.Variable((k, n), nonneg=True), cp.Variable((k, n), nonneg=True)
    t = cp.Variable((k, n))
    prm = {name: cp.Parameter((k, n), name=name) for name in ("w_max", "w_min", "off", "c_in")}
    prm.update({name: cp.Parameter((k, n), nonneg=True, name=name)
                for name in ("cap_out", "cap_in")})
    prm["vol"] = cp.Parameter(k, nonneg=True, name="vol")
    rows = cp.sum(t, axis=1) - cp.sum(cp.multiply(prm["c_in"], r), axis=1)
    cons = [t <= cp.multiply(prm["w_max"], q), t <= prm["off"] + cp.multiply(prm["w_min"], q),
            q <= prm["cap_out"], r <= prm["cap_in"], cp.sum(q, axis=1) == cp.sum(r, axis=1),
            cp.sum(q, axis=1) <= prm["vol"]]
    prob = cp.Problem(cp.Maximize(cp.sum(rows)), cons)
    return prob, {"prm": prm, "rows": rows, "q": q}


@lru_cache(maxsize=1)
def _quiet_highs() -> None:
    """Create the process's first HiGHS instance with fd 1 muted (it prints a banner)."""
    try:
        import highspy
    except ImportError:  # pragma: no cover
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _solve(prob: cp.Problem) -> None:
    _quiet_highs()
    try:
        prob.solve(solver=cp.HIGHS)
    except (cp.error.SolverError, KeyError):  # pragma: no cover - HiGHS missing
        prob.solve(solver=cp.CLARABEL)
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise RuntimeError(f"bound LP: {prob.status}")


def lp_bound(boat: Boat, sea: Sea, speeds: np.ndarray, st: BoundSettings,
             integrand: str | LpIntegrand = "thrust", n: int = N_CELLS
             ) -> tuple[np.ndarray, np.ndarray]:
    """Upper bound of the ``integrand``'s mean (:data:`INTEGRANDS`: ``thrust`` N, ``power``
    W) at each speed (m/s), and stroke use (-)."""
    sea = regular_wave(sea)
    integrand = _integrand(integrand)
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    prob, h = _problem(len(speeds), n)
    cols = [_coefficients(boat, sea, float(u), st, integrand, n) for u in speeds]
    for name in _MATRIX_PRM:
        h["prm"][name].value = np.vstack([c[name] for c in cols])
    h["prm"]["vol"].value = np.array([c["vol"] for c in cols])
    _solve(prob)
    use = h["q"].value.sum(axis=1) / h["prm"]["vol"].value
    return np.asarray(h["rows"].value, dtype=float), use


def _feasible(boat: Boat, sea: Sea, grid: np.ndarray, st: BoundSettings, n: int
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T_ub >= R at each grid speed, T_ub (N), stroke use (-))."""
    t_ub, use = lp_bound(boat, sea, grid, st, "thrust", n)
    drag = np.array([float(resistance(boat, float(u))) for u in grid])
    return t_ub >= drag - 1e-9 * np.maximum(drag, 1.0), t_ub, use


def speed_bound(boat: Boat, sea: Sea, st: BoundSettings, n: int = N_CELLS,
                k: int = N_SPEEDS) -> BoundResult:
    """Upper bound of the cruise speed (m/s): the last U with T̄_ub(U) >= R(U).

    Also the bound on the speed reached from rest (``branch_speed_m_s``), by the rule that
    defines a cruise speed (:mod:`ocp.reach`): the period-averaged surge from rest ends at the
    first U where T(U) <= R(U); since T <= T̄_ub, it ends at or below the end of the first
    interval of U with T̄_ub(U) >= R(U) from the lower speed bound (rest). 0 if that interval is
    empty at rest (the boat cannot move); NaN if the lower speed bound, above rest, is already
    out of reach.
    """
    lo, hi = st.speed_bounds
    grid = np.linspace(lo, hi, k)
    ok, t_ub, use = _feasible(boat, sea, grid, st, n)
    solves = 1
    if not ok.any():  # no grid speed reaches R(U): nothing certified (NaN)
        return BoundResult("speed", math.nan, math.nan, math.nan, math.nan, solves, math.nan)

    def refine(a: float, b: float, _last: bool) -> tuple[float, float, float]:
        """Bisect [a (feasible), b (infeasible)] with single-speed LPs; returns b's data."""
        nonlocal solves
        t_b, s_b = math.nan, math.nan
        while b - a > BISECT_TOL:
            m = 0.5 * (a + b)
            f, t, sv = _feasible(boat, sea, np.array([m]), st, n)
            solves += 1
            if f[0]:
                a = m
            else:
                b, t_b, s_b = m, float(t[0]), float(sv[0])
        if not math.isfinite(t_b):
            _, t, sv = _feasible(boat, sea, np.array([b]), st, n)
            solves += 1
            t_b, s_b = float(t[0]), float(sv[0])
        return float(b), t_b, s_b

    last = int(np.nonzero(ok)[0][-1])
    if last == k - 1:
        u_g, t_g, s_g = float(grid[-1]), float(t_ub[-1]), float(use[-1])
    else:
        u_g, t_g, s_g = refine(grid[last], grid[last + 1], True)
    bad = np.nonzero(~ok)[0]
    if not ok[0]:
        u_b = 0.0 if lo == 0.0 else math.nan  # at rest: stays there; above: out of reach
    elif not bad.size:
        u_b = float(grid[-1])
    elif int(bad[0]) == last + 1:
        u_b = u_g
    else:
        u_b = refine(grid[bad[0] - 1], grid[bad[0]], False)[0]
    return BoundResult("speed", u_g, t_g, math.nan, s_g, solves, u_b)


def fixed_speed_bound(boat: Boat, sea: Sea, speed: float, st: BoundSettings,
                      integrand: str | LpIntegrand = "thrust", n: int = N_CELLS
                      ) -> BoundResult:
    """Upper bound of the ``integrand``'s mean (mean thrust N, plate power W) at a fixed
    speed (m/s), in the integrand's field of the result (``thrust_N``, ``power_W``)."""
    integrand = _integrand(integrand)
    val, use = lp_bound(boat, sea, np.array([speed]), st, integrand, n)
    values = {"thrust_N": math.nan, "power_W": math.nan, integrand.field: float(val[0])}
    return BoundResult(integrand.name, float(speed), values["thrust_N"], values["power_W"],
                       float(use[0]), 1, float(speed))


@dataclass(frozen=True)
class ConvexBound:
    """A bound an objective names (``Objective.bound``): how it is computed and where its
    value is (a field of :class:`BoundResult`)."""

    name: str
    field: str  #: attribute of :class:`BoundResult` holding the bound of the objective
    at_fixed_speed: bool  #: True: at the achieved fixed speed; False: bounds the speed
    compute: Callable[[Boat, Sea, float, BoundSettings], BoundResult]  #: (boat, sea, U, st)

    def value(self, result: BoundResult) -> float:
        """The bound of the objective's quantity in ``result``."""
        return float(getattr(result, self.field))


#: The bounds an objective can name, by name (``ocp.objectives.BOUND_KINDS`` lists the same).
BOUNDS: dict[str, ConvexBound] = {b.name: b for b in (
    ConvexBound("cruise_speed", "speed_m_s", False,
                lambda boat, sea, u, st: speed_bound(boat, sea, st)),
    ConvexBound("mean_thrust", "thrust_N", True,
                lambda boat, sea, u, st: fixed_speed_bound(boat, sea, u, st, "thrust")),
    ConvexBound("plate_power", "power_W", True,
                lambda boat, sea, u, st: fixed_speed_bound(boat, sea, u, st, "power")),
)}


def bound_for(objective: Objective) -> ConvexBound | None:
    """The convex bound of an objective (an ``ocp.objectives.Objective``), None when it has
    none (:func:`no_bound_note` says so); ValueError for a bound this module lacks."""
    if objective.bound is None:
        return None
    if objective.bound not in BOUNDS:
        raise ValueError(f"objective {objective.name!r} names the bound {objective.bound!r}, "
                         f"which studies/bound.py does not compute ({', '.join(BOUNDS)})")
    return BOUNDS[objective.bound]


def no_bound_note(objective: Objective) -> str:
    """Why no bound is reported for an objective without one ("" when it has one)."""
    if objective.bound is not None:
        return ""
    return f"no convex upper bound for the objective {objective.name} (none is defined for it)"


def diagnose(result: BoundResult) -> str:
    """One phrase on which constraint shapes the bound."""
    if result.stroke_use >= 0.999:
        return "stroke volume binds (A1 H_t per period)"
    return "orifice/pressure caps bind (stroke not full)"


def bound_applies(boat: Boat) -> tuple[bool, str]:
    """(True, "") if the relaxation above is a bound for ``boat``'s tank model, else (False,
    why). It rests on the quasi-steady force balance p A1 = F_w - c_t z_t - b_t z_t' with a
    spring neutral at z_t = 0 (step 2). Water columns (and a plate mass) store kinetic energy
    and, tuned by the spring, resonate: p then exceeds F_w+/A1 and the flows exceed step 3's
    caps; the tank water's inertia makes the plate force depend on z_t; a spring neutral above
    z_t = 0 pushes the plate out (c_t (z_t - z_n) < 0). None of these is inside the LP."""
    t = boat.tank
    why = []
    if t.inertial:
        why.append("water-column inertia (resonance with the spring)")
    if t.tank_water_inertia:
        why.append("tank-water inertia (plate force depends on z_t)")
    if t.spring_neutral > 0.0:
        why.append("spring neutral above z_t = 0")
    return (not why), "; ".join(why)

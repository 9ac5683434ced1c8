"""Parameters, bounds and initial guesses of the collocated OCP, and one solve call."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.dynamics import consistent_model, hydraulic_vector, sea_vector
from wave_actuator_ocp.models.hull import resolved_speed_max, steady_heave
from wave_actuator_ocp.models.layout import HYD

from .config import OcpConfig
from .objectives import get_objective
from .points import PARAM_NAMES, PRESSURE_UNIT
from .transcription import CT_UNIT, PeriodicNlp, Solution

#: Weight of the mid-stroke preference of z_t (a tie-breaker where c_t z_t has no effect), -.
ZT_REG = 1e-6

#: (the default c_t bounds, the paper variant's bounds in their place), N/m: the wide range
#: that tunes water columns is not the paper's (its plate has no columns to tune).
PAPER_C_T_DEFAULT = ((0.0, 5.0e7), (0.0, 5000.0))

GuessFn = Callable[[np.ndarray], dict[str, np.ndarray]]


def nlp_parameters(boat: Boat, sea: SeaState, config: OcpConfig, drag_area: float = 1.0
                   ) -> np.ndarray:
    """The NLP parameter vector (:data:`ocp.points.PARAM_NAMES`); the objective's scaling is
    that of ``config``'s objective and variant (:mod:`ocp.objectives`)."""
    obj_scale = get_objective(config.objective).scale(config.variant)
    t = boat.tank
    vals = {"b_t": t.damping, "C_dis": t.discharge_coefficient,
            "A_in_fixed": t.inlet_area_m2, "inlet_tied": 1.0 if t.inlet_area is None else 0.0,
            "eps": config.eps, "obj_scale": obj_scale, "u_reg": config.u_reg,
            "zt_reg": ZT_REG, "drag_area": drag_area,
            # the column lengths follow the radius decided where they are the geometric ones
            "L_out_tied": 1.0 if t.nozzle_length_m is None else 0.0,
            "L_in_tied": 1.0 if t.inlet_length_m is None else 0.0}
    vals.update(HYD.unpack(hydraulic_vector(t)))  # L_out, ..., z_n, h_0 by name
    sv = sea_vector(sea)
    vals.update(dict(zip(("A0", "omega", "k", "cos_phi"), sv)))
    return np.array([float(vals[n]) for n in PARAM_NAMES])


def max_head_speed(sea: SeaState, margin: float = 0.95) -> float:
    """Largest speed (m/s) keeping omega_e > 0 (only binding in following seas)."""
    c = sea.cos_heading
    return np.inf if c <= 1e-12 else margin * sea.omega / (sea.wavenumber * c)


def grid_tau(nlp: PeriodicNlp, durations: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """tau at interval starts (n,) and at collocation points (n, d) for given stage durations."""
    if durations is None:  # the fixed uniform mesh of PeriodicNlp
        counts = np.array([n for n, _ in nlp.stages], dtype=float)
        durations = counts / counts.sum()
    durations = np.asarray(durations, dtype=float)
    starts, cols = [], []
    t0 = 0.0
    for (n, _), d in zip(nlp.stages, durations):
        h = d / n
        for i in range(n):
            starts.append(t0 + i * h)
            cols.append(t0 + (i + nlp.col.tau[1:]) * h)
        t0 += d
    return np.array(starts), np.array(cols)


@dataclass
class ScalarDecisions:
    """The NLP's scalar decision variables, speed (m/s), c_t (N/m) and nozzle radius (m):
    start values and bounds (equal bounds fix one)."""

    speed: float
    c_t: float
    radius: float
    speed_bounds: tuple[float, float]
    c_t_bounds: tuple[float, float]
    radius_bounds: tuple[float, float]

    def __post_init__(self) -> None:
        # start values inside their bounds: a solution read back from IPOPT may lie up to its
        # bound relaxation (1e-8 relative) outside, e.g. c_t = -0.1 N/m at a lower bound of 0,
        # which a Tank (c_t >= 0) rejects
        for name in ("speed", "c_t", "radius"):
            lo, hi = getattr(self, name + "_bounds")
            setattr(self, name, float(min(max(getattr(self, name), lo), hi)))


def scalar_decisions(boat: Boat, sea: SeaState, config: OcpConfig, speed: float,
                     fixed_speed: bool) -> ScalarDecisions:
    """Start values and bounds of speed, c_t and nozzle radius for ``config``: the speed fixed
    at ``speed`` or free in the configured range (below :func:`max_head_speed` and the
    speed up to which the hull resolves the encounter frequency,
    :func:`models.hull.resolved_speed_max`), c_t free in
    its bounds, the nozzle free only when optimised (consistent variant)."""
    r = boat.tank.nozzle_radius
    rb = config.nozzle_bounds if config.optimize_nozzle and config.variant == "consistent" \
        else (r, r)
    if fixed_speed:
        sb = (speed, speed)
    else:
        sb = (config.speed_bounds[0], min(config.speed_bounds[1], max_head_speed(sea),
                                          resolved_speed_max(boat.hull, sea)))
    ctb = config.c_t_bounds
    if config.variant == "paper" and ctb == PAPER_C_T_DEFAULT[0]:
        ctb = PAPER_C_T_DEFAULT[1]  # the paper's massless plate: its own c_t range
    return ScalarDecisions(speed, boat.tank.stiffness, r, sb, ctb, rb)


def bounds_and_guess(nlp: PeriodicNlp, decisions: ScalarDecisions, guess: GuessFn,
                     durations: np.ndarray | None = None,
                     control_bounds: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
                     | None = None, duration_window: float = 1.0
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lbx, ubx, x0). ``guess(tau)`` returns the model's states, 'w' and 'u_out'/'u_in'
    ('gate' for the paper variant) at the phases 2 pi tau. Stage durations may move by
    ``duration_window`` (tau) from ``durations``."""
    n = nlp.n_x
    lbx, ubx, x0 = np.full(n, -np.inf), np.full(n, np.inf), np.zeros(n)
    m = nlp.model
    names = m.state_names
    st_lo = {"z": -20.0, "z_dot": -50.0, "zt": 0.0, "V_out": 0.0, "V_in": 0.0}
    st_hi = {"z": 20.0, "z_dot": 50.0, "zt": m.stroke, "V_out": 50.0, "V_in": 50.0}
    lo = np.array([st_lo[k] for k in names])
    hi = np.array([st_hi[k] for k in names])
    starts, cols = grid_tau(nlp, durations)
    gs = guess(starts)
    gc = guess(cols.ravel())
    ix, ixc = nlp.index("X"), nlp.index("Xc")
    for r, k in enumerate(names):
        lbx[ix[:, r]], ubx[ix[:, r]] = lo[r], hi[r]
        lbx[ixc[:, r]], ubx[ixc[:, r]] = lo[r], hi[r]
        x0[ix[:, r]] = gs[k]
        x0[ixc[:, r]] = gc[k]
    if m.n_z:
        iz = nlp.index("Z")
        alg_hi = {"w": 100.0, "p": 1e3, "a_out": 1e4, "a_in": 1e4}
        alg_unit = {"p": PRESSURE_UNIT}
        for r, k in enumerate(m.alg_names):
            lbx[iz[:, r]], ubx[iz[:, r]] = -alg_hi[k], alg_hi[k]
            x0[iz[:, r]] = gc[k] / alg_unit.get(k, 1.0)
    if m.inertial and not m.boat.tank.closes_instantly:
        _close_at_rest(nlp, lbx, ubx, x0)
    iu = nlp.index("U")
    if iu.size:
        ist = [s for s, (nn, _) in enumerate(nlp.stages) for _ in range(nn)]
        mask = np.array([nlp.stages[s][1] is None for s in ist])
        ustarts = starts[mask]
        gu = guess(cols[mask].mean(axis=1))
        cnames = ("u_out", "u_in") if m.variant == "consistent" else ("gate",)
        ulo, uhi = (np.zeros((len(ustarts), m.n_u)), np.ones((len(ustarts), m.n_u))) \
            if control_bounds is None else control_bounds(ustarts)
        for r, k in enumerate(cnames):
            lbx[iu[:, r]], ubx[iu[:, r]] = ulo[:, r], uhi[:, r]
            x0[iu[:, r]] = np.clip(gu[k], ulo[:, r], uhi[:, r])
    for grp, val, (blo, bhi), scale in (
            ("speed", decisions.speed, decisions.speed_bounds, 1.0),
            ("ct", decisions.c_t, decisions.c_t_bounds, CT_UNIT),
            ("radius", decisions.radius, decisions.radius_bounds, 1.0)):
        i = nlp.index(grp)[0, 0]
        lbx[i], ubx[i] = blo / scale, bhi / scale
        x0[i] = np.clip(val, blo, bhi) / scale
    if nlp.free_durations:
        idur = nlp.index("dur")[0]
        lbx[idur] = np.maximum(0.0, durations - duration_window)
        ubx[idur] = np.minimum(1.0, durations + duration_window)
        x0[idur] = durations
    return lbx, ubx, x0


def _close_at_rest(nlp: PeriodicNlp, lbx: np.ndarray, ubx: np.ndarray, x0: np.ndarray
                   ) -> None:
    """A fixed-opening stage that shuts a valve starts with that valve's column at rest: a
    commanded closure only takes effect at zero flow (the simulator's rule), so the polish
    closes each valve where its flow has stopped."""
    ix = nlp.index("X")
    names = nlp.model.state_names
    k = 0
    prev = nlp.stages[-1][1]
    for n_int, fixed in nlp.stages:
        if fixed is not None:
            for j, name in enumerate(("V_out", "V_in")):
                if fixed[j] == 0.0 and (prev is None or prev[j] != 0.0):
                    col = ix[k, names.index(name)]
                    lbx[col] = ubx[col] = x0[col] = 0.0
        prev = fixed
        k += n_int


def fill_running_sum(nlp: PeriodicNlp, x0: np.ndarray, p: np.ndarray) -> np.ndarray:
    """x0 with the running thrust integrals S consistent with the rest of the guess."""
    ev = nlp.evaluate(x0, p)
    i_t = nlp.model.outputs.index(nlp.model.thrust_output)
    from .transcription import THRUST_SCALE
    contrib = (ev["weights"] * np.asarray(ev["y"])[i_t]).reshape(-1, nlp.degree).sum(axis=1)
    x = x0.copy()
    x[nlp.index("S")[:, 0]] = np.cumsum(contrib) * THRUST_SCALE
    return x


def analytic_guess(boat: Boat, sea: SeaState, speed: float, c_t: float, radius: float,
                   schedule, zt_level: float | None = None) -> GuessFn:
    """Quasi-steady guess: hull in closed-form steady state, z_t at mid-stroke, w from the
    exact orifice law with the schedule's openings (used when no simulation is given)."""
    we = sea.encounter_frequency(speed)
    zt0 = 0.5 * boat.tank.stroke if zt_level is None else zt_level
    model = consistent_model(boat)
    b2 = boat.with_tank(stiffness=c_t, nozzle_radius=radius)
    from wave_actuator_ocp.models.dynamics import tank_vector  # local: a light module import
    dv = tank_vector(b2.tank)
    hv = hydraulic_vector(b2.tank)
    sv = sea_vector(sea)

    def fn(tau: np.ndarray) -> dict[str, np.ndarray]:
        th = 2.0 * np.pi * np.asarray(tau, dtype=float)
        z, zd, _ = steady_heave(boat.hull, sea.amplitude, we, th, sea.omega, sea.cos_heading)
        uo, ui = schedule.sample(th)
        x = np.vstack([z, zd, np.full_like(z, zt0), th, np.full_like(z, speed)])
        u = np.vstack([uo, ui])
        _, y = model.rhs.map(len(th))(x, u, sv, dv, hv, 0.0, 0.0)
        y = np.asarray(y)
        out = {k: y[model.output_index(k)] for k in ("w", "p", "V_out", "V_in")}
        out.update({"z": z, "z_dot": zd, "zt": np.full_like(z, zt0), "u_out": uo,
                    "u_in": ui, "gate": uo, "a_out": 0.0 * z, "a_in": 0.0 * z})
        return out

    return fn


def run(nlp: PeriodicNlp, p: np.ndarray, bounds: tuple[np.ndarray, np.ndarray, np.ndarray],
        config: OcpConfig, thrust_lb: float, warm: Solution | None = None,
        fill: bool = True) -> Solution:
    """One IPOPT solve with the configuration's options (warm from ``warm`` when given).
    ``fill`` makes the running thrust sums of the guess consistent with it."""
    lbx, ubx, x0 = bounds
    if fill:
        x0 = fill_running_sum(nlp, x0, p)
    if warm is not None:
        return nlp.solve(p, lbx, ubx, warm.x, thrust_lb, warm.lam_x, warm.lam_g,
                         config.max_iter, config.tol, config.print_level,
                         config.solver_options)
    return nlp.solve(p, lbx, ubx, x0, thrust_lb, max_iter=config.max_iter, tol=config.tol,
                     print_level=config.print_level, solver_options=config.solver_options)

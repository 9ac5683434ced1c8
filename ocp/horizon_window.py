"""One window of the non-causal optimum: the horizon OCP along a given path of the boat.

The boat's path x(t) and speed U(t) over the window [t_a, t_a + n h] are given (time series:
the path the boat ran under the current schedule, with surge). The forcing at the boat along
that path is the superposition of the components at the encounter phases the path gives
(:class:`simulation.irregular._Forcing`, the transfer re-evaluated at the path's speed every
``CHUNK_STEPS`` steps, exactly as the simulator does), and the thrust is the model's
rho Q V_j - rho Q_in U(t) at the path's speed. The openings u_out, u_in in [0, 1] are free and
piecewise constant on n intervals of length h (the simulator's control step); the plate z_t
follows the model's ``forced_smooth`` form by Radau collocation of degree d with the orifice
velocity w algebraic; 0 <= z_t <= H_t; z_t(t_a) is the state the window starts from; and
z_t is capped at given interval boundaries (``caps``: the plate no lower than a reference's,
i.e. the stored volume A1 (H_t - z_t) at least the reference's there). The objective is the
mean thrust over the window (with U(t) given, R(U(t)) is fixed, so the mean of thrust - R is
the same problem). Each interval couples to its neighbours only; a cap is one more row on one
variable: the KKT matrix stays banded and IPOPT's sparse factorisation costs O(n).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from wave_actuator_ocp.models.dynamics import consistent_model, require_quasi_steady_tank, \
    tank_vector
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import DEFAULT_MAX_UNRESOLVED_ENERGY, resolve_irregular
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.waves import Sea

from .collocation import collocation
from .horizon_nlp import banded_nlp, create_solver, initial_guess, interval_layout, \
    pack_parameters, solve_banded, variable_bounds


@dataclass
class WindowSolution:
    """One window's optimum: openings per interval, z_t at the interval boundaries, figures."""

    t0_s: float
    h_s: float
    intervals: int
    degree: int
    mean_thrust_N: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    build_time_s: float
    variables: int
    outlet: np.ndarray
    inlet: np.ndarray
    zt: np.ndarray  #: n + 1 values, m
    extra: dict = field(default_factory=dict)


@lru_cache(maxsize=6)
def _window_solver(model, tank: tuple, stroke: float, n: int, d: int, h: float,
                   caps: tuple[int, ...], max_iter: int, tol: float) -> tuple[ca.Function, float]:
    """(NLP solver, build time s); p = [U (d x n), forcing (7 x d n), z_t(0), cap values]
    (:func:`ocp.horizon_nlp.banded_nlp`, U at every collocation point)."""
    t0 = time.perf_counter()
    nlp = banded_nlp(model, tank, n, d, h, True, 1 + len(caps), "window_interval")
    Z0, z_end_all = nlp.z_start, nlp.z_end
    cont = Z0[1:] - z_end_all[:n - 1]  # continuity; z_t(T) is the last interval's end
    zb = ca.horzcat(Z0, z_end_all[n - 1])  # z_t at the n + 1 boundaries
    cap_rows = [zb[c] - nlp.end(1 + i) for i, c in enumerate(caps)]
    g = ca.vertcat(ca.vec(nlp.rows), ca.vec(cont), z_end_all[n - 1], Z0[0] - nlp.end(0),
                   *cap_rows)
    solver = create_solver("window", nlp, g, max_iter, tol)
    return solver, time.perf_counter() - t0


def solve_window(boat: Boat, forcing: np.ndarray, speeds: np.ndarray, h: float, zt0: float,
                 caps: dict[int, float] | None = None, t0_s: float = 0.0, degree: int = 3,
                 guess_openings: np.ndarray | None = None, guess_zt: np.ndarray | None = None,
                 max_iter: int = 500, tol: float = 1e-8, fixed_openings: np.ndarray | None = None
                 ) -> WindowSolution:
    """Maximise the mean thrust over one window (module text).

    Parameters
    ----------
    forcing : (7, n, d) array
        zeta, zeta', zeta'', z, z', z'', F_w at the collocation points (m, m/s, m/s^2, N).
    speeds : (n, d) array
        The boat's speed at the collocation points, m/s.
    h : float
        Interval length, s.
    zt0 : float
        z_t at the window's start, m.
    caps : dict
        boundary index (0..n) -> upper bound on z_t there, m.
    guess_openings : (n, 2) array, optional
        Start point of the openings (e.g. the reference run's); ``guess_zt`` (n + 1) its z_t.
    fixed_openings : (n, 2) array, optional
        Openings imposed (the model's response to a given schedule: a check of the
        transcription against the simulator).
    """
    require_quasi_steady_tank(boat.tank, "the horizon OCP")
    F = np.asarray(forcing, dtype=float)
    if F.ndim != 3 or F.shape[0] != 7 or F.shape[2] != degree:
        raise InputError("forcing", f"an array (7, n, {degree})", F.shape)
    n, d = F.shape[1], degree
    if n < 1:
        raise InputError("intervals", ">= 1", n)
    caps = dict(caps or {})
    keys = tuple(sorted(caps))
    if any(not 0 <= c <= n for c in keys):
        raise InputError("caps", f"boundary indices in [0, {n}]", keys)
    stroke, a1 = boat.tank.stroke, boat.tank.plate_area
    solver, build = _window_solver(consistent_model(boat), tuple(tank_vector(boat.tank)),
                                   stroke, n, d, float(h), keys, max_iter, tol)
    U = np.asarray(speeds, dtype=float).reshape(n, d)
    prm = pack_parameters(U, F, [zt0, *(caps[c] for c in keys)])
    nv = interval_layout(d).size
    lbx, ubx = variable_bounds(n, d, stroke, fixed_openings)
    if fixed_openings is not None:
        guess_openings = fixed_openings
    if guess_zt is not None:
        zg = np.clip(np.asarray(guess_zt, dtype=float), 0.0, stroke)
        tau = collocation(d, "radau").tau[1:]
        z_start, z_points = zg[:-1], zg[:-1] + np.outer(tau, np.diff(zg))
    else:
        z_start, z_points = zt0, zt0
    x0 = initial_guess(F, boat.water.density, a1, z_start, z_points, guess_openings)
    ng = solver.size1_out("g")
    lbg, ubg = np.zeros(ng), np.zeros(ng)
    ie = ng - 2 - len(keys)  # the row of z_t(T): within the stroke
    lbg[ie], ubg[ie] = 0.0, stroke
    lbg[ng - len(keys):] = -np.inf
    out = solve_banded(solver, x0, prm, lbx, ubx, lbg, ubg, n, d)
    zt = np.append(out.x[interval_layout(d).index("z0")], out.g[ie])
    return WindowSolution(t0_s, float(h), n, d, out.mean_thrust_N, out.status, out.success,
                          out.iterations, out.solve_time_s, build, nv * n, out.outlet,
                          out.inlet, zt)


def forcing_on_path(boat: Boat, sea: Sea, t_steps: np.ndarray, x_steps: np.ndarray,
                    u_steps: np.ndarray, degree: int = 3, block_steps: int | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(forcing (7, n, d), speeds (n, d)) at the Radau points of the n = len(t_steps) - 1
    steps of a path given at the step boundaries (t s, x m, U m/s): x between them by cubic
    Hermite interpolation on (x, U), U linearly; the heave transfer at the path's speed at
    the start of each block of ``block_steps`` steps (the simulator's chunks). ``sea`` is the
    sea as the hull meets it (its callers cut it to the range the hull resolves first:
    :func:`models.hull.resolve_irregular`)."""
    from wave_actuator_ocp.simulation.irregular import CHUNK_STEPS, _Forcing
    block = CHUNK_STEPS if block_steps is None else int(block_steps)
    t = np.asarray(t_steps, dtype=float)
    pos = np.asarray(x_steps, dtype=float)
    vel = np.asarray(u_steps, dtype=float)
    n = t.size - 1
    tau = collocation(degree, "radau").tau[1:]
    h = np.diff(t)
    s = tau[None, :]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    hh = h[:, None]
    xc = h00 * pos[:-1, None] + h10 * hh * vel[:-1, None] + h01 * pos[1:, None] \
        + h11 * hh * vel[1:, None]
    uc = vel[:-1, None] + s * (vel[1:, None] - vel[:-1, None])
    tc = t[:-1, None] + s * hh
    f = _Forcing(boat, sea.components)
    out = np.empty((7, n, degree))
    for b0 in range(0, n, block):
        b1 = min(n, b0 + block)
        f.set_speed(float(vel[b0]))
        out[:, b0:b1, :] = f(tc[b0:b1].ravel(), xc[b0:b1].ravel(),
                             uc[b0:b1].ravel()).reshape(7, b1 - b0, degree)
    return out, uc


@dataclass
class WindowedSolution:
    """The windows of :func:`solve_windowed` stitched: openings per interval, z_t."""

    outlet: np.ndarray
    inlet: np.ndarray
    zt: np.ndarray
    windows: list[WindowSolution]
    success: bool

    @property
    def solve_time_s(self) -> float:
        return sum(w.solve_time_s for w in self.windows)

    @property
    def iterations(self) -> list[int]:
        return [w.iterations for w in self.windows]


def solve_windowed(boat: Boat, sea: Sea, speed: float, horizon_s: float, intervals: int,
                   window: int, overlap: int = 0, zt0: float | None = None, degree: int = 3,
                   max_iter: int = 500,
                   max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY
                   ) -> WindowedSolution:
    """The horizon OCP at a held ``speed`` (m/s, x = U t) over [0, horizon_s] in overlapping
    windows of ``window`` intervals planned ``overlap`` intervals further: each window starts
    from the previous one's z_t at its kept end, and the stored volume at its kept end and at
    its overlap's end is at least the start's (z_t <= z_t(0)). One window covering the horizon
    is :func:`ocp.horizon.solve_horizon` with z_t(T) <= z_t(0) (= where the cap is active).
    A BEM hull meets the sea cut to the frequencies it resolves at ``speed``, as there."""
    if intervals < 1 or window < 1 or overlap < 0:
        raise InputError("window", "intervals >= 1, window >= 1, overlap >= 0",
                         (intervals, window, overlap))
    sea, _ = resolve_irregular(boat.hull, sea, speed, max_unresolved_energy)
    h = horizon_s / intervals
    z0 = 0.5 * boat.tank.stroke if zt0 is None else float(zt0)
    out, inl, zt = np.empty(intervals), np.empty(intervals), np.empty(intervals + 1)
    zt[0] = z0
    sols: list[WindowSolution] = []
    i = 0
    while i < intervals:
        keep = min(window, intervals - i)
        n = keep + overlap
        t = (i + np.arange(n + 1)) * h
        F, U = forcing_on_path(boat, sea, t, speed * t, np.full(n + 1, speed), degree)
        caps = {keep: z0} if keep == n else {keep: z0, n: z0}
        sol = solve_window(boat, F, U, h, float(zt[i]), caps, t0_s=t[0], degree=degree,
                           max_iter=max_iter)
        sols.append(sol)
        out[i:i + keep], inl[i:i + keep] = sol.outlet[:keep], sol.inlet[:keep]
        zt[i + 1:i + keep + 1] = sol.zt[1:keep + 1]
        i += keep
    return WindowedSolution(out, inl, zt, sols, all(s.success for s in sols))

"""Exact evaluation of the ``paper`` variant's OCP objective on a fine phase grid.

The paper-variant OCP models the regime Tables 3-6 settle in: the plate has reached its stop
(z_t = H_t, reached within the first crests since z_t only grows while the outlet is open) and,
under the best reading (docs/model.md §4a), F_r keeps the value F_w - c_t H_t there while the
outlet is open. So F_r = gate * max(F_w - c_t H_t, 0) with F_w = m (zeta'' - z''), the hull in
its harmonic steady state at the forcing speed, and V_drag = sqrt(2 F_r / (rho C)) (Eq. 26). The
objective is the crest mean of V_drag (Eq. 29 over [t_A, t_B], theta in [0, pi]); the outlet
is only credited on the crest. Nothing here uses the collocation equations.
"""
from __future__ import annotations

import math

import numpy as np

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.dynamics import tank_vector, paper_model, sea_vector
from wave_actuator_ocp.models.hull import steady_heave

from wave_actuator_ocp.simulation.valves import PhaseSchedule


def paper_signals(boat: Boat, sea: SeaState, speed0: float, drag_area: float,
                  theta: np.ndarray, gate: np.ndarray) -> dict[str, np.ndarray]:
    """F_w, F_net, F_r (N) and V_drag (m/s) at phases ``theta`` with the plate on its stop."""
    model = paper_model(boat)
    we = sea.encounter_frequency(speed0)
    z, zd, _ = steady_heave(boat.hull, sea.amplitude, we, theta)
    n = len(theta)
    x = np.vstack([z, zd, np.full(n, boat.tank.stroke), theta])
    _, y = model.rhs.map(n)(x, np.asarray(gate, float)[None, :], 1.0, 0.0, 0.0,
                            sea_vector(sea), tank_vector(boat.tank), speed0, 0.0, 1.0,
                            drag_area)
    y = np.asarray(y)
    return {k: y[model.output_index(k)] for k in ("Fw", "F_net", "F_r", "V_drag")}


def crest_mean_drag_speed(boat: Boat, sea: SeaState, speed0: float, drag_area: float,
                          schedule: PhaseSchedule, samples: int = 20000) -> float:
    """Crest mean of V_drag (m/s) under ``schedule``'s outlet (midpoint rule on the crest)."""
    theta = (np.arange(samples) + 0.5) * math.pi / samples
    gate, _ = schedule.sample(theta)
    return float(np.mean(paper_signals(boat, sea, speed0, drag_area, theta, gate)["V_drag"]))


def crest_mean_jet_force(boat: Boat, sea: SeaState, speed0: float, drag_area: float,
                         schedule: PhaseSchedule, samples: int = 20000) -> float:
    """Crest mean of F_r (N) under ``schedule``'s outlet."""
    theta = (np.arange(samples) + 0.5) * math.pi / samples
    gate, _ = schedule.sample(theta)
    return float(np.mean(paper_signals(boat, sea, speed0, drag_area, theta, gate)["F_r"]))


def force_window(boat: Boat, sea: SeaState, speed0: float, samples: int = 20000
                 ) -> list[tuple[float, float]]:
    """Phase arcs (rad) within the crest where F_net = F_w - c_t H_t > 0: where an open outlet
    produces a jet (the switching function of the gate)."""
    theta = np.linspace(0.0, math.pi, samples + 1)
    fnet = paper_signals(boat, sea, speed0, 1.0, theta, np.ones_like(theta))["F_net"]
    pos = fnet > 0.0
    arcs, start = [], None
    for i, p in enumerate(pos):
        if p and start is None:
            start = _crossing(theta, fnet, i) if i > 0 else 0.0
        if not p and start is not None:
            arcs.append((start, _crossing(theta, fnet, i)))
            start = None
    if start is not None:
        arcs.append((start, math.pi))
    return arcs


def _crossing(theta: np.ndarray, f: np.ndarray, i: int) -> float:
    """Linear zero crossing of f between samples i-1 and i."""
    a, b = f[i - 1], f[i]
    return float(theta[i - 1] + (theta[i] - theta[i - 1]) * a / (a - b)) if a != b \
        else float(theta[i])

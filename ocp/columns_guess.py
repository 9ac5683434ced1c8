"""Initial guess of the water-column OCP: a tuned spring and the trough rule.

With water columns the plate, the spring and the columns form an oscillator
(:func:`tuned_stiffness`). The relaxed OCP starts from the periodic orbit of the trough rule
(outlet open while the hull falls through the trough, inlet on the crest: the quasi-steady
optimum's structure) with the spring that tunes that oscillator to the encounter frequency,
simulated with the event-driven simulator; the paper rule (outlet on the crest) gives almost
no flow in the consistent model and is a poor start.
"""
from __future__ import annotations

import math

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.waves import Sea
from wave_actuator_ocp.simulation.valves import PhaseSchedule


def column_mass(boat: Boat) -> float:
    """Mass (kg) of plate plus one water column referred to the plate, averaged over the two
    valves (each is open for about half the period): m_p + rho A1^2 (L_out/A2 + L_in/A_in)/2."""
    t, rho = boat.tank, boat.water.density
    return t.plate_mass_kg + 0.5 * rho * t.plate_area**2 * (
        t.nozzle_column_length / t.nozzle_area + t.inlet_column_length / t.inlet_area_m2)


def tuned_stiffness(boat: Boat, omega_e: float) -> float:
    """c_t (N/m) that puts the plate-column oscillator's resonance at ``omega_e`` (rad/s)."""
    return column_mass(boat) * omega_e**2


def trough_rule() -> PhaseSchedule:
    """Outlet open over the trough half of the wave phase, inlet over the crest half."""
    return PhaseSchedule((0.0, math.pi), (0.0, 1.0), (1.0, 0.0))


def column_guess_state(boat: Boat, sea: Sea, speed: float, c_t_bounds: tuple[float, float],
                       c_t: float | None = None):
    """(c_t, periodic state) of the trough rule with the tuned (or given) spring at ``speed``,
    or (c_t, None) if the simulation fails."""
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    if c_t is None:
        c_t = tuned_stiffness(boat, sea.encounter_frequency(speed))
    c_t = min(max(c_t, c_t_bounds[0]), c_t_bounds[1])
    try:
        st = periodic_steady_state(boat.with_tank(stiffness=c_t), sea, speed, trough_rule(),
                                   samples=200)
    except RuntimeError:
        return c_t, None
    return c_t, st


#: Samples per period of the orbit from which the effective timing is read.
EFFECTIVE_SAMPLES = 2000


def effective_timing(boat: Boat, sea: Sea, speed: float, schedule: PhaseSchedule):
    """(timing, periodic state) actually in effect for ``schedule`` at ``speed``: with water
    columns a check valve holds an open valve shut against an adverse pressure, and with
    closures at rest a commanded closure waits for the flow to stop (instant closures take
    effect at once). The polish starts from that timing and orbit (None if the simulation
    fails)."""
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    try:
        st = periodic_steady_state(boat, sea, speed, schedule, samples=EFFECTIVE_SAMPLES)
    except RuntimeError:
        return None
    return timing_in_effect(st), st


def timing_in_effect(state):
    """The valve timing (:class:`ocp.bangbang.Timing`) in effect on a periodic orbit: each
    valve open while it passes flow (``u_*_eff``), read on :data:`EFFECTIVE_SAMPLES`
    phases."""
    import numpy as np

    from . import bangbang as bb
    tau = state.t / state.period_s
    grid = (np.arange(EFFECTIVE_SAMPLES) + 0.5) / EFFECTIVE_SAMPLES
    ctrl = np.column_stack([np.interp(grid, tau, state.outputs[k]) for k in
                            ("u_out_eff", "u_in_eff")])
    return bb.timing_from_relaxed((ctrl >= 0.5).astype(float))

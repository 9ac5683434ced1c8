"""The tank's reaction on the hull, which the one-way coupling leaves out (docs/model.md §4c).

The hull's heave equation (§3) is solved without the tank: the plate and the tank water ride
with the hull (their inertia enters the plate's force balance as F_i = (m_p + rho A1 h) z''),
but the hull does not feel them. Summing the plate's, the tank water's and the hull's
equations, the internal forces (tank pressure on the top face, spring and damper) cancel and
the coupled heave equation reads

    (m + m_p + rho A1 h) z'' + m_p z_t'' = F_hull,

so the one-way coupling omits on the hull the force

    F_omit = (m_p + rho A1 h) z'' + m_p z_t''   (N),   h = H_t - z_t + h_0.

By the plate's own force balance it is also F_w - p A1 - b_t z_t' - c_t (z_t - z_n): the plate
force minus what the plate passes on to the hull through the tank water and the spring
(:func:`omitted_force` checks the two against each other).
"""
from __future__ import annotations

import numpy as np

from . import hull as hull_eqs
from .parameters import Boat
from .tank import water_height
from .waves import Sea, regular_wave


def plate_relative_acceleration(boat: Boat, outputs: dict[str, np.ndarray]) -> np.ndarray:
    """z_t'' = (A2 V_out' - A_in V_in') / A1 (m/s^2) from the simulator's outputs ``a_out``,
    ``a_in`` (the column accelerations, m/s^2; zero on a stop or with a shut valve)."""
    t = boat.tank
    return (t.nozzle_area * np.asarray(outputs["a_out"])
            - t.inlet_area_m2 * np.asarray(outputs["a_in"])) / t.plate_area


def omitted_force(boat: Boat, outputs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The force the one-way coupling omits on the hull, along an orbit (N).

    Parameters
    ----------
    boat : Boat
        The boat the outputs are of (water-column tank: ``a_out``, ``a_in`` are states' rates).
    outputs : dict of numpy.ndarray
        Simulator outputs (simulation/consistent.py): ``F_inertial`` (= (m_p + rho A1 h) z'',
        N), ``a_out``, ``a_in`` (m/s^2), ``Fw``, ``p``, ``zt_dot``, ``zt`` and ``spring_power``
        (for the check).

    Returns
    -------
    dict
        ``inertial`` (m_p + rho A1 h) z'' (N), ``relative`` m_p z_t'' (N), ``total`` their sum
        (N) and ``transmitted`` F_w - p A1 - b_t z_t' - c_t (z_t - z_n) (N), which equals
        ``total`` by the plate's force balance.
    """
    t = boat.tank
    inertial = np.asarray(outputs["F_inertial"], dtype=float)
    relative = t.plate_mass_kg * plate_relative_acceleration(boat, outputs)
    spring = t.stiffness * (np.asarray(outputs["zt"]) - t.spring_neutral)
    transmitted = (np.asarray(outputs["Fw"]) - np.asarray(outputs["p"]) * t.plate_area
                   - t.damping * np.asarray(outputs["zt_dot"]) - spring)
    return {"inertial": inertial, "relative": relative, "total": inertial + relative,
            "transmitted": transmitted}


def half_range(values: np.ndarray) -> float:
    """(max - min) / 2 of a periodic signal: its amplitude (units of ``values``)."""
    v = np.asarray(values, dtype=float)
    return 0.5 * float(np.max(v) - np.min(v))


def reaction_ratios(boat: Boat, sea: Sea, speed: float, outputs: dict[str, np.ndarray],
                    means: dict[str, float] | None = None) -> dict[str, float]:
    """Amplitudes of the omitted force against the hull's heave force, over one period.

    Parameters
    ----------
    boat, sea : Boat, Sea
        The boat and the regular wave of the orbit.
    speed : float
        Forward speed of the orbit, m/s (sets the encounter frequency).
    outputs : dict of numpy.ndarray
        The sampled period of a periodic orbit (``PeriodicState.outputs``: uniform samples
        over one period, both ends included).
    means : dict, optional
        Its exact period means (``PeriodicState.means``); without them the mean inertia power
        is the trapezoidal mean of the samples.

    Returns
    -------
    dict
        ``omitted_N`` (amplitude of F_omit), ``inertial_N``, ``relative_N`` (its two parts),
        ``hull_inertia_N`` (amplitude of m z''), ``excitation_N`` (|X| A0, the hull's heave
        wave force), ``ratio_to_hull_inertia`` and ``ratio_to_excitation`` (-),
        ``tank_mass_kg`` (m_p + rho A1 h at the mean h), ``hull_mass_kg`` and
        ``heave_ratio_with_tank_mass`` (-): the closed-form heave amplitude with the tank's
        mass added to the hull's over the one without, the first-order effect of the
        reaction on the hull's motion; ``inertia_power_W`` (the period mean of
        -(m_p + rho A1 h) z'' z_t', the work the hull frame does on the plate, which the
        one-way hull does not pay for), ``hull_radiated_power_W`` (B33 w_e^2 |z|^2 / 2, the
        power the heaving hull exchanges with the sea) and their ratio
        ``inertia_power_over_radiated`` (-).
    """
    sea = regular_wave(sea)
    hull, t, rho = boat.hull, boat.tank, boat.water.density
    f = omitted_force(boat, outputs)
    we = sea.encounter_frequency(speed)
    x = hull_eqs.excitation(hull, we, sea.omega, sea.cos_heading)
    zt = np.asarray(outputs["zt"], dtype=float)[:-1]  # one period, its end not twice
    h_mean = float(np.mean(water_height(t.stroke, zt, t.tank_header_m)))
    m_tank = t.plate_mass_kg + (rho * t.plate_area * h_mean if t.tank_water_inertia else 0.0)
    a, b = hull_eqs.radiation(hull, we)
    c, m = hull.stiffness, hull.mass
    heave_ratio = abs((c - (m + a) * we**2 + 1j * b * we)
                      / (c - (m + m_tank + a) * we**2 + 1j * b * we))
    omitted = half_range(f["total"])
    inertia = hull.mass * half_range(outputs["z_ddot"])
    excitation = abs(complex(x)) * sea.amplitude
    if means is not None:
        p_inertia = float(means["inertia_power"])
    else:
        # uniform samples over one period, both ends included: the trapezoidal mean
        p_inertia = float(np.mean(np.asarray(outputs["inertia_power"])[:-1]))
    p_radiated = 0.5 * float(b) * (we * half_range(outputs["z"]))**2
    return {"omitted_N": omitted, "inertial_N": half_range(f["inertial"]),
            "relative_N": half_range(f["relative"]), "hull_inertia_N": inertia,
            "excitation_N": excitation, "ratio_to_hull_inertia": omitted / inertia,
            "ratio_to_excitation": omitted / excitation, "tank_mass_kg": m_tank,
            "hull_mass_kg": float(m), "heave_ratio_with_tank_mass": float(heave_ratio),
            "inertia_power_W": p_inertia, "hull_radiated_power_W": p_radiated,
            "inertia_power_over_radiated": p_inertia / p_radiated}

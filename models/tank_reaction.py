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

A hull + tank-shell body (database ``default_tank``) carries a plate mass m_pc and the water
over the plate at its mean position, h_c, in its heave equation: its mass is
m + m_pc + rho A1 h_c. What the one-way coupling still omits on it is the remainder
(:func:`remainder_force`)

    F_rem = F_omit - (m_pc + rho A1 h_c) z''
          = (m_p - m_pc) z'' + rho A1 (h - h_c) z'' + m_p z_t'',

the plate's motion relative to the body (the water it displaces from the mean, its own
acceleration); it vanishes for a rigid plate at h_c and m_p = m_pc. The plate's relative
motion also radiates: by the symmetry of the added-mass matrix the force it puts on the body
is A_p(w_e) z_t'' + B_p(w_e) z_t' (A_p, B_p the plate's coefficients of the body's heave),
estimated in :func:`reaction_ratios` (``plate_radiation_N``).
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


def carried_tank(hull) -> tuple[float, float]:
    """(m_pc (kg), h_c (m)): the plate mass and the water height over the plate that ``hull``'s
    heave equation carries -- a hull + tank-shell database's ``plate_mass_kg`` and
    ``tank_depth_m`` attributes; (0, 0) for a bare hull (or a hull without a database)."""
    try:
        attrs = hull.db.attrs
    except AttributeError:
        return 0.0, 0.0
    if "tank_depth_m" not in attrs:
        return 0.0, 0.0
    return float(attrs.get("plate_mass_kg", 0.0)), float(attrs["tank_depth_m"])


def remainder_force(boat: Boat, outputs: dict[str, np.ndarray],
                    carried: tuple[float, float] | None = None) -> dict[str, np.ndarray]:
    """What the one-way coupling omits on a hull that carries part of the tank (N).

    Parameters
    ----------
    boat : Boat
        The boat of the outputs (its tank: m_p, A1, H_t, h_0, ``tank_water_inertia``).
    outputs : dict of numpy.ndarray
        Simulator outputs as for :func:`omitted_force`, with ``z_ddot`` (m/s^2).
    carried : (float, float), optional
        (m_pc (kg), h_c (m)): the plate mass and water height the hull's heave equation
        carries; None: :func:`carried_tank` of ``boat.hull``.

    Returns
    -------
    dict
        ``carried`` (m_pc + rho A1 h_c) z'', ``plate`` (m_p - m_pc) z'', ``water``
        rho A1 (h - h_c) z'' (with ``tank_water_inertia``; else -rho A1 h_c z''),
        ``relative`` m_p z_t'' and ``total`` = F_omit - ``carried`` (N), which is the sum of
        ``plate``, ``water`` and ``relative``.
    """
    t, rho = boat.tank, boat.water.density
    m_pc, h_c = carried_tank(boat.hull) if carried is None else carried
    z_dd = np.asarray(outputs["z_ddot"], dtype=float)
    f = omitted_force(boat, outputs)
    h = water_height(t.stroke, np.asarray(outputs["zt"], dtype=float), t.tank_header_m)
    water = rho * t.plate_area * ((h if t.tank_water_inertia else 0.0) - h_c) * z_dd
    return {"carried": (m_pc + rho * t.plate_area * h_c) * z_dd,
            "plate": (t.plate_mass_kg - m_pc) * z_dd, "water": water,
            "relative": f["relative"],
            "total": f["total"] - (m_pc + rho * t.plate_area * h_c) * z_dd}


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
        ``inertia_power_over_radiated`` (-). ``hull_inertia_N`` uses the hull's own mass
        (without the tank a hull + tank-shell body carries). Against a hull that carries part
        of the tank (:func:`carried_tank`; zeros for a bare hull, where the remainder is
        F_omit): ``carried_kg`` (m_pc + rho A1 h_c), ``remainder_N`` (amplitude of F_rem,
        :func:`remainder_force`), ``remainder_water_N``, ``remainder_relative_N`` (its
        parts), ``remainder_ratio_to_hull_inertia``, ``remainder_ratio_to_excitation`` (-),
        ``heave_ratio_with_remainder_mass`` (-; the closed-form heave with the remainder's
        mean mass (m_p - m_pc) + rho A1 (h_mean - h_c) added, over the one without),
        ``remainder_power_W`` (period mean of F_rem z', the power the remainder would take
        from the heave; equal to that of F_omit, the carried inertia doing no mean work) over
        the radiated power, and ``plate_radiation_N``, the amplitude of
        A_p(w_e) z_t'' + B_p(w_e) z_t' (the force the plate's relative motion radiates onto
        the body; BEM hulls only, else 0).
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
    db = getattr(hull, "db", None)
    m_own = float(m) if db is None else float(db.attrs.get("hull_mass_kg", m))
    inertia = m_own * half_range(outputs["z_ddot"])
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
            "hull_mass_kg": m_own, "heave_ratio_with_tank_mass": float(heave_ratio),
            "inertia_power_W": p_inertia, "hull_radiated_power_W": p_radiated,
            "inertia_power_over_radiated": p_inertia / p_radiated,
            **_remainder_ratios(boat, outputs, we, h_mean, inertia, excitation, p_radiated)}


def _remainder_ratios(boat: Boat, outputs: dict[str, np.ndarray], we: float, h_mean: float,
                      inertia: float, excitation: float, p_radiated: float) -> dict[str, float]:
    """The remainder's figures of :func:`reaction_ratios` (see there; N, -, W)."""
    hull, t, rho = boat.hull, boat.tank, boat.water.density
    m_pc, h_c = carried_tank(hull)
    r = remainder_force(boat, outputs, (m_pc, h_c))
    a, b = hull_eqs.radiation(hull, we)
    c, m = hull.stiffness, hull.mass
    dm = (t.plate_mass_kg - m_pc) + rho * t.plate_area * (
        (h_mean if t.tank_water_inertia else 0.0) - h_c)
    heave_ratio = abs((c - (m + a) * we**2 + 1j * b * we)
                      / (c - (m + dm + a) * we**2 + 1j * b * we))
    z_dot = np.asarray(outputs["z_dot"], dtype=float)[:-1]
    p_rem = float(np.mean(np.asarray(r["total"])[:-1] * z_dot))  # trapezoid, periodic
    plate_rad = 0.0
    if hasattr(hull, "db"):
        from .hydro_database import radiation_coefficients  # noqa: PLC0415
        _, _, a_p, b_p, _, _ = radiation_coefficients(hull.db, we)
        zt_dd = plate_relative_acceleration(boat, outputs)
        plate_rad = half_range(a_p * zt_dd + b_p * np.asarray(outputs["zt_dot"], float))
    rem = half_range(r["total"])
    return {"carried_kg": m_pc + rho * t.plate_area * h_c, "remainder_N": rem,
            "remainder_water_N": half_range(r["water"]),
            "remainder_relative_N": half_range(r["relative"]),
            "remainder_ratio_to_hull_inertia": rem / inertia,
            "remainder_ratio_to_excitation": rem / excitation,
            "heave_ratio_with_remainder_mass": float(heave_ratio),
            "remainder_power_W": p_rem, "remainder_power_over_radiated": p_rem / p_radiated,
            "plate_radiation_N": plate_rad}

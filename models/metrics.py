"""Wave-power metrics and the energy audit (docs/model.md §6).

Incident power per metre of crest (deep water, regular wave): J = rho g^2 H^2 T / (32 pi), W/m.
Over the beam J B; heave capture-width limit J lambda / (2 pi) (a point absorber in heave).
"""
from __future__ import annotations

import math

import numpy as np

from .parameters import Boat
from .waves import Sea, regular_wave


def incident_power_per_metre(sea: Sea, water_density: float) -> float:
    """J = rho g^2 H^2 T / (32 pi), W/m (T = 1/f, the wave's own period)."""
    sea = regular_wave(sea)
    g = sea.gravity
    return water_density * g**2 * sea.height**2 / sea.frequency_hz / (32.0 * math.pi)


def wave_power_figures(boat: Boat, sea: Sea) -> dict[str, float]:
    """J (W/m), J B (W) and the heave limit J lambda/2pi (W) for ``sea``."""
    sea = regular_wave(sea)
    j = incident_power_per_metre(sea, boat.water.density)
    return {"incident_power_W_per_m": j, "incident_power_beam_W": j * boat.hull.beam,
            "heave_capture_limit_W": j * sea.wavelength / (2.0 * math.pi)}


def period_mean(t: np.ndarray, values: np.ndarray) -> float:
    """Trapezoidal mean of samples over [t[0], t[-1]]."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    return float(np.trapezoid(v, t) / (t[-1] - t[0]))


#: Terms of the consistent audit: plate power + inertia power (the hull-frame inertial force
#: on plate and tank water, -(m_p + rho A1 h) z'' z_t' with h = H_t - z_t + h_0) = spring +
#: damper + hydraulic (+ plate kinetic energy change); hydraulic = jet + outlet orifice loss +
#: inlet loss (+ column kinetic energy change). The audit is the tank's: the inertia power is
#: work of the hull frame that the one-way-coupled hull does not pay (docs/model.md §4c,
#: "The tank's reaction on the hull"; models/tank_reaction.py).
AUDIT_TERMS = ("plate_power", "inertia_power", "spring_power", "damper_loss",
               "hydraulic_power", "jet_power", "outlet_loss", "inlet_loss", "impact_loss",
               "closure_loss", "thrust_power")


def consistent_energy_audit(means: dict[str, float], stored_energy_change_W: float = 0.0
                            ) -> dict[str, float]:
    """Energy balance of the consistent variant from period-mean powers (W).

    ``stored_energy_change_W`` is the change of spring and kinetic energy (plate and water
    columns) over the window divided by its length (zero over an exact period). Returns the
    terms and ``balance_error_rel``: the relative residual of plate power + inertia power =
    damper + jet + orifice losses + impact and closure losses + storage, relative to the larger side's
    scale.
    """
    out = {k: float(means.get(k, 0.0)) for k in AUDIT_TERMS}
    sinks = (out["damper_loss"] + out["jet_power"] + out["outlet_loss"] + out["inlet_loss"]
             + out["impact_loss"] + out["closure_loss"] + stored_energy_change_W)
    source = out["plate_power"] + out["inertia_power"]
    scale = max(abs(out["plate_power"]), abs(out["inertia_power"]), abs(source), 1e-300)
    out["stored_energy_change_W"] = float(stored_energy_change_W)
    out["dissipated_and_jet_W"] = sinks
    out["balance_error_rel"] = abs(source - sinks) / scale
    return out


def paper_energy_audit(means: dict[str, float], boat: Boat, sea: Sea) -> dict[str, float]:
    """What the paper's jet force implies: jet power over plate work, P over incident power."""
    fig = wave_power_figures(boat, sea)
    plate = float(means["plate_power"])
    jet = float(means["jet_power"])
    return {"plate_power_W": plate, "jet_power_W": jet,
            "jet_over_plate": jet / plate if plate > 0 else float("nan"),
            "area_ratio_A1_over_A2": boat.tank.plate_area / boat.tank.nozzle_area, **fig}

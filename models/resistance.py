"""Calm-water resistance (docs/model.md §4b) and the paper's drag speed (Eqs. 24-26).

R(U) = 1/2 rho S (1 + k_f) C_F(Re) U|U| + 1/2 rho C_R A_wl U|U|,  C_F = 0.075 / (log10 Re - 2)^2.
"""
from __future__ import annotations

import casadi as ca

from .parameters import Boat


def ittc57(reynolds):
    """ITTC-1957 model-ship correlation line C_F(Re), -."""
    return 0.075 / (ca.log10(reynolds) - 2.0) ** 2


def friction_coefficient(boat: Boat, speed):
    """C_F at speed U (m/s); Re is held at ``resistance.min_reynolds`` or above, -."""
    re = ca.fmax(ca.fabs(speed) * boat.hull.length / boat.water.kinematic_viscosity,
                 boat.resistance.min_reynolds)
    return ittc57(re)


def resistance(boat: Boat, speed):
    """Calm-water resistance R(U), N (odd in U)."""
    w, h, r = boat.water, boat.hull, boat.resistance
    s = h.wetted_surface(w)
    coef = 0.5 * w.density * (s * (1.0 + r.form_factor) * friction_coefficient(boat, speed)
                              + r.residuary_coefficient * h.waterplane_area(w))
    return coef * speed * ca.fabs(speed)


def paper_drag_speed(force_r, density: float, drag_area: float):
    """V_drag = sqrt(A2 V_r^2 / C) = sqrt(2 F_r / (rho C)) (Eq. 26), m/s; C = c_d A_wl + c_f A_wt."""
    return ca.sqrt(2.0 * ca.fmax(force_r, 0.0) / (density * drag_area))

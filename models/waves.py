"""Regular deep-water wave at the boat and its encounter frequency (Eqs. 7, 11).

zeta(t) = A0 sin(theta(t)),  theta' = omega_e = omega - k U cos(phi).
The expressions take CasADi symbols or floats alike.
"""
from __future__ import annotations

import casadi as ca


def encounter_frequency(omega, k, speed, cos_heading):
    """omega_e = omega - k U cos(phi), rad/s (Eq. 11, deep water)."""
    return omega - k * speed * cos_heading


def wave_kinematics(theta, amplitude, omega_e):
    """(zeta, zeta', zeta'') in m, m/s, m/s^2 at wave phase ``theta`` (rad).

    The encounter frequency is treated as quasi-steady (theta'' = 0); with surge it changes
    over tens of periods, so the neglected term k cos(phi) U' A0 cos(theta) is tiny.
    """
    s, c = ca.sin(theta), ca.cos(theta)
    return amplitude * s, omega_e * amplitude * c, -(omega_e**2) * amplitude * s

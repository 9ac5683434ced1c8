"""Heave of the hull in a regular wave (Eqs. 2, 8, 12) and its closed-form steady state.

(m + a) z'' + b z' + c z = a zeta'' + b zeta' + c zeta.
The hull is driven by the wave only: the tank's plate is massless and sits inside the hull, so
the heave equation (docs/model.md §3) has no tank term (the coupling is one-way, hull to tank).
"""
from __future__ import annotations

import numpy as np

from .parameters import Hull


def heave_acceleration(hull: Hull, z, z_dot, zeta, zeta_dot, zeta_ddot):
    """z'' of Eq. 12, m/s^2."""
    return (hull.added_mass * zeta_ddot + hull.damping * (zeta_dot - z_dot)
            + hull.stiffness * (zeta - z)) / (hull.mass + hull.added_mass)


def heave_transfer(hull: Hull, omega_e: float) -> complex:
    """H = (c - a w^2 + i b w) / (c - (m+a) w^2 + i b w): complex heave RAO, -."""
    m, a, b, c = hull.mass, hull.added_mass, hull.damping, hull.stiffness
    w = omega_e
    return (c - a * w**2 + 1j * b * w) / (c - (m + a) * w**2 + 1j * b * w)


def heave_phasor(hull: Hull, amplitude: float, omega_e: float) -> complex:
    """Complex heave amplitude H A0 (m): z = Im(H A0 e^{i theta}) in steady state."""
    return heave_transfer(hull, omega_e) * amplitude


def steady_heave(hull: Hull, amplitude: float, omega_e: float, theta):
    """(z, z', z'') of the harmonic steady state z = Im(H A0 e^{i theta}); m, m/s, m/s^2."""
    h = heave_phasor(hull, amplitude, omega_e)
    e = np.exp(1j * np.asarray(theta, dtype=float))
    return (np.imag(h * e), np.imag(1j * omega_e * h * e), np.imag(-(omega_e**2) * h * e))

"""The wave actuator's tank and valves, in both variants (docs/model.md §4).

Plate displacement z_t in [0, H_t] (compression positive), massless plate:
    F_w = F_fluid + b_t z_t' + c_t z_t                                        (Eq. 13)

Variant ``consistent`` (energy-conserving orifice and momentum physics), tank gauge pressure p:
    F_fluid = p A1,   A1 z_t' = Q_out - Q_in,
    Q_out = u_out A2 C_dis w+,   Q_in = u_in A_in C_dis w-,   p = rho w|w| / 2,
with w = sign(p) sqrt(2|p|/rho) the signed orifice velocity head (w+ = max(w, 0), w- = max(-w, 0)).
Eliminating z_t' gives, with F = F_w - c_t z_t and beta = b_t u A C_dis / A1,
    rho A1 w^2 / 2 + beta w = |F|  =>  w = sign(F) 2|F| / (beta + sqrt(beta^2 + 2 rho A1 |F|)),
the closed form the simulator uses; the OCP keeps w as an algebraic variable with the residual
:func:`consistent_residual`.
    Thrust T = rho Q_out V_j - rho Q_in U,  V_j = C_dis w+  (jet momentum minus intake drag).

Variant ``paper`` (Eqs. 20-22, as published): F_fluid = F_r = rho A2 V_r^2 / 2, V_r = A1 z_t'/A2,
so F = b_t z_t' + alpha z_t'^2 with alpha = rho A1^2 / (2 A2), while the outlet is open.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca


@dataclass(frozen=True)
class TankCoefficients:
    """The tank quantities an optimiser may vary (symbols or floats)."""

    damping: object  #: b_t, N s/m
    stiffness: object  #: c_t, N/m
    nozzle_area: object  #: A2, m^2
    inlet_area: object  #: A_in, m^2
    discharge_coefficient: object  #: C_dis, -


def smooth_pos(x, eps):
    """Smooth max(x, 0) = (x + sqrt(x^2 + eps^2)) / 2; exact as eps -> 0."""
    return 0.5 * (x + ca.sqrt(x * x + eps * eps))


def consistent_flows(coeffs: TankCoefficients, w, u_out, u_in, pos=None):
    """(Q_out, Q_in, V_j, V_in) in m^3/s, m/s from the signed orifice velocity ``w`` (m/s).

    ``pos`` is the max(., 0) to use (exact by default, :func:`smooth_pos` in the OCP).
    """
    pos = pos or (lambda x: ca.fmax(x, 0.0))
    cd = coeffs.discharge_coefficient
    v_j = cd * pos(w)
    v_in = cd * pos(-w)
    return u_out * coeffs.nozzle_area * v_j, u_in * coeffs.inlet_area * v_in, v_j, v_in


def consistent_orifice_velocity(coeffs: TankCoefficients, plate_area: float, density: float,
                                net_force, u_out, u_in):
    """Closed-form signed orifice velocity w (m/s) for net plate force F = F_w - c_t z_t (N)."""
    f_abs = ca.fabs(net_force)
    cd = coeffs.discharge_coefficient
    beta_out = coeffs.damping * u_out * coeffs.nozzle_area * cd / plate_area
    beta_in = coeffs.damping * u_in * coeffs.inlet_area * cd / plate_area
    beta = ca.if_else(net_force >= 0, beta_out, beta_in)
    mag = 2.0 * f_abs / (beta + ca.sqrt(beta * beta + 2.0 * density * plate_area * f_abs) + 1e-300)
    return ca.sign(net_force) * mag


def consistent_residual(coeffs: TankCoefficients, plate_area: float, density: float, net_force,
                        w, u_out, u_in, pos=None, absw=None):
    """Force balance residual p A1 + b_t z_t' - F (N), zero at the solution for ``w``."""
    absw = absw or ca.fabs
    q_out, q_in, _, _ = consistent_flows(coeffs, w, u_out, u_in, pos)
    p = 0.5 * density * w * absw(w)
    return p * plate_area + coeffs.damping * (q_out - q_in) / plate_area - net_force


def paper_plate_velocity(coeffs: TankCoefficients, plate_area: float, density: float, net_force):
    """z_t' (m/s) solving F = b_t z_t' + rho A1^2 z_t'^2 / (2 A2) for F > 0 (Eq. 22), else 0."""
    alpha = 0.5 * density * plate_area**2 / coeffs.nozzle_area
    f = ca.fmax(net_force, 0.0)
    b = coeffs.damping
    return 2.0 * f / (b + ca.sqrt(b * b + 4.0 * alpha * f) + 1e-300)


def paper_jet_force(coeffs: TankCoefficients, plate_area: float, density: float, plate_velocity):
    """F_r = rho A2 V_r^2 / 2 with V_r = A1 z_t' / A2 (Eqs. 20-21), N."""
    v_r = plate_area * plate_velocity / coeffs.nozzle_area
    return 0.5 * density * coeffs.nozzle_area * v_r**2

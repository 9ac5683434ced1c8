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


# -- water columns with inertance (consistent variant, flows as states) ---------------------
#
# Plate velocity from continuity, A1 z_t' = A2 V_out - A_in V_in (V: column velocities, m/s).
# Each valve opening u scales its orifice area, so the orifice loss is rho V^2 / (2 C_dis^2 u^2)
# and the jet leaves at V / u. While a valve is open:
#     rho L_out V_out' = p - rho V_out^2 / (2 C_dis^2 u_out^2)          (outlet, V_out >= 0)
#     rho L_in  V_in'  = -p - rho V_in^2 / (2 C_dis^2 u_in^2)           (inlet, sea at 0 gauge)
# and the plate (mass m_p, in the hull's frame, which accelerates at z''):
#     m_p z_t'' = F_w - F_i - p A1 - b_t z_t' - c_t (z_t - z_n),  F_i = (m_p + rho A1 h) z''
# with h = H_t - z_t + h_0 the water height above the plate, h_0 the tank's header (the water
# above the plate at the top of its stroke), F_i's water part switchable; docs/model.md §4c
# derives it from the pressures on both sides of the plate. Since
# z_t'' = (A2 V_out' - A_in V_in') / A1, p follows from one linear equation
# (:func:`inertial_pressure`). L -> 0 returns the quasi-steady orifice law.


def water_height(stroke: float, zt, header):
    """h = H_t - z_t + h_0 (m): the tank water's height above the plate at plate position
    ``zt`` (m), with the stroke H_t (m) and the header h_0 (m, the height at z_t = H_t)."""
    return stroke - zt + header


def hull_frame_force(plate_mass, density: float, plate_area: float, stroke: float, zt,
                     z_ddot, water_on, header):
    """F_i = (m_p + on rho A1 h) z'' (N), h = H_t - z_t + h_0 (:func:`water_height`): the
    inertial force of the plate (mass ``plate_mass``, kg) and of the tank water above it, both
    carried with the hull's heave acceleration ``z_ddot`` (m/s^2); ``water_on`` (0/1) switches
    the water's part, ``header`` is h_0 (m)."""
    h = water_height(stroke, zt, header)
    return (plate_mass + water_on * density * plate_area * h) * z_ddot


def orifice_head_loss(density: float, cd, velocity, opening, floor: float = 1e-9,
                      one_way: bool = False):
    """rho V|V| / (2 C_dis^2 u^2) (Pa) of a column velocity V through an opening u (> 0).

    ``one_way``: rho V^2 / (...) instead. A column flows one way only (its check valve shuts
    at V = 0 and takes a reversal), so the two agree wherever the model is used; V^2 is the
    analytic continuation past V = 0, where the closure is an event: an integrator step that
    overshoots the event before it is located meets no kink (with V|V| the irregular-sea
    simulator rejected such steps again and again, a quarter of its forcing evaluations)."""
    u = ca.fmax(opening, floor)
    mag = velocity if one_way else ca.fabs(velocity)
    return density * velocity * mag / (2.0 * cd * cd * u * u)


def inertial_pressure(coeffs: TankCoefficients, plate_area: float, density: float, drive, plate_mass,
                      l_out, l_in, loss_out, loss_in, open_out, open_in):
    """Tank gauge pressure p (Pa) with both columns and the plate accelerating together.

    ``drive`` = F_w - F_i - b_t z_t' - c_t (z_t - z_n) (N); ``loss_*`` the orifice head losses
    (Pa); ``open_*`` 1 for a flowing valve, 0 for a shut one (its column at rest).
    """
    g_out = open_out * coeffs.nozzle_area / (density * l_out)
    g_in = open_in * coeffs.inlet_area / (density * l_in)
    mr = plate_mass / plate_area
    return (drive + mr * (g_out * loss_out - g_in * loss_in)) / (plate_area + mr * (g_out + g_in))


def column_accelerations(density: float, pressure, l_out, l_in, loss_out, loss_in, open_out,
                         open_in):
    """(V_out', V_in') in m/s^2 of the two columns at tank pressure ``pressure`` (Pa)."""
    return (open_out * (pressure - loss_out) / (density * l_out),
            open_in * (-pressure - loss_in) / (density * l_in))


def kinetic_energy(density: float, plate_mass, l_out, l_in, nozzle_area, inlet_area, v_out,
                   v_in, zt_dot):
    """1/2 m_p z_t'^2 + 1/2 rho (L_out A2 V_out^2 + L_in A_in V_in^2) (J): plate and columns."""
    return 0.5 * plate_mass * zt_dot**2 + 0.5 * density * (
        l_out * nozzle_area * v_out**2 + l_in * inlet_area * v_in**2)


def closure_jump(plate_mass, plate_area: float, density: float, l_out, l_in, nozzle_area,
                 inlet_area, v_out, v_in, close_out: bool, close_in: bool):
    """(V_out, V_in) in m/s just after an instantaneous commanded closure (water hammer).

    The closing valve stops its column at once. Its impulse acts on that column alone, so the
    momentum conjugate to the other column's velocity is conserved; the two are coupled only
    through the plate (z_t' = (A2 V_out - A_in V_in) / A1), which gives
    V_k+ = V_k - m_p A_j A_k V_j / (A1^2 M_k), M_k = rho L_k A_k + m_p A_k^2 / A1^2
    (V_k unchanged without plate mass). The kinetic energy lost is the closure loss.
    """
    if close_out and close_in:
        return 0.0 * v_out, 0.0 * v_in
    a1sq = plate_area * plate_area
    if close_out:
        m_in = density * l_in * inlet_area + plate_mass * inlet_area * inlet_area / a1sq
        return 0.0 * v_out, v_in - plate_mass * nozzle_area * inlet_area * v_out / (a1sq * m_in)
    if close_in:
        m_out = density * l_out * nozzle_area + plate_mass * nozzle_area * nozzle_area / a1sq
        return v_out - plate_mass * nozzle_area * inlet_area * v_in / (a1sq * m_out), 0.0 * v_in
    return v_out, v_in


#: Velocity scale (m/s) of the linear resistance rho c0 (1 - u) V that the OCP adds for a
#: partly shut valve: it vanishes at u = 1, keeps V = 0 well conditioned at u = 0.
CLOSED_VALVE_SPEED = 10.0


def column_residuals(coeffs: TankCoefficients, plate_area: float, density: float, drive, plate_mass,
                     l_out, l_in, v_out, v_in, a_out, a_in, pressure, u_out, u_in, eps):
    """Implicit form the OCP collocates (u^2-weighted, so that a shut valve gives V = 0):
    (outlet Pa, inlet Pa, plate N) residuals, zero at the solution. Exact for u in {0, 1};
    ``eps`` (m/s) smooths |V|."""
    cd = coeffs.discharge_coefficient
    k = density / (2.0 * cd * cd)
    rc = density * CLOSED_VALVE_SPEED
    r_out = u_out * u_out * (density * l_out * a_out - pressure) \
        + k * v_out * ca.sqrt(v_out * v_out + eps * eps) + rc * (1.0 - u_out) * v_out
    r_in = u_in * u_in * (density * l_in * a_in + pressure) \
        + k * v_in * ca.sqrt(v_in * v_in + eps * eps) + rc * (1.0 - u_in) * v_in
    r_plate = plate_mass * (coeffs.nozzle_area * a_out - coeffs.inlet_area * a_in) / plate_area \
        + pressure * plate_area - drive
    return r_out, r_in, r_plate

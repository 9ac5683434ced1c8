"""The symbolic model, assembled once into CasADi Functions that the simulator and the OCP share.

Inputs that change between studies are Function inputs, not constants, so nothing is rebuilt
per sea state or tank setting:

* ``sea``    = [A0 (m), omega (rad/s), k (rad/m), cos(phi) (-)]        -> :func:`sea_vector`
* ``tank`` = [b_t (N s/m), c_t (N/m), A2 (m^2), A_in (m^2), C_dis (-)] -> :func:`tank_vector`
* ``hyd``    = [L_out (m), L_in (m), m_p (kg), tank-water inertia (0/1), z_n (m), h_0 (m)]
  -> :func:`hydraulic_vector` (consistent variant)

Hull, water, plate area, stroke and resistance are fixed per :class:`Boat` and baked in; the
Functions are cached per boat (:func:`consistent_model`, :func:`paper_model`).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import hull as hull_eqs
from . import resistance as res_eqs
from . import tank as tank_eqs
from .errors import InputError
from .layout import (COLLOCATED, COLLOCATED_COLUMNS, COLUMN_ALGEBRAIC, FORCED_COLLOCATED,
                     FORCED_STATE, FORCING, HYD, OPENINGS, PAPER_STATE, SEA, STATE,
                     STATE_COLUMNS, TANK, Layout)
from .parameters import Boat, Tank
from .waves import Sea, encounter_frequency, regular_wave, wave_kinematics

SEA_NAMES = SEA.names  #: the ``sea`` input (:data:`models.layout.SEA`)
TANK_NAMES = TANK.names  #: the ``tank`` input (:data:`models.layout.TANK`)
#: The ``hyd`` input: water-column lengths, plate mass, tank-water inertia switch, spring
#: neutral position, tank header -> :func:`hydraulic_vector` (:data:`models.layout.HYD`).
HYDRAULIC_NAMES = HYD.names
#: State of ``forced_inertial``: z_t (m), U (m/s), V_out, V_in (m/s).
FORCED_COLUMNS = Layout.scalars("x", FORCED_STATE.names + ("V_out", "V_in"))

#: Outputs of the consistent variant, in order (units in :data:`OUTPUT_UNITS`).
CONSISTENT_OUTPUTS = (
    "zeta", "zeta_dot", "zeta_ddot", "z_ddot", "Fw", "F_net", "p", "w", "Q_out", "Q_in",
    "V_j", "zt_dot", "thrust", "resistance", "omega_e", "plate_power", "hydraulic_power",
    "jet_power", "damper_loss", "outlet_loss", "inlet_loss", "spring_power", "thrust_power",
    "V_out", "V_in", "F_inertial", "inertia_power", "kinetic_energy", "spring_energy",
    "plate_kinetic_power", "column_kinetic_power", "impact_loss", "a_out", "a_in",
    "closure_loss",
)
#: Outputs of the paper variant, in order.
PAPER_OUTPUTS = (
    "zeta", "zeta_dot", "zeta_ddot", "z_ddot", "Fw", "F_net", "zt_dot", "F_r", "V_r",
    "V_drag", "plate_power", "jet_power", "Fw_zeta", "Fr_zt",
)
OUTPUT_UNITS = {
    "zeta": "m", "zeta_dot": "m/s", "zeta_ddot": "m/s^2", "z_ddot": "m/s^2", "Fw": "N",
    "F_net": "N", "p": "Pa", "w": "m/s", "Q_out": "m^3/s", "Q_in": "m^3/s", "V_j": "m/s",
    "zt_dot": "m/s", "thrust": "N", "resistance": "N", "omega_e": "rad/s", "F_r": "N",
    "V_r": "m/s", "V_drag": "m/s", "Fw_zeta": "N m", "Fr_zt": "N m", "V_out": "m/s",
    "V_in": "m/s", "F_inertial": "N", "kinetic_energy": "J", "spring_energy": "J",
    "inertia_power": "W", "plate_kinetic_power": "W", "column_kinetic_power": "W", "impact_loss": "W",
    "closure_loss": "W", "a_out": "m/s^2", "a_in": "m/s^2",
    **{k: "W" for k in ("plate_power", "hydraulic_power", "jet_power", "damper_loss",
                        "outlet_loss", "inlet_loss", "spring_power", "thrust_power")},
}


def sea_vector(sea: Sea) -> np.ndarray:
    """The ``sea`` input of the model Functions (a one-component sea, :func:`regular_wave`)."""
    sea = regular_wave(sea)
    return SEA.pack(A0=sea.amplitude, omega=sea.omega, k=sea.wavenumber, cos_phi=sea.cos_heading)


def tank_vector(tank: Tank) -> np.ndarray:
    """The ``tank`` input of the model Functions."""
    return TANK.pack(b_t=tank.damping, c_t=tank.stiffness, A2=tank.nozzle_area,
                     A_in=tank.inlet_area_m2, C_dis=tank.discharge_coefficient)


#: Regularisation of the jet speed V / u at u = 0 in the simulator's water-column form, -.
JET_FLOOR = 1e-12


def hydraulic_vector(tank: Tank) -> np.ndarray:
    """The ``hyd`` input of the consistent Functions: [L_out (m), L_in (m), m_p (kg),
    tank-water inertia (0/1), z_n (m), h_0 (m)]."""
    h = tank.hydraulics()
    return HYD.pack(L_out=h["nozzle_length_m"], L_in=h["inlet_length_m"], m_p=h["plate_mass_kg"],
                    water_inertia=1.0 if h["tank_water_inertia"] else 0.0,
                    z_n=h["spring_neutral_m"], h_0=h["tank_header_m"])


#: The ``hyd`` input of the quasi-steady tank (:data:`models.parameters.QUASI_STEADY`; its
#: header h_0 = 0 has no effect with the tank-water inertia off).
QUASI_STEADY_HYD = np.zeros(HYD.size)


#: What the fixed-step irregular-sea simulator (and the horizon OCP, the quasi-steady
#: non-causal optimum built on it) says of its tank: the ``tank`` field of its summary
#: (summary.json, a non-causal schedule.json) and the ``tank: ...`` line the command line
#: prints with ``--tank quasi-steady``. The whole tank runs on the event-driven simulator
#: (:mod:`simulation.irregular_tank`), which says ``tank: whole (...)``.
IRREGULAR_TANK = ("quasi-steady (the fixed-step irregular-sea simulator and the horizon OCP "
                  "take the quasi-steady tank only)")


def require_quasi_steady_tank(tank: Tank, where: str) -> None:
    """Raise :class:`InputError` unless ``tank`` is the quasi-steady tank (no water columns,
    plate mass, tank-water inertia; spring neutral at z_t = 0): the irregular-sea simulator and
    horizon OCP (``where``) have no water-column states yet, the paper variant's equations
    none at all."""
    from .parameters import QUASI_STEADY
    have = tank.hydraulics()
    for key, want in QUASI_STEADY.items():
        if have[key] != want:
            raise InputError(f"tank.{key}", f"{want} for {where} (it takes the quasi-steady "
                             "tank only: Boat.quasi_steady(), --tank quasi-steady)", have[key])


def tank_coefficients(d) -> tank_eqs.TankCoefficients:
    """The ``tank`` input (vector or symbols) as named tank coefficients."""
    t = TANK.unpack(d)
    return tank_eqs.TankCoefficients(t["b_t"], t["c_t"], t["A2"], t["A_in"], t["C_dis"])


def openings(u) -> tuple:
    """(outlet, inlet) openings of the ``u`` input (vector or symbols), -."""
    return OPENINGS.get(u, "outlet"), OPENINGS.get(u, "inlet")


def _boat_key(boat: Boat) -> tuple:
    return (boat.water, boat.hull, boat.resistance, boat.tank.plate_area, boat.tank.stroke)


@dataclass(frozen=True)
class ConsistentModel:
    """CasADi Functions of the ``consistent`` variant for one boat.

    ``rhs(x, u, sea, tank, blocked, surge) -> (xdot, y)``: exact closed-form orifice law,
    x = [z, z', z_t, theta, U]; ``blocked`` = 1 while the plate rests on a stop that stops the
    flow; ``surge`` = 0 holds the speed. y follows :data:`CONSISTENT_OUTPUTS`.

    ``smooth(x, w, theta, U, u, sea, tank, eps) -> (xdot, residual, y)``: the form the OCP
    collocates, x = [z, z', z_t] with the signed orifice velocity w as an algebraic variable
    and max(., 0) smoothed with width ``eps`` (m/s); ``residual`` = 0 is the force balance.

    ``forced(x, u, forcing, tank, hyd, blocked, surge) -> (xdot, y)``: the quasi-steady tank
    and surge of ``rhs`` with the sea given as ``forcing`` = [zeta, zeta', zeta'', z, z', z'',
    F_w] (m, m/s, m/s^2, N) at the boat, x = [z_t, U], xdot = [z_t', U']: the irregular-sea
    simulator supplies the wave, the hull heave and the plate force by superposition of the
    hull's transfers (models/hull.py), the tank and valves are these equations (no water-column
    states: an irregular sea takes a quasi-steady tank).

    ``forced_smooth(x, w, U, u, forcing, tank, hyd, eps) -> (xdot, residual, y)``: ``smooth``
    with the sea given as ``forcing`` (x = [z_t]), for the OCP over an irregular sea.

    ``forced_inertial(x, u, forcing, tank, hyd, blocked, surge) -> (xdot, y)``: the water-column
    form of ``inertial_rhs`` (the same algebra, :func:`_inertial_terms`) with the sea given as
    ``forcing``, x = [z_t, U, V_out, V_in] (:data:`FORCED_COLUMNS`; m, m/s, m/s, m/s): the
    whole tank in an irregular sea (simulation/irregular_tank.py).
    """

    boat: Boat
    rhs: ca.Function
    smooth: ca.Function
    inertial_rhs: ca.Function
    inertial_smooth: ca.Function
    forced: ca.Function
    forced_smooth: ca.Function
    forced_inertial: ca.Function

    def output_index(self, name: str) -> int:
        """Row of output ``name`` in y."""
        return CONSISTENT_OUTPUTS.index(name)


@dataclass(frozen=True)
class PaperModel:
    """CasADi Functions of the ``paper`` variant for one boat.

    ``rhs(x, gate, stop, fw_override, use_override, sea, tank, speed0, hydro_force,
    keep_stop_force, drag_area) -> (xdot, y)`` with x = [z, z', z_t, theta]; the wave is met at
    the fixed speed ``speed0``. ``gate`` = 1 while the outlet is open, ``stop`` = 1 while the
    plate rests at H_t; ``hydro_force`` = 1 takes Eq. 12's F_w instead of m(zeta'' - z'');
    ``keep_stop_force`` = 1 keeps F_r = F_w - c_t z_t on the stop (else 0); ``use_override`` = 1
    replaces F_w by ``fw_override`` (the crest-mean reading of Eq. 27). y: :data:`PAPER_OUTPUTS`.
    """

    boat: Boat
    rhs: ca.Function

    def output_index(self, name: str) -> int:
        """Row of output ``name`` in y."""
        return PAPER_OUTPUTS.index(name)


def _omega_e(sea, speed):
    """Encounter frequency (rad/s) of the ``sea`` input met at ``speed`` (m/s)."""
    s = SEA.unpack(sea)
    return encounter_frequency(s["omega"], s["k"], speed, s["cos_phi"])


def _wave_and_hull(boat: Boat, z, z_dot, theta, omega_e, sea):
    """(zeta, zeta', zeta'', z'', F_w): the wave at the boat, the hull's heave acceleration and
    the force that drives the tank plate (``boat.hull.plate_force``), from the hull's
    hydrodynamics (models/hull.py). ``sea`` = [A0, omega, k, cos(phi)]."""
    s = SEA.unpack(sea)
    zeta, zeta_d, zeta_dd = wave_kinematics(theta, s["A0"], omega_e)
    hull = boat.hull
    omega, cos_heading = s["omega"], s["cos_phi"]  # the same objects for both: shared splines
    z_dd = hull_eqs.heave_acceleration(hull, z, z_dot, zeta, zeta_d, zeta_dd, omega_e,
                                       omega, cos_heading)
    fw = hull_eqs.plate_force(hull, None, z, z_dot, z_dd, zeta, zeta_d, omega_e, omega,
                              cos_heading, boat.tank.length, boat.tank.beam, boat.water)
    return zeta, zeta_d, zeta_dd, z_dd, fw


def _wave_or_given(boat: Boat, z, z_dot, zt, theta, speed, sea, wave):
    """(omega_e, (zeta, zeta', zeta'', z'', F_w)): from the regular ``sea`` at ``theta``
    (:func:`_wave_and_hull`), or ``wave`` as given (a forced form; omega_e reported as 0)."""
    if wave is None:
        omega_e = _omega_e(sea, speed)
        return omega_e, _wave_and_hull(boat, z, z_dot, theta, omega_e, sea)
    return 0.0 * zt, wave


def _consistent_terms(boat: Boat, x3, w, theta, speed, u, sea, tank, hyd, pos, absw,
                      blocked, wave=None):
    """Shared algebra of the exact, smooth and forced quasi-steady consistent forms.

    ``wave`` = (zeta, zeta', zeta'', z'', F_w) given from outside (the irregular-sea forcing)
    replaces the regular wave of phase ``theta`` and its hull; ``omega_e`` is then reported as
    0.
    """
    rho, a1, stroke = boat.water.density, boat.tank.plate_area, boat.tank.stroke
    dsg = tank_coefficients(tank)
    z, z_dot, zt = (COLLOCATED.get(x3, n) for n in ("z", "z_dot", "zt"))
    h = HYD.unpack(hyd)
    omega_e, (zeta, zeta_d, zeta_dd, z_dd, fw) = _wave_or_given(boat, z, z_dot, zt, theta,
                                                                 speed, sea, wave)
    f_i = tank_eqs.hull_frame_force(0.0, rho, a1, stroke, zt, z_dd, h["water_inertia"],
                                    h["h_0"])
    f_net = fw - f_i - dsg.stiffness * (zt - h["z_n"])
    q_out, q_in, v_j, v_in = tank_eqs.consistent_flows(dsg, w, *openings(u), pos)
    free = 1.0 - blocked
    q_out, q_in = free * q_out, free * q_in
    p = free * 0.5 * rho * w * absw(w)
    zt_dot = (q_out - q_in) / a1
    thrust = rho * q_out * v_j - rho * q_in * speed
    drag = res_eqs.resistance(boat, speed)
    jet = 0.5 * rho * q_out * v_j**2
    y = {
        "zeta": zeta, "zeta_dot": zeta_d, "zeta_ddot": zeta_dd, "z_ddot": z_dd, "Fw": fw,
        "F_net": f_net, "p": p, "w": w, "Q_out": q_out, "Q_in": q_in, "V_j": v_j,
        "zt_dot": zt_dot, "thrust": thrust, "resistance": drag, "omega_e": omega_e,
        "plate_power": fw * zt_dot, "hydraulic_power": p * (q_out - q_in), "jet_power": jet,
        "damper_loss": dsg.damping * zt_dot**2, "outlet_loss": p * q_out - jet,
        "inlet_loss": -p * q_in, "spring_power": dsg.stiffness * (zt - h["z_n"]) * zt_dot,
        "thrust_power": thrust * speed,
        "V_out": q_out / dsg.nozzle_area, "V_in": q_in / dsg.inlet_area,
        "F_inertial": f_i, "inertia_power": -f_i * zt_dot, "kinetic_energy": 0.0 * zt,
        "spring_energy": 0.5 * dsg.stiffness * (zt - h["z_n"])**2,
    }
    xdot = ca.vertcat(z_dot, z_dd, zt_dot)
    return xdot, y, f_net, dsg


def _inertial_terms(boat: Boat, x5, p, a_out, a_in, theta, speed, u, sea, tank, hyd,
                    blocked, jet_floor, wave=None):
    """Shared algebra of the water-column forms: x5 = [z, z', z_t, V_out, V_in], tank pressure
    ``p`` and column accelerations given (solved in :func:`_inertial_solve` for the simulator,
    algebraic variables in the OCP). ``jet_floor`` regularises V / u at u -> 0.

    ``wave`` = (zeta, zeta', zeta'', z'', F_w) given from outside (the irregular-sea forcing)
    replaces the regular wave of phase ``theta`` and its hull, as in
    :func:`_consistent_terms`; ``omega_e`` is then reported as 0."""
    rho, a1, stroke = boat.water.density, boat.tank.plate_area, boat.tank.stroke
    dsg = tank_coefficients(tank)
    h = HYD.unpack(hyd)
    l_out, l_in, m_p, water_on, z_n = h["L_out"], h["L_in"], h["m_p"], h["water_inertia"], h["z_n"]
    z, z_dot, zt, v_out, v_in = (COLLOCATED_COLUMNS.get(x5, n) for n in COLLOCATED_COLUMNS.names)
    omega_e, (zeta, zeta_d, zeta_dd, z_dd, fw) = _wave_or_given(boat, z, z_dot, zt, theta,
                                                                 speed, sea, wave)
    f_i = tank_eqs.hull_frame_force(m_p, rho, a1, stroke, zt, z_dd, water_on, h["h_0"])
    free = 1.0 - blocked
    q_out = free * dsg.nozzle_area * v_out
    q_in = free * dsg.inlet_area * v_in
    zt_dot = (q_out - q_in) / a1
    zt_ddot = free * (dsg.nozzle_area * a_out - dsg.inlet_area * a_in) / a1
    cd = dsg.discharge_coefficient
    uo, ui = openings(u)
    v_j = v_out * uo / (uo * uo + jet_floor**2)  # jet speed V_out / u_out
    v_ji = v_in * ui / (ui * ui + jet_floor**2)  # inflow speed through the inlet opening
    jet = 0.5 * rho * q_out * v_j**2
    k = rho / (2.0 * cd * cd)
    spring_dev = zt - z_n
    drive = fw - f_i - dsg.stiffness * spring_dev - dsg.damping * zt_dot
    thrust = rho * q_out * v_j - rho * q_in * speed
    drag = res_eqs.resistance(boat, speed)
    y = {
        "zeta": zeta, "zeta_dot": zeta_d, "zeta_ddot": zeta_dd, "z_ddot": z_dd, "Fw": fw,
        "F_net": drive, "p": free * p, "w": (v_j - v_ji) / cd, "Q_out": q_out, "Q_in": q_in,
        "V_j": v_j, "zt_dot": zt_dot, "thrust": thrust, "resistance": drag,
        "omega_e": omega_e, "plate_power": fw * zt_dot,
        "hydraulic_power": free * p * (q_out - q_in), "jet_power": jet,
        "damper_loss": dsg.damping * zt_dot**2, "outlet_loss": k * q_out * v_j**2 - jet,
        "inlet_loss": k * q_in * v_ji**2,
        "spring_power": dsg.stiffness * spring_dev * zt_dot, "thrust_power": thrust * speed,
        "V_out": v_out, "V_in": v_in, "F_inertial": f_i, "inertia_power": -f_i * zt_dot,
        "kinetic_energy": tank_eqs.kinetic_energy(rho, m_p, l_out, l_in, dsg.nozzle_area,
                                                  dsg.inlet_area, v_out, v_in, zt_dot),
        "spring_energy": 0.5 * dsg.stiffness * spring_dev**2,
        "plate_kinetic_power": m_p * zt_ddot * zt_dot,
        "column_kinetic_power": free * rho * (l_out * q_out * a_out + l_in * q_in * a_in),
        "impact_loss": 0.0 * zt,  # booked by the simulator at stop impacts (events)
        "a_out": free * a_out, "a_in": free * a_in,
        "closure_loss": 0.0 * zt,  # booked by the simulator at instant valve closures
    }
    xdot = COLLOCATED_COLUMNS.pack(z=z_dot, z_dot=z_dd, zt=zt_dot, V_out=free * a_out,
                                   V_in=free * a_in)
    return xdot, y, drive, dsg


def _inertial_solve(boat: Boat, x5, theta, speed, u, sea, tank, hyd, wave=None,
                    one_way: bool = False):
    """(p, V_out', V_in') of the exact water-column dynamics; a valve with u = 0 is shut.
    ``wave`` as :func:`_inertial_terms`; ``one_way``: the orifice loss written V^2
    (:func:`models.tank.orifice_head_loss`, the irregular-sea form's)."""
    rho, a1 = boat.water.density, boat.tank.plate_area
    dsg = tank_coefficients(tank)
    cd = dsg.discharge_coefficient
    _, y, drive, _ = _inertial_terms(boat, x5, 0.0, 0.0, 0.0, theta, speed, u, sea, tank,
                                     hyd, 0.0, JET_FLOOR, wave=wave)
    uo, ui = openings(u)
    v_out, v_in = COLLOCATED_COLUMNS.get(x5, "V_out"), COLLOCATED_COLUMNS.get(x5, "V_in")
    open_out = ca.if_else(uo > 0, 1.0, 0.0)
    open_in = ca.if_else(ui > 0, 1.0, 0.0)
    loss_out = open_out * tank_eqs.orifice_head_loss(rho, cd, v_out, uo, one_way=one_way)
    loss_in = open_in * tank_eqs.orifice_head_loss(rho, cd, v_in, ui, one_way=one_way)
    h = HYD.unpack(hyd)
    p = tank_eqs.inertial_pressure(dsg, a1, rho, drive, h["m_p"], h["L_out"], h["L_in"],
                                   loss_out, loss_in, open_out, open_in)
    a_out, a_in = tank_eqs.column_accelerations(rho, p, h["L_out"], h["L_in"], loss_out,
                                                loss_in, open_out, open_in)
    return p, a_out, a_in


def _surge_mass(boat: Boat) -> float:
    """Hull mass with the surge added mass, kg."""
    return boat.hull.mass * (1.0 + boat.resistance.surge_added_mass_fraction)


def _output_vector(y: dict, like) -> ca.SX:
    """y in the order of :data:`CONSISTENT_OUTPUTS` (a missing output is 0, shaped ``like``)."""
    return ca.vertcat(*[y.get(n, 0.0 * like) for n in CONSISTENT_OUTPUTS])


def _smoothing(eps):
    """(max(., 0), |.|) smoothed with width ``eps`` (m/s)."""
    pos = lambda v: tank_eqs.smooth_pos(v, eps)  # noqa: E731
    absw = lambda v: ca.sqrt(v * v + eps * eps)  # noqa: E731
    return pos, absw


def _exact_orifice_velocity(boat: Boat, a1: float, zt, z_dd, fw, u, tank, hyd):
    """The signed orifice velocity w (m/s) of the exact quasi-steady orifice law at plate
    position ``zt`` (m) with heave acceleration ``z_dd`` (m/s^2) and plate force ``fw`` (N);
    ``a1`` is the plate area, m^2."""
    rho, stroke = boat.water.density, boat.tank.stroke
    h = HYD.unpack(hyd)
    f_i = tank_eqs.hull_frame_force(0.0, rho, a1, stroke, zt, z_dd, h["water_inertia"],
                                    h["h_0"])
    f_net = fw - f_i - TANK.get(tank, "c_t") * (zt - h["z_n"])
    return tank_eqs.consistent_orifice_velocity(tank_coefficients(tank), a1, rho, f_net,
                                                *openings(u))


def _inputs():
    """Fresh symbols of the inputs every consistent form shares: u, sea, tank, hyd."""
    return OPENINGS.sym(), SEA.sym(), TANK.sym(), HYD.sym()


def _build_rhs(boat: Boat, a1: float) -> ca.Function:
    """``rhs``: the exact quasi-steady form with surge, x = [z, z', z_t, theta, U]."""
    x = STATE.sym()
    s = STATE.unpack(x)
    u, sea, tank, hyd = _inputs()
    blocked, surge = ca.SX.sym("blocked"), ca.SX.sym("surge")
    speed, theta = s["speed"], s["theta"]
    omega_e = _omega_e(sea, speed)
    _, _, _, z_dd, fw = _wave_and_hull(boat, s["z"], s["z_dot"], theta, omega_e, sea)
    w = _exact_orifice_velocity(boat, a1, s["zt"], z_dd, fw, u, tank, hyd)
    x3 = COLLOCATED.pack(**{n: s[n] for n in COLLOCATED.names})
    xdot3, y, _, _ = _consistent_terms(boat, x3, w, theta, speed, u, sea, tank, hyd,
                                       None, ca.fabs, blocked)
    u_dot = surge * (y["thrust"] - y["resistance"]) / _surge_mass(boat)
    xdot = STATE.pack(**COLLOCATED.unpack(xdot3), theta=omega_e, speed=u_dot)
    return ca.Function("consistent_rhs", [x, u, sea, tank, hyd, blocked, surge],
                       [xdot, _output_vector(y, s["z"])],
                       ["x", "u", "sea", "tank", "hyd", "blocked", "surge"], ["xdot", "y"])


def _build_smooth(boat: Boat, a1: float) -> ca.Function:
    """``smooth``: the collocated quasi-steady form, x = [z, z', z_t], w algebraic."""
    x3, ws, th, us, eps = (COLLOCATED.sym(), ca.SX.sym("w"), ca.SX.sym("theta"),
                           ca.SX.sym("U"), ca.SX.sym("eps"))
    u, sea, tank, hyd = _inputs()
    pos, absw = _smoothing(eps)
    xdot, y, f_net, dsg = _consistent_terms(boat, x3, ws, th, us, u, sea, tank, hyd, pos, absw,
                                            0.0)
    resid = tank_eqs.consistent_residual(dsg, a1, boat.water.density, f_net, ws,
                                         *openings(u), pos, absw)
    return ca.Function("consistent_smooth", [x3, ws, th, us, u, sea, tank, hyd, eps],
                       [xdot, resid, _output_vector(y, COLLOCATED.get(x3, "z"))],
                       ["x", "w", "theta", "U", "u", "sea", "tank", "hyd", "eps"],
                       ["xdot", "residual", "y"])


def _build_inertial_rhs(boat: Boat, a1: float) -> ca.Function:
    """``inertial_rhs``: the exact water-column form with surge,
    x = [z, z', z_t, theta, U, V_out, V_in]."""
    xi = STATE_COLUMNS.sym()
    s = STATE_COLUMNS.unpack(xi)
    u, sea, tank, hyd = _inputs()
    blocked, surge = ca.SX.sym("blocked"), ca.SX.sym("surge")
    x5 = COLLOCATED_COLUMNS.pack(**{n: s[n] for n in COLLOCATED_COLUMNS.names})
    theta, speed = s["theta"], s["speed"]
    p, a_out, a_in = _inertial_solve(boat, x5, theta, speed, u, sea, tank, hyd)
    xdot5, y, _, _ = _inertial_terms(boat, x5, p, a_out, a_in, theta, speed, u, sea, tank, hyd,
                                     blocked, JET_FLOOR)
    u_dot = surge * (y["thrust"] - y["resistance"]) / _surge_mass(boat)
    xdot = STATE_COLUMNS.pack(**COLLOCATED_COLUMNS.unpack(xdot5),
                              theta=_omega_e(sea, speed), speed=u_dot)
    return ca.Function("inertial_rhs", [xi, u, sea, tank, hyd, blocked, surge],
                       [xdot, _output_vector(y, s["z"])],
                       ["x", "u", "sea", "tank", "hyd", "blocked", "surge"], ["xdot", "y"])


def _build_inertial_smooth(boat: Boat, a1: float) -> ca.Function:
    """``inertial_smooth``: the collocated water-column form, x = [z, z', z_t, V_out, V_in],
    z = [p (Pa), V_out', V_in' (m/s^2)] algebraic."""
    xs5, zs, th, us, eps = (COLLOCATED_COLUMNS.sym(), COLUMN_ALGEBRAIC.sym(), ca.SX.sym("theta"),
                            ca.SX.sym("U"), ca.SX.sym("eps"))
    u, sea, tank, hyd = _inputs()
    h, c, a = HYD.unpack(hyd), COLLOCATED_COLUMNS.unpack(xs5), COLUMN_ALGEBRAIC.unpack(zs)
    xdot, y, drive, dsg = _inertial_terms(boat, xs5, a["p"], a["a_out"], a["a_in"], th, us, u,
                                          sea, tank, hyd, 0.0, eps)
    r_o, r_i, r_p = tank_eqs.column_residuals(dsg, a1, boat.water.density, drive, h["m_p"],
                                             h["L_out"], h["L_in"], c["V_out"], c["V_in"],
                                             a["a_out"], a["a_in"], a["p"], *openings(u), eps)
    return ca.Function("inertial_smooth", [xs5, zs, th, us, u, sea, tank, hyd, eps],
                       [xdot, ca.vertcat(r_o, r_i, r_p), _output_vector(y, c["z"])],
                       ["x", "z", "theta", "U", "u", "sea", "tank", "hyd", "eps"],
                       ["xdot", "residual", "y"])


def _column_mode_terms(boat: Boat, a1: float, xs5, zs, th, us, sea, tank, hyd, eps, tau_c,
                       outlet_open: bool, inlet_open: bool, wave=None):
    """(xdot, residual, y) of one valve mode (:func:`_build_column_mode`) at the collocated
    water-column state ``xs5`` with algebraic variables ``zs`` = [p, V_out', V_in']; ``wave``
    as :func:`_inertial_terms` (the forced form of :func:`_build_forced_column_mode`)."""
    u = OPENINGS.pack(outlet=float(outlet_open), inlet=float(inlet_open))
    h, c, a = HYD.unpack(hyd), COLLOCATED_COLUMNS.unpack(xs5), COLUMN_ALGEBRAIC.unpack(zs)
    rho = boat.water.density
    xdot, y, drive, dsg = _inertial_terms(boat, xs5, a["p"], a["a_out"], a["a_in"], th, us,
                                          ca.DM(u), sea, tank, hyd, 0.0, eps, wave=wave)
    r_o, r_i, r_p = tank_eqs.column_residuals(dsg, a1, rho, drive, h["m_p"], h["L_out"],
                                             h["L_in"], c["V_out"], c["V_in"], a["a_out"],
                                             a["a_in"], a["p"], 1.0, 1.0, eps)
    loss = 0.0 * c["z"]
    if not outlet_open:
        r_o = rho * h["L_out"] * (a["a_out"] + c["V_out"] / tau_c)
        loss = loss + (a["p"] - rho * h["L_out"] * a["a_out"]) * dsg.nozzle_area * c["V_out"]
    if not inlet_open:
        r_i = rho * h["L_in"] * (a["a_in"] + c["V_in"] / tau_c)
        loss = loss + (-a["p"] - rho * h["L_in"] * a["a_in"]) * dsg.inlet_area * c["V_in"]
    y["closure_loss"] = loss
    return xdot, ca.vertcat(r_o, r_i, r_p), _output_vector(y, c["z"])


def _build_column_mode(boat: Boat, a1: float, outlet_open: bool, inlet_open: bool
                       ) -> ca.Function:
    """``column_mode``: one valve mode of the collocated water-column form (each valve fully
    open or shut), for the outer convexification of the whole-tank OCP (ocp/convexified.py).

    An open valve's column follows ``inertial_smooth``'s law at u = 1 (the same
    :func:`models.tank.column_residuals`); a shut valve's column obeys the closing law
    rho L V' = -rho L V / tau_c (``tau_c`` in s), which holds V = 0 once it is 0 and stops a
    flowing column within a few tau_c; the valve's work on that column, Delta p Q with
    Delta p the head the valve takes (p - rho L V' at the outlet, -p - rho L V' at the inlet),
    is the mode's ``closure_loss`` (W). Signature (x, z, theta, U, sea, tank, hyd, eps, tau_c)
    -> (xdot, residual, y) as ``inertial_smooth`` (z = [p (Pa), V_out', V_in'])."""
    xs5, zs, th, us, eps, tau_c = (COLLOCATED_COLUMNS.sym(), COLUMN_ALGEBRAIC.sym(),
                                   ca.SX.sym("theta"), ca.SX.sym("U"), ca.SX.sym("eps"),
                                   ca.SX.sym("tau_c"))
    _, sea, tank, hyd = _inputs()
    xdot, res, y = _column_mode_terms(boat, a1, xs5, zs, th, us, sea, tank, hyd, eps, tau_c,
                                      outlet_open, inlet_open)
    name = f"column_mode_{int(outlet_open)}{int(inlet_open)}"
    return ca.Function(name, [xs5, zs, th, us, sea, tank, hyd, eps, tau_c], [xdot, res, y],
                       ["x", "z", "theta", "U", "sea", "tank", "hyd", "eps", "tau_c"],
                       ["xdot", "residual", "y"])


#: State of :func:`forced_column_modes`: z_t (m), V_out, V_in (m/s) (the hull's z, z' are in
#: the ``forcing`` input).
FORCED_MODE_STATE = Layout.scalars("x", ("zt", "V_out", "V_in"))


def _build_forced_column_mode(boat: Boat, a1: float, outlet_open: bool, inlet_open: bool
                              ) -> ca.Function:
    """``forced_column_mode``: :func:`_build_column_mode` with the sea given as ``forcing``
    (:data:`models.layout.FORCING`, as ``forced_inertial`` takes it: the wave, the hull's
    heave z, z', z'' and F_w at the boat) instead of (theta, sea), for the whole-tank OCP over
    an irregular sea (ocp/window_tank.py). Signature (x, z, U, forcing, tank, hyd, eps, tau_c)
    -> (xdot, residual, y), x = [z_t, V_out, V_in] (:data:`FORCED_MODE_STATE`), xdot its
    rates, z = [p (Pa), V_out', V_in']; ``omega_e`` is reported as 0."""
    x3, zs, us, eps, tau_c = (FORCED_MODE_STATE.sym(), COLUMN_ALGEBRAIC.sym(), ca.SX.sym("U"),
                              ca.SX.sym("eps"), ca.SX.sym("tau_c"))
    _, _, tank, hyd = _inputs()
    forcing = FORCING.sym()
    wave, z, z_dot = _forced_wave(forcing)
    s = FORCED_MODE_STATE.unpack(x3)
    xs5 = COLLOCATED_COLUMNS.pack(z=z, z_dot=z_dot, zt=s["zt"], V_out=s["V_out"],
                                  V_in=s["V_in"])
    xdot5, res, y = _column_mode_terms(boat, a1, xs5, zs, 0.0, us, None, tank, hyd, eps,
                                       tau_c, outlet_open, inlet_open, wave=wave)
    c = COLLOCATED_COLUMNS.unpack(xdot5)
    xdot = FORCED_MODE_STATE.pack(zt=c["zt"], V_out=c["V_out"], V_in=c["V_in"])
    name = f"forced_column_mode_{int(outlet_open)}{int(inlet_open)}"
    return ca.Function(name, [x3, zs, us, forcing, tank, hyd, eps, tau_c], [xdot, res, y],
                       ["x", "z", "U", "forcing", "tank", "hyd", "eps", "tau_c"],
                       ["xdot", "residual", "y"])


def _forced_wave(forcing):
    """((zeta, zeta', zeta'', z'', F_w), z, z') of the ``forcing`` input."""
    fc = FORCING.unpack(forcing)
    return (fc["zeta"], fc["zeta_dot"], fc["zeta_ddot"], fc["z_ddot"], fc["Fw"]), fc["z"], \
        fc["z_dot"]


def _build_forced(boat: Boat, a1: float) -> ca.Function:
    """``forced``: the exact quasi-steady tank and surge with the sea given as ``forcing``,
    x = [z_t, U]."""
    xf = FORCED_STATE.sym()
    zt, speed = FORCED_STATE.get(xf, "zt"), FORCED_STATE.get(xf, "speed")
    u, _, tank, hyd = _inputs()
    forcing = FORCING.sym()
    blocked, surge = ca.SX.sym("blocked"), ca.SX.sym("surge")
    wave, z, z_dot = _forced_wave(forcing)
    _, _, _, z_dd, fw = wave
    w = _exact_orifice_velocity(boat, a1, zt, z_dd, fw, u, tank, hyd)
    xdot, y, _, _ = _consistent_terms(boat, COLLOCATED.pack(z=z, z_dot=z_dot, zt=zt), w, 0.0,
                                      speed, u, None, tank, hyd, None, ca.fabs, blocked,
                                      wave=wave)
    u_dot = surge * (y["thrust"] - y["resistance"]) / _surge_mass(boat)
    xdot_f = FORCED_STATE.pack(zt=COLLOCATED.get(xdot, "zt"), speed=u_dot)
    return ca.Function("consistent_forced", [xf, u, forcing, tank, hyd, blocked, surge],
                       [xdot_f, _output_vector(y, zt)],
                       ["x", "u", "forcing", "tank", "hyd", "blocked", "surge"], ["xdot", "y"])


def _build_forced_inertial(boat: Boat, a1: float) -> ca.Function:
    """``forced_inertial``: the exact water-column form and surge with the sea given as
    ``forcing``, x = [z_t, U, V_out, V_in] (:data:`FORCED_COLUMNS`)."""
    xf = FORCED_COLUMNS.sym()
    s = FORCED_COLUMNS.unpack(xf)
    u, _, tank, hyd = _inputs()
    forcing = FORCING.sym()
    blocked, surge = ca.SX.sym("blocked"), ca.SX.sym("surge")
    wave, z, z_dot = _forced_wave(forcing)
    x5 = COLLOCATED_COLUMNS.pack(z=z, z_dot=z_dot, zt=s["zt"], V_out=s["V_out"], V_in=s["V_in"])
    p, a_out, a_in = _inertial_solve(boat, x5, 0.0, s["speed"], u, None, tank, hyd, wave=wave,
                                     one_way=True)
    xdot5, y, _, _ = _inertial_terms(boat, x5, p, a_out, a_in, 0.0, s["speed"], u, None, tank,
                                     hyd, blocked, JET_FLOOR, wave=wave)
    u_dot = surge * (y["thrust"] - y["resistance"]) / _surge_mass(boat)
    c = COLLOCATED_COLUMNS.unpack(xdot5)
    xdot = FORCED_COLUMNS.pack(zt=c["zt"], speed=u_dot, V_out=c["V_out"], V_in=c["V_in"])
    return ca.Function("consistent_forced_inertial", [xf, u, forcing, tank, hyd, blocked, surge],
                       [xdot, _output_vector(y, s["zt"])],
                       ["x", "u", "forcing", "tank", "hyd", "blocked", "surge"], ["xdot", "y"])


def _build_forced_smooth(boat: Boat, a1: float) -> ca.Function:
    """``forced_smooth``: ``smooth`` with the sea given as ``forcing``, x = [z_t]."""
    x1, ws, us, eps = FORCED_COLLOCATED.sym(), ca.SX.sym("w"), ca.SX.sym("U"), ca.SX.sym("eps")
    zt = FORCED_COLLOCATED.get(x1, "zt")
    u, _, tank, hyd = _inputs()
    forcing = FORCING.sym()
    pos, absw = _smoothing(eps)
    wave, z, z_dot = _forced_wave(forcing)
    xdot, y, f_net, dsg = _consistent_terms(boat, COLLOCATED.pack(z=z, z_dot=z_dot, zt=zt), ws,
                                            0.0, us, u, None, tank, hyd, pos, absw, 0.0,
                                            wave=wave)
    resid = tank_eqs.consistent_residual(dsg, a1, boat.water.density, f_net, ws,
                                         *openings(u), pos, absw)
    return ca.Function("consistent_forced_smooth", [x1, ws, us, u, forcing, tank, hyd, eps],
                       [COLLOCATED.get(xdot, "zt"), resid, _output_vector(y, zt)],
                       ["x", "w", "U", "u", "forcing", "tank", "hyd", "eps"],
                       ["xdot", "residual", "y"])


@lru_cache(maxsize=16)
def _consistent_model(key: tuple) -> ConsistentModel:
    water, hull, resistance, plate_area, stroke = key
    boat = Boat(water=water, hull=hull, resistance=resistance)
    boat = boat.with_tank(length=plate_area / boat.tank.beam, stroke=stroke)
    # the key's plate area (the tank's length x beam may differ from it in the last bit)
    builders = (_build_rhs, _build_smooth, _build_inertial_rhs, _build_inertial_smooth,
                _build_forced, _build_forced_smooth,
                _build_forced_inertial)  # the fields of ConsistentModel, in order
    return ConsistentModel(boat, *(build(boat, plate_area) for build in builders))


def consistent_model(boat: Boat) -> ConsistentModel:
    """The consistent-variant Functions for ``boat`` (built once per hull/water/plate)."""
    return _consistent_model(_boat_key(boat))


#: The valve modes (outlet open, inlet open) of :func:`column_modes`, in order.
COLUMN_MODES = ((True, True), (True, False), (False, True), (False, False))


@lru_cache(maxsize=16)
def _column_modes(key: tuple) -> tuple[ca.Function, ...]:
    water, hull, resistance, plate_area, stroke = key
    boat = Boat(water=water, hull=hull, resistance=resistance)
    boat = boat.with_tank(length=plate_area / boat.tank.beam, stroke=stroke)
    return tuple(_build_column_mode(boat, plate_area, o, i) for o, i in COLUMN_MODES)


def column_modes(boat: Boat) -> tuple[ca.Function, ...]:
    """The ``column_mode`` Functions of ``boat``, one per valve mode of
    :data:`COLUMN_MODES` (built once per hull/water/plate, :func:`_build_column_mode`)."""
    return _column_modes(_boat_key(boat))


@lru_cache(maxsize=16)
def _forced_column_modes(key: tuple) -> tuple[ca.Function, ...]:
    water, hull, resistance, plate_area, stroke = key
    boat = Boat(water=water, hull=hull, resistance=resistance)
    boat = boat.with_tank(length=plate_area / boat.tank.beam, stroke=stroke)
    return tuple(_build_forced_column_mode(boat, plate_area, o, i) for o, i in COLUMN_MODES)


def forced_column_modes(boat: Boat) -> tuple[ca.Function, ...]:
    """The ``forced_column_mode`` Functions of ``boat``, one per valve mode of
    :data:`COLUMN_MODES` (built once per hull/water/plate,
    :func:`_build_forced_column_mode`)."""
    return _forced_column_modes(_boat_key(boat))


def _require_paper_hull(boat: Boat) -> None:
    if hull_eqs.hydrodynamics_name(boat.hull) != "paper" or boat.hull.plate_force != "hull":
        raise InputError("hydrodynamics", "paper with plate_force hull for the paper variant "
                         "(the published model)",
                         f"{hull_eqs.hydrodynamics_name(boat.hull)}/{boat.hull.plate_force}")


@lru_cache(maxsize=16)
def _paper_model(key: tuple) -> PaperModel:
    water, hull, resistance, plate_area, stroke = key
    boat = Boat(water=water, hull=hull, resistance=resistance)
    rho = water.density
    x = PAPER_STATE.sym()
    gate, stop = ca.SX.sym("gate"), ca.SX.sym("stop")
    fw_over, use_over = ca.SX.sym("fw_override"), ca.SX.sym("use_override")
    sea, tank = SEA.sym(), TANK.sym()
    speed0, hydro, keep = ca.SX.sym("speed0"), ca.SX.sym("hydro_force"), ca.SX.sym("keep")
    drag_area = ca.SX.sym("drag_area")
    dsg = tank_coefficients(tank)
    omega_e = _omega_e(sea, speed0)
    z, z_dot, zt, theta = (PAPER_STATE.get(x, n) for n in PAPER_STATE.names)
    zeta, zeta_d, zeta_dd, z_dd, _ = _wave_and_hull(boat, z, z_dot, theta, omega_e, sea)
    fw_rel = hull.mass * (zeta_dd - z_dd)  # Eq. 27's integrand m d2(zeta - z)/dt2
    fw_hyd = hull.added_mass * (zeta_dd - z_dd) + hull.damping * (zeta_d - z_dot) \
        + hull.stiffness * (zeta - z)  # Eq. 12
    fw = ca.if_else(use_over > 0.5, fw_over, ca.if_else(hydro > 0.5, fw_hyd, fw_rel))
    f_net = fw - dsg.stiffness * zt
    moving = gate * (1.0 - stop)
    zt_dot = moving * tank_eqs.paper_plate_velocity(dsg, plate_area, rho, f_net)
    f_r_moving = tank_eqs.paper_jet_force(dsg, plate_area, rho, zt_dot)
    f_r = ca.if_else(stop > 0.5, gate * keep * ca.fmax(f_net, 0.0), f_r_moving)
    v_r = ca.sqrt(2.0 * f_r / (rho * dsg.nozzle_area))
    v_drag = res_eqs.paper_drag_speed(f_r, rho, drag_area)
    y = {
        "zeta": zeta, "zeta_dot": zeta_d, "zeta_ddot": zeta_dd, "z_ddot": z_dd, "Fw": fw,
        "F_net": f_net, "zt_dot": zt_dot, "F_r": f_r, "V_r": v_r, "V_drag": v_drag,
        "plate_power": fw * zt_dot, "jet_power": 0.5 * rho * dsg.nozzle_area * v_r**3,
        "Fw_zeta": fw * zeta, "Fr_zt": f_r * zt,
    }
    xdot = PAPER_STATE.pack(z=z_dot, z_dot=z_dd, zt=zt_dot, theta=omega_e)
    yv = ca.vertcat(*[y[n] for n in PAPER_OUTPUTS])
    rhs = ca.Function("paper_rhs",
                      [x, gate, stop, fw_over, use_over, sea, tank, speed0, hydro, keep,
                       drag_area], [xdot, yv],
                      ["x", "gate", "stop", "fw_override", "use_override", "sea", "tank",
                       "speed0", "hydro_force", "keep_stop_force", "drag_area"],
                      ["xdot", "y"])
    return PaperModel(boat, rhs)


def paper_model(boat: Boat) -> PaperModel:
    """The paper-variant Functions for ``boat`` (built once per hull/water/plate).

    The paper variant is the published model: it needs the paper's hydrodynamics with the
    plate driven by the hull's force (:class:`InputError` otherwise)."""
    _require_paper_hull(boat)
    return _paper_model(_boat_key(boat))

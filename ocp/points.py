"""Point models: the dynamics the transcription collocates, one point at a time.

Each point model maps (x, z, theta, U, u, c_t, radius, p) to (xdot in physical time, algebraic
residuals, outputs). ``p`` is the NLP parameter vector (:data:`PARAM_NAMES`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.dynamics import CONSISTENT_OUTPUTS, consistent_model, paper_model
from wave_actuator_ocp.models.layout import (ALGEBRAIC, COLLOCATED, COLLOCATED_COLUMNS,
                                             COLUMN_ALGEBRAIC, HYD, OPENINGS,
                                             PAPER_COLLOCATED, PAPER_OPENINGS, PAPER_STATE,
                                             SEA)
from wave_actuator_ocp.models.parameters import geometric_nozzle_length
from wave_actuator_ocp.models.tank import smooth_pos
from wave_actuator_ocp.models.waves import encounter_frequency

#: NLP parameters: sea state, fixed tank data, smoothing width, objective scaling, penalties,
#: then the ``hyd`` input (:data:`models.layout.HYD`: L_out, L_in, m_p, water_inertia, z_n,
#: h_0) under its own names, then whether the column lengths follow the nozzle radius
#: (``L_out_tied`` = 1: the tank's geometric nozzle length, pipe + 0.85 r, of the radius
#: decided; ``L_in_tied`` = 1: the inlet's length is the nozzle's; :func:`column_lengths_of`).
PARAM_NAMES = ("A0", "omega", "k", "cos_phi", "b_t", "C_dis", "A_in_fixed", "inlet_tied",
               "eps", "obj_scale", "u_reg", "zt_reg", "drag_area") + HYD.names + (
    "L_out_tied", "L_in_tied")
param_index = PARAM_NAMES.index  #: position of a named NLP parameter in p

#: Residuals of the force balance are scaled by this (1/N), so that they read in ~10 kPa.
RESIDUAL_SCALE = 1e-4
#: Unit of the algebraic tank pressure of the water-column form, Pa.
PRESSURE_UNIT = 1e3
#: Scaling of the water-column residuals (outlet, inlet in Pa; plate in N).
COLUMN_RESIDUAL_SCALE = (1e-3, 1e-3, 1e-4)

PAPER_OUTPUTS = ("Fw", "F_net", "F_r", "V_drag")


def sea_of(p):
    """The ``sea`` input of the model Functions from the NLP parameters."""
    return ca.vertcat(*(p[param_index(n)] for n in SEA.names))


def column_lengths_of(radius, p):
    """(L_out, L_in), m: the nozzle's and the inlet's water-column lengths for the nozzle
    radius ``radius`` (m, a decision variable): the tank's geometric nozzle length
    (:func:`models.parameters.geometric_nozzle_length`) where
    ``L_out_tied`` = 1, else the parameter L_out; the inlet's the nozzle's where ``L_in_tied``
    = 1, else L_in (:attr:`models.parameters.Tank.nozzle_column_length`)."""
    t_out, t_in = p[param_index("L_out_tied")], p[param_index("L_in_tied")]
    l_out = t_out * geometric_nozzle_length(radius) + (1.0 - t_out) * p[param_index("L_out")]
    l_in = t_in * l_out + (1.0 - t_in) * p[param_index("L_in")]
    return l_out, l_in


def hyd_of(p, radius=None):
    """The ``hyd`` input of the consistent Functions from the NLP parameters, with the
    column lengths of the nozzle radius ``radius`` (m; :func:`column_lengths_of`) when given."""
    vals = [p[param_index(n)] for n in HYD.names]
    if radius is not None:
        vals[HYD.names.index("L_out")], vals[HYD.names.index("L_in")] = \
            column_lengths_of(radius, p)
    return ca.vertcat(*vals)


def omega_e_of(p, speed):
    """Encounter frequency omega - k U cos(phi), rad/s (:func:`models.waves.encounter_frequency`)."""
    return encounter_frequency(p[param_index("omega")], p[param_index("k")], speed,
                               p[param_index("cos_phi")])


@dataclass(frozen=True)
class PointModel:
    """Sizes and names of one variant's collocated dynamics."""

    variant: str
    n_x: int
    n_z: int
    n_u: int
    outputs: tuple[str, ...]
    state_names: tuple[str, ...]
    stroke: float  #: H_t, m
    boat: Boat
    thrust_output: str = "thrust"  #: output whose period mean the thrust constraint takes
    #: water-column states V_out, V_in and algebraic (p, V_out', V_in') instead of w
    inertial: bool = False
    alg_names: tuple[str, ...] = ("w",)

    def evaluate(self, x, z, theta, speed, u, c_t, radius, p):
        """(xdot, residual, y) at one point; c_t in N/m, radius in m."""
        if self.variant == "consistent" and self.inertial:
            return _inertial_point(self.boat, x, z, theta, speed, u, c_t, radius, p)
        if self.variant == "consistent":
            return _consistent_point(self.boat, x, z, theta, speed, u, c_t, radius, p)
        return _paper_point(self.boat, x, theta, speed, u, c_t, radius, p, self.stroke)


def point_model(boat: Boat, variant: str) -> PointModel:
    """The point model of ``variant`` for ``boat``."""
    if variant == "consistent" and boat.tank.inertial:
        return PointModel("consistent", COLLOCATED_COLUMNS.size, COLUMN_ALGEBRAIC.size,
                          OPENINGS.size, CONSISTENT_OUTPUTS, COLLOCATED_COLUMNS.names,
                          boat.tank.stroke, boat, inertial=True,
                          alg_names=COLUMN_ALGEBRAIC.names)
    if variant == "consistent":
        return PointModel("consistent", COLLOCATED.size, ALGEBRAIC.size, OPENINGS.size,
                          CONSISTENT_OUTPUTS, COLLOCATED.names, boat.tank.stroke, boat,
                          alg_names=ALGEBRAIC.names)
    return PointModel("paper", PAPER_COLLOCATED.size, 0, PAPER_OPENINGS.size, PAPER_OUTPUTS,
                      PAPER_COLLOCATED.names, boat.tank.stroke, boat, "F_r")


def tank_vector_of(c_t, radius, p):
    """The ``tank`` input of the model Functions, [b_t, c_t, A2, A_in, C_dis], from the
    decision variables and the parameters; A_in is tied to A2 when ``inlet_tied`` = 1."""
    a2 = math.pi * radius**2
    tied = p[param_index("inlet_tied")]
    a_in = tied * a2 + (1.0 - tied) * p[param_index("A_in_fixed")]
    return ca.vertcat(p[param_index("b_t")], c_t, a2, a_in, p[param_index("C_dis")])


def _consistent_point(boat, x, z, theta, speed, u, c_t, radius, p):
    model = consistent_model(boat)
    xdot, res, y = model.smooth(x, ALGEBRAIC.get(z, "w"), theta, speed, u, sea_of(p),
                                tank_vector_of(c_t, radius, p), hyd_of(p, radius),
                                p[param_index("eps")])
    return xdot, res * RESIDUAL_SCALE, y


def _inertial_point(boat, x, z, theta, speed, u, c_t, radius, p):
    """Water-column form: x = [z, z', z_t, V_out, V_in], z = [p (kPa), V_out', V_in']."""
    model = consistent_model(boat)
    a = COLUMN_ALGEBRAIC.unpack(z)
    zs = COLUMN_ALGEBRAIC.pack(p=a["p"] * PRESSURE_UNIT, a_out=a["a_out"], a_in=a["a_in"])
    xdot, res, y = model.inertial_smooth(x, zs, theta, speed, u, sea_of(p),
                                         tank_vector_of(c_t, radius, p), hyd_of(p, radius),
                                         p[param_index("eps")])
    return xdot, res * ca.DM(COLUMN_RESIDUAL_SCALE), y


def _paper_point(boat, x, theta, speed, u, c_t, radius, p, stroke):
    """Paper variant with the plate resting on its stop (z_t = H_t): F_r = gate F_net+ and
    V_drag = sqrt(2 F_r / (rho C)), smoothed with width eps (m/s) and 1000 eps (N)."""
    model = paper_model(boat)
    x4 = PAPER_STATE.pack(z=PAPER_COLLOCATED.get(x, "z"), z_dot=PAPER_COLLOCATED.get(x, "z_dot"),
                          zt=stroke, theta=theta)
    xdot, y = model.rhs(x4, 1.0, 1.0, 0.0, 0.0, sea_of(p), tank_vector_of(c_t, radius, p), speed,
                        0.0, 1.0, p[param_index("drag_area")])
    fw = y[model.output_index("Fw")]
    f_net = y[model.output_index("F_net")]
    eps = p[param_index("eps")]
    f_r = PAPER_OPENINGS.get(u, "gate") * smooth_pos(f_net, 1e3 * eps)
    rho = boat.water.density
    v_drag = ca.sqrt(2.0 * f_r / (rho * p[param_index("drag_area")]) + eps**2) - eps
    return (xdot[PAPER_STATE.span("z", "z_dot")], ca.DM.zeros(0, 1),
            ca.vertcat(fw, f_net, f_r, v_drag))

"""The nozzle radius as a decision of the periodic OCP moves the water columns with it: the
column lengths are the tank's geometric ones (pipe + 0.85 r) of the radius decided, so the
collocated dynamics at a radius r are those of the boat built with r (what the simulator and
verify run)."""
import casadi as ca
import numpy as np
import pytest

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.dynamics import hydraulic_vector
from wave_actuator_ocp.models.layout import HYD
from wave_actuator_ocp.ocp import OcpConfig
from wave_actuator_ocp.ocp.points import column_lengths_of, point_model
from wave_actuator_ocp.ocp.solve import nlp_parameters

SEA = SeaState(1.06, 1 / 6.0)


@pytest.mark.parametrize("radius", [0.05, 0.1, 0.3, 0.5])
def test_collocated_point_at_a_radius_is_the_boat_built_with_it(radius):
    """At one state, the point model of the default boat (r = 0.1 m) evaluated at the radius
    r equals the point model of the boat whose tank has r, evaluated at r: the rates,
    residuals and outputs (the thrust among them) agree to rounding. Before the lengths
    followed the radius, the outlet column's residual differed by rho (L(r) - L(0.1)) V'."""
    base = Boat()
    moved = base.with_tank(nozzle_radius=radius)
    x = np.array([0.02, -0.1, 0.27, 1.3, 0.2])  # z, z', z_t, V_out, V_in
    z = np.array([4.0, 2.5, -1.5])  # p (kPa), V_out', V_in'
    args = (x, z, 0.7, 0.3, np.array([1.0, 0.0]), 5.0e6, radius)
    ref = [np.asarray(v).ravel() for v in point_model(moved, "consistent").evaluate(
        *args, ca.DM(nlp_parameters(moved, SEA, OcpConfig())))]
    got = [np.asarray(v).ravel() for v in point_model(base, "consistent").evaluate(
        *args, ca.DM(nlp_parameters(base, SEA, OcpConfig())))]
    for a, b in zip(got, ref):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_column_lengths_follow_the_radius_only_where_they_are_geometric():
    """The lengths are pipe + 0.85 r of the radius decided where the tank's are its geometric
    ones (the default), and the tank's given lengths where it sets them (a set nozzle length;
    the quasi-steady tank's 0)."""
    for boat in (Boat(), Boat().with_tank(nozzle_length_m=0.9, inlet_length_m=0.4),
                 Boat().quasi_steady()):
        p = nlp_parameters(boat, SEA, OcpConfig())
        for r in (0.05, 0.2, 0.5):
            l_out, l_in = (float(v) for v in column_lengths_of(r, ca.DM(p)))
            hyd = HYD.unpack(hydraulic_vector(boat.with_tank(nozzle_radius=r).tank))
            assert l_out == pytest.approx(float(hyd["L_out"]), abs=1e-12)
            assert l_in == pytest.approx(float(hyd["L_in"]), abs=1e-12)

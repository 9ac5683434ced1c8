"""The convex upper bound (studies/bound.py): >= every feasible policy of the exact model
(forward simulations, independent of the OCP), >= the OCP optimum, and tight where it should be."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.simulation.consistent import cruise_speed, periodic_steady_state
from wave_actuator_ocp.simulation.valves import PhaseSchedule
from wave_actuator_ocp.studies.bound import (BoundSettings, sin_extrema, fixed_speed_bound, lp_bound,
                           speed_bound)

TWO_PI = 2 * math.pi


def half_wave_rule(a: float, w: float = math.pi) -> PhaseSchedule:
    """Outlet open on [a, a + w), inlet on [a + pi, a + pi + w) (phase mod 2 pi, rad)."""
    cuts = sorted({0.0, *((x % TWO_PI) for x in (a, a + w, a + math.pi, a + math.pi + w))})
    mids = [(c + e) / 2 for c, e in zip(cuts, cuts[1:] + [TWO_PI])]
    inside = [lambda m, s=s: (m - s) % TWO_PI < w for s in (a, a + math.pi)]
    return PhaseSchedule.from_arrays(cuts, [float(inside[0](m)) for m in mids],
                                     [float(inside[1](m)) for m in mids])


def test_sin_extrema_exact() -> None:
    rng = np.random.default_rng(1)
    a = rng.uniform(-10, 10, 200)
    b = a + rng.uniform(0, 3, 200)
    hi, lo = sin_extrema(a, b)
    dense = np.sin(np.linspace(a, b, 4001))
    assert np.all(hi >= dense.max(axis=0) - 1e-12) and np.all(hi - dense.max(axis=0) < 1e-6)
    assert np.all(lo <= dense.min(axis=0) + 1e-12) and np.all(dense.min(axis=0) - lo < 1e-6)


CASES = [(1.0, 0.2, 0.1, 0.0), (2.0, 0.25, 0.3, 0.0), (2.0, 0.25, 0.5, 500.0),
         (0.5, 0.45, 0.1, 0.0), (1.5, 0.35, 0.2, 200.0)]


@pytest.mark.parametrize("height, freq, radius, c_t", CASES)
def test_bound_above_simulated_policies(height, freq, radius, c_t) -> None:
    """Mean thrust and plate power of valve rules (forward simulation) <= the LP bound."""
    boat = Boat.paper().with_tank(nozzle_radius=radius, stiffness=c_t)
    sea, speed = SeaState(height, freq), 0.6
    st = BoundSettings(5000.0, radius, (0.0, 6.0))
    t_ub = fixed_speed_bound(boat, sea, speed, st).thrust_N
    p_ub = fixed_speed_bound(boat, sea, speed, st, "power").power_W
    best = -math.inf
    for a in (0.0, 0.75 * math.pi, math.pi, 1.25 * math.pi):
        ps = periodic_steady_state(boat, sea, speed, half_wave_rule(a))
        assert ps.converged
        # the relaxation assumes mass balance; a simulator that loses it is flagged here
        assert ps.means["Q_out"] == pytest.approx(ps.means["Q_in"], rel=1e-3, abs=1e-7), \
            "forward simulation does not conserve volume over the period (simulator defect)"
        assert ps.means["thrust"] <= t_ub * (1 + 1e-9)
        assert ps.means["plate_power"] <= p_ub * (1 + 1e-9)
        best = max(best, ps.means["thrust"])
    # the best half-wave rule (outlet on the plate-force crest) nearly reaches the bound
    assert best > 0.75 * t_ub


def test_speed_bound_above_simulated_cruise_speed() -> None:
    boat, sea = Boat.paper(), SeaState(1.25, 0.3)
    b = speed_bound(boat, sea, BoundSettings(5000.0, 0.1, (0.0, 6.0)))
    u = cruise_speed(boat, sea, half_wave_rule(math.pi)).speed
    assert 0 < u <= b.branch_speed_m_s <= b.speed_m_s
    t_ub, _ = lp_bound(boat, sea, np.array([b.branch_speed_m_s]),
                       BoundSettings(5000.0, 0.1, (0.0, 6.0)))
    assert t_ub[0] < float(resistance(boat, b.branch_speed_m_s))  # infeasible end reported


def test_bound_grows_with_design_bounds() -> None:
    boat, sea = Boat.paper(), SeaState(1.5, 0.25)
    vals = [speed_bound(boat, sea, BoundSettings(c, r, (0.0, 6.0))).branch_speed_m_s
            for c, r in ((0.0, 0.1), (5000.0, 0.1), (5000.0, 0.2), (5000.0, 0.4))]
    assert all(b >= a - 1e-9 for a, b in zip(vals, vals[1:])) and vals[-1] > vals[0]
    wide = speed_bound(boat, sea, BoundSettings(5000.0, 0.1, (0.0, 6.0)))
    narrow = speed_bound(boat, sea, BoundSettings(5000.0, 0.1, (0.0, 0.3)))
    assert narrow.speed_m_s == pytest.approx(0.3) and wide.speed_m_s > 0.3

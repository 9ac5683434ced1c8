"""verify searches an optimum's periodic orbit where the optimum has it (ocp/reach.py:
orbit_start_zt): with a weak spring the plate holds any mean position for hundreds of periods,
and the orbit an optimum claims is found only from there."""
from __future__ import annotations

import math

import pytest

from wave_actuator_ocp.ocp.reach import orbit_start_zt


def test_the_start_is_the_middle_of_the_predicted_range_or_the_stop_it_touches():
    assert orbit_start_zt({"zt_min_m": 0.1, "zt_max_m": 0.3}, 0.5) == pytest.approx(0.2)
    assert orbit_start_zt({"zt_min_m": 0.49, "zt_max_m": 0.53}, 0.5) == 0.5
    assert orbit_start_zt({"zt_min_m": -0.03, "zt_max_m": 0.01}, 0.5) == 0.0
    # a range touching a stop (within 1e-6 of the stroke): the stop itself
    assert orbit_start_zt({"zt_min_m": -1e-8, "zt_max_m": 0.0034}, 0.5) == 0.0
    assert orbit_start_zt({"zt_min_m": 0.4975, "zt_max_m": 0.50000001}, 0.5) == 0.5
    assert orbit_start_zt({"zt_min_m": 1e-5, "zt_max_m": 0.0034}, 0.5) == pytest.approx(0.001705)
    for bad in ({}, {"zt_min_m": 0.1}, {"zt_min_m": None, "zt_max_m": 0.2},
                {"zt_min_m": math.nan, "zt_max_m": 0.2}, {"zt_min_m": "x", "zt_max_m": 0.2}):
        assert orbit_start_zt(bad, 0.5) is None


def test_a_paper_spring_optimum_on_the_top_stop_is_verified_there(tmp_path):
    """The whole tank with the paper's c_t = 20 N/m, H 1.02 m, f 0.202 Hz (a bin of the
    shipped year), 20 intervals: the optimum rides on the top stop (z_t 0.4975-0.5 m). From
    that stop the simulator finds the orbit there (plate 0.4973-0.4998 m, measured): cruise
    speed to 0.06 %, mean thrust to 0.14 %. The schedule still fails verify: its tank holds
    2.5 t less water than the hull body was built with (hull_contents). Searched from
    mid-stroke (the former start), the plate drifts by about 2e-5 m a period and after 400
    periods has no orbit (thrust -0.07 N against 1.27 N predicted), a run of about 90 s, not
    repeated here."""
    import wave_actuator_ocp as wao
    from wave_actuator_ocp.ocp.config import OcpConfig
    from wave_actuator_ocp.ocp.optimize import optimize, write_outputs
    from wave_actuator_ocp.ocp.verify import verify
    # the optimiser alone (the front door's reach verdict, from mid-stroke, is slow here)
    res = optimize(wao.Boat().with_tank(stiffness=20.0), wao.SeaState(1.02, 0.202),
                   OcpConfig(c_t_bounds=(20.0, 20.0), intervals=20))
    assert res.success
    stroke = res.boat.tank.stroke
    lo, hi = res.metrics["zt_min_m"], res.metrics["zt_max_m"]
    assert hi == pytest.approx(stroke, abs=1e-6) and lo > 0.9 * stroke  # on the top stop
    write_outputs(res, tmp_path, plot=False)
    rep = verify(tmp_path, tolerance=0.01, surge=False, plot=False)
    c = rep["checks"]
    assert c["periodic_steady_state"]["ok"]
    sim_lo, sim_hi = c["zt_range"]["simulated_m"]
    assert sim_lo > 0.99 * stroke and sim_hi <= stroke + 1e-9  # the same orbit: on the stop
    assert c["cruise_speed"]["rel_error"] < 0.01
    assert c["energy_balance"]["ok"]
    assert not c["reach"]["counted"] and "outside the hull model" in c["reach"]["note"]
    # but on the top stop the tank holds rho A1 (z_t - z_n) = 1025 * 10 * 0.247 = 2.5 t less
    # water than the hull body (9.3 t, its water at the neutral): outside the hull model
    hc = c["hull_contents"]
    assert not hc["ok"] and not rep["passed"]
    assert hc["rel_error"] == pytest.approx(1025.0 * 10.0 * (hc["mean_zt_m"] - 0.25) / 9310.4,
                                            rel=1e-3)
    assert 0.25 < hc["rel_error"] < 0.28


def test_a_stiff_springs_orbit_holds_the_bodys_water():
    """The default boat's optimum (c_t free) keeps the plate within millimetres of the
    neutral: the hull_contents check passes by a wide margin."""
    import wave_actuator_ocp as wao
    from wave_actuator_ocp.ocp.verify import CONTENTS_TOL, hull_contents
    boat = wao.Boat().with_tank(stiffness=1.0e6)
    ok = hull_contents(boat, boat.tank.spring_neutral + 0.003)
    assert ok["ok"] and ok["rel_error"] < 0.1 * CONTENTS_TOL
    limit = CONTENTS_TOL * boat.hull.mass / (boat.water.density * boat.tank.plate_area)
    assert hull_contents(boat, boat.tank.spring_neutral + 0.99 * limit)["ok"]
    assert not hull_contents(boat, boat.tank.spring_neutral - 1.01 * limit)["ok"]
    assert hull_contents(wao.Boat.paper(), 0.3) is None  # no tank in the paper's hull

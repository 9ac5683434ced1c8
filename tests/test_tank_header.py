"""The tank header h_0 (docs/model.md §4c, "The plate's force balance, from both sides").

The water height above the plate is h = H_t - z_t + h_0 wherever the tank water's inertia
enters; at rest in still water the plate stays at the spring neutral (the static pressures
cancel); a constant hull acceleration displaces it by the closed form of the force balance;
the energy audit closes with the header; the header reaches the NLP parameters, schedule.json,
the CLI and the study key; the tank's reaction on the hull is what the plate's balance says.
"""
from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
from scipy.optimize import brentq

import wave_actuator_ocp as wao
from wave_actuator_ocp.models import Boat, InputError, SeaState
from wave_actuator_ocp.models.dynamics import (CONSISTENT_OUTPUTS, consistent_model,
                                               hydraulic_vector, tank_vector)
from wave_actuator_ocp.models.layout import HYD, SEA, STATE, STATE_COLUMNS
from wave_actuator_ocp.models.parameters import DEFAULT_TANK_HEADER, QUASI_STEADY
from wave_actuator_ocp.models.tank_reaction import omitted_force, reaction_ratios
from wave_actuator_ocp.simulation.consistent import periodic_steady_state, simulate
from wave_actuator_ocp.simulation.valves import PhaseSchedule

#: Check valves: both gates open the whole period, the check valves decide the flows.
CHECK_VALVES = PhaseSchedule((0.0,), (1.0,), (1.0,))
SHUT = PhaseSchedule((0.0,), (0.0,), (0.0,))
#: A calm sea (A0 = 0): the hull's acceleration is then set by its displacement alone.
CALM = SEA.pack(A0=0.0, omega=1.0, k=1.0 / 9.81, cos_phi=-1.0)
C_T = 5.0e6  #: a stiff spring (N/m) that keeps the plate off its stops


def _boat(header: float = DEFAULT_TANK_HEADER, **tank) -> Boat:
    """The paper's boat (constant coefficients, F_w = m z'') with every effect on."""
    return Boat.paper().with_water_columns().with_tank(stiffness=C_T, tank_header_m=header,
                                                       **tank)


def _outputs(boat: Boat, z: float, zt: float, u=(1.0, 1.0), columns: bool = True) -> dict:
    """Outputs (and xdot) of the model's exact right-hand side, hull displaced by ``z`` (m) at
    rest in a calm sea, plate at ``zt`` (m), columns at rest."""
    model = consistent_model(boat)
    state = dict(z=z, z_dot=0.0, zt=zt, theta=0.0, speed=0.0)
    if columns:
        x, fn = STATE_COLUMNS.pack(**state, V_out=0.0, V_in=0.0), model.inertial_rhs
    else:
        x, fn = STATE.pack(**state), model.rhs
    xdot, y = fn(x, np.asarray(u, float), CALM, tank_vector(boat.tank),
                 hydraulic_vector(boat.tank), 0.0, 0.0)
    out = {n: float(v) for n, v in zip(CONSISTENT_OUTPUTS, np.asarray(y).ravel())}
    out["xdot"] = np.asarray(xdot).ravel()
    return out


def _heave_for(boat: Boat, accel: float) -> float:
    """The hull displacement z (m) at which the paper's hull, at rest in a calm sea,
    accelerates at ``accel`` (m/s^2): z'' = -c z / (m + a)."""
    h = boat.hull
    return -accel * (h.mass + h.added_mass) / h.stiffness


# ------------------------------------------------------------------------------ (a) rest
@pytest.mark.parametrize("header", [0.0, 0.2, 1.0])
@pytest.mark.parametrize("u", [(1.0, 1.0), (0.0, 0.0), (1.0, 0.0)])
def test_rest_in_still_water_is_an_equilibrium_at_the_spring_neutral(header, u):
    """Hull at rest in still water, plate at z_n, columns at rest: every rate is zero, for
    every header and valve state (no static rho g h A1 is left on the plate). Off the neutral
    the open valves let the spring push the plate back."""
    boat = _boat(header)
    zn = boat.tank.spring_neutral
    rest = _outputs(boat, 0.0, zn, u)
    moving = [STATE_COLUMNS.index(n) for n in STATE_COLUMNS.names if n != "theta"]
    assert np.max(np.abs(rest["xdot"][moving])) <= 1e-12  # theta runs at omega_e
    assert abs(rest["F_net"]) <= 1e-9 and abs(rest["p"]) <= 1e-9
    if u == (1.0, 1.0):
        # 1 cm above z_n the spring pulls the plate down: the tank pressure falls by about
        # c_t dz / A1 (the plate's mass takes a part 3e-4 of it), the inlet column
        # accelerates inwards, the outlet's back into the tank
        off = _outputs(boat, 0.0, zn + 0.01, u)
        assert off["p"] == pytest.approx(-C_T * 0.01 / boat.tank.plate_area, rel=1e-3)
        assert off["a_in"] > 0.0 > off["a_out"]


@pytest.mark.parametrize("schedule", [SHUT, CHECK_VALVES], ids=["shut", "check-valves"])
def test_tiny_wave_leaves_the_plate_at_the_neutral(schedule):
    """A plate starting at z_n under a hull starting at rest in a tiny wave stays there: with
    both valves shut exactly (the tank is incompressible), with check valves to within a
    response linear in the wave height (so it vanishes with the forcing: no static offset)."""
    boat = _boat()
    zn = boat.tank.spring_neutral

    def excursion(height: float) -> float:
        res = simulate(boat, SeaState(height, 0.3), schedule, speed=0.0, hold_speed=True,
                       duration=10.0, zt0=zn, initial="rest")
        assert np.max(np.abs(res.outputs["z"])) > 0.3 * height  # the hull does move
        return float(np.max(np.abs(res.outputs["zt"] - zn)))

    small, double = excursion(1e-3), excursion(2e-3)
    if schedule is SHUT:
        assert small == 0.0 and double == 0.0
    else:
        assert 0.0 < small < 1e-5 * boat.tank.stroke
        assert double / small == pytest.approx(2.0, rel=2e-2)


# ------------------------------------------------------- (b) constant hull acceleration
@pytest.mark.parametrize("header", [0.0, 0.2])
@pytest.mark.parametrize("accel", [0.3, -0.3])
def test_constant_hull_acceleration_displaces_the_plate_by_the_closed_form(header, accel):
    """Both valves open, columns at rest (p = 0): the plate's balance
    c_t (z_t - z_n) = F_w - (m_p + rho A1 (H_t - z_t + h_0)) a has the root
    z_t - z_n = (F_w - (m_p + rho A1 h_n) a) / (c_t - rho A1 a), h_n = H_t - z_n + h_0.
    The model's right-hand side is at rest exactly there (F_w = m a for the paper hull's
    force; without the tank water's inertia the plate would sit elsewhere)."""
    boat = _boat(header)
    t, rho = boat.tank, boat.water.density
    zn, z = t.spring_neutral, _heave_for(boat, accel)
    first = _outputs(boat, z, zn)
    assert first["z_ddot"] == pytest.approx(accel, rel=1e-12)
    fw = first["Fw"]
    assert fw == pytest.approx(boat.hull.mass * accel, rel=1e-12)

    def drive(zt: float) -> float:
        return _outputs(boat, z, zt)["F_net"]

    root = brentq(drive, 0.0, t.stroke, xtol=1e-15, rtol=1e-15)
    h_n = t.stroke - zn + header
    closed = (fw - (t.plate_mass_kg + rho * t.plate_area * h_n) * accel) \
        / (t.stiffness - rho * t.plate_area * accel)
    assert root - zn == pytest.approx(closed, rel=1e-9)
    at_root = _outputs(boat, z, root)
    assert np.max(np.abs(at_root["xdot"][[STATE_COLUMNS.index("V_out"),
                                         STATE_COLUMNS.index("V_in")]])) < 1e-9
    assert abs(at_root["p"]) < 1e-6
    without_water = (fw - t.plate_mass_kg * accel) / t.stiffness  # the water's part matters
    assert abs(without_water - closed) > 0.5 * abs(closed)


def _bare(boat: Boat) -> Boat:
    """``boat`` on the bare BEM hull ``default`` (any tank; the body takes its own only)."""
    from dataclasses import replace
    from wave_actuator_ocp.models.hull import bem_hull
    return replace(boat, hull=bem_hull("default", plate_force=boat.hull.plate_force))


# ----------------------------------------------------------------- (c) energy audit
@pytest.mark.parametrize("header", [0.2, 1.0])
def test_energy_audit_closes_with_the_header(header):
    """Every effect on (the API's case boat, BEM hull), the header on, check valves: the
    audit closes over the periodic orbit and over a transient window; the inertia power,
    which the header raises, is a real part of the balance; the tank-water force along the
    orbit is (m_p + rho A1 (H_t - z_t + h_0)) z''."""
    case = wao.paper_case(2)
    # the bare hull: the hull + tank body is built for the default header only
    boat = _bare(wao.case_boat(case)).with_water_columns().with_tank(stiffness=C_T,
                                                                      tank_header_m=header)
    st = periodic_steady_state(boat, case.sea, 0.4, CHECK_VALVES)
    assert st.converged
    assert st.audit["balance_error_rel"] < 1e-6
    assert st.means["inertia_power"] > 0.5 * abs(st.means["plate_power"])
    o, t = st.outputs, boat.tank
    h = t.stroke - o["zt"] + header
    np.testing.assert_allclose(o["F_inertial"],
                               (t.plate_mass_kg + boat.water.density * t.plate_area * h)
                               * o["z_ddot"], rtol=1e-12, atol=1e-9)
    res = simulate(boat, case.sea, CHECK_VALVES, speed=0.4, hold_speed=True, duration=7.3)
    audit = res.summary["energy_audit"]
    assert audit["balance_error_rel"] < 1e-6
    assert abs(audit["stored_energy_change_W"]) > 1e-3 * abs(audit["inertia_power"])


# ------------------------------------------------------- (d) the header's own effect
@pytest.mark.parametrize("columns", [True, False], ids=["water-columns", "quasi-steady"])
def test_tank_water_force_scales_with_the_water_height(columns):
    """F_i / z'' - m_p = rho A1 (H_t - z_t + h_0) for h_0 in {0, 0.2, 0.7} at two plate
    positions, in the water-column and the quasi-steady forms; with the tank-water inertia
    off the header changes nothing."""
    rho_a1 = None
    for water in (True, False):
        for zt in (0.1, 0.4):
            seen = []
            for header in (0.0, 0.2, 0.7):
                if columns:
                    boat = _boat(header, tank_water_inertia=water)
                else:
                    boat = Boat.paper().with_tank(  # the paper's quasi-steady tank
                        tank_water_inertia=water, tank_header_m=header)
                t = boat.tank
                rho_a1 = boat.water.density * t.plate_area
                y = _outputs(boat, _heave_for(boat, 0.5), zt, columns=columns)
                per_accel = y["F_inertial"] / y["z_ddot"] - t.plate_mass_kg
                want = rho_a1 * (t.stroke - zt + header) if water else 0.0
                assert per_accel == pytest.approx(want, rel=1e-12, abs=1e-9)
                seen.append(y["F_inertial"])
            if not water:
                assert seen[0] == seen[1] == seen[2]
            else:
                assert seen[2] - seen[0] == pytest.approx(3.5 * (seen[1] - seen[0]),
                                                          rel=1e-10)
    assert rho_a1 is not None


def test_tank_reaction_is_what_the_plate_passes_on():
    """F_omit = (m_p + rho A1 h) z'' + m_p z_t'' equals F_w - p A1 - b_t z_t' - c_t (z_t - z_n)
    along an orbit (the plate's balance); the tank's mass makes it about m_tank / m times the
    hull's inertial force m z''."""
    case = wao.paper_case(2)
    boat = wao.case_boat(case).with_water_columns().with_tank(stiffness=C_T)
    st = periodic_steady_state(boat, case.sea, 0.4, CHECK_VALVES)
    f = omitted_force(boat, st.outputs)
    scale = np.max(np.abs(f["total"]))
    assert np.max(np.abs(f["total"] - f["transmitted"])) < 1e-9 * scale
    r = reaction_ratios(boat, case.sea, 0.4, st.outputs, st.means)
    assert r["ratio_to_hull_inertia"] == pytest.approx(r["tank_mass_kg"] / r["hull_mass_kg"],
                                                       rel=2e-2)
    assert r["ratio_to_hull_inertia"] > 1.0  # not second order: the tank outweighs the hull
    assert r["relative_N"] < 1e-2 * r["omitted_N"]  # the stiff spring holds the plate


# ----------------------------------------------------------------- the header's path
def test_header_is_validated_and_recorded():
    """tank_header_m: a number in [0, 10] m, named in the error; the JSON record holds it;
    the tank's defaults and the quasi-steady preset are as before."""
    assert Boat().tank.tank_header_m == DEFAULT_TANK_HEADER == 0.2
    bare = _bare(Boat())  # the hull + tank body takes its own header only
    assert bare.with_tank(tank_header_m=0.35).tank.hydraulics()["tank_header_m"] == 0.35
    for bad in (-0.1, 10.5, float("nan"), "0.2", True):
        with pytest.raises(InputError, match="tank_header_m"):
            bare.with_tank(tank_header_m=bad)
    assert "tank_header_m" not in QUASI_STEADY
    assert Boat().with_water_columns().tank.tank_header_m == DEFAULT_TANK_HEADER


def test_header_reaches_the_nlp_parameters():
    """nlp_parameters fills h_0 from the tank; the point models' hyd input is the model's."""
    import casadi as ca
    from wave_actuator_ocp.ocp.config import OcpConfig
    from wave_actuator_ocp.ocp.points import PARAM_NAMES, hyd_of, param_index
    from wave_actuator_ocp.ocp.solve import nlp_parameters
    boat = _boat(0.37)
    p = nlp_parameters(boat, SeaState(1.25, 0.3), OcpConfig())
    assert len(p) == len(PARAM_NAMES)
    assert p[param_index("h_0")] == 0.37
    hyd = np.asarray(ca.evalf(hyd_of(ca.DM(p)))).ravel()
    np.testing.assert_array_equal(hyd, hydraulic_vector(boat.tank))
    assert HYD.get(hyd, "h_0") == 0.37


def _schedule_data(boat: Boat) -> dict:
    from wave_actuator_ocp.ocp.schedule_io import boat_parameters
    sea, speed = SeaState(1.25, 0.3, 180.0), 0.5
    return {"model": "consistent", "objective": "speed", "sea_state": sea.as_dict(),
            "parameters": boat_parameters(boat), "cruise_speed_m_s": speed,
            "period_s": sea.encounter_period(speed), "timing": [],
            "metrics": {"mean_thrust_N": 1.0, "absorbed_power_W": 1.0},
            "solver": {"status": "Solve_Succeeded", "iterations": 1, "solve_time_s": 0.1,
                       "max_constraint_violation": 0.0}}


def test_schedule_json_carries_the_header_and_reads_an_old_file_as_zero(tmp_path):
    """schedule.json holds tank_header_m and reads it back; a file without it (written
    before the header existed) reads as 0, the header it was computed with; a bad value is
    one error naming parameters.tank_header_m."""
    from wave_actuator_ocp.ocp.schedule_io import read_schedule, write_schedule
    sched = PhaseSchedule((0.0, 1.0, 4.0), (0.0, 1.0, 0.0), (1.0, 0.0, 1.0))
    boat = _boat(0.45)
    write_schedule(tmp_path, sched, _schedule_data(boat), samples=24)
    assert read_schedule(tmp_path).boat.tank.tank_header_m == 0.45
    path = tmp_path / "schedule.json"
    data = json.loads(path.read_text())
    del data["parameters"]["tank_header_m"]
    path.write_text(json.dumps(data))
    assert read_schedule(tmp_path).boat.tank.tank_header_m == 0.0
    data["parameters"]["tank_header_m"] = 12.0
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"parameters\.tank_header_m"):
        read_schedule(tmp_path)


def test_cli_option_and_study_key():
    """--tank-header (simulate/optimize and sweep) and the study key tank_header_m reach the
    tank; a study's settings carry the header only with the tank-water inertia on (a study
    without it keeps its fingerprint)."""
    from wave_actuator_ocp import cmd_sweep
    from wave_actuator_ocp.common import add_hydraulics_arguments, apply_hydraulics, \
        hydraulic_changes
    from wave_actuator_ocp.studies.study import parse_study
    p = argparse.ArgumentParser()
    add_hydraulics_arguments(p, optimise=False)
    args = p.parse_args(["--nozzle-length", "0.585", "--tank-water-inertia", "on",
                         "--tank-header", "0.3"])
    assert apply_hydraulics(args, _bare(Boat())).tank.tank_header_m == 0.3
    with pytest.raises(InputError, match="tank-header"):
        hydraulic_changes(tank_header="-1")
    sp = argparse.ArgumentParser()
    cmd_sweep.add_arguments(sp)
    sargs = sp.parse_args(["--heights", "1.25", "--frequencies", "0.3", "--hydrodynamics",
                           "paper", "--plate-force", "hull", "--nozzle-length", "0.585",
                           "--tank-water-inertia", "on", "--tank-header", "0.3",
                           "--out", "unused"])
    study = cmd_sweep.build_study(sargs)
    assert study.tank_changes()["tank_header_m"] == 0.3
    assert study.settings()["tank_header_m"] == 0.3
    doc = {"study": {"name": "h", "hydrodynamics": "paper", "plate_force": "hull"},
           "tank": {"nozzle_length_m": 0.585, "tank_water_inertia": True,
                    "tank_header_m": 0.25},
           "sea_states": [{"case": 2}]}
    assert parse_study(doc).settings()["tank_header_m"] == 0.25
    doc["tank"] = {"nozzle_length_m": 0.585, "tank_water_inertia": False, "tank_header_m": 0.25}
    assert "tank_header_m" not in parse_study(doc).settings()
    doc["tank"] = {"nozzle_length_m": 0.585, "tank_header_m": 0.25}  # the inertia by default
    assert parse_study(doc).settings()["tank_header_m"] == 0.25
    doc["tank"]["tank_header_m"] = -0.5
    with pytest.raises(InputError, match=r"tank\.tank_header_m"):
        parse_study(doc)

"""CLI of the hydrodynamics: options of simulate, the hydro command's bad input."""
from __future__ import annotations

import json

import pytest

from wave_actuator_ocp.cli import main

BAD = [
    (["simulate", "--case", "2", "--hydrodynamics", "cfd"], "hydrodynamics", "bem, paper"),
    (["simulate", "--case", "2", "--plate-force", "tank"], "plate_force", "pressure, hull"),
    (["simulate", "--case", "2", "--hull", "nope.nc"], "hull", "default, box"),
    (["simulate", "--case", "2", "--model", "paper", "--hydrodynamics", "bem"],
     "hydrodynamics", "paper with --model paper"),
    (["hydro", "--hull", "ship"], "hull", "box"),
    (["hydro", "--hull", "box", "--panels", "3"], "panels", "[8, 20000]"),
    (["hydro", "--hull", "box", "--panels", "12.5"], "panels", "integer"),
    (["hydro", "--hull", "box", "--frequencies", "3,1,10"], "frequencies", "LO < HI"),
    (["hydro", "--hull", "box", "--frequencies", "1,2"], "frequencies", "LO,HI,N"),
    (["hydro", "--hull", "box", "--frequencies", "1,2,x"], "frequencies", "finite number"),
]


@pytest.mark.parametrize("argv,field,allowed", BAD)
def test_hydro_options_reject(argv, field, allowed, tmp_path, capsys):
    out = tmp_path / "o.nc" if argv[0] == "hydro" else tmp_path / "o"
    rc = main([*argv, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"wave-ocp: error: {field}") and allowed in err
    assert not out.exists()


def test_simulate_records_the_hydrodynamics(tmp_path):
    out = tmp_path / "sim"
    assert main(["simulate", "--case", "2", "--duration", "3", "--hull", "box",
                 "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert (s["hydrodynamics"], s["plate_force"], s["hull"]) == ("bem", "pressure", "box")
    assert len(s["hull_database_sha256"]) == 64
    assert s["energy_audit"]["balance_error_rel"] < 1e-9


# ----------------------------------------------------------------- study keys, schedule files
from dataclasses import asdict  # noqa: E402

from wave_actuator_ocp.models import Boat, SeaState  # noqa: E402
from wave_actuator_ocp.models.errors import InputError  # noqa: E402
from wave_actuator_ocp.models.hull import bem_hull  # noqa: E402
from wave_actuator_ocp.ocp.schedule_io import (boat_parameters, read_schedule,  # noqa: E402
                                               write_schedule)
from wave_actuator_ocp.simulation.valves import PhaseSchedule  # noqa: E402
from wave_actuator_ocp.studies.study import load_study, parse_study  # noqa: E402

DOC = {"study": {"name": "t"}, "sea_states": [{"height_m": 1.0, "frequency_hz": 0.3}]}


def test_study_defaults_and_keys():
    s = load_study("paper_cases")
    assert s.hydro_choice() == {"hydrodynamics": "bem", "plate_force": "pressure",
                                "hull": "default_tank"}
    assert len(s.settings()["hull_database_sha256"]) == 64
    p = parse_study({"study": {"name": "t", "model": "paper"}, "sea_states": DOC["sea_states"]})
    assert p.hydro_choice()["hydrodynamics"] == "paper"
    assert s.with_overrides(hydrodynamics="paper").fingerprint() != s.fingerprint()


@pytest.mark.parametrize("study, key", [
    ({"hydrodynamics": "cfd"}, "study.hydrodynamics"),
    ({"plate_force": "tank"}, "study.plate_force"),
    ({"hull": "nope.nc"}, "study.hull"),
    ({"model": "paper", "hydrodynamics": "bem"}, "study.hydrodynamics"),
])
def test_study_rejects_bad_hydrodynamics(study, key):
    with pytest.raises(InputError) as exc:
        parse_study({"study": {"name": "t", **study}, "sea_states": DOC["sea_states"]})
    assert exc.value.field == key


def _pair(tmp_path, boat):
    sea, speed = SeaState(1.25, 0.3, 180.0), 0.5
    data = {"model": "consistent", "objective": "speed", "sea_state": sea.as_dict(),
            "parameters": boat_parameters(boat), "hull": asdict(boat.hull),
            "cruise_speed_m_s": speed, "period_s": sea.encounter_period(speed), "timing": [],
            "metrics": {"mean_thrust_N": 1.0, "absorbed_power_W": 1.0},
            "solver": {"status": "Solve_Succeeded", "iterations": 1, "solve_time_s": 0.1,
                       "max_constraint_violation": 0.0}}
    write_schedule(tmp_path, PhaseSchedule((0.0, 3.0), (1.0, 0.0), (0.0, 1.0)), data, 24)
    return data


def test_schedule_round_trip_keeps_the_bem_hull(tmp_path):
    boat = Boat(hull=bem_hull("box"))
    data = _pair(tmp_path, boat)
    prm = data["parameters"]
    assert (prm["hydrodynamics"], prm["plate_force"], prm["hull"]) == ("bem", "pressure", "box")
    assert read_schedule(tmp_path).boat.hull == boat.hull


def test_schedule_with_another_database_is_rejected(tmp_path, capsys):
    data = _pair(tmp_path, Boat(hull=bem_hull("box")))
    data["hull"]["database_sha256"] = "0" * 64
    (tmp_path / "schedule.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match="database_sha256"):
        read_schedule(tmp_path)
    assert main(["verify", str(tmp_path)]) == 2
    assert "database_sha256" in capsys.readouterr().err


def test_optimize_uses_bem_and_pressure_by_default_and_verifies(tmp_path):
    out = tmp_path / "opt"
    assert main(["optimize", "--case", "2", "--intervals", "50", "--nozzle-length", "0",
                 "--tank-water-inertia", "off", "--spring-neutral", "0",
                 "--out", str(out)]) == 0
    data = json.loads((out / "schedule.json").read_text())
    prm = data["parameters"]
    assert (prm["hydrodynamics"], prm["plate_force"], prm["hull"]) == ("bem", "pressure",
                                                                      "default_tank")
    assert data["hull"]["database"] == "default_tank"
    assert main(["verify", str(out), "--no-surge"]) == 0
    ver = json.loads((out / "verification.json").read_text())
    assert ver["passed"] and ver["checks"]["energy_balance"]["ok"]


def test_the_resonance_band_belongs_to_the_papers_constants(tmp_path):
    """H 0.55 m, f 0.5 Hz: under the paper's constants the periodic optimum sits on a heave
    resonance the boat cannot reach from rest (tests/test_edges.py); with the BEM hull and the
    plate pressure it is an ordinary optimum, reached and verified, far below that band (the
    quasi-steady tank of that test, whose convex bound shows no second band)."""
    from wave_actuator_ocp.studies.matrix import read_matrix
    out = tmp_path / "Y"
    assert main(["sweep", "--heights", "0.55", "--frequencies", "0.5", "--workers", "1",
                 "--tank", "quasi-steady", "--no-report", "--out", str(out)]) == 0
    (row,) = read_matrix(out / "matrix.csv")
    assert row["status"] == "optimal" and row["verified"]
    assert 0 < row["cruise_speed_m_s"] < 1.0
    assert row["upper_bound_speed_m_s"] == pytest.approx(
        row["upper_bound_branch_speed_m_s"], rel=1e-6)  # no second band


def test_side_by_side_report(tmp_path):
    """The comparison reads two sweeps' matrices and schedules and explains from the numbers."""
    from wave_actuator_ocp.models.hull import hull_for
    from wave_actuator_ocp.studies.hydro_compare import write_comparison
    from wave_actuator_ocp.studies.matrix import to_csv
    sweeps = {}
    for label, u, timing in (("paper", 0.68, (190.0, 350.0)), ("bem", 0.163, (5.0, 171.0))):
        d = tmp_path / label
        (d / "case2").mkdir(parents=True)
        (d / "matrix.csv").write_text(to_csv([{
            "key": "case2", "label": "case2", "case": 2, "status": "optimal", "verified": True,
            "cruise_speed_m_s": u, "baseline_speed_m_s": 0.1, "c_t_N_m": 0.0,
            "solve_time_s": 1.0}]))
        (d / "case2" / "schedule.json").write_text(json.dumps({"timing": [
            {"valve": "outlet", "open_deg": timing[0], "close_deg": timing[1]}]}))
        hull = hull_for(label, "hull" if label == "paper" else "pressure")
        sweeps[label] = (d, Boat(hull=hull))
    text = write_comparison(tmp_path, sweeps, plot=False).read_text()
    assert "| 2 | bem | optimal |" in text and "| 2 | paper | optimal |" in text
    assert "trough → crest" in text and "190–350°" in text
    assert "factor 0.24" in text  # 0.163 / 0.68

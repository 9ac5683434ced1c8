"""Strict reading of the schedule pair: every malformed input is one InputError / exit 2."""
import json

import pytest

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.ocp.schedule_io import boat_parameters, read_schedule, write_schedule
from wave_actuator_ocp.simulation.valves import PhaseSchedule
from wave_actuator_ocp.cli import main

SEA = SeaState(1.25, 0.3, 180.0)
SPEED = 0.5


def _data() -> dict:
    return {"model": "consistent", "objective": "speed", "sea_state": SEA.as_dict(),
            # no hull record: a file written before there was one, the paper's boat
            "parameters": boat_parameters(Boat.paper()), "cruise_speed_m_s": SPEED,
            "period_s": SEA.encounter_period(SPEED), "timing": [],
            "metrics": {"mean_thrust_N": 1.0, "absorbed_power_W": 1.0},
            "solver": {"status": "Solve_Succeeded", "iterations": 1, "solve_time_s": 0.1,
                       "max_constraint_violation": 0.0}}


@pytest.fixture
def pair_dir(tmp_path):
    sched = PhaseSchedule((0.0, 1.0, 4.0), (0.0, 1.0, 0.0), (1.0, 0.0, 1.0))
    write_schedule(tmp_path, sched, _data(), samples=24)
    return tmp_path


def test_round_trip(pair_dir):
    pair = read_schedule(pair_dir)
    assert pair.schedule.start == pytest.approx((0.0, 1.0, 4.0), abs=1e-9)
    assert pair.schedule.outlet == (0.0, 1.0, 0.0)
    from dataclasses import replace
    tank = Boat.paper().tank  # the file holds the resolved water-column values
    assert pair.boat.tank == replace(tank, **tank.hydraulics())
    assert pair.period_s == pytest.approx(SEA.encounter_period(SPEED))


def _edit_csv(d, fn):
    p = d / "schedule.csv"
    lines = p.read_text().splitlines()
    p.write_text("\n".join(fn(lines)) + "\n")


def _edit_json(d, fn):
    p = d / "schedule.json"
    data = json.loads(p.read_text())
    fn(data)
    p.write_text(json.dumps(data))


def _replace_field(row: int, col: int, value: str):
    def fn(lines):
        f = lines[row].split(",")
        f[col] = value
        lines[row] = ",".join(f)
        return lines
    return fn


CSV_DEFECTS = {
    "missing column": lambda L: [L[0].replace("inlet_open", "inlet")] + L[1:],
    "nan": _replace_field(3, 2, "nan"),
    "text": _replace_field(3, 2, "open"),
    "opening above 1": _replace_field(4, 3, "1.5"),
    "opening below 0": _replace_field(4, 2, "-0.1"),
    "non-increasing time": lambda L: L[:3] + [L[4], L[3]] + L[5:],
    "time not from 0": _replace_field(1, 0, "0.01"),
    "phase disagrees": _replace_field(5, 1, "123.0"),
    "empty": lambda L: L[:1],
}
JSON_DEFECTS = {
    "missing key": lambda d: d.pop("period_s"),
    "missing sea key": lambda d: d["sea_state"].pop("frequency_hz"),
    "missing parameter": lambda d: d["parameters"].pop("c_t"),
    "period disagrees": lambda d: d.update(period_s=d["period_s"] * 1.01),
    "nan speed": lambda d: d.update(cruise_speed_m_s=float("nan")),
    "bad model": lambda d: d.update(model="other"),
    "breaking wave": lambda d: d["sea_state"].update(height_m=50.0),
}


@pytest.mark.parametrize("name", sorted(CSV_DEFECTS))
def test_csv_defects_rejected(pair_dir, name, capsys):
    _edit_csv(pair_dir, CSV_DEFECTS[name])
    with pytest.raises(InputError):
        read_schedule(pair_dir)
    assert main(["verify", str(pair_dir)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wave-ocp: error:")
    assert not (pair_dir / "verification.json").exists()


@pytest.mark.parametrize("name", sorted(JSON_DEFECTS))
def test_json_defects_rejected(pair_dir, name, capsys):
    _edit_json(pair_dir, JSON_DEFECTS[name])
    with pytest.raises(InputError):
        read_schedule(pair_dir)
    assert main(["verify", str(pair_dir)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_missing_files_and_bad_json(tmp_path, pair_dir, capsys):
    assert main(["verify", str(tmp_path / "nowhere")]) == 2
    (pair_dir / "schedule.json").write_text("{not json")
    with pytest.raises(InputError):
        read_schedule(pair_dir)
    (pair_dir / "schedule.csv").unlink()
    with pytest.raises(InputError):
        read_schedule(pair_dir)
    assert main(["verify", str(pair_dir), "--tolerance", "abc"]) == 2


def test_csv_alone(pair_dir, tmp_path):
    from wave_actuator_ocp.ocp.schedule_io import read_schedule_csv
    sched = read_schedule_csv(pair_dir / "schedule.csv")
    assert sched.outlet == (0.0, 1.0, 0.0)
    assert sched.start == pytest.approx((0.0, 1.0, 4.0), abs=1e-9)
    for name in ("nan", "opening above 1", "non-increasing time", "phase disagrees"):
        d = tmp_path / name.replace(" ", "_")
        d.mkdir()
        (d / "schedule.csv").write_text((pair_dir / "schedule.csv").read_text())
        _edit_csv(d, CSV_DEFECTS[name])
        with pytest.raises(InputError):
            read_schedule_csv(d / "schedule.csv")

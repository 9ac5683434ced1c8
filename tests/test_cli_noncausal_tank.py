"""``wave-ocp optimize --spectrum ...`` under the default boat (the whole tank): the non-causal
optimum as an on/off schedule with its events.csv, verified from the events, refused when the
events are tampered with."""
import csv
import json

import numpy as np
import pytest

from wave_actuator_ocp.cli import main

SEA = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "7",
       "--duration", "20", "--ramp", "5", "--pilot", "10"]


@pytest.fixture(scope="module")
def optimum(tmp_path_factory):
    out = tmp_path_factory.mktemp("nc") / "nc"
    code = main(["optimize", *SEA, "--realisations", "1", "--tune-duration", "10",
                 "--max-evals", "1", "--window", "10", "--overlap", "2", "--out", str(out)])
    return code, out


def test_the_whole_tanks_optimum_is_on_off_with_events(optimum):
    code, out = optimum
    assert code == 0
    data = json.loads((out / "schedule.json").read_text())
    assert data["kind"].startswith("non-causal") and "whole" in data["kind"]
    assert data["tank_parameters"]["stiffness"] > 0 and data["status"] == "optimal"
    with open(out / "schedule.csv") as f:
        rows = list(csv.DictReader(f))
    opens = np.array([[float(r["outlet_open"]), float(r["inlet_open"])] for r in rows])
    assert set(np.unique(opens)) <= {0.0, 1.0}  # never a fractional opening
    with open(out / "events.csv") as f:
        ev = list(csv.DictReader(f))
    assert ev and {e["valve"] for e in ev} <= {"outlet", "inlet"}
    assert all(float(e["close_s"]) > float(e["open_s"]) for e in ev)


def test_verify_re_simulates_it_from_the_events(optimum, tmp_path):
    code, out = optimum
    assert main(["verify", str(out)]) == 0
    rep = json.loads((out / "verification.json").read_text())
    assert rep["checks"]["mean_speed_with_surge"]["rel_error"] < 1e-6


def test_a_tampered_event_fails_verification(optimum, tmp_path):
    import shutil
    code, out = optimum
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    with open(bad / "events.csv") as f:
        lines = f.read().splitlines()
    # the longest opening shortened by half: another schedule than schedule.csv's
    rows = [ln.split(",") for ln in lines[1:]]
    k = max(range(len(rows)), key=lambda i: float(rows[i][2]) - float(rows[i][1]))
    a, b = float(rows[k][1]), float(rows[k][2])
    rows[k][2] = repr(a + 0.5 * (b - a))
    (bad / "events.csv").write_text("\n".join([lines[0]] + [",".join(r) for r in rows]) + "\n")
    assert main(["verify", str(bad)]) != 0


def test_a_schedule_run_in_other_waves_says_so(optimum, tmp_path, capsys):
    """The schedule's spring is taken from its schedule.json, and a run in another
    realisation (another seed) prints a note; in its own realisation none."""
    code, out = optimum
    assert code == 0
    capsys.readouterr()
    args = ["simulate", *SEA, "--schedule", str(out / "events.csv")]
    assert main(args + ["--out", str(tmp_path / "own")]) == 0
    own = capsys.readouterr().out
    assert "the schedule's" in own and "another realisation" not in own
    other = [a if a != "7" else "8" for a in args]
    assert main(other + ["--out", str(tmp_path / "other")]) == 0
    assert "another realisation (seed 7 (now 8))" in capsys.readouterr().out
    recorded = json.loads((out / "schedule.json").read_text())["cruise_speed_m_s"]
    again = json.loads((tmp_path / "own" / "summary.json").read_text())["mean_speed_m_s"]
    assert again == pytest.approx(recorded, rel=1e-6)  # the same run, from the events


@pytest.mark.parametrize("option,value", [("--window", "0"), ("--overlap", "-1"),
                                          ("--fixed-point-iterations", "0")])
def test_bad_window_options_are_one_line_before_the_sea_is_built(option, value, tmp_path,
                                                                 capsys):
    """A window option out of its range is refused (exit 2, one line naming it) before the
    sea is met: no note about the sea's cut, no output folder."""
    out = tmp_path / "o"
    assert main(["optimize", *SEA, option, value, "--out", str(out)]) == 2
    cap = capsys.readouterr()
    assert "note: cut" not in cap.out and option.lstrip("-").split("-")[0] in cap.err
    assert not out.exists()

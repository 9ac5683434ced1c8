"""The command line's irregular seas and causal laws on the whole tank (the default boat's):
``simulate --spectrum``, ``optimize --policy LAW`` (the spring tuned with the law) and
``verify`` of a law's record, against the fixed-step path of ``--tank quasi-steady``.

Records are short (20 s after a 20 s ramp and a 5 s pilot; one 20 s tuning realisation, three
simulations) so that each test runs in a few seconds."""
from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.simulation.consistent import RTOL

SEA = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "7", "--duration",
       "20", "--pilot", "5"]
TUNE = ["--realisations", "1", "--tune-duration", "20", "--max-evals", "3"]
#: The energy audit of a whole-tank record: its terms are the integrator's quadratures
#: (rtol 1e-9, restarted at every event), so it closes far below this.
AUDIT_TOL = 1e-6


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> tuple[Path, str]:
    """``optimize --policy check-valve`` on the default boat: (its directory, its stdout)."""
    import contextlib
    import io
    out = tmp_path_factory.mktemp("tank") / "tuned"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["optimize", *SEA, "--policy", "check-valve", *TUNE, "--out", str(out)])
    assert rc == 0
    return out, buf.getvalue()


def test_simulate_spectrum_runs_the_whole_tank_by_default(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["simulate", *SEA, "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("tank: whole (water columns L_out = 0.585 m")
    s = json.loads((out / "summary.json").read_text())
    assert s["tank"].startswith("whole (water columns")
    assert s["model"] == "consistent (water columns, irregular sea)"
    assert s["energy_audit"]["balance_error_rel"] < AUDIT_TOL
    assert s["policy"]["policy"] == "paper-rule"  # the default law, as before
    # the run's start speed (what a re-simulation starts from), the record after the pilot
    assert s["initial_speed_m_s"] == 0.5 and s["pilot_s"] == 5.0
    assert s["record_start_s"] == pytest.approx(s["ramp_s"] + 5.0, rel=1e-12)
    assert s["tank_parameters"]["plate_mass_kg"] == 300.0
    assert 0.0 < s["mean_speed_m_s"] < 2.0 and s["mean_speed_stderr_m_s"] > 0.0
    # the convergence of the mean speed: record lengths up to the record, its last mean that
    # of the samples (within a few standard errors of the exact distance / duration)
    conv = s["convergence"]
    assert conv["record_length_s"][-1] == pytest.approx(s["duration_s"], rel=0.01)
    assert abs(conv["mean_speed_m_s"][-1] - s["mean_speed_m_s"]) < 3 * s["mean_speed_stderr_m_s"]
    for name in ("sea.csv", "timeseries.csv", "convergence.png", "timeseries.png",
                 "policy.json", "schedule.csv", "events.csv"):
        assert (out / name).is_file(), name
    # the paper rule's realised openings: every one 0 or 1
    openings = [(float(r["outlet_open"]), float(r["inlet_open"]))
                for r in _rows(out / "schedule.csv")]
    assert set(np.unique(openings)) <= {0.0, 1.0}


def test_tank_quasi_steady_keeps_the_fixed_step_path(tmp_path, capsys):
    from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
    out = tmp_path / "qs"
    assert main(["simulate", *SEA, "--policy", "check-valve", "--tank", "quasi-steady",
                 "--out", str(out)]) == 0
    assert f"tank: {IRREGULAR_TANK}" in capsys.readouterr().out.splitlines()
    s = json.loads((out / "summary.json").read_text())
    assert s["tank"] == IRREGULAR_TANK and s["model"] == "consistent" and s["steps"] > 0
    assert s["tank_parameters"]["nozzle_length_m"] == 0.0
    assert not (out / "events.csv").exists() and not (out / "schedule.csv").exists()
    assert main(["verify", str(out)]) == 0


def test_optimize_tunes_the_law_and_its_spring(tuned):
    from wave_actuator_ocp.simulation.events import read_events_table, series_events
    from wave_actuator_ocp.simulation.tuning import C_T_RANGE
    out, stdout = tuned
    pol = json.loads((out / "policy.json").read_text())
    assert pol["policy"] == "check-valve" and pol["tuning"]["c_t_tuned"] is True
    c_t = pol["c_t_N_per_m"]
    assert C_T_RANGE[0] <= c_t <= C_T_RANGE[1]
    assert f"c_t = {c_t:.4g} N/m" in stdout  # printed
    assert pol["cruise_speed_m_s"] >= pol["default_parameters_speed_m_s"]
    s = json.loads((out / "summary.json").read_text())
    assert s["tank_parameters"]["stiffness"] == c_t  # the record ran with the tuned spring
    assert s["energy_audit"]["balance_error_rel"] < AUDIT_TOL
    # the openings it commanded: 0/1 in schedule.csv, whose open intervals events.csv holds
    rows = _rows(out / "schedule.csv")
    t = np.array([float(r["time_s"]) for r in rows])
    o = np.array([float(r["outlet_open"]) for r in rows])
    i = np.array([float(r["inlet_open"]) for r in rows])
    assert set(np.unique(np.r_[o, i])) <= {0.0, 1.0}
    end = s["record_start_s"] + s["duration_s"]
    want = series_events(t, o, i, end)
    got = [e for e, _ in read_events_table(out / "events.csv", False, end)]
    assert len(got) == len(want) > 0
    assert max(abs(a.open_s - b.open_s) + abs(a.close_s - b.close_s)
               for a, b in zip(got, want)) <= 1e-9 * end
    assert pol["realised_events"]["file"] == "events.csv"


def test_verify_re_simulates_the_law_and_its_events(tuned, tmp_path):
    d = tmp_path / "v"
    shutil.copytree(tuned[0], d)
    assert main(["verify", str(d)]) == 0
    rep = json.loads((d / "verification.json").read_text())
    # the integrator's tolerance: rtol per segment over the run's segments
    s = json.loads((d / "summary.json").read_text())
    assert rep["tolerance"] == pytest.approx(RTOL * s["segments"], rel=0.5)
    assert rep["tolerance"] < 1e-6
    checks = rep["checks"]
    assert {"mean_speed", "spring", "schedule_csv", "events_csv"} <= set(checks)
    assert all(c["ok"] and c["rel_error"] <= rep["tolerance"] for c in checks.values()
               if c.get("counted", True))
    # events.csv replayed as a time schedule: reported, within the record's standard error
    replayed = checks["events_replayed"]
    assert replayed["counted"] is False and replayed["difference_in_stderr"] < 1.0


def test_verify_fails_on_a_tampered_spring(tuned, tmp_path, capsys):
    d = tmp_path / "spring"
    shutil.copytree(tuned[0], d)
    pol = json.loads((d / "policy.json").read_text())
    pol["c_t_N_per_m"] *= 1.01
    (d / "policy.json").write_text(json.dumps(pol))
    assert main(["verify", str(d)]) == 1
    fails = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("FAIL")]
    assert any("spring" in ln for ln in fails) and any("mean_speed" in ln for ln in fails)


def test_verify_fails_on_tampered_events(tuned, tmp_path, capsys):
    d = tmp_path / "events"
    shutil.copytree(tuned[0], d)
    lines = (d / "events.csv").read_text().splitlines()
    (d / "events.csv").write_text("\n".join(lines[:-1]) + "\n")  # the last interval gone
    assert main(["verify", str(d)]) == 1
    fails = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("FAIL")]
    assert any("events_csv" in ln for ln in fails)


def test_verify_refuses_a_law_the_record_was_not_run_with(tuned, tmp_path, capsys):
    d = tmp_path / "law"
    shutil.copytree(tuned[0], d)
    pol = json.loads((d / "policy.json").read_text())
    pol["parameters"]["p_out_crack_Pa"] += 100.0
    (d / "policy.json").write_text(json.dumps(pol))
    assert main(["verify", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wave-ocp: error: policy.json")


@pytest.mark.parametrize("name", ["events.csv", "schedule.csv", "policy.json"])
def test_the_records_files_re_run_the_record(tuned, tmp_path, name):
    """The law with its spring (--policy-file) runs the recorded mean speed again: the same
    integrator on the same segments (to its tolerance, rtol x segments). The openings it
    commanded (events.csv, schedule.csv) with the tuned spring run the same record on other
    segments: a check valve whose flow stops near a commanded closure can then move by more
    than rtol, so they are held to the record's own standard error."""
    out = tuned[0]
    rec = json.loads((out / "summary.json").read_text())
    c_t = json.loads((out / "policy.json").read_text())["c_t_N_per_m"]
    sim = tmp_path / "re"
    given = ["--policy-file", str(out / name)] if name == "policy.json" else \
        ["--schedule", str(out / name), "--spring-stiffness", repr(c_t)]
    assert main(["simulate", *SEA, *given, "--out", str(sim)]) == 0
    s = json.loads((sim / "summary.json").read_text())
    if name == "policy.json":
        tol = RTOL * max(s["segments"], rec["segments"])
        assert s["mean_speed_m_s"] == pytest.approx(rec["mean_speed_m_s"], rel=tol)
    else:
        assert abs(s["mean_speed_m_s"] - rec["mean_speed_m_s"]) < rec["mean_speed_stderr_m_s"]
        assert s["policy"] == {"policy": "schedule"}


@pytest.mark.parametrize("command, extra, field", [
    ("simulate", ["--hs", "-1"], "hs"),
    ("optimize", ["--hs", "-1", "--policy", "check-valve"], "hs"),
    ("simulate", ["--hs", "1", "--policy", "nonsense"], "policy"),
    ("optimize", ["--hs", "1", "--policy", "nonsense"], "policy"),
    # the spring is tuned over the tuner's range: the OCP's bounds would be ignored
    ("optimize", ["--hs", "1", "--policy", "check-valve", "--c-t-bounds", "1e5,1e6"],
     "c-t-bounds"),
    # a law without parameters, its spring fixed: nothing to tune
    ("optimize", ["--hs", "1", "--policy", "paper-rule", "--spring-stiffness", "1e6"],
     "policy"),
    # a causal law decides the openings itself
    ("simulate", ["--hs", "1", "--policy", "check-valve", "--schedule", "x.csv"], "schedule"),
])
def test_bad_input_is_one_line_before_any_work(command, extra, field, tmp_path, capsys):
    out = tmp_path / "x"
    tune = TUNE if command == "optimize" else []
    assert main([command, "--spectrum", "jonswap", "--tp", "4", "--duration", "20", *extra,
                 *tune, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {field}"), err
    assert not out.exists()

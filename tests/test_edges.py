"""Honest at the edges: cruise speeds the boat reaches, one-line errors, one run per directory,
no pickles (the commands of issue 11, each with its documented behaviour)."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.ocp.reach import assess_reach
from wave_actuator_ocp.ocp.schedule_io import boat_parameters, read_schedule, \
    read_schedule_csv, write_schedule
from wave_actuator_ocp.simulation.valves import PhaseSchedule

REPO = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------ the cruise-speed rule
def test_reach_agrees_with_the_lowest_root_from_rest(case2, trough_rule):
    """From rest the averaged surge ends at the lowest root of T = R (what cruise_speed
    finds by bracketing from rest): that root is stable and reached; twice it is neither an
    equilibrium nor reached."""
    from wave_actuator_ocp.simulation.consistent import cruise_speed
    boat, sea = case2.paper_boat, case2.sea  # the paper's hull: the trough rule's phase
    u = cruise_speed(boat, sea, trough_rule, samples=0).speed
    r = assess_reach(boat, sea, trough_rule, u, 0.0, points=12)
    assert r.stable and r.reachable and r.status == "cruise"
    assert r.reached_speed_m_s == pytest.approx(u, rel=1e-4)
    # from above it decelerates onto the same root
    assert assess_reach(boat, sea, trough_rule, u, 3.0 * u, points=12).reachable
    fake = assess_reach(boat, sea, trough_rule, 2.0 * u, 0.0, points=12)
    assert not fake.reachable and fake.reached_speed_m_s == pytest.approx(u, rel=1e-4)


def test_a_cruise_speed_is_found_below_an_unreachable_optimum():
    """H 0.55 m, f 0.5 Hz: the periodic optimum (heave-resonance band) is unreachable; one
    bisection step on the speed bound finds a cruise speed that a surge from rest reaches.
    20 intervals (40 before): the same verdicts and figures, the periodic optimum 2.9563 m/s
    (2.9552 at 40), the surge from rest ending at 0.149 (0.154), the capped cruise speed 1.4781
    (1.4776), in 3 s of CPU instead of 5."""
    import wave_actuator_ocp as wao
    from wave_actuator_ocp.ocp.reach import search_reachable
    sea = wao.SeaState(0.55, 0.5)
    first = wao.optimize(sea, wao.Boat.paper(), intervals=20, cap_search=False)  # paper hull
    assert first.outcome == "unreachable" and first.cruise_speed_m_s > 2.5
    assert "unreachable: reached" in repr(first) and len(repr(first)) < 400
    from wave_actuator_ocp.ocp.optimize import optimize
    best = search_reachable(optimize, wao.Boat.paper(), sea, first.config, first, 0.0, steps=1)
    assert best is not None and best.outcome == "capped"
    reach = best.metrics["reach"]
    assert reach["reachable"] and reach["start_speed_m_s"] == 0.0
    assert reach["reached_speed_m_s"] == pytest.approx(best.cruise_speed_m_s, rel=1e-3)
    assert best.cruise_speed_m_s > 5 * first.metrics["reach"]["reached_speed_m_s"]


@pytest.fixture(scope="module")
def unreachable_sweep(tmp_path_factory):
    """The issue's sea state H 0.55 m, f 0.5 Hz, swept (solve, verify, bound) under the paper's
    hydrodynamics, whose lightly damped heave resonance puts a periodic optimum there that the
    boat cannot reach (with the BEM hull that resonance does not exist)."""
    out = tmp_path_factory.mktemp("sw") / "Y"
    assert main(["sweep", "--heights", "0.55", "--frequencies", "0.5", "--workers", "1",
                 "--hydrodynamics", "paper", "--plate-force", "hull",
                 "--nozzle-length", "0", "--tank-water-inertia", "off", "--spring-neutral", "0",
                 "--c-t-bounds", "0,5000", "--no-report", "--out", str(out)]) == 0
    return out


def test_periodic_optimum_not_reached_is_unreachable(unreachable_sweep):
    from wave_actuator_ocp.studies.matrix import read_matrix
    (row,) = read_matrix(unreachable_sweep / "matrix.csv")
    assert row["status"] == "unreachable"
    assert np.isnan(row["cruise_speed_m_s"]) and np.isnan(row["gap_pct"])
    assert row["periodic_speed_m_s"] > 2.5  # on the heave-resonance band
    assert row["reached_speed_m_s"] < 0.5 * row["periodic_speed_m_s"]
    # the from-rest bound holds for the speed really reached
    assert row["upper_bound_branch_speed_m_s"] >= row["reached_speed_m_s"]
    data = json.loads((unreachable_sweep / row["key"] / "schedule.json").read_text())
    assert data["status"] == "unreachable" and not data["metrics"]["reach"]["reachable"]


def test_verify_in_a_sweep_folder_keeps_the_sweeps_files(unreachable_sweep, capsys):
    d = next(p for p in unreachable_sweep.iterdir() if (p / "row.json").is_file())
    before = (d / "verification.json").read_bytes()
    matrix = (unreachable_sweep / "matrix.csv").read_bytes()
    rc = main(["verify", str(d), "--tolerance", "1e-12", "--no-surge"])
    out = capsys.readouterr().out
    assert rc == 1
    assert "FAIL reach" in out and "(counted" in out
    for line in out.splitlines()[:-2]:
        assert "counted" in line
    assert (d / "verification.json").read_bytes() == before
    assert (unreachable_sweep / "matrix.csv").read_bytes() == matrix
    assert json.loads((d / "verification_rerun.json").read_text())["passed"] is False


def test_no_pickle_anywhere():
    """No module imports pickle and no warm start is a .pkl (nothing is unpickled)."""
    hits = subprocess.run(["git", "grep", "-n", "-E", r"import pickle|pickle\.load|\.pkl\b",
                           "--", "*.py"], cwd=REPO, capture_output=True, text=True).stdout
    hits = [h for h in hits.splitlines() if not h.startswith("tests/test_edges.py")]
    assert hits == []


def test_warm_start_round_trip_without_pickle(unreachable_sweep):
    from wave_actuator_ocp.studies.warm import NPZ_FILE, WarmStart, decode
    d = next(p for p in unreachable_sweep.iterdir() if (p / NPZ_FILE).is_file())
    with np.load(d / NPZ_FILE, allow_pickle=False) as z:
        assert set(z.files) >= {"x", "lam_x", "lam_g", "p", "meta"}
    w = decode(NPZ_FILE, (d / NPZ_FILE).read_bytes())
    assert isinstance(w, WarmStart) and w.relaxed.x.size > 100
    assert decode(NPZ_FILE, b"not an npz") is None


# ------------------------------------------------------------------ one study, one run per dir
def test_sweep_refuses_another_studys_directory(tmp_path, capsys):
    from wave_actuator_ocp.studies.study import study_from_grid
    from wave_actuator_ocp.studies.store import ResultStore
    ResultStore(tmp_path / "Y", study_from_grid([0.5, 1.0], [0.25, 0.35])).open()
    rc = main(["sweep", "paper_cases", "--out", str(tmp_path / "Y")])
    err = capsys.readouterr().err
    assert rc == 2 and "out: must be a new directory or one holding the same study" in err
    assert json.loads((tmp_path / "Y" / "study.json").read_text())["name"] == "grid"


SEA = SeaState(1.25, 0.3, 180.0)


def _pair(d: Path, sea: SeaState = SEA, **extra) -> Path:
    data = {"model": "consistent", "objective": "speed", "sea_state": sea.as_dict(),
            "parameters": boat_parameters(Boat.paper()), "cruise_speed_m_s": 0.5,
            "period_s": sea.encounter_period(0.5), "timing": [],
            "metrics": {"mean_thrust_N": 1.0, "absorbed_power_W": 1.0},
            "solver": {"status": "Solve_Succeeded", "iterations": 1, "solve_time_s": 0.1,
                       "max_constraint_violation": 0.0}, **extra}
    write_schedule(d, PhaseSchedule((0.0, 3.0), (0.0, 1.0), (1.0, 0.0)), data, samples=12)
    return d


def test_a_failed_run_leaves_no_schedule_and_a_success_no_failed_json(tmp_path):
    from types import SimpleNamespace

    from wave_actuator_ocp.ocp.report import write_result_files
    from wave_actuator_ocp.result_dir import read_manifest, staged_run
    d = tmp_path / "D"
    with staged_run(d, "optimize") as tmp:  # an earlier run's schedule (listed in run.json)
        _pair(tmp)
    (d / "notes.txt").write_text("mine")
    failed = SimpleNamespace(success=False, schedule=None,
                             to_json_dict=lambda: {"status": "Infeasible_Problem_Detected"})
    write_result_files(failed, d)
    assert sorted(p.name for p in d.iterdir()) == ["failed.json", "notes.txt", "run.json"]
    assert read_manifest(d)["files"] == ["failed.json"]
    with pytest.raises(InputError, match="failed.json"):
        from wave_actuator_ocp.ocp.verify import verify
        verify(d)
    # another command's run is not overwritten (simulate would delete the schedule it reads)
    assert main(["simulate", "--case", "2", "--out", str(d)]) == 2
    assert (d / "failed.json").is_file()


def test_optimize_checks_out_before_solving(tmp_path, monkeypatch, capsys):
    import wave_actuator_ocp.ocp.optimize as opt
    monkeypatch.setattr(opt, "optimize", lambda *a, **k: pytest.fail("solved first"))
    (tmp_path / "f").write_text("x")
    for out in (str(tmp_path / "f"), "/proc/x/y"):
        assert main(["optimize", "--case", "2", "--out", out]) == 2
        assert capsys.readouterr().err.startswith("wave-ocp: error: out: must be a directory")


@pytest.mark.parametrize("edit,field", [
    (lambda d: d["hull"].update(keel=1.0), "hull.keel"),
    (lambda d: d["hull"].update(mass=-4000.0), "hull.mass"),
    (lambda d: d["water"].update(density=0), "water.density"),
    (lambda d: d["water"].update(density="1025"), "water.density"),
])
def test_schedule_json_defects_are_one_line(tmp_path, capsys, edit, field):
    d = _pair(tmp_path, hull=dict(Boat.paper().as_dict()["hull"]),
              water=dict(Boat.paper().as_dict()["water"]))
    data = json.loads((d / "schedule.json").read_text())
    edit(data)
    (d / "schedule.json").write_text(json.dumps(data))
    assert main(["verify", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"wave-ocp: error: schedule.json {field}:") and len(err.splitlines()) == 1


def test_simulate_schedule_checks_its_sea_state(tmp_path, capsys, monkeypatch):
    d = _pair(tmp_path / "S", initial_speed_m_s=0.25)
    assert main(["simulate", "--case", "3", "--schedule", str(d / "schedule.csv"),
                 "--out", str(tmp_path / "o")]) == 2
    assert "schedule: must be a schedule made for this sea state" in capsys.readouterr().err
    import wave_actuator_ocp.simulation.consistent as cons
    seen = {}

    def fake(boat, sea, schedule, speed, **kw):
        seen["speed"] = speed
        raise InputError("stop", "here")
    monkeypatch.setattr(cons, "simulate", fake)
    main(["simulate", "--height", "1.25", "--frequency", "0.3", "--schedule",
          str(d / "schedule.csv"), "--out", str(tmp_path / "o")])
    assert seen["speed"] == 0.25  # the schedule's start, not 1.0


def test_csv_with_bom_and_crlf_is_read_and_lf_is_written(tmp_path):
    d = _pair(tmp_path)
    raw = (d / "schedule.csv").read_bytes()
    assert b"\r\n" not in raw
    (d / "schedule.csv").write_bytes(b"\xef\xbb\xbf" + raw.replace(b"\n", b"\r\n"))
    assert read_schedule_csv(d / "schedule.csv").outlet == (0.0, 1.0)
    lines = (d / "schedule.csv").read_text().splitlines()
    lines[4] = lines[4].rsplit(",", 1)[0] + ",1.5"
    (d / "schedule.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"schedule.csv line 5 inlet_open: must be in \[0, 1\] "
                                         r"\(got 1.5\)"):
        read_schedule(d)


@pytest.mark.parametrize("argv,msg", [
    (["sweep", "--heights", "-0.5,1", "--frequencies", "0.3"], "heights item 1: must be in"),
    (["sweep", "--heights", "0.5,,1", "--frequencies", "0.3"], "heights item 2: must be a number"),
    (["simulate", "--case", "2", "--speed", "-1"], "speed: must be in [0, 30] m/s"),
    (["optimize", "--case", "2", "--speed", "1"], "speed: must be given only with"),
    (["optimize", "--case", "2", "--model", "paper", "--optimize-nozzle"], "optimize-nozzle"),
    (["sweep", "--heights", "0.5", "--frequencies", "0.3", "--speed", "1"], "speed: must be"),
    (["optimize", "--height", "1e-309", "--frequency", "1e-308"], "height: must be in"),
    (["optimize", "--height", "1", "--frequency", "1e308"], "frequency: must be in"),
    (["optimize", "--case", "2", "--nozzle-length", "0.5", "--valve-closure", "slow"],
     "valve-closure: must be instant or at-rest (got 'slow')"),
    (["sweep", "--heights", "0.5", "--frequencies", "0.3", "--valve-closure", "x"],
     "valve-closure: must be instant or at-rest"),
])
def test_small_ones_are_one_line(tmp_path, capsys, argv, msg):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert msg in err and len(err.splitlines()) == 1 and "np.float64" not in err
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------ make run
def test_main_job_recomputes_a_part_whose_fingerprint_changed(tmp_path):
    from wave_actuator_ocp.studies.main_job import _fresh, _record, headline
    part = tmp_path / "paper_cases"
    part.mkdir()
    (part / "study.json").write_text("{}")
    (part / "report.md").write_text("old")
    _record(tmp_path, "paper_cases", "aaaa")
    assert _fresh(tmp_path, "paper_cases", "aaaa", "report.md")  # unchanged: kept
    assert not _fresh(tmp_path, "paper_cases", "bbbb", "report.md")  # changed: removed
    assert not part.exists()
    lines = headline([{"key": "case1", "label": "case1", "status": "optimal", "verified": True,
                       "cruise_speed_m_s": 1.23, "periodic_speed_m_s": 1.23},
                      {"key": "k", "label": "", "status": "unreachable", "verified": True,
                       "cruise_speed_m_s": float("nan"), "periodic_speed_m_s": 2.956,
                       "reached_speed_m_s": 0.149}])
    assert "optimum U* = 1.2300 m/s; optimal, verified" in lines[0]
    assert "not a cruise speed" in lines[1] and "0.1490" in lines[1]


def test_code_fingerprint_covers_the_library_versions(monkeypatch):
    from wave_actuator_ocp.studies import fingerprint
    a = fingerprint.code_fingerprint()
    fingerprint.code_fingerprint.cache_clear()
    monkeypatch.setattr(fingerprint, "LIBRARIES", ("numpy", "a-library-that-is-absent"))
    assert fingerprint.code_fingerprint() != a
    fingerprint.code_fingerprint.cache_clear()


def test_eta_does_not_count_breaking_states(monkeypatch):
    """Breaking states finish instantly: the ETA's rate is over solved sea states only."""
    import io

    from wave_actuator_ocp.studies import progress
    clock = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    p = progress.Progress(12, 0, io.StringIO(), tty=False)
    for k in range(10):
        p.update(f"b{k}", "breaking")
    assert p.eta() == float("inf")
    clock[0] = 60.0
    p.update("s1", "optimal")  # one solve took 60 s, one sea state is left
    assert p.eta() == pytest.approx(60.0)

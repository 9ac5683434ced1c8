"""The ablation's rows and report: figures only for optimal solves (solver replaced)."""
from __future__ import annotations

import csv
import itertools
import math
from types import SimpleNamespace

import numpy as np

import wave_actuator_ocp.ocp.optimize as ocp_optimize
import wave_actuator_ocp.studies.ablation as ablation
from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.studies.ablation import CONFIGURATIONS, run_ablation

#: (IPOPT converged, the verdict of verify on it) of the fake solves, in turn
OUTCOMES = ((True, "optimal"), (True, "unreachable"), (False, None), (True, "unverified"))


def test_non_optimal_rows_claim_no_figures(tmp_path, monkeypatch):
    """A solve that did not converge, converged to a periodic optimum the boat does not
    reach, or one the simulator does not reproduce, gives no U*, c_t*, stroke or power; the
    report names each such row and why."""
    outcomes = itertools.cycle(OUTCOMES)

    def fake(boat, sea, cfg, warm_start=None):
        ok, word = next(outcomes)
        return SimpleNamespace(success=ok, schedule=object() if ok else None, verdict=word,
                               status="Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded",
                               cruise_speed_m_s=0.5, c_t=1e6, absorbed_power_W=100.0,
                               iterations=7, trajectory={"zt": np.array([0.1, 0.3])})
    starts = []

    def fake_verdict(res, start_speed=0.0):
        starts.append(start_speed)
        return {"status": res.verdict}
    monkeypatch.setattr(ocp_optimize, "optimize", fake)
    monkeypatch.setattr(ablation, "verdict", fake_verdict)
    rows = run_ablation(PAPER_CASES[2].boat, PAPER_CASES[2].sea, tmp_path, start_speed=2.0)
    assert starts and set(starts) == {2.0}  # judged from the stated start
    assert len(rows) == 2 * len(CONFIGURATIONS)
    with (tmp_path / "ablation.csv").open() as fh:
        table = list(csv.DictReader(fh))
    for r, written in zip(rows, table):
        assert written["status"] == r["status"]
        if r["status"] == "optimal":
            assert r["cruise_speed_m_s"] == 0.5 and r["c_t_N_m"] == 1e6
            assert math.isclose(r["stroke_used_m"], 0.2)
        else:
            assert all(math.isnan(r[k]) for k in ("cruise_speed_m_s", "c_t_N_m",
                                                  "stroke_used_m", "absorbed_power_W"))
            assert written["cruise_speed_m_s"] == "nan"
        assert (r["periodic_speed_m_s"] == 0.5) == (r["status"] != "Maximum_Iterations_"
                                                    "Exceeded")
    assert {r["status"] for r in rows} == {"optimal", "unreachable", "unverified",
                                           "Maximum_Iterations_Exceeded"}
    report = (tmp_path / "report.md").read_text()
    n_bad = sum(r["status"] != "optimal" for r in rows)
    assert f"{n_bad} of {len(rows)} rows are not optimal figures" in report
    assert "`unreachable`: " in report and "not a cruise speed" in report
    assert "`Maximum_Iterations_Exceeded`: " in report and "iteration limit" in report
    assert "`unverified`: " in report and "does not reproduce" in report
    assert (tmp_path / "ablation.png").stat().st_size > 0


def test_a_row_past_its_time_limit_is_a_timeout(tmp_path, monkeypatch):
    """A row that runs past ``row_time_limit_s`` is ``timeout`` with no figures; the others
    are unaffected."""
    import time

    from wave_actuator_ocp.studies.ablation import AblationSettings
    calls = itertools.count()

    def fake(boat, sea, cfg, warm_start=None):
        if next(calls) == 3:
            time.sleep(2.0)  # interrupted by the limit
        return SimpleNamespace(success=True, schedule=object(), verdict="optimal",
                               status="Solve_Succeeded", cruise_speed_m_s=0.5, c_t=1e6,
                               absorbed_power_W=100.0, iterations=7,
                               trajectory={"zt": np.array([0.1, 0.3])})
    monkeypatch.setattr(ocp_optimize, "optimize", fake)
    monkeypatch.setattr(ablation, "verdict", lambda res, start_speed=0.0: {"status": "optimal"})
    rows = run_ablation(PAPER_CASES[2].boat, PAPER_CASES[2].sea, tmp_path,
                        AblationSettings(row_time_limit_s=0.3))
    assert [r["status"] for r in rows].count("timeout") == 1
    late = next(r for r in rows if r["status"] == "timeout")
    assert math.isnan(late["cruise_speed_m_s"]) and late["wall_time_s"] < 1.5
    assert "`timeout`: " in (tmp_path / "report.md").read_text()


def test_a_subset_of_configurations_in_two_workers(tmp_path):
    """The main job's subset of the configurations, two rows at a time in worker processes:
    the rows come back in the configurations' order, both c_t modes each, and the chart and
    report are drawn for the configurations solved only (a real solve: the quasi-steady tank
    under the published model is quick)."""
    from wave_actuator_ocp.studies.ablation import AblationSettings
    case = PAPER_CASES[2]
    settings = AblationSettings(intervals=20, configurations=("quasi-steady", "tank water"))
    rows = run_ablation(case.paper_boat, case.sea, tmp_path, settings, workers=2)
    assert [(r["configuration"], r["c_t_mode"]) for r in rows] == [
        ("quasi-steady", "0"), ("quasi-steady", "optimised"), ("tank water", "0"),
        ("tank water", "optimised")]
    assert rows[0]["status"] == "optimal" and math.isclose(rows[0]["cruise_speed_m_s"],
                                                          0.68, rel_tol=0.02)
    assert (tmp_path / "ablation.png").stat().st_size > 0
    with (tmp_path / "ablation.csv").open() as fh:
        assert {r["configuration"] for r in csv.DictReader(fh)} == {"quasi-steady",
                                                                     "tank water"}


def test_an_unknown_configuration_is_refused():
    import pytest

    from wave_actuator_ocp.studies.ablation import AblationSettings
    with pytest.raises(ValueError, match="unknown ablation configurations"):
        AblationSettings(configurations=("colums",)).selected()

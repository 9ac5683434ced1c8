"""The ablation's rows and report: figures only for optimal solves (solver replaced)."""
from __future__ import annotations

import csv
import itertools
import math
from types import SimpleNamespace

import numpy as np

import wave_actuator_ocp.ocp.optimize as ocp_optimize
from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.studies.ablation import CONFIGURATIONS, run_ablation

#: (IPOPT converged, reach verdict stored in metrics or None) of the fake solves, in turn
OUTCOMES = ((True, None), (True, {"reachable": False, "status": "unreachable"}),
            (False, None))


def test_non_optimal_rows_claim_no_figures(tmp_path, monkeypatch):
    """A solve that did not converge, or converged to a periodic optimum the boat does not
    reach, gives no U*, c_t*, stroke or power; the report names each such row and why."""
    outcomes = itertools.cycle(OUTCOMES)

    def fake(boat, sea, cfg, warm_start=None):
        ok, reach = next(outcomes)
        return SimpleNamespace(success=ok, schedule=object() if ok else None,
                               variant="not judged here", objective="speed",
                               status="Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded",
                               metrics={"reach": reach} if reach else {},
                               cruise_speed_m_s=0.5, c_t=1e6, absorbed_power_W=100.0,
                               iterations=7, trajectory={"zt": np.array([0.1, 0.3])})
    monkeypatch.setattr(ocp_optimize, "optimize", fake)
    rows = run_ablation(PAPER_CASES[2].boat, PAPER_CASES[2].sea, tmp_path)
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
    assert {r["status"] for r in rows} == {"optimal", "unreachable",
                                           "Maximum_Iterations_Exceeded"}
    report = (tmp_path / "report.md").read_text()
    n_bad = sum(r["status"] != "optimal" for r in rows)
    assert f"{n_bad} of {len(rows)} rows are not optimal figures" in report
    assert "`unreachable`: " in report and "not a cruise speed" in report
    assert "`Maximum_Iterations_Exceeded`: " in report and "iteration limit" in report
    assert (tmp_path / "ablation.png").stat().st_size > 0

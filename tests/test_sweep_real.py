"""A small real sweep (IPOPT + verification + bound), through the CLI: every row optimal and
verified, warm-started after the first, the optimum below the convex bound and close to it."""
from __future__ import annotations

import math

from wave_actuator_ocp.studies.matrix import read_matrix
from wave_actuator_ocp.cli import main

STUDY = """
[study]
name = "real"
# the configuration this test was written for (the default is BEM + plate pressure)
hydrodynamics = "paper"
plate_force = "hull"
[ocp]
intervals = 100
c_t_bounds_N_m = [0.0, 5000.0]
[tank]
model = "quasi-steady"  # the tank this test was written for (no water columns)
[[sea_states]]
case = 2
[grid]
heights_m = [0.75, 1.25]
frequencies_hz = [0.25]
"""


def test_real_sweep_bound_and_verification(tmp_path, capsys) -> None:
    f = tmp_path / "s.toml"
    f.write_text(STUDY)
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--workers", "1", "--out", str(out)]) == 0
    rows = read_matrix(out / "matrix.csv")
    assert [r["key"] for r in rows] == ["case2", "H0.750_f0.250", "H1.250_f0.250"]
    for r in rows:
        assert r["status"] == "optimal" and r["verified"], r
        u, ub = r["cruise_speed_m_s"], r["upper_bound_branch_speed_m_s"]
        assert 0 < u <= ub <= r["upper_bound_speed_m_s"]  # bound >= optimum
        # tight here: c_t -> 0 gives p = F_w/A1 on the crest and the stroke is far from full,
        # so only the 6-degree cells and the 0.5 mm/s bracket separate bound and optimum
        assert r["c_t_N_m"] < 1.0 and r["bound_stroke_use"] < 0.1
        assert r["branch_gap_pct"] < 1.0
        assert r["simulated_speed_m_s"] == __import__("pytest").approx(u, rel=0.01)
        assert r["capture_width_ratio"] < 1 and r["absorbed_power_W"] < r["heave_limit_W"]
        for name in ("schedule.csv", "schedule.json", "verification.json"):
            assert (out / r["key"] / name).exists()
    assert sum(r["warm_started"] for r in rows) == 2
    assert (out / "report.md").read_text().count("| optimal |") == 3
    assert (out / "cruise_speed_m_s.png").stat().st_size > 1000
    # rerun: nothing to do, same matrix
    before = (out / "matrix.csv").read_text()
    assert main(["sweep", str(f), "--workers", "1", "--out", str(out), "--no-report"]) == 0
    assert (out / "matrix.csv").read_text() == before
    assert "3 kept from before" in capsys.readouterr().out
    assert not math.isnan(rows[0]["solve_time_s"])

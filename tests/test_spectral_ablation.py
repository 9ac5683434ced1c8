"""``wave-ocp ablate --spectrum``: a causal law under each hull model in one realisation."""
from __future__ import annotations

import csv
import json

import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.studies.spectral_ablation import CONFIGURATIONS

SEA = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "3", "--duration",
       "40", "--components", "40", "--ramp", "10", "--pilot", "10"]


def test_rows_are_the_simulations_of_each_hull_model(tmp_path, capsys):
    """Each row is what ``simulate`` gives with that hull model (same law, same realisation),
    and the report says which effects the irregular-sea simulator does not have."""
    out = tmp_path / "abl"
    assert main(["ablate", *SEA, "--policy", "check-valve", "--out", str(out)]) == 0
    with open(out / "ablation.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["hydrodynamics"], r["plate_force"]) for r in rows] == \
        [(h, f) for _, h, f in CONFIGURATIONS]
    for r in rows:
        assert r["status"] == "simulated"
        sim = tmp_path / f"sim-{r['hydrodynamics']}-{r['plate_force']}"
        # (ablate runs the quasi-steady tank: simulate's with --tank quasi-steady)
        assert main(["simulate", *SEA, "--policy", "check-valve", "--hydrodynamics",
                     r["hydrodynamics"], "--plate-force", r["plate_force"], "--tank",
                     "quasi-steady", "--out", str(sim)]) == 0
        summary = json.loads((sim / "summary.json").read_text())
        assert float(r["mean_speed_m_s"]) == pytest.approx(summary["mean_speed_m_s"],
                                                           rel=1e-9)
    report = (out / "report.md").read_text()
    assert "tank-water inertia" in report and (out / "ablation.png").stat().st_size > 0


@pytest.mark.parametrize("extra, field", [(["--case", "2"], "case"),
                                          (["--hydrodynamics", "paper"], "hydrodynamics")])
def test_refused_combinations(tmp_path, capsys, extra, field):
    assert main(["ablate", *SEA, *extra, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err

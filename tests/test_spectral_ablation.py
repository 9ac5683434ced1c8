"""``wave-ocp ablate --spectrum``: a causal law under each hull model, then with the whole
tank's effects added one at a time, in one realisation."""
from __future__ import annotations

import csv
import json

import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.studies.spectral_ablation import CONFIGURATIONS, TANK_CONFIGURATIONS

SEA = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "3", "--duration",
       "30", "--components", "30", "--ramp", "10", "--pilot", "10"]
#: The default boat's tank changes of each tank row (``simulate --plate-mass 0
#: --tank-water-inertia off``, ``--tank-water-inertia off``, the default): the whole tank
#: with the effects not yet added switched off
TANK_CHANGES = {"columns": {"plate_mass_kg": 0.0, "tank_water_inertia": False},
                "columns + plate": {"tank_water_inertia": False},
                "all": {}}


@pytest.fixture(scope="module")
def ablation(tmp_path_factory):
    """(rows of ablation.csv, the output folder, what the command printed)."""
    out = tmp_path_factory.mktemp("abl") / "abl"
    assert main(["ablate", *SEA, "--policy", "check-valve", "--out", str(out)]) == 0
    with open(out / "ablation.csv", newline="") as fh:
        return list(csv.DictReader(fh)), out


def _simulate(tmp_path, name: str, *options: str) -> dict:
    sim = tmp_path / name
    assert main(["simulate", *SEA, "--policy", "check-valve", *options, "--out",
                 str(sim)]) == 0
    return json.loads((sim / "summary.json").read_text())


def test_rows_are_the_simulations_of_each_hull_model(ablation, tmp_path):
    """Each hull-model row is what ``simulate --tank quasi-steady`` gives with that hull model
    (same law, same realisation)."""
    rows, out = ablation
    hull_rows = rows[:len(CONFIGURATIONS)]
    assert [(r["hydrodynamics"], r["plate_force"]) for r in hull_rows] == \
        [(h, f) for _, h, f in CONFIGURATIONS]
    for r in hull_rows:
        assert r["status"] == "simulated" and r["tank"] == "quasi-steady"
        summary = _simulate(tmp_path, f"sim-{r['hydrodynamics']}-{r['plate_force']}",
                            "--hydrodynamics", r["hydrodynamics"], "--plate-force",
                            r["plate_force"], "--tank", "quasi-steady")
        # the same fixed-step run: equal to the csv's 10 digits
        assert float(r["mean_speed_m_s"]) == pytest.approx(summary["mean_speed_m_s"],
                                                           rel=1e-9)
    report = (out / "report.md").read_text()
    assert "closure at rest" in report and (out / "ablation.png").stat().st_size > 0


def test_tank_rows_add_the_whole_tanks_effects(ablation, tmp_path):
    """The rows after the hull models add water columns, plate mass and tank water over the
    BEM hull with the plate pressure, each the event-driven run ``simulate`` gives with that
    tank (:func:`wave_actuator_ocp.simulate`, the command line's, without its plots), in the
    same realisation with the same spring; the last is the default boat's."""
    import wave_actuator_ocp as wao
    from wave_actuator_ocp.models.spectra import SpectralSea
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=3, duration_s=30.0, components_n=30)
    rows, out = ablation
    tank_rows = rows[len(CONFIGURATIONS):]
    assert [(r["configuration"], r["tank"]) for r in tank_rows] == list(TANK_CONFIGURATIONS)
    springs = {r["c_t_N_m"] for r in rows}
    assert len(springs) == 1  # one spring in every row
    for r in tank_rows:
        assert r["status"] == "simulated"
        assert (r["hydrodynamics"], r["plate_force"]) == ("bem", "pressure")
        boat = wao.Boat().with_tank(**TANK_CHANGES[r["tank"]])
        summary = wao.simulate(sea, boat, "check-valve", ramp_s=10.0, pilot_s=10.0).summary
        assert summary["tank"].startswith("whole (")
        # the same event-driven run: equal to the integrator's tolerance over the record
        for k in ("mean_speed_m_s", "absorbed_power_W"):
            assert float(r[k]) == pytest.approx(summary[k], rel=1e-7), (r["tank"], k)
        assert float(r["ramp_s"]) == summary["ramp_s"] == 10.0
    # the same realisation in every row (the sea's figures)
    assert len({(r["hm0_m"], r["te_s"], r["energy_flux_W_per_m"]) for r in rows}) == 1
    # each effect changes the figure by more than the records' noise, here: the columns
    # (the spring centred mid-stroke) against the quasi-steady tank of the same hull
    qs, cols = rows[len(CONFIGURATIONS) - 1], tank_rows[0]
    noise = 3 * (float(qs["mean_speed_stderr_m_s"]) + float(cols["mean_speed_stderr_m_s"]))
    assert abs(float(qs["mean_speed_m_s"]) - float(cols["mean_speed_m_s"])) > noise
    assert "whole tank" in (out / "report.md").read_text()


@pytest.mark.parametrize("extra, field", [(["--case", "2"], "case"),
                                          (["--hydrodynamics", "paper"], "hydrodynamics")])
def test_refused_combinations(tmp_path, capsys, extra, field):
    assert main(["ablate", *SEA, *extra, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err

"""Sweeps over spectral sea states (studies/spectral.py, ``wave-ocp sweep --spectrum``)."""
from __future__ import annotations

import json
import math

import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies.spectral import SPECTRAL_COLUMNS, SpectralStore, \
    parse_spectral_study, run_spectral_sweep, simulate_state, spectral_study
from wave_actuator_ocp.studies.study import load_study, parse_study

TINY = """
[study]
name = "tiny"
[sea]
spectrum = "jonswap"
hm0_m = [0.5, 1.0]
te_s = [3.5, 4.5]
seeds = [1, 2]
components = 12
duration_s = 30.0
ramp_s = 5.0
pilot_s = 5.0
tank = "quasi-steady"
"""
SETTINGS = dict(seeds=[1, 2], components=12, duration_s=30.0, ramp_s=5.0, pilot_s=5.0)
#: The sweep mechanics (resume, crashes) on the quasi-steady tank: the cheaper simulator.
QUASI = dict(SETTINGS, tank="quasi-steady")


def _tiny():
    return spectral_study("jonswap", [0.5, 1.0], [3.5, 4.5], "te", name="tiny", **QUASI)


def _rows(path):
    import csv
    with open(path / "matrix.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_toml_sweep_2x2_rows_report_and_capture_width(tmp_path, capsys) -> None:
    f = tmp_path / "s.toml"
    f.write_text(TINY)
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--workers", "2"]) == 0
    rows = _rows(out)
    inline = tmp_path / "inline"  # the same sea states in this process: the same rows
    run_spectral_sweep(load_study(f), inline,
                       progress=False, workers=1)
    drop = ("wall_time_s",)
    assert [{k: v for k, v in r.items() if k not in drop} for r in rows] == \
        [{k: v for k, v in r.items() if k not in drop} for r in _rows(inline)]
    assert list(rows[0]) == list(SPECTRAL_COLUMNS)
    assert [r["key"] for r in rows] == ["Hs0.500_Te3.500", "Hs1.000_Te3.500",
                                        "Hs0.500_Te4.500", "Hs1.000_Te4.500"]
    beam = Boat().hull.beam
    csv_rel = 2e-9  # matrix.csv holds 10 significant digits: 5e-10 per cell, two cells
    for r in rows:
        assert r["status"] == "simulated" and r["realisations"] == "2"
        assert r["tank"] == "quasi-steady"  # the study's [sea] tank
        speed, se = float(r["mean_speed_m_s"]), float(r["mean_speed_stderr_m_s"])
        assert speed > 0 and 0 < se < speed
        p, j = float(r["absorbed_power_W"]), float(r["energy_flux_W_per_m"])
        cw = float(r["capture_width_m"])
        assert cw == pytest.approx(p / j, rel=csv_rel)
        assert float(r["capture_width_ratio"]) == pytest.approx(cw / beam, rel=csv_rel)
        # the discretised spectrum's T_e near the requested one; J of the same spectrum
        assert float(r["te_s"]) == pytest.approx(float(r["T_s"]), rel=0.03)
        detail = json.loads((out / r["key"] / "summary.json").read_text())
        # the default boat with the quasi-steady tank (tank = "quasi-steady"): said so
        from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
        assert detail["tank"] == IRREGULAR_TANK and IRREGULAR_TANK.startswith("quasi-steady (")
        real = detail["realisations"]
        assert len(real) == 2 and real[0]["sea_state"]["seed"] == 1
        assert p == pytest.approx(sum(x["absorbed_power_W"] for x in real) / 2, rel=csv_rel)
        assert float(r["mean_speed_m_s"]) == pytest.approx(
            sum(x["mean_speed_m_s"] for x in real) / 2, rel=csv_rel)
        assert j == pytest.approx(real[1]["sea_state"]["energy_flux_W_per_m"], rel=csv_rel)
        assert (out / r["key"] / "sea_seed2.csv").is_file()
    # deep-water J grows as H_m0^2: same T_e, twice the height -> about four times J
    j = {r["key"]: float(r["energy_flux_W_per_m"]) for r in rows}
    assert j["Hs1.000_Te4.500"] / j["Hs0.500_Te4.500"] == pytest.approx(4.0, rel=0.02)
    report = (out / "report.md").read_text()
    assert "Capture-width matrix" in report and "| 0.500 |" in report
    for col in ("mean_speed_m_s", "capture_width_m", "capture_width_ratio"):
        assert (out / f"{col}.png").stat().st_size > 1000
    capsys.readouterr()
    assert main(["sweep", str(f), "--out", str(out), "--no-report"]) == 0
    assert "4 kept from before, 0 run now" in capsys.readouterr().out
    # --tank whole over the study's quasi-steady tank: another study, never resumed here
    assert main(["sweep", str(f), "--tank", "whole", "--out", str(out), "--no-report"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "settings differ: tank, tank_parameters" in err[0]
    assert _rows(out) == rows


def test_cli_spectrum_grid_equals_study(tmp_path, capsys) -> None:
    out = tmp_path / "cli"
    assert main(["sweep", "--spectrum", "pm", "--hs", "0.5,1", "--tp", "4", "--seeds", "3",
                 "--components", "10", "--duration", "20", "--policy", "paper-rule",
                 "--ramp", "5", "--pilot", "5", "--no-report", "--out", str(out)]) == 0
    assert capsys.readouterr().out.startswith("tank: whole (water columns")  # the default
    rows = _rows(out)
    assert [r["key"] for r in rows] == ["Hs0.500_Tp4.000", "Hs1.000_Tp4.000"]
    assert all(r["status"] == "simulated" and r["policy"] == "paper-rule" for r in rows)
    assert all(float(r["tp_s"]) == pytest.approx(4.0) and r["gamma"] == "1" for r in rows)
    assert all(r["tank"] == "whole" and float(r["c_t_N_m"]) == Boat().tank.stiffness
               for r in rows)
    # the study the options make: the one the Python API makes (its fingerprint stored)
    study = spectral_study("pm", [0.5, 1.0], [4.0], "tp", seeds=[3], components=10,
                           duration_s=20.0, policy="paper-rule", ramp_s=5.0, pilot_s=5.0)
    assert json.loads((out / "study.json").read_text())["fingerprint"] == study.fingerprint()


def test_breaking_state_is_a_row(tmp_path) -> None:
    s = spectral_study("jonswap", [0.5, 2.5], [3.0], "te", **SETTINGS)
    run_spectral_sweep(s, tmp_path, progress=False)
    st = {r["key"]: r["status"] for r in _rows(tmp_path)}
    assert st == {"Hs0.500_Te3.000": "simulated", "Hs2.500_Te3.000": "breaking"}


class _Crash(SpectralStore):
    count = 0

    def _before_matrix(self) -> None:
        type(self).count += 1
        if type(self).count == 2:
            raise KeyboardInterrupt("simulated kill between rename and matrix rewrite")


class _CrashBeforeRename(SpectralStore):
    count = 0

    def _before_rename(self, tmp) -> None:
        type(self).count += 1
        if type(self).count == 3:
            raise KeyboardInterrupt("simulated kill between folder write and rename")


@pytest.mark.parametrize("store_cls", [_Crash, _CrashBeforeRename])
def test_resume_after_simulated_crash(tmp_path, store_cls) -> None:
    s = _tiny()
    calls: list[str] = []

    def counted(p, study):
        calls.append(p.key)
        return simulate_state(p, study)
    with pytest.raises(KeyboardInterrupt):
        run_spectral_sweep(s, tmp_path, simulate=counted, store_cls=store_cls,
                           progress=False)
    committed = {p.name for p in tmp_path.iterdir()
                 if (p / "row.json").exists() and not p.name.startswith(".")}
    assert len(committed) == 2
    calls.clear()
    summary = run_spectral_sweep(s, tmp_path, simulate=counted, progress=False)
    assert summary.reused == 2 and summary.solved == 2
    assert not set(calls) & committed
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".wave-ocp-")]
    rows = _rows(tmp_path)
    assert [r["key"] for r in rows] == [p.key for p in s.sea_points]
    fresh = tmp_path.parent / f"{tmp_path.name}-fresh"
    run_spectral_sweep(s, fresh, progress=False)
    drop = ("wall_time_s",)
    assert [{k: v for k, v in r.items() if k not in drop} for r in rows] == \
        [{k: v for k, v in r.items() if k not in drop} for r in _rows(fresh)]


def test_error_rows_kept_then_retried(tmp_path) -> None:
    s = spectral_study("pm", [0.5], [4.0], "te", **QUASI)

    def broken(p, study):
        raise RuntimeError("boom")
    run_spectral_sweep(s, tmp_path, simulate=broken, progress=False)
    assert _rows(tmp_path)[0]["status"] == "error" and "boom" in _rows(tmp_path)[0]["message"]
    assert run_spectral_sweep(s, tmp_path, progress=False).solved == 0
    run_spectral_sweep(s, tmp_path, retry_failed=True, progress=False)
    assert _rows(tmp_path)[0]["status"] == "simulated"


def _slow(p, study):
    import time
    time.sleep(5.0)
    return simulate_state(p, study)


def test_timeout_rows_kept_then_retried(tmp_path) -> None:
    """A sea state past the wall-time limit is a ``timeout`` row, not a hang; a resumed run
    keeps it, ``retry_failed`` runs it again."""
    s = spectral_study("pm", [0.5], [4.0], "te", **QUASI)
    run_spectral_sweep(s, tmp_path, simulate=_slow, progress=False, timeout_s=0.2)
    row = _rows(tmp_path)[0]
    assert row["status"] == "timeout" and "0.2 s" in row["message"]
    assert run_spectral_sweep(s, tmp_path, progress=False).solved == 0
    run_spectral_sweep(s, tmp_path, retry_failed=True, progress=False)
    assert _rows(tmp_path)[0]["status"] == "simulated"


def test_changed_settings_rejected(tmp_path) -> None:
    run_spectral_sweep(spectral_study("pm", [0.5], [4.0], "te", **QUASI), tmp_path,
                       progress=False)
    other = spectral_study("pm", [0.5], [4.0], "te", **{**QUASI, "duration_s": 40.0})
    with pytest.raises(InputError, match="duration_s"):
        run_spectral_sweep(other, tmp_path, progress=False)


def _doc(**sea):
    base = {"spectrum": "jonswap", "hm0_m": [1.0], "te_s": [4.0]}
    return {"sea": {**base, **sea}}


@pytest.mark.parametrize("doc, field", [
    (_doc(seedz=[1]), "sea.seedz"),
    (_doc(tp_s=[4.0]), "sea.te_s"),
    ({"sea": {"spectrum": "pm", "te_s": [4.0]}}, "sea.hm0_m"),
    (_doc(spectrum="bretschneider"), "sea.spectrum"),
    (_doc(hm0_m=[1.0, -1.0]), "sea.hm0_m[1]"),
    (_doc(te_s=[4.0, 4.0]), "sea.te_s"),
    (_doc(te_s=[4.0, "x"]), "sea.te_s[1]"),
    (_doc(spectrum="pm", gamma=3.3), "sea.gamma"),
    (_doc(policy="schedule"), "sea.policy"),
    (_doc(seeds=[1], realisations=2), "sea.realisations"),
    (_doc(seeds=[1, -2]), "sea.seeds[1]"),
    (_doc(components=0), "sea.components"),
    (_doc(duration_s=0.0), "sea.duration_s"),
    (_doc(policy="paper-rule", tune_evals=3, tank="quasi-steady"), "sea.tune_evals"),
    (_doc(tank="half"), "sea.tank"),
    (_doc(tank=1), "sea.tank"),
    ({**_doc(), "tank": {"model": "quasi-steady"}}, "tank"),
    ({**_doc(), "grid": {"heights_m": [1.0]}}, "grid"),
    ({**_doc(), "study": {"model": "paper"}}, "study.model"),
    ({**_doc(), "study": {"hydrodynamics": "cfd"}}, "study.hydrodynamics"),
])
def test_bad_toml_keys_name_the_key(doc, field) -> None:
    with pytest.raises(InputError) as exc:
        parse_study(doc, "x.toml")
    assert exc.value.field == field


def test_python_api_runs_a_spectral_study(tmp_path) -> None:
    import wave_actuator_ocp as wao
    s = wao.spectral_study("pm", [0.5], [4.0], "te", **SETTINGS)
    summary = wao.sweep(s, tmp_path, progress=False)
    assert summary.statuses == {"simulated": 1} and (tmp_path / "report.md").is_file()


def test_toml_realisations_and_dispatch(tmp_path) -> None:
    f = tmp_path / "r.toml"
    f.write_text('[sea]\nspectrum = "pm"\nhm0_m = 1.0\ntp_s = [4.0, 5.0]\nrealisations = 3\n')
    s = load_study(f)
    assert s.seeds == (0, 1, 2) and s.name == "r" and s.policy == "check-valve"
    assert [p.key for p in s.sea_points] == ["Hs1.000_Tp4.000", "Hs1.000_Tp5.000"]
    assert parse_spectral_study({"sea": {"spectrum": "pm", "hm0_m": [1.0],
                                         "te_s": [4.0]}}).seeds == (0,)


@pytest.mark.parametrize("argv, word", [
    (["sweep", "--spectrum", "jonswap", "--hs", "1", "--te", "4", "--tp", "4", "--out", "X"],
     "te"),
    (["sweep", "--spectrum", "jonswap", "--te", "4", "--out", "X"], "hs"),
    (["sweep", "--spectrum", "jonswap", "--hs", "1,x", "--te", "4", "--out", "X"], "hs"),
    (["sweep", "--spectrum", "jonswap", "--hs", "1", "--te", "4", "--heights", "1",
      "--out", "X"], "heights"),
    (["sweep", "--spectrum", "jonswap", "--hs", "1", "--te", "4", "--policy", "fast",
      "--out", "X"], "sea.policy"),
    (["sweep", "--spectrum", "swell", "--hs", "1", "--te", "4", "--out", "X"], "sea.spectrum"),
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--hs", "1", "--out", "X"], "hs"),
    (["sweep", "--spectrum", "pm", "--hs", "1", "--te", "4", "--hull", "nope.nc",
      "--out", "X"], "study.hull"),
    (["sweep", "--spectrum", "pm", "--hs", "1", "--te", "4", "--plate-mass", "10",
      "--out", "X"], "plate-mass"),
    (["sweep", "--spectrum", "pm", "--hs", "1", "--te", "4", "--tank", "half",
      "--out", "X"], "tank"),
    (["sweep", "--spectrum", "pm", "--hs", "1", "--te", "4", "--ramp", "-1",
      "--out", "X"], "ramp"),
    (["sweep", "--spectrum", "pm", "--hs", "1", "--te", "4", "--tank", "quasi-steady",
      "--policy", "paper-rule", "--tune-evals", "3", "--out", "X"], "sea.tune_evals"),
])
def test_spectral_cli_errors(argv, word, capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {word}")
    assert not (tmp_path / "X").exists()


def test_stderr_of_the_mean_over_realisations(tmp_path) -> None:
    s = spectral_study("jonswap", [1.0], [4.0], "te", **QUASI)
    row, _ = simulate_state(s.sea_points[0], s)
    one = [simulate_state(s.sea_points[0], spectral_study(
        "jonswap", [1.0], [4.0], "te", **{**QUASI, "seeds": [k]}))[0] for k in (1, 2)]
    se = math.sqrt(sum(r["mean_speed_stderr_m_s"] ** 2 for r in one)) / 2
    assert row["mean_speed_stderr_m_s"] == pytest.approx(se, rel=1e-12)
    assert row["mean_speed_m_s"] == pytest.approx(
        (one[0]["mean_speed_m_s"] + one[1]["mean_speed_m_s"]) / 2, rel=1e-12)


def test_row_equals_wave_ocp_simulate_in_the_same_realisation(tmp_path) -> None:
    """The sweep runs what ``wave-ocp simulate`` runs (same default hydrodynamics, law, sea)."""
    sim = tmp_path / "sim"
    assert main(["simulate", "--spectrum", "jonswap", "--hs", "1", "--te", "4", "--seed", "1",
                 "--components", "12", "--duration", "30", "--policy", "check-valve",
                 "--tank", "quasi-steady",  # a spectral sweep's tank (quasi-steady)
                 "--out", str(sim)]) == 0  # the simulator's default ramp and pilot
    ref = json.loads((sim / "summary.json").read_text())
    one = {"seeds": [1], "components": 12, "duration_s": 30.0, "tank": "quasi-steady"}
    s = spectral_study("jonswap", [1.0], [4.0], "te", **one)
    row, _ = simulate_state(s.sea_points[0], s)
    for k in ("mean_speed_m_s", "mean_speed_stderr_m_s", "absorbed_power_W",
              "capture_width_m", "capture_width_ratio"):
        assert row[k] == pytest.approx(ref[k], rel=1e-12), k
    assert row["energy_flux_W_per_m"] == pytest.approx(
        ref["sea_state"]["energy_flux_W_per_m"], rel=1e-12)
    paper = spectral_study("jonswap", [1.0], [4.0], "te", hydrodynamics="paper",
                           plate_force="hull", **one)
    assert paper.fingerprint() != s.fingerprint()
    assert simulate_state(paper.sea_points[0], paper)[0]["mean_speed_m_s"] != \
        pytest.approx(row["mean_speed_m_s"], rel=1e-6)


# --------------------------------------------------------------------------- the whole tank
def test_whole_tank_row_is_simulate_in_each_realisation(tmp_path) -> None:
    """The default tank of a spectral sweep is the default boat's whole tank: each
    realisation is what ``wave-ocp simulate --spectrum`` runs by default (the event-driven
    simulator), the row their mean, the folder says which tank with every field."""
    from dataclasses import asdict
    short = dict(SETTINGS, duration_s=20.0)
    s = spectral_study("jonswap", [1.0], [4.0], "te", **short)
    assert s.tank == "whole" and s.boat().tank == Boat().tank
    row, files = simulate_state(s.sea_points[0], s)
    assert row["tank"] == "whole" and row["c_t_N_m"] == Boat().tank.stiffness
    detail = json.loads(files["summary.json"])
    assert detail["tank"].startswith("whole (") and \
        detail["tank_parameters"] == json.loads(json.dumps(asdict(Boat().tank)))
    speeds = []
    for seed, real in zip(SETTINGS["seeds"], detail["realisations"]):
        sim = tmp_path / f"sim{seed}"
        assert main(["simulate", "--spectrum", "jonswap", "--hs", "1", "--te", "4", "--seed",
                     str(seed), "--components", "12", "--duration", "20", "--ramp", "5",
                     "--pilot", "5", "--policy", "check-valve", "--out", str(sim)]) == 0
        ref = json.loads((sim / "summary.json").read_text())
        assert ref["tank"] == detail["tank"]
        # the same event-driven run: equal to the integrator's tolerance over the record
        for k in ("mean_speed_m_s", "absorbed_power_W"):
            assert real[k] == pytest.approx(ref[k], rel=1e-7), k
        assert real["energy_fraction_cut"] == ref["energy_fraction_cut"]
        # the record's own energy audit closes (quadrature states: the integrator's rtol)
        assert real["energy_audit"]["balance_error_rel"] < 1e-4
        speeds.append(ref["mean_speed_m_s"])
    assert row["mean_speed_m_s"] == pytest.approx(sum(speeds) / 2, rel=1e-7)


def test_whole_tank_tuning_tunes_the_spring_and_runs_with_it(monkeypatch) -> None:
    """``tune_evals`` on the whole tank tunes the spring c_t with the law (the paper rule,
    without parameters: the spring alone); the realisations then run with the tuned spring,
    the row names it."""
    from wave_actuator_ocp.simulation import tuning as tuner
    # the spring's search starts here (its own start, the check valves' best spring in the
    # energy-equivalent regular wave, costs ~11 s: not what this test is about)
    monkeypatch.setattr(tuner, "spring_start", lambda boat, sea: 1.0e6)
    one = dict(SETTINGS, seeds=[1], tune_evals=3, policy="paper-rule")
    s = spectral_study("jonswap", [1.0], [4.0], "te", **one)
    row, files = simulate_state(s.sea_points[0], s)
    tuning = json.loads(files["summary.json"])["tuning"]
    assert tuning["tuning"]["c_t_tuned"] and tuning["tuning"]["c_t_start_N_per_m"] == 1.0e6
    assert 2 <= tuning["tuning"]["evaluations"] <= 3  # the start and at least one more
    c_t = tuning["c_t_N_per_m"]
    lo, hi = tuner.C_T_RANGE
    assert lo <= c_t <= hi and row["c_t_N_m"] == pytest.approx(c_t, rel=1e-12)
    assert json.loads(files["summary.json"])["tank_parameters"]["stiffness"] == \
        pytest.approx(c_t, rel=1e-12)
    # one realisation, the tuner's own (seed 1, same record): the row's speed is the tuned
    # one, not below the start spring's (the search keeps its best)
    assert row["mean_speed_m_s"] == pytest.approx(tuning["cruise_speed_m_s"], rel=1e-9)
    assert row["mean_speed_m_s"] >= tuning["default_parameters_speed_m_s"] - 1e-12
    with pytest.raises(InputError) as exc:  # the quasi-steady tank keeps its spring
        spectral_study("jonswap", [1.0], [4.0], "te", **dict(one, tank="quasi-steady"))
    assert exc.value.field == "sea.tune_evals"


def _fake_state(p, study):
    """A row without a simulation (the store's resume rules only)."""
    from wave_actuator_ocp.studies.spectral import base_row
    return {**base_row(p), "status": "simulated", "tank": study.tank}, {}


def test_a_quasi_steady_folder_is_never_resumed_as_whole_tank_rows(tmp_path) -> None:
    """The tank is part of the stored fingerprint: a folder of quasi-steady rows refuses the
    whole-tank study (and the reverse), and resumes its own; a spelling of the same tank is
    the same study."""
    qs = spectral_study("pm", [0.5], [4.0], "te", **QUASI)
    whole = spectral_study("pm", [0.5], [4.0], "te", **SETTINGS)
    assert qs.fingerprint() != whole.fingerprint()
    assert spectral_study("pm", [0.5], [4.0], "te", **dict(QUASI, tank="Quasi_Steady")) \
        .fingerprint() == qs.fingerprint()
    # every tank field is in the settings (the quasi-steady tank's its own)
    from dataclasses import asdict
    assert whole.settings()["tank_parameters"] == asdict(Boat().tank)
    assert qs.settings()["tank_parameters"] == asdict(Boat().quasi_steady().tank)
    for first, other, name in ((qs, whole, "qs"), (whole, qs, "whole")):
        out = tmp_path / name
        run_spectral_sweep(first, out, simulate=_fake_state, progress=False)
        before = _rows(out)
        assert before[0]["tank"] == first.tank
        with pytest.raises(InputError, match="settings differ: tank, tank_parameters"):
            run_spectral_sweep(other, out, simulate=_fake_state, progress=False)
        assert _rows(out) == before
        again = run_spectral_sweep(first, out, simulate=_fake_state, progress=False)
        assert (again.reused, again.solved) == (1, 0)

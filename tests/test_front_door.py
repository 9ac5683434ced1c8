"""One front door: ``wave-ocp optimize`` is a thin caller of :func:`wave_actuator_ocp.optimize`
(one implementation of the solve, the reach judgement and the cap search, the same defaults),
and every sea type is taken by every entry point that takes a sea, through one dispatch
(:func:`models.waves.as_regular`)."""
from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.models.waves import GRAVITY, Sea, WaveComponents
from wave_actuator_ocp.ocp import reach

IRREGULAR = wao.IrregularWave([0.4, 0.3], [0.25, 0.35], [0.0, 1.0])
SPECTRAL = SpectralSea("pm", 1.0, 5.0, duration_s=20.0, components_n=40)
#: A short irregular run (ramp and pilot of a few seconds, 20 s record): a second or less.
SHORT = dict(duration_s=20.0, ramp_s=5.0, pilot_s=5.0)
#: A short non-causal optimum: 6 s horizon in 3 s windows, one path iteration.
SHORT_OPT = dict(start_policy="paper-rule", duration_s=6.0, ramp_s=2.0, pilot_s=2.0,
                 window_s=3.0, overlap_s=1.0, iterations=1)


def _cli_cruise_speed(tmp_path, *argv: str) -> float:
    out = tmp_path / "cli"
    assert main(["optimize", *argv, "--out", str(out)]) == 0
    return json.loads((out / "schedule.json").read_text())["cruise_speed_m_s"]


def test_optimize_of_a_case_is_the_command_lines_case(tmp_path) -> None:
    api = wao.optimize(wao.paper_case(2), intervals=20)
    cli = _cli_cruise_speed(tmp_path, "--case", "2", "--intervals", "20")
    # the same NLP from the same start in one process: equal to round-off (1e-9 m/s is far
    # above IPOPT's run-to-run noise in one process, far below any change of model: the
    # paper's published model gives 0.68 m/s here, the BEM hull with the quasi-steady tank
    # 0.163 m/s, the default boat (BEM hull, whole tank) 0.553 m/s)
    assert api.cruise_speed_m_s == pytest.approx(cli, rel=0, abs=1e-9)
    assert api.boat.hull == wao.case_boat(wao.paper_case(2)).hull
    assert api.boat.hull.plate_force == "pressure" and api.boat.tank.inertial


def test_case_boat_is_the_command_lines_boat() -> None:
    from wave_actuator_ocp.cli import build_parser
    from wave_actuator_ocp.hydro_args import boat_with_hydro, hydro_choice
    case = wao.paper_case(4)
    for argv, variant in ((["--hull", "box"], "consistent"), ([], "consistent"),
                          (["--model", "paper"], "paper")):
        args = build_parser().parse_args(["optimize", "--case", "4", "--out", "x", *argv])
        given = {k: getattr(args, k) for k in ("hydrodynamics", "plate_force", "hull")}
        base = case.paper_boat if variant == "paper" else case.boat
        assert wao.case_boat(case, **given, variant=variant) == \
            boat_with_hydro(base, hydro_choice(args, variant)), argv
    assert wao.case_boat(case).hull.plate_force == "pressure"
    assert wao.case_boat(case) == case.boat  # the default boat: BEM hull, whole tank
    assert wao.case_boat(case).tank.inertial
    two = wao.paper_case(2)
    assert wao.case_boat(two) == two.boat and wao.case_boat(two) != two.paper_boat
    # the paper variant is the published model: its hull and the quasi-steady tank
    assert wao.case_boat(case, variant="paper") == case.paper_boat
    assert not wao.case_boat(case, variant="paper").tank.inertial
    with pytest.raises(wao.InputError, match="case"):
        wao.case_boat(case.sea)


def test_an_explicit_paper_boat_is_the_papers_boat() -> None:
    case = wao.paper_case(2)
    res = wao.optimize(case, boat=case.paper_boat, intervals=20)
    assert res.boat.hull == case.paper_boat.hull and res.boat.hull.plate_force == "hull"
    assert not res.boat.tank.inertial  # the published model's quasi-steady tank
    assert res.cruise_speed_m_s == pytest.approx(0.68, abs=0.01)  # the paper hull's 0.6802


@pytest.fixture
def unreachable(monkeypatch):
    """Every periodic optimum judged unreachable; the cap search recorded, not run."""
    calls = []

    def judge(result, start_speed=0.0):
        r = reach.Reach(result.cruise_speed_m_s, start_speed, 0.0, True, False, 1)
        result.metrics["reach"] = r.as_dict()
        return r

    def search(optimize, boat, sea, config, first, start_speed=0.0, steps=reach.CAP_STEPS):
        calls.append(start_speed)
        return None
    monkeypatch.setattr(reach, "judge_result", judge)
    monkeypatch.setattr(reach, "search_reachable", search)
    return calls


def test_the_cap_search_is_on_by_default_in_python_and_on_the_command_line(
        unreachable, tmp_path, capsys) -> None:
    sea = wao.RegularWave(1.25, 0.3)
    # the paper's published model (a quick solve), as the CLI's below
    res = wao.optimize(sea, wao.Boat.paper(), intervals=20)
    assert unreachable == [0.0] and res.metrics["reach"]["status"] == "unreachable"
    wao.optimize(sea, wao.Boat.paper(), intervals=20, cap_search=False)
    assert unreachable == [0.0]
    code = main(["optimize", "--height", "1.25", "--frequency", "0.3", "--intervals", "20",
                 "--hydrodynamics", "paper", "--plate-force", "hull", "--tank", "quasi-steady",
                 "--out", str(tmp_path / "a")])
    assert code == 1 and unreachable == [0.0, 0.0]
    assert "searching below it" in capsys.readouterr().out
    main(["optimize", "--height", "1.25", "--frequency", "0.3", "--intervals", "20",
          "--hydrodynamics", "paper", "--plate-force", "hull", "--tank", "quasi-steady",
          "--no-cap-search", "--out", str(tmp_path / "b")])
    assert unreachable == [0.0, 0.0]


@pytest.mark.parametrize("sea", [wao.RegularWave(1.25, 0.3), wao.paper_case(2)],
                         ids=["RegularWave", "PaperCase"])
def test_simulate_takes_the_regular_seas(sea) -> None:
    sim = wao.simulate(sea, duration_s=3.0)
    assert sim.t[-1] == pytest.approx(3.0, abs=1e-9)  # the grid ends on the duration
    assert "periodic_steady_state" in sim.summary


@pytest.mark.parametrize("sea", [IRREGULAR, SPECTRAL], ids=["IrregularWave", "SpectralSea"])
def test_simulate_takes_the_irregular_seas(sea) -> None:
    sim = wao.simulate(sea, **SHORT)
    s = sim.summary
    # the fixed-step simulator (a quasi-steady tank) runs whole steps of dt; the whole tank's
    # event-driven one the record exactly
    assert s["duration_s"] == pytest.approx(20.0, abs=1.01 * getattr(sim, "dt", 1e-9))
    assert "whole" in s["tank"]  # the default boat's tank, in an irregular sea too
    assert s["ramp_s"] == 5.0 and s["pilot_s"] == 5.0
    assert 0.0 < s["mean_speed_m_s"] < 5.0
    assert s["energy_audit"]["balance_error_rel"] < 1e-3  # the simulator's own audit


def test_a_causal_law_in_a_regular_wave_runs_the_irregular_simulator() -> None:
    from wave_actuator_ocp.simulation.laws import Policy
    sim = wao.simulate(wao.RegularWave(1.25, 0.3), schedule=Policy.make("check-valve"),
                       **SHORT)
    assert "mean_speed_stderr_m_s" in sim.summary  # the irregular simulator's summary
    assert sim.summary["ramp_s"] == 5.0


def test_simulate_of_a_spectrum_is_the_command_lines_simulate_spectrum(tmp_path,
                                                                      capsys) -> None:
    from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
    out = tmp_path / "sim"
    assert main(["simulate", "--spectrum", "pm", "--hs", "1", "--tp", "5", "--duration", "20",
                 "--components", "40", "--ramp", "5", "--pilot", "5", "--tank", "quasi-steady",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    cli = summary["mean_speed_m_s"]
    # the default boat with the quasi-steady tank (the command line's with --tank
    # quasi-steady, its default being the whole tank), said so
    assert summary["tank"] == IRREGULAR_TANK
    assert f"tank: {IRREGULAR_TANK}" in capsys.readouterr().out.splitlines()
    api = wao.simulate(SPECTRAL, wao.Boat().quasi_steady(), **SHORT)
    # one simulator, the same steps: equal to round-off of a 30 s integration
    assert api.summary["mean_speed_m_s"] == pytest.approx(cli, rel=1e-9)
    bare = wao.simulate(SPECTRAL, **SHORT)  # no boat: the default boat, the whole tank
    assert "whole" in bare.summary["tank"]
    out2 = tmp_path / "whole"
    assert main(["simulate", "--spectrum", "pm", "--hs", "1", "--tp", "5", "--duration", "20",
                 "--components", "40", "--ramp", "5", "--pilot", "5", "--out", str(out2)]) == 0
    whole = json.loads((out2 / "summary.json").read_text())["mean_speed_m_s"]
    # the same event-driven run: equal to the integrator's tolerance over the record
    assert bare.summary["mean_speed_m_s"] == pytest.approx(whole, rel=1e-7)


@pytest.mark.parametrize("sea", [wao.RegularWave(1.25, 0.3), wao.paper_case(2)],
                         ids=["RegularWave", "PaperCase"])
def test_optimize_takes_the_regular_seas(sea) -> None:
    # below the cruise speed (net thrust to spare: the jets beat the intake's drag there)
    res = wao.optimize(sea, objective="thrust", speed=0.2, intervals=20)
    assert res.success and res.cruise_speed_m_s == pytest.approx(0.2, rel=1e-12)  # fixed
    assert res.mean_thrust_N >= 0.0 and res.resistance_N > 0.0


@pytest.mark.parametrize("sea", [IRREGULAR, SPECTRAL], ids=["IrregularWave", "SpectralSea"])
def test_optimize_takes_the_irregular_seas(sea) -> None:
    nc = wao.optimize(sea, **SHORT_OPT)
    assert nc.success, nc.status
    # the non-causal optimum starts from the paper rule in the same record: not slower than it
    # beyond the record's noise (its standard error)
    u, u0 = nc.result.summary["mean_speed_m_s"], nc.causal.summary["mean_speed_m_s"]
    assert u >= u0 - 2 * nc.causal.summary["mean_speed_stderr_m_s"]


def test_an_irregular_sea_refuses_the_periodic_options() -> None:
    with pytest.raises(wao.InputError, match="config"):
        wao.optimize(IRREGULAR, config=wao.OcpConfig())
    with pytest.raises(TypeError, match="intervals"):
        wao.optimize(IRREGULAR, intervals=20)
    with pytest.raises(wao.InputError, match="model"):
        wao.simulate(IRREGULAR, model="paper")
    with pytest.raises(wao.InputError, match="schedule"):
        wao.simulate(IRREGULAR, schedule=wao.PhaseSchedule.paper_rule(), **SHORT)


@dataclass(frozen=True)
class Bichromatic(Sea):
    """A toy sea-state type defined here only: two regular components, head seas. It gives
    what :class:`Sea` asks for (components, as_dict, gravity) and nothing else."""

    a1_m: float
    f1_hz: float
    a2_m: float
    f2_hz: float
    gravity: float = GRAVITY

    @property
    def components(self) -> WaveComponents:
        return WaveComponents(np.array([self.a1_m, self.a2_m]),
                              np.array([self.f1_hz, self.f2_hz]), np.zeros(2),
                              np.full(2, 180.0), self.gravity)

    def as_dict(self) -> dict:
        return {"kind": "bichromatic", "a_m": [self.a1_m, self.a2_m],
                "f_hz": [self.f1_hz, self.f2_hz]}


def test_a_new_sea_type_runs_through_the_one_dispatch() -> None:
    run = dict(boat=wao.Boat.paper(), hold_speed=True, speed_m_s=1.0, **SHORT)  # paper hull
    both = wao.simulate(Bichromatic(0.4, 0.25, 0.3, 0.35), **run)
    one = wao.simulate(Bichromatic(0.4, 0.25, 0.0, 0.35), **run)
    two = wao.simulate(Bichromatic(0.0, 0.25, 0.3, 0.35), **run)
    assert both.summary["sea_state"]["kind"] == "bichromatic"
    # the paper hull's heave is linear in the wave at a held speed: the two-component response
    # is the sum of the one-component ones up to the integrator's tolerance
    z, z_sum = both.outputs["z"], one.outputs["z"] + two.outputs["z"]
    assert np.max(np.abs(z - z_sum)) <= 1e-3 * np.max(np.abs(z))
    assert np.max(np.abs(z)) > 0.1  # it moved
    nc = wao.optimize(Bichromatic(0.4, 0.25, 0.3, 0.35), wao.Boat.paper(), **SHORT_OPT)
    assert nc.success and nc.result.summary["sea_state"]["kind"] == "bichromatic"


# ---------------------------------------------------------------- a bare sea: one default boat
def test_default_boat_is_the_command_lines_boat_of_a_bare_sea() -> None:
    from wave_actuator_ocp.cli import build_parser
    from wave_actuator_ocp.hydro_args import boat_with_hydro, hydro_choice
    for argv, variant in (([], "consistent"), (["--hull", "box"], "consistent"),
                          (["--hydrodynamics", "paper", "--plate-force", "hull"], "consistent"),
                          (["--model", "paper"], "paper")):
        args = build_parser().parse_args(["simulate", "--height", "1", "--frequency", "0.3",
                                          "--out", "x", *argv])
        given = {k: getattr(args, k) for k in ("hydrodynamics", "plate_force", "hull")}
        base = wao.Boat.paper() if variant == "paper" else wao.Boat()
        assert wao.default_boat(**given, variant=variant) == \
            boat_with_hydro(base, hydro_choice(args, variant)), argv
    assert wao.default_boat().hull.plate_force == "pressure"  # the BEM hull, plate pressure
    assert wao.default_boat() == wao.Boat()  # Boat() itself is the default boat
    assert wao.default_boat(variant="paper") == wao.Boat.paper()  # the published model
    assert wao.Boat.paper().hull.plate_force == "hull" and not wao.Boat.paper().tank.inertial
    case = wao.paper_case(3)
    assert wao.case_boat(case) == wao.default_boat().with_tank(
        damping=case.tank_damping, stiffness=case.tank_stiffness)
    with pytest.raises(wao.InputError, match="hull"):
        wao.default_boat(hull=3)
    with pytest.raises(wao.InputError, match="variant"):
        wao.default_boat(variant="Paper")


def test_optimize_of_a_bare_sea_is_the_command_lines(tmp_path) -> None:
    api = wao.optimize(wao.RegularWave(1.0, 0.3), intervals=20)
    cli = _cli_cruise_speed(tmp_path, "--height", "1.0", "--frequency", "0.3",
                            "--intervals", "20")
    # the same NLP from the same start in one process: equal to round-off (1e-9 m/s, as for a
    # case above; the paper's hull and the BEM hull differ by far more here)
    assert api.cruise_speed_m_s == pytest.approx(cli, rel=0, abs=1e-9)
    assert api.boat.hull == wao.default_boat().hull  # (its c_t is the optimised one)


def _cli_summary(tmp_path, *argv: str) -> dict:
    out = tmp_path / "sim"
    assert main(["simulate", *argv, "--out", str(out)]) == 0
    return json.loads((out / "summary.json").read_text())


def test_simulate_of_a_bare_sea_is_the_command_lines(tmp_path) -> None:
    api = wao.simulate(wao.RegularWave(1.0, 0.3), duration_s=20.0).summary
    cli = _cli_summary(tmp_path, "--height", "1.0", "--frequency", "0.3", "--duration", "20")
    # one simulator, the same boat and steps in one process: equal to round-off of a 20 s
    # integration (the paper's published model ends this run at another speed altogether)
    assert api["final_speed_m_s"] == pytest.approx(cli["final_speed_m_s"], rel=1e-9)
    assert api["means"]["thrust"] == pytest.approx(cli["means"]["thrust"], rel=1e-9)
    paper = wao.simulate(wao.RegularWave(1.0, 0.3), wao.Boat.paper(), duration_s=20.0).summary
    assert abs(paper["final_speed_m_s"] - cli["final_speed_m_s"]) > 1e-3  # the test can fail


@pytest.mark.parametrize("argv, model", [
    (["--case", "2"], "consistent"), (["--case", "2", "--model", "paper"], "paper"),
    (["--height", "1.0", "--frequency", "0.3", "--hold-speed"], "consistent")],
    ids=["case", "paper", "bare-sea"])
def test_simulate_on_the_command_line_calls_the_api(argv, model, tmp_path, monkeypatch) -> None:
    import wave_actuator_ocp.api as api
    calls = []
    real = api.simulate

    def spy(sea, boat=None, schedule=None, **kw):
        calls.append((sea, boat, kw))
        return real(sea, boat, schedule, **kw)
    monkeypatch.setattr(api, "simulate", spy)
    s = _cli_summary(tmp_path, *argv, "--duration", "2")
    assert len(calls) == 1, "the regular path runs api.simulate once"
    sea, boat, kw = calls[0]
    assert kw["model"] == model and kw["duration_s"] == 2.0
    if "--case" in argv:
        assert isinstance(sea, wao.PaperCase) and boat == wao.case_boat(sea, variant=model)
    else:
        assert kw["hold_speed"] is True and boat == wao.default_boat()
    key = "cruise_speed_m_s" if model == "paper" else "final_speed_m_s"
    assert key in s

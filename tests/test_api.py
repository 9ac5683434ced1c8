"""The library API a notebook user sees: names exported once, results in memory (sample,
verify, plots into given Axes), no backend switching in library code."""
from __future__ import annotations

import re
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

import wave_actuator_ocp as wao

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def res():
    case = wao.paper_case(2)
    r = wao.optimize(case, case.paper_boat, intervals=20)  # the paper's published model
    assert r.success
    return r


def test_all_names_exist_and_are_the_library_classes() -> None:
    for name in wao.__all__:
        assert getattr(wao, name) is not None, name
    from wave_actuator_ocp.models.waves import RegularWave
    from wave_actuator_ocp.ocp.result import OptimizationResult
    assert wao.RegularWave is RegularWave and wao.OptimizationResult is OptimizationResult
    case = wao.paper_case(2)
    assert isinstance(case.sea, wao.RegularWave) and isinstance(case.boat, wao.Boat)
    assert case.sea == wao.RegularWave(height_m=1.25, frequency_hz=0.3)


def test_case_and_sea_boat_forms_agree(res) -> None:
    case = wao.paper_case(2)
    other = wao.optimize(case.sea, boat=case.paper_boat, config=wao.OcpConfig(intervals=20))
    # the same NLP solved from the same start: equal up to IPOPT's tolerance (tol 1e-8 on the
    # scaled problem; in practice bit-equal in one process)
    assert other.cruise_speed_m_s == pytest.approx(res.cruise_speed_m_s, rel=1e-7)
    assert other.c_t == pytest.approx(res.c_t, rel=1e-6, abs=1e-3)


def test_short_repr_and_sample(res) -> None:
    assert len(repr(res)) < 300 and "Solve_Succeeded" in repr(res)
    ph = np.linspace(0.0, 360.0, 721)
    for name in ("z", "zt", "p", "Q_out", "thrust", "u_out", "u_in"):
        assert res.sample(name, phase_deg=ph).shape == (721,), name
    # at the collocation points the interpolation returns the points themselves
    tr = res.trajectory
    assert np.allclose(res.sample("p", phase_deg=tr["phase_deg"]), tr["p"], rtol=0, atol=1e-9)
    assert np.array_equal(res.sample("thrust"), tr["thrust"])
    # time and phase address the same instants; openings are the schedule's exact steps
    t = res.sample("time_s", phase_deg=ph)
    assert np.allclose(res.sample("zt", time_s=t), res.sample("zt", phase_deg=ph))
    uo, ui = res.schedule.sample(phase_deg=ph)
    assert np.array_equal(res.sample("u_out", phase_deg=ph), uo)
    assert set(np.unique(uo)) <= {0.0, 1.0}
    start, out, inl = res.schedule.to_arrays()
    assert start[0] == 0.0 and np.all(np.diff(start) > 0) and out.shape == inl.shape
    with pytest.raises(wao.InputError):
        res.sample("no_such_output")
    with pytest.raises(wao.InputError):
        res.sample("zt", phase_deg=[0.0], time_s=[0.0])


def test_verify_in_memory_equals_verify_of_the_written_files(res, tmp_path) -> None:
    mem = wao.verify(res, surge=False)
    res.write(tmp_path, plot=False)
    disk = wao.verify(tmp_path, surge=False)
    assert mem.passed and disk.passed and mem.checks.keys() == disk.checks.keys()
    # the files carry the schedule to 12 digits: the same figures to far below the tolerance
    for name in ("mean_thrust", "cruise_speed"):
        a, b = mem.checks[name]["rel_error"], disk.checks[name]["rel_error"]
        assert abs(a - b) < 1e-6, name
    assert not (tmp_path / "verification.json").exists()  # verify() writes nothing
    mem.write(tmp_path, plot=False)
    assert (tmp_path / "verification.json").is_file()


def test_plots_draw_into_given_axes(res, tmp_path) -> None:
    fig, axes = plt.subplots(4, 1)
    assert list(wao.plot_solution(res, axes)) == list(axes)
    fig2, one = plt.subplots()
    assert wao.plot_solution(res, one)[0] is one and one.lines
    v = wao.verify(res, surge=False)
    fig3, two = plt.subplots(2, 1)
    assert list(wao.plot_verification(v, two)) == list(two) and two[0].lines
    rows = [{"key": f"k{i}", "T_s": t, "H_m": h, "status": "optimal",
             "cruise_speed_m_s": 0.1 * i} for i, (t, h) in
            enumerate([(3.0, 1.0), (4.0, 1.0), (3.0, 1.5), (4.0, 1.5)])]
    fig4, ax = plt.subplots()
    assert wao.plot_heat_map(rows, "cruise_speed_m_s", ax=ax) is ax and ax.collections
    plt.close("all")


def test_library_code_never_chooses_a_backend() -> None:
    pattern = re.compile(r"matplotlib\.use\(|\]\.use\(|MPLBACKEND|pyplot\.switch_backend|"
                         r"plt\.switch_backend")
    hits = [str(p.relative_to(ROOT)) for d in ("models", "ocp", "simulation", "studies",
                                               "wave_ocp")
            for p in (ROOT / d).glob("*.py") if pattern.search(p.read_text())]
    assert hits == ["wave_ocp/cli.py"]


def test_bem_boat_in_python_is_the_command_lines_default(tmp_path):
    """``case.boat`` (= ``Boat(hull=hull_for("bem", "pressure"), tank=case.boat.tank)``, the
    whole tank) is what ``wave-ocp optimize --case 2`` solves by default (to 1e-9)."""
    import json

    import wave_actuator_ocp as wao
    from wave_actuator_ocp.cli import main
    case = wao.paper_case(2)
    assert case.boat == wao.Boat(hull=wao.hull_for("bem", "pressure"), tank=case.boat.tank)
    assert case.boat.tank.inertial and case.boat.tank.plate_mass_kg == 300.0
    res = wao.optimize(case.sea, boat=case.boat, intervals=40)
    assert main(["optimize", "--case", "2", "--intervals", "40",
                 "--out", str(tmp_path / "cli")]) == 0
    cli = json.loads((tmp_path / "cli" / "schedule.json").read_text())
    assert res.cruise_speed_m_s == pytest.approx(cli["cruise_speed_m_s"], rel=1e-9, abs=0.0)

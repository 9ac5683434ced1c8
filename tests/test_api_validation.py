"""Honest at the edges: every path, every Python-API argument and every hull database is checked
before any work, and a BEM hull is only met at frequencies its panels resolve.

Every test here fails before the solve or simulation it guards would start (none solves)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

import wave_actuator_ocp as wao
from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.errors import (NAME_MAX_BYTES, InputError, check_int,
                                             check_number, require_path)
from wave_actuator_ocp.models.hull import (check_resolved, cut_to_resolved, hull_for,
                                           resolved_omega_max, resolved_speed_max)
from wave_actuator_ocp.models.hydro_database import SHIPPED, load_database, shipped_path

LONG = "a" * (NAME_MAX_BYTES + 45)  # one name over NAME_MAX: ENAMETOOLONG if it reached the OS
SEA = wao.RegularWave(1.25, 0.3)


def _one_line_error(capsys, field: str) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    assert err.startswith(f"wave-ocp: error: {field}: must be"), err
    return err


# -- item 10: paths ----------------------------------------------------------------------------
def test_require_path_turns_what_the_os_refuses_into_an_input_error(tmp_path):
    for bad in (LONG, str(tmp_path / LONG), str(tmp_path / LONG / "x"), "x" * 5000, "a\0b",
                "", "  "):
        with pytest.raises(InputError) as e:
            require_path("out", bad)
        assert e.value.field == "out"
    for bad in (5, None, ["x"], b"x"):
        with pytest.raises(InputError):
            require_path("out", bad)
    assert require_path("out", tmp_path / "new" / "dir") == tmp_path / "new" / "dir"
    assert require_path("hull", "box").name == "box"


@pytest.mark.parametrize("argv, field", [
    (["verify", LONG], "dir"),
    (["simulate", "--case", "2", "--out", "OUT/" + LONG], "out"),
    (["simulate", "--case", "2", "--hull", LONG, "--out", "OUT"], "hull"),
    (["simulate", "--case", "2", "--schedule", LONG, "--out", "OUT"], "schedule"),
    (["sweep", LONG + ".toml", "--out", "OUT"], "study"),
    (["optimize", "--case", "2", "--out", LONG], "out"),
    (["hydro", "--hull", "box", "--out", "OUT/" + LONG + ".nc"], "out"),
    (["simulate", "--spectrum", "pm", "--hs", "1", "--tp", "6", "--policy", "check-valve",
      "--policy-file", LONG, "--out", "OUT"], "policy-file"),
])
def test_cli_paths_over_255_bytes_are_one_line_and_exit_2(argv, field, tmp_path, capsys):
    argv = [a.replace("OUT", str(tmp_path / "o")) for a in argv]
    assert main(argv) == 2
    _one_line_error(capsys, field)
    assert not (tmp_path / "o").exists()  # refused before anything was made


def _database_file(tmp_path, name: str, change) -> str:
    ds = xr.load_dataset(shipped_path("box"))
    change(ds)
    path = tmp_path / f"{name}.nc"
    ds.to_netcdf(path, engine="scipy")
    return str(path)


def _set_flat(var: str, value: float):
    def change(ds):
        ds[var].values.flat[5] = value
    return change


@pytest.mark.parametrize("name, change, field", [
    ("nan_added_mass", _set_flat("added_mass", np.nan), "hull variable added_mass"),
    ("inf_excitation", _set_flat("excitation_force", np.inf), "hull variable excitation_force"),
    ("nan_plate", _set_flat("plate_radiation_force", np.nan),
     "hull variable plate_radiation_force"),
    ("no_length", lambda ds: ds.attrs.pop("hull_length_m"), "hull attribute hull_length_m"),
    ("text_rho", lambda ds: ds.attrs.__setitem__("rho", "1025"), "hull attribute rho"),
    ("zero_draft", lambda ds: ds.attrs.__setitem__("hull_draft_m", 0.0),
     "hull attribute hull_draft_m"),
    ("text_resolved", lambda ds: ds.attrs.__setitem__("resolved_omega_max", "high"),
     "hull attribute resolved_omega_max"),
])
def test_a_hand_made_database_is_validated_on_load(name, change, field, tmp_path, capsys):
    path = _database_file(tmp_path, name, change)
    with pytest.raises(InputError) as e:
        load_database(path)
    assert e.value.field == field
    with pytest.raises(InputError):
        hull_for("bem", "pressure", path)
    # the command line: one line, exit code 2, before the simulation starts
    assert main(["simulate", "--case", "2", "--duration", "1", "--hull", path, "--out",
                 str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and field in err


def test_a_database_of_the_wrong_shape_is_refused(tmp_path):
    path = _database_file(tmp_path, "one_heading", lambda ds: None)
    xr.load_dataset(path).isel(wave_direction=0).to_netcdf(tmp_path / "flat.nc",
                                                           engine="scipy")
    with pytest.raises(InputError) as e:
        load_database(str(tmp_path / "flat.nc"))
    assert e.value.field == "hull"


def test_a_spectral_study_policy_that_is_not_text_is_an_input_error(tmp_path):
    from wave_actuator_ocp.studies.study import load_study
    p = tmp_path / "s.toml"
    p.write_text('[sea]\nspectrum = "jonswap"\nhm0_m = [1.0]\ntp_s = [6.0]\npolicy = ["x"]\n')
    with pytest.raises(InputError) as e:
        load_study(p)
    assert e.value.field == "sea.policy"


# -- item 11: the Python API -------------------------------------------------------------------
@pytest.mark.parametrize("model", ["paper", "consistent"])
def test_simulate_speed_must_be_a_number(model):
    for bad in ("x", "1.5", True, float("nan"), -1.0, 1e9, [1.0]):
        with pytest.raises(InputError) as e:
            wao.simulate(SEA, model=model, speed_m_s=bad)
        assert e.value.field == "speed_m_s"


def test_simulate_duration_is_bounded_by_the_documented_maximum():
    for bad in (1e12, wao.api.MAX_DURATION_S * 1.001, 0.0, -1.0, "30", math.inf):
        with pytest.raises(InputError) as e:
            wao.simulate(SEA, duration_s=bad)
        assert e.value.field == "duration_s"
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, duration_s=1e12)
    assert f"{wao.api.MAX_DURATION_S:g}" in e.value.allowed
    # the sample count: the memory limit, named with its range
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, duration_s=30000.0, sample_dt=1e-3)
    assert e.value.field == "duration_s" and str(wao.api.MAX_SAMPLES) in e.value.allowed
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, model="paper", duration_s=1e12)
    assert e.value.field == "duration_s"


def test_simulate_options_are_checked_by_name_and_type():
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, hold_speed="no")
    assert e.value.field == "hold_speed"
    with pytest.raises(InputError):
        wao.simulate(SEA, hold_speed=1)
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, sample_dt="0.1")
    assert e.value.field == "sample_dt"
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, initial="moving")
    assert e.value.field == "initial"
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, model="paper", counted_cycles=2.5)
    assert e.value.field == "counted_cycles"
    with pytest.raises(TypeError, match="hold_sped"):
        wao.simulate(SEA, hold_sped=True)
    with pytest.raises(TypeError, match="hold_speed"):  # the paper variant has no such option
        wao.simulate(SEA, model="paper", hold_speed=True)
    with pytest.raises(InputError) as e:
        wao.simulate(SEA, model="Paper")
    assert e.value.field == "model"


@pytest.mark.parametrize("call, field", [
    (lambda: wao.simulate(SEA, boat="x"), "boat"),
    (lambda: wao.optimize(SEA, boat="x"), "boat"),
    (lambda: wao.optimize(SEA, boat=wao.paper_case(2)), "boat"),
    (lambda: wao.optimize(SEA, config="x"), "config"),
    (lambda: wao.optimize(SEA, config={"intervals": 20}), "config"),
    (lambda: wao.optimize(SEA, warm_start="x"), "warm_start"),
    (lambda: wao.optimize(SEA, cap_search="yes"), "cap_search"),
    (lambda: wao.optimize(SEA, initial_speed_m_s="1"), "initial_speed_m_s"),
    (lambda: wao.optimize(SEA, intervals="20"), "intervals"),
    (lambda: wao.optimize(SEA, optimize_nozzle="no"), "optimize_nozzle"),
    (lambda: wao.optimize(SEA, eps="x"), "eps"),
    (lambda: wao.optimize(SEA, bangbang=0), "bangbang"),
    (lambda: wao.verify(LONG), "result_or_dir"),
    (lambda: wao.verify(LONG, tolerance="x"), "tolerance"),
    (lambda: wao.verify(LONG, surge="no"), "surge"),
    (lambda: wao.read_schedule(LONG), "out_dir"),
    (lambda: wao.simulate(SEA, schedule=LONG), "schedule"),
    (lambda: wao.hull_for("bem", "pressure", LONG), "hull"),
    (lambda: wao.hull_for("bem", "pressure", 5), "hull"),
    # what the package exports beside the entry points
    (lambda: wao.Boat(tank="x"), "boat.tank"),
    (lambda: wao.Boat(hull="bem"), "boat.hull"),
    (lambda: wao.knots_to_m_s("4"), "knots"),
    (lambda: wao.PhaseSchedule("x", [1.0], [0.0]), "schedule start"),
    (lambda: wao.load_study(LONG), "study"),
    (lambda: wao.read_matrix(LONG), "matrix"),
    (lambda: wao.read_matrix("no_such_matrix.csv"), "matrix"),
    (lambda: wao.plot_heat_map(LONG, "cruise_speed_m_s"), "matrix"),
])
def test_a_wrong_argument_is_named_before_any_work(call, field):
    with pytest.raises(InputError) as e:
        call()
    assert e.value.field == field


def test_numpy_numbers_are_numbers_and_stay_json():
    cfg = wao.OcpConfig(intervals=np.int64(20), degree=np.int32(3), max_iter=np.int64(50),
                        speed=np.float32(1.5), objective="thrust")
    assert type(cfg.intervals) is int and type(cfg.degree) is int and cfg.intervals == 20
    assert type(cfg.speed) is float and type(cfg.max_iter) is int
    json.dumps(cfg.as_dict())  # no numpy scalar left
    assert wao.OcpConfig(intervals=20).with_(intervals=np.int64(40)).intervals == 40
    assert check_int("n", np.int64(7), 0, 9) == 7 and type(check_int("n", np.int8(7), 0, 9)) is int
    assert check_number("x", np.int64(3), 0, 9) == 3.0
    for bad in (np.bool_(True), True, "3"):
        with pytest.raises(InputError):
            check_int("n", bad, 0, 9)
    with pytest.raises(InputError):
        wao.OcpConfig(intervals=np.int64(7))  # odd: the range still holds


def test_sweep_checks_its_arguments_before_touching_out_dir(tmp_path):
    study = wao.study_from_grid([1.0], [0.3], intervals=20)
    out = tmp_path / "out"
    for kw, field in (({"timeout_s": "x"}, "timeout_s"), ({"timeout_s": -1.0}, "timeout_s"),
                      ({"workers": "2"}, "workers"), ({"workers": 0}, "workers"),
                      ({"retry_failed": "yes"}, "retry_failed"), ({"report": 1}, "report"),
                      ({"progress": None}, "progress"), ({"dask": 5}, "dask")):
        with pytest.raises(InputError) as e:
            wao.sweep(study, out, **kw)
        assert e.value.field == field
    assert not out.exists()
    a_file = tmp_path / "f"
    a_file.write_text("")
    with pytest.raises(InputError) as e:
        wao.sweep(study, a_file, progress=False)
    assert e.value.field == "out_dir"
    with pytest.raises(InputError) as e:
        wao.sweep(study, tmp_path / LONG)
    assert e.value.field == "out_dir"
    with pytest.raises(InputError) as e:
        wao.sweep(LONG + ".toml", out)
    assert e.value.field == "study"
    with pytest.raises(InputError) as e:
        wao.sweep(42, out)
    assert e.value.field == "study"


# -- item 13: the frequencies a BEM hull resolves ----------------------------------------------
@pytest.mark.parametrize("name", SHIPPED)
def test_the_limit_is_the_databases_resolved_omega(name):
    hull = hull_for("bem", "pressure", name)
    db = load_database(name)
    assert resolved_omega_max(hull) == pytest.approx(db.attrs["resolved_omega_max"], rel=1e-12)
    assert resolved_omega_max(hull) < db.omega[-1]
    assert resolved_omega_max(hull_for("paper", "hull")) == math.inf
    # below the limit the Haskind relation holds within a few %, above it fails by tens of %:
    # the limit is where the database stops being trustworthy (test_hydro_database checks the
    # resolved side within the panel error)
    x2 = np.abs(db.excitation) ** 2
    dbeta = db.heading[1] - db.heading[0]
    integral = 2.0 * dbeta * (x2[:, 1:-1].sum(axis=1) + 0.5 * (x2[:, 0] + x2[:, -1]))
    w = wao.Water()
    resid = db.omega**3 / (4 * math.pi * w.density * w.gravity**3) * integral / db.damping - 1
    above = db.omega > 1.15 * resolved_omega_max(hull)
    assert np.max(np.abs(resid[above])) > 0.3


@pytest.mark.parametrize("name", SHIPPED)
def test_the_toolkits_own_regular_sea_states_lie_inside(name):
    """Paper cases 1-4 at their initial speeds and at the BEM optimum (README: 0.34, 0.16,
    0.15 m/s; and 1 m/s to spare), and every point of studies/regular_grid.toml up to 1 m/s
    (the BEM optima there are below 0.5 m/s)."""
    from wave_actuator_ocp.studies.study import load_study
    hull = hull_for("bem", "pressure", name)
    for case in wao.PAPER_CASES.values():
        check_resolved(hull, case.sea, [0.0, case.initial_speed, 1.0])
    grid = load_study("regular_grid")
    for p in grid.sea_points:
        if not p.breaking:
            sea = wao.RegularWave(p.height_m, p.frequency_hz, p.heading_deg)
            check_resolved(hull, sea, [0.0, 1.0])
            assert resolved_speed_max(hull, sea) > 1.5  # m/s


def test_a_sea_met_above_the_limit_is_refused_before_any_work(tmp_path, capsys):
    bem = wao.Boat(hull=hull_for("bem", "pressure"))
    short = wao.RegularWave(0.1, 0.8)  # omega 5.03 rad/s, k 2.57 /m: omega_e 7.6 at 1 m/s
    with pytest.raises(InputError) as e:
        wao.optimize(short, bem, objective="thrust", speed=1.0, intervals=20)
    assert e.value.field == "sea" and f"{resolved_omega_max(bem.hull):.4g}" in e.value.allowed
    with pytest.raises(InputError) as e:
        wao.simulate(short, bem, speed_m_s=1.0)
    assert e.value.field == "sea"
    from wave_actuator_ocp.ocp.optimize import optimize
    with pytest.raises(InputError):
        optimize(bem, short, wao.OcpConfig(objective="thrust", speed=1.0, intervals=20))
    from wave_actuator_ocp.simulation.consistent import simulate
    with pytest.raises(InputError):
        simulate(bem, short, speed=1.0, duration=1.0)
    # a free speed reached from a start the hull does not resolve (Case 1: up to 4.31 m/s)
    with pytest.raises(InputError) as e:
        wao.optimize(wao.paper_case(1), bem, initial_speed_m_s=5.0, intervals=20)
    assert e.value.field == "initial_speed_m_s"
    # the box hull (4.92 rad/s) does not resolve the wave itself, at any speed
    box = hull_for("bem", "pressure", "box")
    assert resolved_speed_max(box, short) == -math.inf
    with pytest.raises(InputError, match="omega = 5.027"):
        check_resolved(box, short, [0.0])
    # the paper's constants have no limit
    check_resolved(hull_for("paper", "hull"), short, [30.0])
    # the command line (BEM hull by default): one line, exit code 2
    assert main(["optimize", "--height", "0.1", "--frequency", "0.8", "--objective", "thrust",
                 "--speed", "1", "--out", str(tmp_path / "o")]) == 2
    _one_line_error(capsys, "sea")


def test_a_free_speed_is_bounded_where_the_hull_stops_resolving():
    from wave_actuator_ocp.ocp.solve import scalar_decisions
    bem = wao.Boat(hull=hull_for("bem", "pressure"))
    sea = wao.RegularWave(0.5, 0.5)  # omega = pi, k = 1.006 /m
    u_res = resolved_speed_max(bem.hull, sea)
    # omega_e(U) = omega + k U (head seas) reaches the database's limit (5.23 rad/s for the
    # default hull + tank body) at U = (omega_max - omega) / k
    w_max = resolved_omega_max(bem.hull)
    assert 5.0 < w_max < 5.5
    assert u_res == pytest.approx((w_max - math.pi) / (math.pi**2 / 9.81), rel=1e-6)
    d = scalar_decisions(bem, sea, wao.OcpConfig(), 0.3, False)
    assert d.speed_bounds[1] == pytest.approx(u_res, rel=1e-12) and u_res < 6.0
    paper = scalar_decisions(wao.Boat.paper(), sea, wao.OcpConfig(), 0.3, False)
    assert paper.speed_bounds[1] == 6.0  # the paper's constants: the configured bound


def test_a_spectrum_is_cut_at_the_limit_and_the_energy_fraction_reported():
    """JONSWAP H_m0 1 m, T_p 4 s (the tests' and README's irregular sea), met at 0.5 m/s (the
    irregular simulator's start): its components up to 3 f_p reach omega_e = 5.84 rad/s, above
    the default hull's 5.285; the cut removes the top 10 % of them, 0.42 % of the variance."""
    from wave_actuator_ocp.models.spectra import SpectralSea
    hull = hull_for("bem", "pressure")
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=7)
    with pytest.raises(InputError, match="cut the spectrum"):
        check_resolved(hull, sea, [0.5])
    cut, fraction = cut_to_resolved(hull, sea, 0.5)
    c, k = sea.components, cut.components
    assert 0.0 < fraction < 0.01 and k.size < c.size
    we = k.omega + k.wavenumber * 0.5  # head seas
    assert np.max(we) <= resolved_omega_max(hull)
    # the same realisation, only shorter: kept components unchanged, the removed ones carried
    # exactly the reported variance (sums of squares: rounding only)
    n = k.size
    assert np.array_equal(k.amplitude_m, c.amplitude_m[:n])
    assert np.array_equal(k.phase_rad, c.phase_rad[:n])
    removed = np.sum(c.amplitude_m[n:] ** 2) / np.sum(c.amplitude_m**2)
    assert removed == pytest.approx(fraction, rel=1e-12)
    assert cut.as_dict()["energy_fraction_cut"] == fraction
    check_resolved(hull, cut, [0.5])
    assert cut_to_resolved(hull, sea, 0.0) == (sea, 0.0)  # nothing above at rest


def test_a_simulation_reports_the_speed_up_to_which_its_bem_hull_is_resolved():
    case = wao.paper_case(1)  # 0.4 Hz: the box hull resolves it up to 3.74 m/s
    boat = wao.Boat(hull=hull_for("bem", "pressure", "box"), tank=case.boat.tank)
    sim = wao.simulate(case, boat, duration_s=2.0)
    s = sim.summary
    assert s["resolved_speed_max_m_s"] == pytest.approx(resolved_speed_max(boat.hull, case.sea),
                                                        rel=1e-12)
    assert s["left_resolved_range"] is bool(np.max(sim.outputs["speed"])
                                            > s["resolved_speed_max_m_s"])
    assert "resolved_speed_max_m_s" not in wao.simulate(case, case.paper_boat,
                                                        duration_s=1.0).summary

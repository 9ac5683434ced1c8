"""Irregular seas: spectra and their IEC figures, the realisation, the irregular-sea simulator
against the regular-wave path and against superposition, causal valve laws."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from wave_actuator_ocp.models import PAPER_CASES, Boat, InputError, IrregularWave
from wave_actuator_ocp.models.spectra import (SpectralSea, discretise, energy_to_peak_period,
                                              iec_gamma, spectral_shape)
from wave_actuator_ocp.simulation.consistent import simulate
from wave_actuator_ocp.simulation.irregular import (TimeSchedule, mean_and_stderr,
                                                    simulate_irregular)
from wave_actuator_ocp.simulation.laws import Policy
from wave_actuator_ocp.simulation.valves import PhaseSchedule

RHO, G = 1025.0, 9.81


def test_iec_gamma_rule():
    assert iec_gamma(1.0, 3.0) == 5.0 and iec_gamma(1.0, 6.0) == 1.0
    assert iec_gamma(1.0, 4.0) == pytest.approx(math.exp(5.75 - 4.6))


def test_spectral_moments_against_wavespectra():
    ws = pytest.importorskip("wavespectra.construct.frequency")
    sea = SpectralSea("jonswap", 1.0, 4.0, gamma=3.3, seed=1)
    d = sea.discretisation
    ref = ws.jonswap(d.frequency_hz, 1.0 / 4.0, gamma=3.3, hs=1.0)
    ratio = ref.values / d.density
    assert np.ptp(ratio) < 1e-12 * ratio.mean()  # the same shape, point by point
    ref = ref * (1.0 / ratio.mean())  # our scaling: m0 = H_m0^2 / 16 on the bins
    assert float(ref.spec.hs(tail=False)) == pytest.approx(sea.hm0_spectral_m, rel=1e-12)
    assert float(ref.spec.hs(tail=False)) == pytest.approx(1.0, rel=1e-12)
    te_ref = float(ref.spec.momf(-1) / ref.spec.momf(0))
    assert sea.te_s == pytest.approx(te_ref, rel=1e-12)
    assert float(ref.spec.tp(smooth=False)) == pytest.approx(4.0, abs=4.0**2 * d.df_hz)
    pm = SpectralSea("pm", 1.0, 4.0, seed=1).discretisation
    ref_pm = ws.pierson_moskowitz(pm.frequency_hz, 0.25, hs=1.0).values
    assert np.ptp(ref_pm / pm.density) < 1e-12 * np.mean(ref_pm / pm.density)


def test_energy_flux_closed_form_and_energy_period():
    # deep water: J = rho g sum c_g S df with c_g = g / (4 pi f) is rho g^2 Hm0^2 Te / (64 pi)
    for sea in (SpectralSea("jonswap", 1.5, 6.0, gamma=7.0, seed=3),
                SpectralSea("pm", 0.8, 5.0, seed=3)):
        closed = RHO * G**2 * sea.hm0_m**2 * sea.te_s / (64.0 * math.pi)
        assert sea.energy_flux(RHO) == pytest.approx(closed, rel=1e-12)
    # the narrower the spectrum, the closer Te to Tp (the regular-wave limit)
    ratios = [SpectralSea("jonswap", 1.0, 5.0, gamma=g, seed=0).te_s / 5.0
              for g in (1.0, 3.3, 7.0, 20.0)]
    assert np.all(np.diff(ratios) > 0) and 0.95 < ratios[-1] < 1.0
    # the Te / Tp ratios of the continuous spectra (PM 0.857)
    assert energy_to_peak_period(1.0, band=(0.05, 60.0)) == pytest.approx(0.8572, abs=2e-4)
    sea = SpectralSea.from_energy_period("jonswap", 1.0, 3.6, seed=7)
    assert sea.te_s == pytest.approx(3.6, rel=2e-3)  # binning only


def test_realisation_reproducible_and_repeat_period():
    a = SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=300.0)
    b = SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=300.0)
    c = SpectralSea("jonswap", 1.0, 4.0, seed=8, duration_s=300.0)
    assert np.array_equal(a.components.phase_rad, b.components.phase_rad)
    assert not np.array_equal(a.components.phase_rad, c.components.phase_rad)
    t = np.linspace(0.0, 50.0, 301)
    assert np.allclose(a.elevation(t), a.elevation(t + 300.0), atol=1e-9)
    # over one repeat period the variance is exactly m0 (Parseval on the bins)
    assert a.hm0_realised() == pytest.approx(1.0, rel=1e-9)
    assert a.discretisation.repeat_period_s == pytest.approx(300.0)
    assert a.realisation.components.size == a.parameters()["components"]


def test_realised_hm0_within_its_statistical_tolerance():
    """Over a record of length T shorter than the repeat period, m0_hat = mean(zeta^2) differs
    from m0 = sum a_i^2 / 2 by the cross terms a_i a_j <cos(theta_i - theta_j)>_T; with
    independent uniform phases they are uncorrelated with variance a_i^2 a_j^2 sinc^2(pi
    (f_i - f_j) T) / 2, so var(m0_hat) = sum_{i<j} of that and H_m0 = 4 sqrt(m0_hat) has half
    its relative standard deviation sigma. 12 seeds stay within 4 sigma, their spread is
    sigma-sized (the sample spread of 12 varies by about 20 %)."""
    T = 600.0
    errs = []
    for seed in range(12):
        sea = SpectralSea("jonswap", 1.0, 4.0, seed=seed, duration_s=1800.0)
        errs.append(sea.hm0_realised(t0=100.0, duration=T) - 1.0)
    d = sea.discretisation
    a2, f = d.amplitude_m**2, d.frequency_hz
    x = np.pi * (f[:, None] - f[None, :]) * T
    sinc = np.sinc(x / np.pi)
    var = 0.5 * np.sum(np.triu(np.outer(a2, a2) * sinc**2, 1))
    sigma = 0.5 * math.sqrt(var) / d.moment(0)
    errs = np.array(errs)
    assert np.all(np.abs(errs) < 4.0 * sigma)
    assert 0.4 * sigma < np.sqrt(np.mean(errs**2)) < 1.6 * sigma


def test_bad_spectra_are_input_errors():
    with pytest.raises(InputError, match="spectrum"):
        SpectralSea("bretschneider", 1.0, 4.0)
    with pytest.raises(InputError, match="hs"):
        SpectralSea("jonswap", -1.0, 4.0)
    with pytest.raises(InputError, match="hs"):
        SpectralSea("jonswap", 5.0, 2.0)  # steeper than H_m0 / lambda_p = 0.1
    with pytest.raises(InputError, match="gamma"):
        SpectralSea("pm", 1.0, 4.0, gamma=3.3)
    with pytest.raises(InputError, match="seed"):
        SpectralSea("jonswap", 1.0, 4.0, seed=-1)
    with pytest.raises(InputError, match="components"):
        discretise(1.0, 4.0, 3.3, repeat_period_s=1e6)


def _one_component():
    reg = PAPER_CASES[2].sea
    return reg, IrregularWave([reg.amplitude], [reg.frequency_hz], [0.0], 180.0)


def test_one_component_sea_matches_the_regular_simulator():
    """Same schedule (outlet open in the trough half, inlet on the crest half), held speed:
    the fixed-step irregular simulator agrees with the event-driven regular one to its
    discretisation error (1e-4 at 128 steps per period, falling with the step)."""
    boat = PAPER_CASES[2].paper_boat
    reg, one = _one_component()
    u = 0.68
    period = reg.encounter_period(u)
    dur = 10 * period
    r = simulate(boat, reg, PhaseSchedule((0.0, math.pi), (0.0, 1.0), (1.0, 0.0)), speed=u,
                 hold_speed=True, duration=dur)
    k = np.arange(21)
    ts = TimeSchedule(k * period / 2, (k % 2 == 1) * 1.0, (k % 2 == 0) * 1.0)
    ri = simulate_irregular(boat, one, ts, speed=u, hold_speed=True, duration=dur, ramp_s=0.0,
                            pilot_s=0.0, dt=period / 128)
    for name in ("thrust", "plate_power", "Q_out", "jet_power"):
        ref = r.summary["means"][name]
        assert ri.summary["means"][name] == pytest.approx(ref, rel=1e-3), name
    assert abs(ri.summary["energy_audit"]["balance_error_rel"]) < 1e-9


def test_wave_and_heave_are_the_superposition():
    """At a held speed the recorded elevation is the sea's at x = U t, and the recorded heave
    solves the hull's ODE (m + a) z'' + b z' + c z = a zeta'' + b zeta' + c zeta driven by it."""
    boat = PAPER_CASES[2].paper_boat
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=2, duration_s=200.0)
    u = 0.7
    res = simulate_irregular(boat, sea, Policy.make("check-valve"), speed=u, hold_speed=True,
                             duration=60.0, ramp_s=0.0, pilot_s=0.0)
    t, o = res.t, res.outputs
    assert np.allclose(o["zeta"], sea.elevation(t, u * t), atol=1e-9)
    assert np.allclose(o["x"], u * t, atol=1e-9)
    h = boat.hull
    comps = sea.components
    kc = comps.wavenumber * comps.cos_direction

    def wave(tt):
        th = comps.omega * tt - kc * u * tt + comps.phase_rad
        we = comps.omega - kc * u
        a = comps.amplitude_m
        return a @ np.sin(th), a @ (we * np.cos(th)), -(a @ (we**2 * np.sin(th)))

    def rhs(tt, y):
        z, zd = y
        zeta, zeta_d, zeta_dd = wave(tt)
        return [zd, (h.added_mass * zeta_dd + h.damping * (zeta_d - zd)
                     + h.stiffness * (zeta - z)) / (h.mass + h.added_mass)]
    sol = solve_ivp(rhs, (0.0, 60.0), [o["z"][0], o["z_dot"][0]], t_eval=t[t <= 60.0],
                    rtol=1e-10, atol=1e-12, method="DOP853")
    assert np.max(np.abs(sol.y[0] - o["z"][: sol.t.size])) < 1e-6 * np.max(np.abs(o["z"]))


def test_mean_and_stderr_of_a_correlated_series():
    rng = np.random.default_rng(0)
    phi, n = 0.9, 200000  # AR(1): tau_int = (1 + phi) / (1 - phi) = 19
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = 0.0
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    m, se, tau = mean_and_stderr(x)
    assert tau == pytest.approx(19.0, rel=0.15)
    assert se == pytest.approx(math.sqrt(np.var(x) * 19.0 / n), rel=0.1)
    assert abs(m) < 5 * se


def test_causal_laws_run_and_balance_energy():
    boat = PAPER_CASES[2].paper_boat
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=120.0)
    speeds = {}
    for name, prm in (("paper-rule", None), ("check-valve", {"p_out_crack_Pa": 500.0}),
                      ("pressure-lead", {"p_out_Pa": 200.0, "lead_s": 0.1})):
        r = simulate_irregular(boat, sea, Policy.make(name, prm), speed=0.8, duration=120.0,
                               ramp_s=20.0, pilot_s=20.0)
        s = r.summary
        assert abs(s["energy_audit"]["balance_error_rel"]) < 1e-9
        assert s["chunks_not_converged"] == 0
        assert 0.0 <= s["zt_range_m"][0] <= s["zt_range_m"][1] <= boat.tank.stroke
        assert s["mean_speed_stderr_m_s"] > 0
        speeds[name] = s["mean_speed_m_s"]
    assert all(0.0 < v < 3.0 for v in speeds.values())
    with pytest.raises(InputError, match="p_out_crack_Pa"):
        Policy.make("check-valve", {"p_out_crack_Pa": -1.0})
    with pytest.raises(InputError, match="policy"):
        Policy.make("no-such-law")


def test_cli_simulate_irregular_writes_the_sea_and_the_mean_speed(tmp_path):
    from wave_actuator_ocp.cli import main
    from wave_actuator_ocp.simulation.irregular_io import read_sea_csv
    import json
    out = tmp_path / "D"
    assert main(["simulate", "--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed",
                 "7", "--duration", "240", "--ramp", "20", "--pilot", "30", "--policy",
                 "check-valve", "--tank", "quasi-steady", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    ss = s["sea_state"]
    assert abs(ss["hm0_m"] - 1.0) < 0.01 and abs(ss["hm0_spectral_m"] - 1.0) < 1e-9
    closed = RHO * G**2 * ss["hm0_m"] ** 2 * ss["te_s"] / (64.0 * math.pi)
    assert ss["energy_flux_W_per_m"] == pytest.approx(closed, rel=1e-12)
    assert s["mean_speed_m_s"] > 0 and s["mean_speed_stderr_m_s"] > 0
    assert s["capture_width_m"] == pytest.approx(
        s["means"]["plate_power"] / ss["energy_flux_W_per_m"], rel=1e-12)
    assert s["capture_width_ratio"] == pytest.approx(s["capture_width_m"] / 2.26, rel=1e-12)
    assert (out / "policy.json").exists() and (out / "convergence.png").exists()
    # sea.csv rebuilds the realisation without this package's spectra: the components the
    # default hull database resolves at the start speed 0.5 m/s (tests/test_resolved_range.py)
    from wave_actuator_ocp.models.hull import hull_for, resolved_omega_max
    rebuilt = read_sea_csv(out / "sea.csv")
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=240.0).cut_to(
        resolved_omega_max(hull_for("bem", "pressure")), 0.5)
    assert s["energy_fraction_cut"] == pytest.approx(sea.energy_fraction_cut, rel=1e-12)
    t = np.linspace(0.0, 100.0, 501)
    assert np.allclose(rebuilt.elevation(t, 0.3 * t), sea.elevation(t, 0.3 * t), atol=1e-12)


@pytest.mark.parametrize("argv, field", [
    (["--spectrum", "jonswap", "--hs", "1", "--duration", "100"], "tp"),
    (["--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--te", "3.6"], "tp"),
    (["--spectrum", "swell", "--hs", "1", "--tp", "4"], "spectrum"),
    (["--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--seed", "x"], "seed"),
    (["--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--policy", "latch"], "policy"),
    (["--hs", "1", "--tp", "4"], "hs"),
    (["--case", "2", "--spectrum", "pm", "--hs", "1", "--tp", "4"], "case"),
])
def test_cli_irregular_bad_input_is_one_line(argv, field, tmp_path, capsys):
    from wave_actuator_ocp.cli import main
    assert main(["simulate", *argv, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {field}")


def test_non_causal_optimum_bounds_the_causal_law_in_the_same_realisation():
    """At a held speed over the same 20 s of the same realisation, the check-valve law's
    openings (decided every control step dt) are one feasible schedule of the horizon OCP with
    intervals dt and the causal run's own end volumes: the optimum's mean thrust is at least
    the law's, up to the two discretisations' difference (1e-3, as in the one-component test)."""
    from wave_actuator_ocp.ocp.horizon import solve_horizon
    boat = Boat.paper()
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=3, duration_s=120.0)
    u, horizon, n = 1.2, 20.0, 400
    rc = simulate_irregular(boat, sea, Policy.make("check-valve"), speed=u, hold_speed=True,
                            duration=horizon, ramp_s=0.0, pilot_s=0.0, dt=horizon / n)
    m = rc.summary["means"]
    z_end = 0.5 * boat.tank.stroke + (m["Q_out"] - m["Q_in"]) * horizon / boat.tank.plate_area
    sol = solve_horizon(boat, sea, u, horizon, n, 3, zt_ends=(0.5 * boat.tank.stroke, z_end))
    assert sol.success
    assert sol.mean_thrust_N >= m["thrust"] * (1.0 - 1e-3)
    # the exported schedule re-simulated (fine step) gives the optimum's mean thrust
    res = simulate_irregular(boat, sea, TimeSchedule(sol.time_s, sol.outlet, sol.inlet),
                             speed=u, hold_speed=True, duration=horizon, ramp_s=0.0,
                             pilot_s=0.0, dt=horizon / n / 4, zt0=float(sol.zt[0]))
    assert res.summary["means"]["thrust"] == pytest.approx(sol.mean_thrust_N, rel=5e-3)


def test_cli_optimize_tune_and_non_causal_then_verify(tmp_path):
    from wave_actuator_ocp.cli import main
    import json
    sea_args = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "7",
                "--duration", "20", "--ramp", "10", "--pilot", "10", "--tank", "quasi-steady"]
    tuned = tmp_path / "tuned"
    assert main(["optimize", *sea_args, "--policy", "check-valve", "--max-evals", "3",
                 "--realisations", "1", "--tune-duration", "20", "--out", str(tuned)]) == 0
    pol = json.loads((tuned / "policy.json").read_text())
    assert pol["policy"] == "check-valve" and set(pol["parameters"]) == {
        "p_out_crack_Pa", "p_in_crack_Pa"}
    assert pol["cruise_speed_m_s"] >= pol["default_parameters_speed_m_s"]
    assert main(["verify", str(tuned)]) == 0  # the law re-simulated from its files
    sim = tmp_path / "sim"
    assert main(["simulate", *sea_args, "--policy-file", str(tuned / "policy.json"),
                 "--out", str(sim)]) == 0
    nc = tmp_path / "nc"
    assert main(["optimize", *sea_args, "--policy-file", str(tuned / "policy.json"),
                 "--window", "10", "--overlap", "2", "--out", str(nc)]) == 0
    data = json.loads((nc / "schedule.json").read_text())
    assert data["sea_state"]["seed"] == 7 and data["sea_state"]["duration_s"] == 20.0
    # the horizon OCP's tank (the default boat's, quasi-steady): said in the record
    from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
    assert data["tank"] == IRREGULAR_TANK
    assert data["status"] == "optimal" and data["solver"]["windows"] == 2
    # the cruise speed is the re-simulated mean speed with surge, as simulate reports it
    summ = json.loads((nc / "summary.json").read_text())
    assert data["cruise_speed_m_s"] == summ["mean_speed_m_s"]
    assert data["cruise_speed_stderr_m_s"] == summ["mean_speed_stderr_m_s"]
    assert data["cruise_speed_m_s"] >= data["start_policy"]["mean_speed_m_s"]
    head = (nc / "schedule.csv").read_text().splitlines()[:2]
    assert head[0] == "time_s,phase_deg,outlet_open,inlet_open" and head[1].split(",")[1] == ""
    assert main(["verify", str(nc)]) == 0
    rep = json.loads((nc / "verification.json").read_text())
    assert rep["passed"] and rep["checks"]["mean_speed_with_surge"]["rel_error"] < 1e-9


@pytest.mark.parametrize("hydro, plate", [("paper", "hull"), ("paper", "pressure"),
                                          ("bem", "pressure"), ("bem", "hull")])
def test_superposed_plate_force_is_the_hulls_plate_transfer(hydro, plate):
    """The irregular forcing's plate force per component (vectorised) is models.hull's
    plate_transfer component by component, for every hydrodynamics choice."""
    from dataclasses import replace
    from wave_actuator_ocp.models.hull import hull_for, plate_transfer
    from wave_actuator_ocp.simulation.irregular import _Forcing
    boat = Boat.paper()
    boat = replace(boat, hull=hull_for(hydro, plate, "default", boat.hull, boat.water))
    sea = IrregularWave([0.2, 0.3, 0.1, 0.05], [0.18, 0.26, 0.41, 0.6], [0.0, 1.0, 2.0, 3.0],
                        [180.0, 170.0, 150.0, 180.0])
    f = _Forcing(boat, sea.components)
    u = 1.3
    we = f.w - f.kc * u
    got = f._plate(we)
    ref = [plate_transfer(boat.hull, None, float(e), float(o), float(c), boat.tank.length,
                          boat.tank.beam, boat.water) for e, o, c in zip(we, f.w, f.cos)]
    assert np.allclose(got, ref, rtol=1e-12, atol=1e-9 * np.max(np.abs(ref)))


@pytest.mark.parametrize("command", ["simulate", "optimize"])
def test_irregular_sea_refuses_water_columns_before_writing(command, tmp_path, capsys):
    """With --tank quasi-steady the irregular-sea paths run the fixed-step simulator, which
    takes the quasi-steady tank only: the tank water's inertia over it is one line and exit
    2, and --out is not created."""
    from wave_actuator_ocp.cli import main
    out = tmp_path / "out"
    rc = main([command, "--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--duration", "60",
               "--hull", "default", "--tank", "quasi-steady", "--tank-water-inertia", "on",
               "--out", str(out)])
    assert rc == 2 and not out.exists()
    assert "tank.tank_water_inertia" in capsys.readouterr().err


def test_nan_figures_are_written_as_null(tmp_path):
    """A record whose volume-balanced speed is undefined (NaN) still writes summary.json, with
    null for that figure (no traceback)."""
    import json

    from wave_actuator_ocp.cli import main
    out = tmp_path / "out"
    assert main(["simulate", "--spectrum", "jonswap", "--hs", "1", "--te", "4", "--seed", "1",
                 "--components", "12", "--duration", "30", "--ramp", "5", "--pilot", "5",
                 "--policy", "check-valve", "--hull", "default", "--tank", "quasi-steady",
                 "--out", str(out)]) == 0
    text = (out / "summary.json").read_text()  # (the bare hull: a record where it is NaN)
    assert "NaN" not in text
    assert json.loads(text)["mean_speed_volume_balanced_m_s"] is None

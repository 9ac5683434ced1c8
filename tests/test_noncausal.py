"""The non-causal optimum with surge (ocp.noncausal) and its windows (ocp.horizon_window)."""
import numpy as np
import pytest

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.simulation.laws import Policy


def test_one_window_is_the_single_horizon_solve():
    """The window NLP (path given, z_t capped) over the whole horizon at a held speed is the
    single-horizon OCP of ocp.horizon with the volume balanced (the cap is active: a window
    that may drain the tank does): same optimal mean thrust to IPOPT's tolerance."""
    from wave_actuator_ocp.ocp.horizon import solve_horizon
    from wave_actuator_ocp.ocp.horizon_window import solve_windowed
    boat = Boat.paper()
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=3, duration_s=120.0)
    u, horizon, n, z0 = 1.2, 8.0, 160, 0.25
    ref = solve_horizon(boat, sea, u, horizon, n, 3, zt_ends=(z0, z0))
    win = solve_windowed(boat, sea, u, horizon, n, window=n, zt0=z0)
    assert ref.success and win.success and len(win.windows) == 1
    assert win.zt[-1] == pytest.approx(z0, abs=1e-6)  # the cap is active
    assert win.windows[0].mean_thrust_N == pytest.approx(ref.mean_thrust_N, rel=1e-5)
    # two windows with an overlap: each one's start is the previous one's kept end
    two = solve_windowed(boat, sea, u, horizon, n, window=n // 2, overlap=20, zt0=z0)
    assert two.success and len(two.windows) == 2
    assert two.windows[1].zt[0] == pytest.approx(two.windows[0].zt[n // 2], abs=1e-9)


def test_non_causal_with_surge_is_at_least_the_causal_law_in_the_same_realisation():
    """Same realisation, same ramp, pilot and record, mean speed with surge as simulate gives
    it: the stitched non-causal schedule is at least the start law (every window keeps the
    better of the law and the fixed-point tries by the window's value), the final
    re-simulation repeats the windows' runs exactly, and no kept try lowers the value."""
    from wave_actuator_ocp.ocp.noncausal import non_causal_optimum
    boat = Boat.paper()
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=5, duration_s=30.0)
    nc = non_causal_optimum(boat, sea, Policy.make("check-valve", {"p_out_crack_Pa": 500.0}),
                            duration=30.0, ramp_s=5.0, pilot_s=10.0, window_s=10.0,
                            overlap_s=2.0, iterations=2)
    assert nc.success, nc.status
    u_nc = nc.result.summary["mean_speed_m_s"]
    u_c = nc.causal.summary["mean_speed_m_s"]
    assert u_nc >= u_c
    assert u_nc == pytest.approx(nc.chain_mean_speed_m_s, rel=1e-12)
    for w in nc.windows:
        assert w.value_gain_m >= 0.0 or not w.reference_volume_ok
        if w.accepted:
            assert w.tries[w.accepted - 1]["value_gain_m"] == pytest.approx(w.value_gain_m)
            assert all(t["value_gain_m"] <= w.value_gain_m for t in w.tries if t.get("volume_ok"))
    # and it ends the record with at least the start law's stored volume (z_t no higher, to
    # the acceptance tolerance ZT_TOL of plate travel: a rounded try meets the cap to that)
    from wave_actuator_ocp.ocp.noncausal import ZT_TOL
    assert nc.end_volume_short_m3 <= ZT_TOL * boat.tank.plate_area
    # the schedule is on/off: every opening 0 or 1, and the tries say what rounding cost
    assert set(np.unique(nc.schedule.outlet)) <= {0.0, 1.0}
    assert set(np.unique(nc.schedule.inlet)) <= {0.0, 1.0}
    tried = [t for w in nc.windows for t in w.tries if t["success"]]
    assert tried and all(0.0 <= t["fractional_share"] <= 1.0 for t in tried)
    assert all(t["rounding_shift_steps"] <= 0.5 + 1e-9 for t in tried)
    assert all(np.isfinite(t["relaxed_value_gain_m"]) for t in tried)
    assert nc.result.summary["zt_record_end_m"] <= nc.causal.summary["zt_record_end_m"] + 1e-4
    assert len(nc.windows) == 3 and sum(len(w.tries) for w in nc.windows) >= 3


@pytest.mark.parametrize("option, value", [("--window", "-3"), ("--overlap", "x"),
                                           ("--fixed-point-iterations", "0"),
                                           ("--start-policy", "valve")])
def test_non_causal_options_are_validated_before_any_work(option, value, tmp_path, capsys):
    from wave_actuator_ocp.cli import main
    rc = main(["optimize", "--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--duration", "60",
               "--tank", "quasi-steady", option, value, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and option.lstrip("-").split("-")[0] in err[0]


def test_a_window_that_did_not_converge_is_never_exported(tmp_path, capsys):
    """IPOPT stopped after one iteration (and two on the retry): exit 1, failed.json with the
    status, no schedule.csv."""
    import json

    from wave_actuator_ocp.cli import main
    out = tmp_path / "nc"
    rc = main(["optimize", "--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--seed", "2",
               "--duration", "10", "--ramp", "5", "--pilot", "5", "--start-policy",
               "paper-rule", "--max-iter", "1", "--tank", "quasi-steady", "--out", str(out)])
    assert rc == 1 and not (out / "schedule.csv").exists()
    data = json.loads((out / "failed.json").read_text())
    assert not data["solver"]["success"] and data["status"].startswith("not converged")
    assert "not converged" in capsys.readouterr().out


def test_sum_up_rounding_is_on_off_and_keeps_the_accumulated_opening_within_half_a_step():
    """b in {0, 1}; |sum_{j<=k} (u_j - b_j)| <= 1/2 at every k (the rounding's theorem);
    on/off openings are kept as they are; a constant u = 0.25 opens one step in four."""
    from wave_actuator_ocp.ocp.noncausal import fractional_share, sum_up_rounding
    rng = np.random.default_rng(4)
    u = rng.uniform(0.0, 1.0, (2, 500))
    b = sum_up_rounding(u)
    assert set(np.unique(b)) <= {0.0, 1.0}
    assert np.max(np.abs(np.cumsum(u - b, axis=1))) <= 0.5 + 1e-12
    on_off = (rng.uniform(size=(2, 50)) > 0.5).astype(float)
    assert np.array_equal(sum_up_rounding(on_off), on_off)
    assert fractional_share(on_off) == 0.0 and fractional_share(u) > 0.99
    quarter = sum_up_rounding(np.full((1, 400), 0.25))
    assert quarter.sum() == pytest.approx(100, abs=1)

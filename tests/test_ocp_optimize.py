"""The periodic OCP end to end: optimum vs the exact-law forward simulation, convergence in
the mesh, the paper rule as a lower bound, honest failure, warm re-solve, CLI."""
import json
import shutil

import numpy as np
import pytest

from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.optimize import optimize, write_outputs
from wave_actuator_ocp.ocp.verify import verify
from wave_actuator_ocp.cli import main

#: the configuration these tests were written for (the CLI default is BEM + plate pressure)
PAPER_HYDRO = ("--hydrodynamics", "paper", "--plate-force", "hull",
               # the quasi-steady tank these tests were written for (no water columns)
               "--tank", "quasi-steady", "--c-t-bounds", "0,5000")

_CACHE: dict = {}
_WRITTEN: dict = {}


def solved(n: int, tmp_factory, write: bool = True, **cfg):
    """Optimised case ``n`` and the folder its files are written to (None without
    ``write``), cached over the module by the configuration itself (``intervals=100`` is the
    default's solve), the files written once, when a test first reads them."""
    key = (n, OcpConfig(**cfg))
    if key not in _CACHE:
        case = PAPER_CASES[n]
        res = optimize(case.paper_boat, case.sea, key[1])
        res.initial_speed = case.initial_speed
        _CACHE[key] = res
    res = _CACHE[key]
    if write and key not in _WRITTEN:
        d = tmp_factory.mktemp(f"case{n}")
        write_outputs(res, d)
        _WRITTEN[key] = d
    return res, _WRITTEN.get(key) if write else None


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_optimum_agrees_with_forward_simulation(n, tmp_path_factory):
    res, d = solved(n, tmp_path_factory)
    assert res.success and res.status == "Solve_Succeeded"
    rep = verify(d, tolerance=0.01, surge=False)
    assert rep["passed"], rep["checks"]
    ch = rep["checks"]
    assert ch["cruise_speed"]["rel_error"] < 0.01
    assert ch["thrust_vs_resistance"]["rel_error"] < 0.01
    assert ch["mean_thrust"]["rel_error"] < 0.01
    assert ch["periodic_steady_state"]["residual"] < 1e-6
    # the optimum is never worse than the paper's rule, and bang-bang keeps the relaxed value
    assert res.cruise_speed_m_s >= res.baseline_speed_m_s
    assert res.relaxed_objective >= res.baseline_speed_m_s
    assert res.bangbang_objective == pytest.approx(res.relaxed_objective, rel=1e-3)
    assert 0.0 < res.cruise_speed_m_s < 6.0


@pytest.mark.parametrize("n", [2])
def test_periodicity_and_energy_balance(n, tmp_path_factory):
    res, _ = solved(n, tmp_path_factory, write=False)
    assert res.max_constraint_violation < 1e-7
    nlp, sol = res.warm.polish_nlp, res.warm.polish
    x0 = sol.x[nlp.index("X")[0]]
    tr = res.trajectory
    end = np.array([tr["z"][-1], tr["z_dot"][-1], tr["zt"][-1]])
    assert tr["time_s"][-1] == pytest.approx(res.period_s)
    assert np.max(np.abs(end - x0)) < 1e-8
    assert res.metrics["energy_balance_error_rel"] < 1e-6
    assert 0.0 <= res.metrics["zt_min_m"] <= res.metrics["zt_max_m"] <= 0.5
    # the exported timing is bang-bang with explicit instants
    assert set(res.schedule.outlet) | set(res.schedule.inlet) <= {0.0, 1.0}
    assert {t["valve"] for t in res.timing} == {"outlet", "inlet"}


def test_interval_convergence(tmp_path_factory):
    u = {N: solved(2, tmp_path_factory, write=False, intervals=N)[0] for N in (50, 100, 200)}
    ref = u[200].cruise_speed_m_s
    assert all(r.success for r in u.values())
    assert abs(u[100].cruise_speed_m_s - ref) <= 1e-4 * ref
    assert abs(u[50].cruise_speed_m_s - ref) <= 1e-3 * ref
    rel = {N: abs(r.relaxed_objective - u[200].relaxed_objective) for N, r in u.items()}
    assert rel[100] <= rel[50] + 1e-9
    assert rel[50] <= 1e-2 * ref


def test_legendre_agrees_with_radau(tmp_path_factory):
    leg, _ = solved(2, tmp_path_factory, write=False, scheme="legendre")
    rad, _ = solved(2, tmp_path_factory, write=False)
    assert leg.success
    assert leg.cruise_speed_m_s == pytest.approx(rad.cruise_speed_m_s, rel=1e-4)


def test_warm_resolve(tmp_path_factory):
    rad, _ = solved(2, tmp_path_factory, write=False)
    case = PAPER_CASES[2]
    sea = type(case.sea)(case.sea.height, 0.303, 180.0)
    cold = optimize(case.paper_boat, sea, OcpConfig())
    warm = optimize(case.paper_boat, sea, OcpConfig(), warm_start=rad)
    assert warm.success and cold.success
    assert warm.cruise_speed_m_s == pytest.approx(cold.cruise_speed_m_s, rel=1e-6)
    assert warm.solver["stages"][0]["iterations"] < cold.solver["stages"][0]["iterations"]


def test_forced_nonconvergence_writes_no_schedule(tmp_path, capsys):
    rc = main(["optimize", "--case", "2", "--max-iter", "1", *PAPER_HYDRO,
               "--out", str(tmp_path)])
    assert rc == 1
    assert not (tmp_path / "schedule.csv").exists()
    assert not (tmp_path / "schedule.json").exists()
    failed = json.loads((tmp_path / "failed.json").read_text())
    assert failed["status"] == "Maximum_Iterations_Exceeded" and not failed["success"]
    assert "Maximum_Iterations_Exceeded" in capsys.readouterr().out


def test_cli_optimize_verify_and_tampering(tmp_path, capsys):
    out = tmp_path / "c4"
    assert main(["optimize", "--case", "4", *PAPER_HYDRO, "--out", str(out)]) == 0
    for f in ("schedule.csv", "schedule.json", "solution.csv", "solution.png"):
        assert (out / f).is_file()
    data = json.loads((out / "schedule.json").read_text())
    for k in ("model", "sea_state", "parameters", "cruise_speed_m_s", "period_s", "timing",
              "metrics", "solver"):
        assert k in data
    assert data["solver"]["status"] == "Solve_Succeeded"
    assert data["solver"]["solve_time_s"] > 0
    assert main(["verify", str(out)]) == 0  # with the surge run from 4 kn
    rep = json.loads((out / "verification.json").read_text())
    assert rep["passed"] and rep["checks"]["surge"]["ok"]
    assert (out / "verification.png").is_file()
    # a surge run that has not settled is compared by its extrapolated end only when it spans
    # SURGE_MIN_TIME_CONSTANTS time constants (else the reach check decides)
    import wave_actuator_ocp.ocp.verify as vmod
    real = vmod._surge
    for tau, counted in ((5000.0, False), (100.0, True)):
        def fake(pair, u0, target, tau=tau):
            sg = real(pair, u0, target)
            sg.update(settled=False, duration_s=3000.0, time_constant_s=tau,
                      asymptote_m_s=1.5 * target)
            return sg
        vmod._surge = fake
        try:
            rep = verify(out, tolerance=0.01, surge=True, plot=False)
        finally:
            vmod._surge = real
        assert rep["checks"]["surge"]["counted"] is counted, tau
        assert rep["passed"] is (not counted), tau
    # a prediction the simulation does not confirm fails verify (exit 1)
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    data["metrics"]["mean_thrust_N"] *= 1.05
    (bad / "schedule.json").write_text(json.dumps(data))
    assert main(["verify", str(bad), "--no-surge"]) == 1
    assert main(["verify", str(bad), "--no-surge", "--tolerance", "0.2"]) == 0


@pytest.mark.parametrize("objective", ["thrust", "power"])
def test_fixed_speed_objectives(objective, tmp_path_factory):
    res, d = solved(2, tmp_path_factory, objective=objective, speed=1.0)
    assert res.success and res.cruise_speed_m_s == pytest.approx(1.0)
    assert res.bangbang_objective >= res.baseline_objective
    rep = verify(d, tolerance=0.01, surge=False)
    assert rep["passed"], rep["checks"]


def test_nozzle_optimisation_helps(tmp_path_factory):
    noz, d = solved(2, tmp_path_factory, optimize_nozzle=True)
    fixed, _ = solved(2, tmp_path_factory, write=False)
    assert noz.success
    assert 0.05 <= noz.nozzle_radius_m <= 0.5
    assert noz.cruise_speed_m_s >= fixed.cruise_speed_m_s
    assert verify(d, tolerance=0.01, surge=False)["passed"]


def test_paper_variant(tmp_path):
    case = PAPER_CASES[2]
    res = optimize(case.paper_boat, case.sea,
                   OcpConfig(variant="paper", speed=case.initial_speed))
    assert res.success
    assert res.bangbang_objective >= res.baseline_objective
    assert res.relaxed_objective == pytest.approx(res.bangbang_objective, rel=1e-2)
    write_outputs(res, tmp_path)
    rep = verify(tmp_path, tolerance=0.01)
    assert rep["passed"], rep["checks"]
    assert rep["checks"]["paper_simulation"]["plate_on_stop"]

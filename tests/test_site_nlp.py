"""The site's multi-scenario NLP (studies.site_nlp) against the site study's outer search over
the design (studies.site.run_site_study), on a site of two sea bins and the default boat.

The sweeps' own solve of a bin (the check-valve seed searched with the spring free, its
polish, the continuation to the fixed spring and the simulator's check) takes seconds to a
minute per bin and design; here each inner solve of the outer search is the bin's own
polished OCP re-solved at the design's spring (:func:`studies.site_nlp.solve_bin`: the bin's
switching-time NLP from a check-valve start at 1e6 N/m, 20 intervals). That is the problem
the NLP stacks, so the outer search's design and the NLP's must agree to the search's
tolerance; the real per-bin solves are tests/test_sweep_*.py's. Each bin's schedule at the
NLP's design is verified by the simulator (the sweep's verdict)."""
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from wave_actuator_ocp.models import SeaState
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.scatter import default_edges, scatter_diagram
from wave_actuator_ocp.models.site import read_occurrence_table
from wave_actuator_ocp.studies import site_nlp
from wave_actuator_ocp.studies.site import (DESIGN_DIGITS, SEARCH_XATOL_DECADES, SiteSettings,
                                            bin_study, design_folder,
                                            run_site_study, site_digest)
from wave_actuator_ocp.studies.site_bins import sea_bins
from wave_actuator_ocp.studies.site_files import design_record
from wave_actuator_ocp.studies.tasks import Outcome

TABLE = "hm0_m,te_s,hours\n0.05,5.0,100\n1.5,6.0,500\n1.0,8.0,300\n"
#: The outer search's inner solves are the fake sweeps' (_InnerSolves: ``inner`` sweep);
#: the continued designs (the default) are compared with them below.
SETTINGS = SiteSettings(intervals=20, paper_design=False, irregular=False, design_nlp=True,
                        inner="sweep")
C_START = 1.0e6  #: N/m, the check-valve start of every bin's polish
SETTINGS_TOLERANCE = 0.01  #: the site study's verification tolerance (a Study's default)
#: A design is rounded to DESIGN_DIGITS significant digits: up to half a unit of the last one,
#: relative, from the search's point (decades).
ROUNDING_DECADES = math.log10(1.0 + 0.5 * 10.0 ** (1 - DESIGN_DIGITS))
#: The NLP and the search's designs each converge to IPOPT's tolerance (1e-8 on the scaled
#: objective, about 1e-8 m/s on U); their site means are compared to this (m/s).
SOLVER_SLACK_M_S = 1e-6


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    f = tmp_path_factory.mktemp("site") / "site.csv"
    f.write_text(TABLE)
    return f


@pytest.fixture(scope="module")
def problems(table):
    """Each sea bin's polished OCP at c_t = C_START (the check-valve orbit at that spring and
    its switching-time polish), the spring free to 5e7 N/m and the radius to the OCP's
    nozzle bounds (a spring-only stack keeps each bin's radius)."""
    from wave_actuator_ocp.ocp.points import point_model
    from wave_actuator_ocp.ocp.polish import polish_from_seed
    from wave_actuator_ocp.ocp.seed import check_valve_seed
    from wave_actuator_ocp.ocp.solve import nlp_parameters, scalar_decisions
    from wave_actuator_ocp.studies.solver import boat_for
    rec = read_occurrence_table(table)
    d = scatter_diagram(rec, default_edges(rec.hm0_m, SETTINGS.hm0_step_m),
                        default_edges(rec.te_s, SETTINGS.te_step_s), SETTINGS.calm_hm0_m)
    study = bin_study(d, SETTINGS, None, "test")
    cfg = study.config
    out = {}
    for pt, b in zip(study.sea_points, sea_bins(d)):
        boat = boat_for(pt, study)
        sea = SeaState(pt.height_m, pt.frequency_hz, pt.heading_deg)
        seed = check_valve_seed(boat, sea, (C_START, C_START))
        dec = replace(scalar_decisions(boat, sea, cfg, 0.3, False),
                      c_t_bounds=(C_START, C_START))
        pol = polish_from_seed(point_model(boat, "consistent"), seed,
                               nlp_parameters(boat, sea, cfg), dec, cfg, 0.0)
        assert pol.sol.success
        out[pt.key] = site_nlp.bin_problem(pt.key, b.probability, boat, sea, cfg, pol.nlp,
                                           pol.sol, (0.0, SETTINGS.c_t_max), cfg.nozzle_bounds)
    return out


class _InnerSolves:
    """A sweep's solve_one whose solve of a bin is its polished OCP at the task's spring,
    warm from the nearest spring solved before; the row and warm start as the real one
    leaves them (the polish and its stage sequence: what the NLP reads back)."""

    def __init__(self, problems):
        self.problems, self.solved = problems, {k: [] for k in problems}

    def __call__(self, task):
        from wave_actuator_ocp.studies.solver import _signature
        from wave_actuator_ocp.studies.warm import WarmStart
        pb = self.problems[task.point.key]
        lo, hi = task.study.config.c_t_bounds
        c = lo if lo == hi else None
        known = self.solved[pb.key]
        near = min(known, key=lambda cs: abs(math.log10(cs[0] / lo)))[1] \
            if known and c is not None else None
        sol = site_nlp.solve_bin(pb, c, warm=near)
        if not sol.success:
            return Outcome({"status": sol.status, "verified": False})
        u, c_t, r = pb.design(sol.x)
        known.append((c_t, sol))
        row = {"status": "optimal", "verified": True, "cruise_speed_m_s": u, "c_t_N_m": c_t,
               "nozzle_radius_m": r, "iterations": float(sol.iterations)}
        warm = WarmStart(pb.key, _signature(task.study.config), None,
                         replace(sol, extra={}), pb.nlp.stages)
        return Outcome(row, {}, warm)


@pytest.fixture(scope="module")
def site_run(problems, table, tmp_path_factory):
    """The site study (outer search, then the NLP from its site design) on the inner solves."""
    import wave_actuator_ocp.studies.solver as solver
    mp = pytest.MonkeyPatch()
    mp.setattr(solver, "solve_one", _InnerSolves(problems))
    out = tmp_path_factory.mktemp("run") / "out"
    try:
        res = run_site_study(table, out, SETTINGS, progress=False)
    finally:
        mp.undo()
    return res, out


def _curvature(designs) -> float:
    """-d2f/d(log10 c)2 (m/s per decade^2) of the parabola through the best solved design
    and its neighbours in log10 c (the search's last bracket)."""
    pts = sorted((math.log10(d.c_t_N_m), d.site_mean_m_s) for d in designs
                 if math.isfinite(d.site_mean_m_s))
    i = max(range(len(pts)), key=lambda j: pts[j][1])
    i = min(max(i, 1), len(pts) - 2)
    x, y = np.array(pts[i - 1:i + 2]).T
    return max(-2.0 * np.polyfit(x, y, 2)[0], 0.0)


def _search_and_nlp_agree(res) -> float:
    """The outer search's site design and the NLP's agree (module text of the test below);
    returns the NLP's site mean (m/s)."""
    best, nlp = res.site_design, res.design_nlp
    assert best is not None and nlp["converged"], nlp
    delta = SEARCH_XATOL_DECADES + ROUNDING_DECADES
    assert abs(math.log10(nlp["c_t_N_m"] / best.c_t_N_m)) <= delta
    flat = 0.5 * _curvature(res.designs) * delta ** 2
    u_nlp, u_outer = nlp["site_mean_speed_m_s"], best.site_mean_m_s
    assert u_nlp >= u_outer - SOLVER_SLACK_M_S
    assert u_nlp - u_outer <= flat + SOLVER_SLACK_M_S
    assert nlp["start"]["site_mean_speed_m_s"] == pytest.approx(u_outer, abs=SOLVER_SLACK_M_S)
    return u_nlp


def test_the_nlp_and_the_outer_search_agree(site_run):
    """Same spring to the search's tolerance (SEARCH_XATOL_DECADES plus the rounding of a
    design), and the same site mean to what the flatness there implies: a design within
    delta decades of the optimum loses at most kappa delta^2 / 2 (kappa the curvature of the
    site mean in log10 c at the search's last bracket); the NLP, started at the search's
    design, ends at least there. Every bin's timing at the shared spring is that bin's own
    optimum (re-solved alone) and is verified by the simulator."""
    res, out = site_run
    best, nlp = res.site_design, res.design_nlp
    u_nlp = _search_and_nlp_agree(res)
    assert nlp["start"]["c_t_N_m"] == pytest.approx(best.c_t_N_m, rel=1e-6)
    bins = nlp["bins"]
    assert sum(b["probability"] * b["U_m_s"] for b in bins.values()) == pytest.approx(
        u_nlp, rel=1e-12)
    for key, b in bins.items():
        assert b["stack_is_own_optimum"], key
        assert {a["valve"] for a in b["timing"]} == {"outlet", "inlet"}, key
        v = b["verification"]
        assert v["verified"] and v["status"] == "optimal", (key, v)
        # the simulated cruise speed is the collocated one within verify's tolerance (1 %)
        assert v["simulated_speed_m_s"] == pytest.approx(b["U_m_s"], rel=1e-2)
        assert (out / site_nlp.NLP_FOLDER / key / "schedule.csv").is_file()
    assert nlp["verified_bins"] == len(bins) == 2
    rec = design_record(res)
    assert rec["design_nlp"]["c_t_N_m"] == nlp["c_t_N_m"]
    assert "multi-scenario NLP" in rec["note"]
    json.dumps(rec, allow_nan=False)
    from wave_actuator_ocp.studies.site_report import _nlp_line
    line = _nlp_line(res)
    assert f"{nlp['c_t_N_m']:.4g} N/m" in line and "2 of 2 bins verified" in line


def test_designing_the_nozzle_too_is_a_superset(site_run):
    """The same bins from the site design with the nozzle radius shared and free too: the
    site mean is at least the spring-only NLP's (and the outer search's), every bin on the
    one radius, each bin's timing its own optimum at that design."""
    res, out = site_run
    c = res.site_design.c_t_N_m
    study = bin_study(res.diagram, SETTINGS, None, "test")
    problems, missing = site_nlp.folder_problems(res.diagram, study, design_folder(out, c),
                                                 True)
    assert not missing
    both = site_nlp.solve_site_nlp(problems, design_nozzle=True)
    assert both.success, both.status
    spring = res.design_nlp["site_mean_speed_m_s"]
    assert both.site_mean_m_s >= spring - SOLVER_SLACK_M_S
    assert both.site_mean_m_s >= res.site_design.site_mean_m_s - SOLVER_SLACK_M_S
    radii = [pb.design(both.solutions[pb.key].x)[2] for pb in problems]
    assert max(radii) - min(radii) <= 1e-8
    lo, hi = problems[0].decisions.radius_bounds
    assert lo <= both.nozzle_radius_m <= hi  # clipped to its bounds
    if hi - both.nozzle_radius_m <= 1e-6 * hi:  # the radius on its bound is named
        assert both.record()["on_bound"].get("nozzle_radius") == "upper"
    assert set(both.alone) == set(both.speeds)
    for k, u in both.alone.items():
        assert both.speeds[k] == pytest.approx(u, rel=site_nlp.ALONE_RTOL), k
    # the columns' lengths follow the designed radius: the simulator's periodic orbit of a
    # bin's schedule at that design holds its collocated speed (mean thrust = R(U), 1 %)
    from wave_actuator_ocp.models.resistance import resistance
    from wave_actuator_ocp.ocp import bangbang as bb
    from wave_actuator_ocp.ocp.polish import schedule_from_timing
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    pb = problems[0]
    sol = both.solutions[pb.key]
    u, c_t, r = pb.design(sol.x)
    ev = pb.nlp.evaluate(sol.x, sol.p)
    schedule = schedule_from_timing(bb.timing_from_stages(pb.nlp.stages, ev["durations"]), 2)
    boat = pb.boat.with_tank(stiffness=c_t, nozzle_radius=r)
    st = periodic_steady_state(boat, pb.sea, u, schedule)
    assert st.means["thrust"] == pytest.approx(float(resistance(boat, u)), rel=1e-2)


def test_another_start_reaches_the_same_design(problems, site_run):
    """From every bin's polish at 1e6 N/m (0.1 decade from the site design) the NLP moves the
    shared spring to the design it reached from the site design, with the same site mean."""
    res, _ = site_run
    other = site_nlp.solve_site_nlp(list(problems.values()), check_alone=False)
    assert other.success and other.start_c_t_N_m == pytest.approx(C_START, rel=1e-6)
    nlp = res.design_nlp
    assert abs(math.log10(other.c_t_N_m / nlp["c_t_N_m"])) <= 1e-3
    assert other.site_mean_m_s == pytest.approx(nlp["site_mean_speed_m_s"],
                                                abs=SOLVER_SLACK_M_S)
    assert other.site_mean_m_s > other.start_site_mean_m_s


def test_a_start_off_the_linking_rows_and_bad_settings_are_refused(problems):
    """Bins solved at different springs are not a common start (one line naming both);
    the new settings are checked like the others and leave the folder's digest alone."""
    pbs = list(problems.values())
    moved = site_nlp.solve_bin(pbs[1], 1.3 * C_START)
    other = replace(pbs[1], sol=moved)
    with pytest.raises(InputError, match="start design"):
        site_nlp.solve_site_nlp([pbs[0], other])
    with pytest.raises(InputError, match="design_nlp"):
        SiteSettings(design_nlp="yes")
    with pytest.raises(InputError, match="design_nozzle"):
        SiteSettings(design_nozzle=1)


def test_the_new_settings_keep_the_folder_digest(table):
    """design_nlp and design_nozzle do not change the sweeps: a folder of the default settings
    resumes with them on (site.json's digest is the same)."""
    rec = read_occurrence_table(table)
    d = scatter_diagram(rec, default_edges(rec.hm0_m, 1.0), default_edges(rec.te_s, 2.0), 0.1)
    base = site_digest(d, SiteSettings())
    for kw in ({"design_nlp": True}, {"design_nozzle": True},
               {"design_nlp": True, "design_nozzle": True}):
        assert site_digest(d, SiteSettings(**kw)) == base


def test_without_stored_polishes_the_nlp_says_it_did_not_run(monkeypatch, table, tmp_path,
                                                            capsys):
    """``wave-ocp site --design-nlp`` on sweeps that leave no polish (the fake optimum of
    tests/sweep_fakes.py): design.json's design_nlp is 'not run' naming the bins, report.md
    and the terminal say so, no design_nlp/ folder is written, and the command exits 1 (the
    design asked for is not there; the site design's files are)."""
    import wave_actuator_ocp.studies.solver as solver
    from sweep_fakes import fake_site_solve
    from wave_actuator_ocp.cli import main
    monkeypatch.setattr(solver, "solve_one", fake_site_solve)
    out = tmp_path / "o"
    assert main(["site", str(table), "--out", str(out), "--design-nlp", "--no-irregular",
                 "--no-paper-design", "--intervals", "20"]) == 1
    r = json.loads((out / "design.json").read_text())["design_nlp"]
    assert r["status"] == "not run" and not r["converged"]
    assert "bin000" in r["note"] and "bin001" in r["note"]
    assert "Multi-scenario NLP" in (out / "report.md").read_text()
    assert "multi-scenario NLP not run" in capsys.readouterr().out
    assert (out / "bins.csv").is_file()
    assert not (out / site_nlp.NLP_FOLDER).exists()


def test_the_continuation_follows_one_branch_and_is_verified(problems, tmp_path):
    """Each bin continued from its polish at 1e6 N/m up to 1.8e6 and down to 4e5 N/m (steps of
    at most 0.1 decade) converges; up to 1.8e6 N/m it stays on one branch of local
    optima: continued back to 1e6 N/m it returns to the polish it left (IPOPT's tolerance:
    1e-6 relative). (Down to 4e5 N/m and back, the first bin returns 2e-4 below its start:
    a stage's bound became active on the way.) The continued schedules pass the simulator's check (the sweep's verdict,
    ``optimal``). The branch is the start's: the same NLP solved at 1.8e6 N/m in one go, or
    a polish from the check-valve seed there, lands on other local optima (for the first
    bin 2.0 % and 0.6 % slower). Beyond about 2.1e6 N/m the first bin's stage sequence of
    1e6 N/m has no feasible point: the continuation stops there and says where (the site
    study then solves that bin in full)."""
    from wave_actuator_ocp.studies import site_continuation as sc
    cont = sc.SpringContinuation(list(problems.values()))
    for c in (1.8e6, 4.0e5):
        for key, pb in problems.items():
            sol, info = cont.solve(key, c)
            assert sol is not None, info
            # at least ceil(0.26 / 0.1) = 3 and ceil(0.40 / 0.1) = 4 steps (more if halved)
            assert info["steps"] >= math.ceil(abs(math.log10(c / C_START)) / sc.STEP_DECADES
                                              - 1e-9)
            if c > C_START:
                back = sc.SpringContinuation([replace(pb, sol=sol)])
                home, binfo = back.solve(key, C_START)
                assert home is not None, binfo
                assert pb.design(home.x)[0] == pytest.approx(pb.design()[0], rel=1e-6), key
    sol, info = cont.solve("bin000", 3e6)
    assert sol is None and info["status"].startswith("continuation stopped at 2.")
    bins = sc.continue_design(cont, list(problems), 1.8e6, tmp_path / "d",
                              SETTINGS_TOLERANCE)
    for key, b in bins.items():
        assert b["status"] == "optimal" and b["verified"] and b["U_m_s"] > 0, (key, b)
        assert b["simulated_speed_m_s"] == pytest.approx(b["U_m_s"], rel=1e-2)
        assert (tmp_path / "d" / key / "schedule.csv").is_file()


def test_the_continued_designs_and_the_nlp_agree(problems, table, tmp_path, monkeypatch):
    """The site study with its default inner solves (each bin's own optimum continued in the
    spring, studies.site_continuation) on the same adjustable solves: its site design and
    the NLP started from the continued solutions there agree as the sweeps' do (the test
    above: the search's tolerance, the flatness it implies). The fake sweeps' inner solves
    (warm from the spring solved last) land on other local optima than the continuation's
    branch, by up to 0.5 % per bin on this site. The simulator's check of each continued
    schedule is stubbed here (it is real in the test above)."""
    import wave_actuator_ocp.studies.site_continuation as sc
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", _InnerSolves(problems))
    monkeypatch.setattr(sc, "_verify_folder", lambda folder, tol, timeout=None: {
        "status": "optimal", "verified": True, "verify_error": 0.0,
        "simulated_speed_m_s": math.nan, "message": ""})
    monkeypatch.setattr(site_nlp, "verify_bins", lambda *a, **k: {})
    res = run_site_study(table, tmp_path / "o", replace(SETTINGS, inner="continuation"),
                         progress=False)
    best, nlp = res.site_design, res.design_nlp
    assert best is not None and nlp["converged"], nlp
    assert set(best.methods.values()) == {"continuation"}
    for d in res.designs:  # a bin the continuation did not reach: solved in full
        assert set(d.methods.values()) <= {"continuation", sc.FULL_SOLVE}
        assert d.folder.startswith(sc.FOLDER)
        assert (tmp_path / "o" / d.folder / sc.RECORD).is_file()
    _search_and_nlp_agree(res)

"""The continuation of a bin's polished OCP in the spring (studies.site_continuation): its
steps, their halving, the starts it keeps, and the site study's fallback to full solves.

The steps' solves are faked here (a problem whose warm solve converges only within a given
distance in log10 c of its start), so that the step logic is checked exactly; the real
continuation of a bin's OCP against a fresh solve at the spring is tests/test_site_nlp.py's.
"""
import json
import math
from types import SimpleNamespace

import pytest

import wave_actuator_ocp.studies.site_continuation as sc
from wave_actuator_ocp.models.errors import InputError


class FakeProblem:
    """A bin whose solution at c is x = [c, U(c)], U peaked at its own spring."""

    def __init__(self, key, c_own, reach_decades, limit=math.inf):
        self.key, self.reach, self.limit = key, reach_decades, limit
        self.sol = self.solution(c_own)

    def solution(self, c, success=True):
        u = 0.1 - 0.01 * math.log10(c / 1e6) ** 2
        return SimpleNamespace(x=[c, u], success=success, iterations=7,
                               status="Solve_Succeeded" if success else "Maximum_Iterations_Exceeded")

    def design(self, x=None):
        x = self.sol.x if x is None else x
        return x[1], x[0], 0.1


@pytest.fixture
def fake_solves(monkeypatch):
    calls = []

    def solve_bin(pb, c, radius=None, warm=None, cold=True, max_iter=100):
        assert cold is False and max_iter == sc.STEP_MAX_ITER
        calls.append((pb.key, c))
        ok = abs(math.log10(c / warm.x[0])) <= pb.reach + 1e-12 and c <= pb.limit \
            and c >= getattr(pb, "floor", 0.0)
        return pb.solution(c, ok)
    monkeypatch.setattr(sc, "solve_bin", solve_bin)
    return calls


def test_steps_are_at_most_a_tenth_of_a_decade_and_the_target_is_exact(fake_solves):
    """From 1e6 to 3e6 N/m (0.477 decade): 5 steps of at most STEP_DECADES, the last exactly
    at the target; each spring reached is kept and the next design starts from the nearest."""
    pb = FakeProblem("bin000", 1e6, 1.0)
    cont = sc.SpringContinuation([pb])
    sol, info = cont.solve("bin000", 3e6)
    assert sol.x[0] == 3e6 and info["status"] == "optimal" and info["steps"] == 5
    cs = [c for _, c in fake_solves]
    steps = [math.log10(b / a) for a, b in zip([1e6] + cs, cs)]
    assert max(steps) <= sc.STEP_DECADES + 1e-12 and cs[-1] == 3e6
    assert info["problem"] is pb and info["from_c_t_N_m"] == 1e6
    fake_solves.clear()
    _, again = cont.solve("bin000", 3.2e6)
    assert again["from_c_t_N_m"] == 3e6 and again["steps"] == 1 and len(fake_solves) == 1


def test_a_step_that_fails_is_halved_and_one_that_keeps_failing_stops(fake_solves):
    """A bin that converges only 0.03 decade from its start: the step halves to 0.025 decade
    and the target is reached; one that converges nowhere stops after halving to
    MIN_STEP_DECADES, with the spring it stopped at named."""
    cont = sc.SpringContinuation([FakeProblem("a", 1e6, 0.03)])
    sol, info = cont.solve("a", 2e6)
    assert sol is not None and sol.x[0] == 2e6 and info["status"] == "optimal"
    assert info["steps"] >= math.ceil(math.log10(2) / 0.03)
    cont = sc.SpringContinuation([FakeProblem("b", 1e6, 0.0)])
    fake_solves.clear()
    sol, info = cont.solve("b", 2e6)
    assert sol is None and "continuation stopped at 1e+06 N/m" in info["status"]
    # 0.1, 0.05, 0.025 decade: halved down to MIN_STEP_DECADES and no further
    assert len(fake_solves) == round(math.log2(sc.STEP_DECADES / sc.MIN_STEP_DECADES)) + 1


def test_a_start_added_later_is_used_when_it_is_nearer(fake_solves):
    """A full solve at 5e6 N/m (a design the continuation did not reach) is a start: a design
    at 4e6 continues from it, on its own problem."""
    own, full = FakeProblem("k", 1e6, 1.0), FakeProblem("k", 5e6, 1.0)
    cont = sc.SpringContinuation([own])
    cont.add(full)
    _, info = cont.solve("k", 4e6)
    assert info["from_c_t_N_m"] == 5e6 and info["problem"] is full
    assert cont.problems["k"] is own  # the bin's own optimum stays its first problem


def test_a_continuation_that_breaks_off_is_tried_from_the_other_side(fake_solves):
    """The bin's own stage sequence has no point above 1.5e6 N/m; a full solve at 5e6 N/m is
    a start too: 1.8e6 N/m (nearer 1e6) is reached from 5e6 after the walk up stops, and
    the failure says where; with no start on the other side it is None."""
    own, full = FakeProblem("k", 1e6, 1.0, limit=1.5e6), FakeProblem("k", 5e6, 1.0)
    cont = sc.SpringContinuation([own])
    sol, info = cont.solve("k", 1.8e6)
    assert sol is None and info["tried_from_c_t_N_m"] == [1e6]
    assert info["status"].startswith("continuation stopped at 1.")
    cont.add(full)
    sol, info = cont.solve("k", 1.8e6)
    assert sol.x[0] == 1.8e6 and info["from_c_t_N_m"] == 5e6 and info["problem"] is full


def test_no_start_and_bad_springs():
    cont = sc.SpringContinuation([])
    sol, info = cont.solve("bin007", 1e6)
    assert sol is None and "no start" in info["status"]
    for bad in (0.0, -1.0, math.nan, math.inf, "1e6", True):
        with pytest.raises(InputError, match="c_t"):
            cont.solve("bin007", bad)


def test_the_record_is_written_once_and_read_back(tmp_path):
    """design.json holds every bin (no NaN: null) and is read back; a damaged one is None."""
    bins = {"bin000": {"U_m_s": 0.1, "status": "optimal"},
            "bin001": {"U_m_s": None, "status": "continuation stopped at 1e+06 N/m (x)"}}
    folder = sc.design_folder(tmp_path, 1.234e6, 3)
    assert folder.name == "c_t_1.23e+06" and folder.parent.name == sc.FOLDER
    sc.write_record(folder, 1.23e6, bins, 1.0)
    rec = sc.read_record(folder)
    assert rec["bins"] == bins and rec["step_max_iter"] == sc.STEP_MAX_ITER
    (folder / sc.RECORD).write_text("{")
    assert sc.read_record(folder) is None
    (folder / sc.RECORD).write_text(json.dumps({"bins": [1]}))
    assert sc.read_record(folder) is None


def test_a_site_without_starts_solves_every_design_in_full(monkeypatch, tmp_path):
    """Sweeps that leave no polish (the fake optimum): every bin of every design is solved in
    full under a fallback-*/ folder, the record says so, and a second run solves nothing, nor
    a third whose records were lost (the full solves there are read back)."""
    import wave_actuator_ocp.studies.solver as solver
    from sweep_fakes import fake_site_solve
    from wave_actuator_ocp.studies.site import SiteSettings, run_site_study
    calls = []

    def counted(task):
        calls.append(task.point.key)
        return fake_site_solve(task)
    monkeypatch.setattr(solver, "solve_one", counted)
    table = tmp_path / "t.csv"
    table.write_text("hm0_m,te_s,hours\n1.2,4.5,500\n0.6,7.0,300\n")
    settings = SiteSettings(intervals=20, paper_design=False, irregular=False)
    res = run_site_study(table, tmp_path / "o", settings, progress=False)
    assert res.site_design is not None
    for d in res.designs:
        rec = sc.read_record(sc.design_folder(tmp_path / "o", d.c_t_N_m, 3))
        assert {v["method"] for v in rec["bins"].values()} == {sc.FULL_SOLVE}
        assert all("no start" in v["before"]["status"] for v in rec["bins"].values())
    n = len(calls)
    again = run_site_study(table, tmp_path / "o", settings, progress=False)
    assert len(calls) == n
    assert again.site_design.site_mean_m_s == pytest.approx(res.site_design.site_mean_m_s,
                                                            rel=1e-12)
    # the records lost: the designs are made again from the full solves already there
    for d in res.designs:
        (tmp_path / "o" / d.folder / sc.RECORD).unlink()
    third = run_site_study(table, tmp_path / "o", settings, progress=False)
    assert len(calls) == n
    assert third.site_design.site_mean_m_s == pytest.approx(res.site_design.site_mean_m_s,
                                                            rel=1e-12)


def test_the_inner_setting_is_checked_and_keeps_the_digest():
    from wave_actuator_ocp.studies.site import SiteSettings
    with pytest.raises(InputError, match="inner"):
        SiteSettings(inner="full")
    from wave_actuator_ocp.studies.site import RESUMABLE_SETTINGS
    assert "inner" in RESUMABLE_SETTINGS


def test_a_second_run_into_the_folder_is_refused(monkeypatch, tmp_path):
    """While a run works in a site folder (its lock held, here by another thread) a second
    run into it is refused with one line, before it solves anything."""
    import wave_actuator_ocp.studies.solver as solver
    from lock_helpers import held_by_another_thread
    from wave_actuator_ocp.studies.site import SiteSettings, run_site_study
    monkeypatch.setattr(solver, "solve_one", lambda task: pytest.fail("solved"))
    table = tmp_path / "t.csv"
    table.write_text("hm0_m,te_s,hours\n1.2,4.5,500\n")
    out = tmp_path / "o"
    out.mkdir()
    with held_by_another_thread(out, "site study"):
        with pytest.raises(InputError, match="no other run"):
            run_site_study(table, out, SiteSettings(intervals=20, irregular=False),
                           progress=False)


def test_a_fallback_sweep_is_named_by_its_bins(tmp_path):
    """One sweep folder per set of bins (a sweep holds one set of sea states): the same set in
    any order gives the same folder (a resumed run finds its sweep), another set another."""
    a = sc.fallback_folder(tmp_path, {"bin002", "bin001"})
    assert a == sc.fallback_folder(tmp_path, {"bin001", "bin002"})
    assert a != sc.fallback_folder(tmp_path, {"bin001"})
    a.mkdir()
    (tmp_path / "fallback").mkdir()  # not a fallback sweep's name
    assert sc.fallback_folders(tmp_path) == [a]


def test_another_stage_sequence_is_tried_after_both_sides_of_one(fake_solves):
    """The own sequence breaks off above 1.5e6 N/m, a full solve's sequence at 5e6 N/m has no
    point below 3e6 N/m, another full solve at 1.2e6 N/m holds everywhere: 1.8e6 N/m is
    reached from that one, after the nearest start (the own sequence at 1.45e6) broke off."""
    own = FakeProblem("k", 1e6, 1.0, limit=1.5e6)
    high = FakeProblem("k", 5e6, 1.0)
    high.floor = 3e6
    other = FakeProblem("k", 1.2e6, 1.0)
    cont = sc.SpringContinuation([own])
    cont.solve("k", 1.45e6)  # the own sequence reached close to its end
    cont.add(high)
    cont.add(other)
    sol, info = cont.solve("k", 1.8e6)
    assert sol is not None and info["problem"] is other and info["from_c_t_N_m"] == 1.2e6
    assert len(cont._starts("k", math.log10(1.8e6))) <= sc.MAX_STARTS


def test_a_bin_design_that_cannot_win_is_not_solved_in_full(monkeypatch, tmp_path):
    """The continuation (faked: the fake optimum's speeds) misses bin002 below 1e7 N/m. At
    bin000's design (9e6 N/m) the solved bins' p U plus bin002's free-spring U* stays below
    the site design: bin002 is not solved in full there, the design is shown at most that
    bound, the check holds with it, and a second run reads it back."""
    import wave_actuator_ocp.studies.solver as solver
    from sweep_fakes import fake_site_solve
    from wave_actuator_ocp.studies.site import SiteSettings, run_site_study
    from wave_actuator_ocp.studies.site_bins import sea_bins
    full = []

    def solve(task):
        lo, hi = task.study.config.c_t_bounds
        if lo == hi:
            full.append((task.point.key, lo))
        return fake_site_solve(task)

    def continued(cont, keys, c, folder, tol, executor=None, timeout_s=None):
        out = {}
        for i, b in enumerate(sea_bins(diagram[0])):
            k = f"bin{i:03d}"
            best = 1e6 * b.te_s ** 2
            u = 0.1 * b.regular_height_m * math.exp(-(math.log10(c / best)) ** 2 / 0.1)
            miss = k == "bin002" and c < 1e7
            out[k] = {"U_m_s": None if miss else u, "method": "continuation",
                      "status": "continuation stopped at 1e+07 N/m (x)" if miss else "optimal"}
        return out
    diagram = []
    import wave_actuator_ocp.studies.site as site
    real = site.sea_bins

    def grab(d):
        diagram[:] = [d]
        return real(d)
    monkeypatch.setattr(site, "sea_bins", grab)
    monkeypatch.setattr(solver, "solve_one", solve)
    monkeypatch.setattr(sc, "continue_design", continued)
    table = tmp_path / "t.csv"
    table.write_text("hm0_m,te_s,hours\n0.05,4.0,100\n1.2,4.5,500\n0.6,7.0,300\n1.4,3.0,50\n")
    res = run_site_study(table, tmp_path / "o", SiteSettings(intervals=20, paper_design=False,
                                                             irregular=False),
                         progress=False)
    own0 = res.design_named("bin000's design")
    best = res.site_design
    assert not math.isfinite(own0.site_mean_m_s) and own0.statuses["bin002"] == "dominated"
    p = {f"bin{i:03d}": b.probability for i, b in enumerate(sea_bins(res.diagram))}
    bound = sum(p[k] * own0.speeds[k] for k in ("bin000", "bin001")) \
        + p["bin002"] * res.adjustable["bin002"]
    assert own0.site_mean_bound_m_s == pytest.approx(bound, rel=1e-12)
    assert own0.site_mean_bound_m_s < best.site_mean_m_s
    assert ("bin002", own0.c_t_N_m) not in full
    assert res.checks["site_at_least_every_bin_design"] is True
    assert res.checks["bin_designs_by_bound"] == [own0.name]
    rec = sc.read_record(tmp_path / "o" / own0.folder)
    assert rec["site_mean_upper_bound_m_s"] == pytest.approx(bound, rel=1e-12)
    again = run_site_study(table, tmp_path / "o", SiteSettings(intervals=20, paper_design=False,
                                                               irregular=False),
                           progress=False)
    assert again.design_named("bin000's design").site_mean_bound_m_s == pytest.approx(bound)


def test_a_check_past_its_time_limit_is_a_timeout(monkeypatch, tmp_path):
    """The simulator's check of a continued schedule runs within the study's time limit: past
    it the bin is ``timeout``, not verified (its design then has no site mean)."""
    import time as _time

    import wave_actuator_ocp.ocp.verify as verify

    def slow(*a, **k):
        _time.sleep(5.0)
        return {}
    monkeypatch.setattr(verify, "verify", slow)
    t0 = _time.perf_counter()
    v = sc._verify_folder(str(tmp_path), 0.01, 0.3)
    assert v["status"] == "timeout" and v["verified"] is False
    assert _time.perf_counter() - t0 < 3.0


def test_a_sigterm_stops_the_wait_for_the_checks():
    """SIGTERM while the study waits for the simulator's checks stops it at once (within a
    wait slice), not when the slowest check ends."""
    import os
    import signal
    import threading
    import time as _time
    from concurrent.futures import ThreadPoolExecutor

    from wave_actuator_ocp import limits
    with ThreadPoolExecutor(1) as ex:
        fut = ex.submit(_time.sleep, 3.0)
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGTERM))
        t0 = _time.perf_counter()
        with pytest.raises(limits.Terminated):
            with limits.interrupt_handlers():
                timer.start()
                sc._wait([fut])
        assert _time.perf_counter() - t0 < 0.3 + 10 * sc.WAIT_SLICE_S


def test_a_bin_design_with_unsolved_bins_is_bounded_when_it_cannot_win(tmp_path):
    """A bin's design whose missing bins failed their solves (not left as dominated) gets the
    bound too once every design is in: its solved bins' p U plus the others' best U found;
    shown at most that when below the best design, else left without a figure."""
    from wave_actuator_ocp.models.scatter import default_edges, scatter_diagram
    from wave_actuator_ocp.models.site import read_occurrence_table
    from wave_actuator_ocp.studies.site import Design, SiteSettings, _Runner
    from wave_actuator_ocp.studies.site_bins import sea_bins
    table = tmp_path / "t.csv"
    table.write_text("hm0_m,te_s,hours\n1.2,4.5,500\n0.6,7.0,300\n")
    rec = read_occurrence_table(table)
    d = scatter_diagram(rec, default_edges(rec.hm0_m, 1.0), default_edges(rec.te_s, 2.0), 0.1)
    p = [b.probability for b in sea_bins(d)]
    run = _Runner(d, SiteSettings(), tmp_path, 1, None, False)
    run.free = {"bin000": 0.10, "bin001": 0.05}
    best = Design("search", 1e6, {"bin000": 0.09, "bin001": 0.045}, {}, 0.09 * p[0] + 0.045 * p[1])
    low = Design("bin000's design", 5e6, {"bin000": 0.01, "bin001": math.nan}, {})
    high = Design("bin001's design", 2e5, {"bin000": 0.095, "bin001": math.nan}, {})
    run.designs = {1e6: best, 5e6: low, 2e5: high}
    run.bound_unsolved()
    assert low.site_mean_bound_m_s == pytest.approx(0.01 * p[0] + 0.05 * p[1], rel=1e-12)
    assert low.site_mean_bound_m_s < best.site_mean_m_s
    assert math.isnan(high.site_mean_bound_m_s)  # 0.095 p0 + 0.05 p1 would beat the best
    assert math.isnan(best.site_mean_bound_m_s)

"""Study grids at their edges: folder names of close sea states, labels that are folder names,
the most sea states a study holds, the sweep's plan, estimate and time budget, progress from
the start, and a scheduler that stays fast on 10,000 sea states. No real solve runs: the
solver is the fake of ``sweep_fakes``."""
from __future__ import annotations

import io
import random
import time

import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies import sweep as sweep_mod
from wave_actuator_ocp.studies.matrix import read_matrix
from wave_actuator_ocp.studies.progress import Plan, Progress, check_budget, plan_sweep
from wave_actuator_ocp.studies.study import MAX_SEA_STATES, SeaPoint, Study, parse_study, \
    study_from_grid
from wave_actuator_ocp.studies.sweep import WARM_RADIUS, _Grid, _pick, run_sweep

from sweep_fakes import fake_solve

#: The paper's hull model: a study that reads no BEM database (fast to set up).
PAPER_HULL = {"hydrodynamics": "paper", "plate_force": "hull"}
FAST = ["--hydrodynamics", "paper", "--plate-force", "hull"]


@pytest.fixture
def fake_solver(monkeypatch):
    """The sweep's default solver replaced by the fake (inline: ``--workers 1``)."""
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", fake_solve)


class _Accepted(Exception):
    """Raised by a stubbed run_sweep: the command got as far as sweeping."""


@pytest.fixture
def no_sweep(monkeypatch):
    """run_sweep stubbed: a command that would sweep raises :class:`_Accepted` instead."""
    def stub(*_a, **_k):
        raise _Accepted
    monkeypatch.setattr(sweep_mod, "run_sweep", stub)


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wave-ocp: error: "), err
    return err[0]


# ------------------------------------------------------------------ close sea states
def test_close_heights_are_two_rows(tmp_path, capsys, fake_solver) -> None:
    """The report's grid: 1.0001 and 1.0002 m are two sea states, two folders, two rows."""
    out = tmp_path / "Y"
    assert main(["sweep", "--heights", "1.0001,1.0002", "--frequencies", "0.3", "--workers",
                 "1", "--no-report", *FAST, "--out", str(out)]) == 0
    rows = read_matrix(out / "matrix.csv")
    assert len(rows) == 2 and len({r["key"] for r in rows}) == 2
    # matrix.csv writes 10 significant digits: 1e-12 m is far below what separates them
    assert sorted(r["H_m"] for r in rows) == pytest.approx([1.0001, 1.0002], abs=1e-12)
    assert all((out / r["key"] / "row.json").is_file() for r in rows)
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("sweep: setting up") and lines[1].startswith(
        "plan: 2 sea states: 2 to solve, about ")


def test_folder_names_grow_only_where_needed() -> None:
    s = study_from_grid([1.0001, 1.0002, 1.5], [0.3], **PAPER_HULL)
    assert [p.key for p in s.sea_points] == ["H1.0001_f0.3000", "H1.0002_f0.3000",
                                             "H1.500_f0.300"]
    s = parse_study({"study": PAPER_HULL,
                     "sea_states": [{"height_m": 1.0, "frequency_hz": 0.3, "heading_deg": h}
                                    for h in (150.0001, 150.0002)]})
    assert [p.key for p in s.sea_points] == ["H1.0000_f0.3000_h150.0001",
                                             "H1.0000_f0.3000_h150.0002"]
    # a [[sea_states]] row and a grid value 1e-4 m apart: the other path to one folder
    s = parse_study({"study": PAPER_HULL, "sea_states": [{"height_m": 1.0001,
                                                          "frequency_hz": 0.3}],
                     "grid": {"heights_m": [1.0002], "frequencies_hz": [0.3]}})
    assert len({p.key for p in s.sea_points}) == 2


@pytest.mark.parametrize("heights, frequencies, field, shown", [
    ([1.0000001, 1.0000002], [0.3], "heights", "1.0000001 and 1.0000002"),
    ([1.0, 1.0], [0.3], "heights", "1.0 and 1.0"),
    ([1.0], [0.3, 0.3000000001], "frequencies", "0.3 and 0.3000000001"),
])
def test_values_closer_than_the_resolution_are_refused(heights, frequencies, field,
                                                       shown) -> None:
    with pytest.raises(InputError) as ei:
        study_from_grid(heights, frequencies)
    assert ei.value.field == field and shown in str(ei.value) and "1e-6" in str(ei.value)


def test_toml_sea_states_alike_are_refused_naming_both() -> None:
    with pytest.raises(InputError) as ei:
        parse_study({"sea_states": [{"height_m": 1.0, "frequency_hz": 0.3}],
                     "grid": {"heights_m": [1.0000001], "frequencies_hz": [0.3]}})
    assert ei.value.field == "sea_states"
    assert "H 1.0 m, f 0.3 Hz and H 1.0000001 m, f 0.3 Hz" in str(ei.value)


# ------------------------------------------------------------------ labels
@pytest.mark.parametrize("label", ["matrix.csv", "study.json", "REPORT.md", "run.json",
                                   "cruise_speed_m_s.png", "notes.lock", ".hidden", "a" * 65,
                                   "a/b", "-x"])
def test_label_that_is_not_a_safe_folder_name(tmp_path, capsys, label, no_sweep) -> None:
    f = tmp_path / "s.toml"
    f.write_text(f'[[sea_states]]\nlabel = "{label}"\nheight_m = 1.0\nfrequency_hz = 0.3\n')
    assert main(["sweep", str(f), "--out", str(tmp_path / "o")]) == 2
    assert _one_error_line(capsys).startswith("wave-ocp: error: sea_states[0].label: must be")
    assert not (tmp_path / "o").exists()


def test_labels_alike_but_for_case_are_refused() -> None:
    rows = [{"label": "calm", "height_m": 1.0, "frequency_hz": 0.3},
            {"label": "Calm", "height_m": 1.5, "frequency_hz": 0.3}]
    with pytest.raises(InputError) as ei:
        parse_study({"sea_states": rows})
    assert ei.value.field == "sea_states" and "calm and Calm" in str(ei.value)


def test_python_api_labels_are_checked_too() -> None:
    with pytest.raises(InputError) as ei:
        Study(name="x", sea_points=(SeaPoint(1.0, 0.3, label="matrix.csv"),))
    assert ei.value.field == "sea_states[0].label"


# ------------------------------------------------------------------ how many sea states
def test_500_by_500_grid_refused_at_once(tmp_path, capsys, no_sweep) -> None:
    values = ",".join(f"{0.2 + 0.002 * i:.3f}" for i in range(500))
    freqs = ",".join(f"{0.1 + 0.0008 * i:.4f}" for i in range(500))
    t0 = time.perf_counter()
    rc = main(["sweep", "--heights", values, "--frequencies", freqs, "--out",
               str(tmp_path / "o")])
    took = time.perf_counter() - t0
    assert rc == 2
    line = _one_error_line(capsys)
    assert f"at most {MAX_SEA_STATES}" in line and "250000 = 500 heights x 500" in line
    assert took < 1.0 and not (tmp_path / "o").exists()  # refused before any set-up


def test_api_and_toml_refuse_more_than_the_maximum() -> None:
    with pytest.raises(InputError, match=f"at most {MAX_SEA_STATES}"):
        study_from_grid([0.2 + 0.002 * i for i in range(500)],
                        [0.1 + 0.0008 * i for i in range(500)])
    doc = {"grid": {"heights_m": {"start": 0.2, "stop": 2.0, "num": 101},
                    "frequencies_hz": {"start": 0.1, "stop": 0.5, "num": 100}}}
    with pytest.raises(InputError, match="10100 = 101 heights x 100 frequencies"):
        parse_study(doc)


def test_largest_study_is_checked_in_well_under_a_second() -> None:
    """100 x 100 = the maximum: its duplicate check hashes (it was quadratic: ~2 s idle)."""
    doc = {"study": PAPER_HULL,  # no hull database to read: the check alone is timed
           "grid": {"heights_m": {"start": 0.2, "stop": 2.0, "num": 100},
                    "frequencies_hz": {"start": 0.1, "stop": 0.5, "num": 100}}}
    parse_study({"study": PAPER_HULL, "sea_states": [{"case": 1}]})  # imports, once
    t0 = time.perf_counter()
    s = parse_study(doc)
    assert time.perf_counter() - t0 < 1.5  # ~0.15 s idle, ~0.5 s on a loaded 2-core machine
    assert len({p.key for p in s.sea_points}) == MAX_SEA_STATES


# ------------------------------------------------------------------ plan, estimate, budget
def test_time_budget_below_the_estimate_is_refused(tmp_path, capsys, no_sweep) -> None:
    argv = ["sweep", "--heights", "0.5,1", "--frequencies", "0.2,0.3", "--workers", "2",
            *FAST, "--out", str(tmp_path / "o")]
    assert main([*argv, "--time-budget", "1"]) == 2
    line = _one_error_line(capsys)
    assert line.startswith("wave-ocp: error: time-budget: must be at least the estimate of ")
    assert "4 solves x ~" in line and "/ 2 workers" in line and line.endswith("(got 1)")
    assert not (tmp_path / "o").exists()
    with pytest.raises(_Accepted):  # a budget above the estimate: the sweep goes ahead
        main([*argv, "--time-budget", "3600"])
    assert "plan: 4 sea states: 4 to solve" in capsys.readouterr().out
    assert main([*argv, "--time-budget", "-5"]) == 2
    assert "time-budget: must be in (0, " in _one_error_line(capsys)


def test_plan_counts_breaking_and_kept(tmp_path) -> None:
    # 1.75 m at 0.4 Hz breaks; the fake crashes at 1.75 m, 0.2 Hz (an error row)
    s = study_from_grid([0.5, 1.0, 1.75], [0.2, 0.4], name="fake", **PAPER_HULL)
    first = plan_sweep(s, tmp_path, workers=2)
    assert (first.total, first.breaking, first.kept, first.solves) == (6, 1, 0, 5)
    # 5 solves x t / 2 workers; the same arithmetic, so only rounding separates them
    assert first.estimate_s == pytest.approx(5 * first.per_solve_s / 2, rel=1e-12)
    run_sweep(s, tmp_path, fake_solve, progress=False)
    again = plan_sweep(s, tmp_path, workers=2)
    assert (again.kept, again.solves) == (6, 0)
    assert again.line().endswith("nothing to solve")
    # --retry-failed redoes the one error row (the fake crashes at H = 1.75 m, 0.2 Hz)
    retry = plan_sweep(s, tmp_path, 2, retry_failed=True)
    assert (retry.kept, retry.solves) == (5, 1)


def test_budget_check_is_one_line() -> None:
    plan = Plan(total=8000, breaking=0, kept=0, solves=8000, workers=2, per_solve_s=1.5)
    assert plan.estimate_s == pytest.approx(6000.0, rel=1e-12)
    check_budget(plan, 6000.0)  # at the estimate: accepted
    with pytest.raises(InputError) as ei:
        check_budget(plan, 3600.0)
    assert ei.value.field == "time-budget" and "\n" not in str(ei.value)
    assert "1.7 h" in str(ei.value)


# ------------------------------------------------------------------ progress from the start
def test_terminal_bar_is_drawn_before_the_first_result() -> None:
    buf = io.StringIO()
    prog = Progress(5, 1, stream=buf, tty=True)
    assert "1/5" in buf.getvalue() and "starting" in buf.getvalue()
    prog.close()
    assert buf.getvalue().endswith("\n")
    buf = io.StringIO()
    Progress(3, 3, stream=buf, tty=True).close()  # all kept: the bar line still ends
    assert buf.getvalue().endswith("\n") and "3/3" in buf.getvalue()


# ------------------------------------------------------------------ the scheduler
def _old_pick(pending, solved, busy, grid):
    """The scheduler before the frontier (a pending x solved scan per pick), for reference."""
    if solved:
        best = min(((min((grid.dist(p.key, s), s) for s in solved), i, p)
                    for i, p in enumerate(pending)), key=lambda t: (t[0][0], t[1]))
        (d, src), _, p = best
        if d <= WARM_RADIUS:
            return p, src
    if busy:
        far = max(((min(grid.dist(p.key, b) for b in busy), -i, p)
                   for i, p in enumerate(pending)), key=lambda t: (t[0], t[1]))
        return far[2], ""
    return pending[0], ""


@pytest.mark.parametrize("seed", range(6))
def test_scheduler_picks_as_before(seed) -> None:
    """The same picks and warm-start sources as the scan it replaces, on grids with holes,
    shared positions (two headings) and failures."""
    rng = random.Random(seed)
    hs, fs = [0.3 + 0.1 * i for i in range(7)], [0.15 + 0.02 * i for i in range(6)]
    points = [SeaPoint(h, f, hd) for f in fs for h in hs for hd in (180.0, 150.0)
              if rng.random() < 0.7]
    points = list(Study(name="t", sea_points=tuple(points)).sea_points)
    pending_new, pending_old = list(points), list(points)
    solved, busy, grid, ref = [], [], _Grid(points), _Grid(points)
    while pending_new:
        p, src = _pick(pending_new, solved, busy[-2:], grid)
        q, src_old = _old_pick(pending_old, solved, busy[-2:], ref)
        assert (p.key, src) == (q.key, src_old)
        pending_new.remove(p)
        pending_old.remove(q)
        busy.append(p.key)
        if rng.random() < 0.8:
            solved.append(p.key)


def test_scheduler_on_the_largest_study_is_fast() -> None:
    """10,000 picks on a 100 x 100 grid: about 0.3 s here (the scan took days)."""
    s = study_from_grid([0.2 + 0.01 * i for i in range(100)],
                        [0.1 + 0.003 * i for i in range(100)], **PAPER_HULL)
    pending, solved, busy = list(s.sea_points), [], []
    rng = random.Random(0)
    t0 = time.perf_counter()
    grid = _Grid(pending)
    while pending:
        p, src = _pick(pending, solved, busy[-2:], grid)
        assert time.perf_counter() - t0 < 3.0  # fails within seconds, not days
        if solved and src:
            assert grid.dist(p.key, src) <= WARM_RADIUS
        pending.remove(p)
        busy.append(p.key)
        if rng.random() < 0.9:
            solved.append(p.key)
    assert len(busy) == MAX_SEA_STATES

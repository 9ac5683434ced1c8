"""The site study (studies.site, `wave-ocp site`): bins, designs, files, resume, checks.

The sweeps run a fake optimum (tests/sweep_fakes.py ``fake_site_solve``: each bin's speed
peaked at its own spring, 1e6 T^2 N/m) and the irregular realisations a fake record
(``fake_simulate_record``) so that every claim of the study is checked in seconds; the real
solves are the sweeps' (tests/test_sweep_*.py), the real irregular records
tests/test_site_irregular.py's."""
import csv
import json
import math

import pytest

from sweep_fakes import fake_simulate_record, fake_site_solve, fake_site_solve_local
from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.site import read_occurrence_table
from wave_actuator_ocp.studies.site import SiteSettings, design_spring, run_site_study
from wave_actuator_ocp.studies.site_report import site_study

TABLE = "hm0_m,te_s,hours\n0.05,4.0,100\n1.2,4.5,500\n0.6,7.0,300\n1.4,3.0,50\n"


@pytest.fixture
def fake(monkeypatch):
    import wave_actuator_ocp.studies.site_irregular as site_irregular
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", fake_site_solve)
    monkeypatch.setattr(site_irregular, "simulate_record", fake_simulate_record)


@pytest.fixture
def table(tmp_path):
    f = tmp_path / "site.csv"
    f.write_text(TABLE)
    return f


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_site_means_designs_and_checks(fake, table, tmp_path):
    """Three sea bins and the calms: the site mean of every design is sum p_i U_i over bins.csv's counted rows, the
    probabilities sum to 1, the site design is at least every bin's design applied to the whole
    site and at most the adjustable spring, and the second run solves nothing again."""
    out = tmp_path / "out"
    res = site_study(table, out, SiteSettings(intervals=20, paper_design=False))
    d = res.diagram
    assert res.checks["probability_sum"] == pytest.approx(1.0, abs=1e-12)
    rows = _rows(out / "bins.csv")
    counted = [r for r in rows if r["status"] in ("sea", "calm")]
    best = res.site_design
    total = sum(float(r["probability"]) * float(r["U_site_design_m_s"]) for r in counted)
    assert total == pytest.approx(best.site_mean_m_s, rel=1e-9)
    adj = sum(float(r["probability"]) * float(r["U_adjustable_m_s"]) for r in counted)
    assert adj == pytest.approx(res.adjustable_mean_m_s, rel=1e-9)
    calm = next(r for r in rows if r["status"] == "calm")
    assert float(calm["U_site_design_m_s"]) == 0.0 and float(calm["hours"]) == 100.0
    bin_designs = [x for x in res.designs if "bin" in x.name]
    assert len(bin_designs) >= 2
    assert all(best.site_mean_m_s >= x.site_mean_m_s for x in bin_designs)
    assert best.site_mean_m_s <= res.adjustable_mean_m_s
    assert res.checks["site_at_least_every_bin_design"] is True
    assert res.checks["site_at_most_adjustable"] is True
    # a shared spring costs speed where the bins' own springs differ (the fake's peaks)
    assert res.checks["gap_to_adjustable_pct"] > 1.0
    rec = json.loads((out / "design.json").read_text())
    assert rec["site_design"]["c_t_N_m"] == best.c_t_N_m == design_spring(best.c_t_N_m)
    assert rec["hours"]["counted"] == pytest.approx(d.hours_counted)
    for name in ("scatter.png", "speed_matrix.png", "contribution.png", "designs.png"):
        assert (out / name).stat().st_size > 1000
    assert "site design" in (out / "report.md").read_text()
    again = run_site_study(table, out, SiteSettings(intervals=20, paper_design=False),
                           progress=False)
    assert again.site_design.site_mean_m_s == pytest.approx(best.site_mean_m_s, rel=1e-12)
    assert again.wall_time_s < res.wall_time_s + 5.0


def test_a_bin_that_is_not_solved_leaves_its_designs_without_a_site_mean(fake, tmp_path):
    """A bin whose solve fails (the fake fails above 0.4 Hz) makes every design's site mean
    missing (NaN, the bin named), so there is no site design; the command exits 1."""
    f = tmp_path / "site.csv"
    f.write_text("hm0_m,te_s,hours\n1.0,6.0,10\n0.4,2.2,5\n")  # 2.2 s: 0.45 Hz
    res = run_site_study(read_occurrence_table(f), tmp_path / "o",
                         SiteSettings(intervals=20, paper_design=False, te_step_s=1.0),
                         progress=False)
    assert res.site_design is None
    assert all(not math.isfinite(d.site_mean_m_s) and d.missing for d in res.designs)
    assert main(["site", str(f), "--out", str(tmp_path / "cli"), "--intervals", "20",
                 "--te-step", "1", "--no-paper-design"]) == 1


@pytest.mark.parametrize("option, value, field", [
    ("--hm0-step", "0", "hm0-step"), ("--te-step", "x", "te-step"),
    ("--intervals", "7", "intervals"), ("--period", "wpd", "period"),
    ("--gamma", "0.5", "gamma"), ("--workers", "0", "workers"),
    ("--c-t-max", "-1", "c-t-max"), ("--irregular-duration", "59", "irregular-duration"),
    ("--irregular-duration", "7201", "irregular-duration"),
    ("--irregular-duration", "nan", "irregular-duration"),
    ("--irregular-seeds", "0", "irregular-seeds"), ("--irregular-seeds", "21", "irregular-seeds"),
    ("--irregular-seeds", "1.5", "irregular-seeds"),
])
def test_bad_options_are_one_line_before_any_work(option, value, field, table, tmp_path,
                                                  capsys):
    out = tmp_path / "out"
    assert main(["site", str(table), "--out", str(out), option, value]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {field}")
    assert not out.exists()


def test_a_missing_record_is_one_line(tmp_path, capsys):
    assert main(["site", str(tmp_path / "none.txt"), "--out", str(tmp_path / "o")]) == 2
    assert "record" in capsys.readouterr().err


def test_a_fixed_spring_that_beats_the_free_solve_is_the_adjustable_figure(monkeypatch, table,
                                                                           tmp_path):
    """A free-spring solve that lands on a local optimum (the fake's: 1.6 times the best
    spring) is beaten by a fixed spring: the bin is named, the adjustable figure takes the
    better speed, and the site design stays at most the adjustable spring."""
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", fake_site_solve_local)
    res = run_site_study(table, tmp_path / "o", SiteSettings(intervals=20, paper_design=False,
                                                             irregular=False), progress=False)
    assert res.irregular is None
    assert res.checks["bins_local_free_spring"]
    for k in res.checks["bins_local_free_spring"]:
        assert res.adjustable[k] >= max(d.speeds[k] for d in res.designs
                                        if math.isfinite(d.speeds.get(k, math.nan)))
    assert res.site_design.site_mean_m_s <= res.adjustable_mean_m_s
    assert res.checks["site_at_most_adjustable"] is True


def test_a_folder_of_another_site_or_command_is_refused(fake, table, tmp_path):
    """A site study's folder names its site (site.json): another record into it is refused,
    not resumed with the old bins' solves; another command's run folder is refused for a
    site, and a site's folder for another command."""
    out = tmp_path / "site"
    settings = SiteSettings(intervals=8, paper_design=False, irregular=False)
    run_site_study(read_occurrence_table(table), out, settings, progress=False)
    assert (out / "site.json").is_file()
    other = tmp_path / "other.csv"
    other.write_text("hm0_m,te_s,hours\n1.7,5.1,10\n")
    assert main(["site", str(other), "--out", str(out), "--no-irregular",
                 "--no-paper-design", "--intervals", "8"]) == 2
    run_site_study(read_occurrence_table(table), out, settings, progress=False)  # resumes
    assert main(["simulate", "--height", "1", "--frequency", "0.3", "--duration", "2",
                 "--out", str(out)]) == 2
    sim = tmp_path / "sim"
    assert main(["simulate", "--height", "1", "--frequency", "0.3", "--duration", "2",
                 "--out", str(sim)]) == 0
    assert main(["site", str(table), "--out", str(sim), "--no-irregular"]) == 2

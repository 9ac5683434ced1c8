"""The site study's irregular figure (studies.site_irregular): per sea bin the check valves in
irregular realisations with the bin's own spring and the site design's.

The bookkeeping tests run the regular sweeps on a fake optimum (tests/sweep_fakes.py
``fake_site_solve``) and the records on a fake simulator (``fake_simulate_record``: 0.8 times
the fake optimum's U(c)) whose calls are counted; one test runs the real whole-tank simulator
on 20 s records."""
import csv
import json
import math
import pytest

from sweep_fakes import FAKE_IRREGULAR_RATIO, fake_simulate_record, fake_site_solve
from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies.site import SiteSettings, bin_study, run_site_study
from wave_actuator_ocp.studies.site_irregular import IDENTITY_FIELDS, run_irregular
from wave_actuator_ocp.studies.site_report import site_study

#: Two sea bins (1.2 m at 4.5 s, 0.6 m at 7 s) and the calms.
TABLE = "hm0_m,te_s,hours\n0.05,4.0,100\n1.2,4.5,500\n0.6,7.0,300\n"
FAST = dict(intervals=20, paper_design=False)


@pytest.fixture
def table(tmp_path):
    f = tmp_path / "site.csv"
    f.write_text(TABLE)
    return f


@pytest.fixture
def calls(monkeypatch):
    """The fake regular solve and the fake record; returns the list of records simulated."""
    import wave_actuator_ocp.studies.site_irregular as site_irregular
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", fake_site_solve)
    made = []

    def counted(boat, sea, policy, **kw):
        made.append((sea.hm0_m, sea.seed, boat.tank.stiffness, kw.get("duration")))
        assert policy is None  # the check valves alone
        return fake_simulate_record(boat, sea, policy, **kw)
    monkeypatch.setattr(site_irregular, "simulate_record", counted)
    return made


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _f(x: str) -> float:
    return float(x) if x != "" else math.nan


def test_irregular_figures_are_written_and_resumed(calls, table, tmp_path):
    """Two bins x two springs x two seeds: the bins' irregular speeds are the fake's 0.8 U(c)
    of each spring, the site means in design.json are sum p_i U_i over bins.csv (calms at 0),
    km/day is 86.4 U; a resumed run simulates nothing; one more seed simulates only it."""
    out = tmp_path / "out"
    res = site_study(table, out, SiteSettings(**FAST, irregular_seeds=2, irregular_duration_s=90))
    assert len(calls) == 2 * 2 * 2 and {c[3] for c in calls} == {90.0}
    assert {c[1] for c in calls} == {1, 2}
    rows = _rows(out / "bins.csv")
    counted = [r for r in rows if r["status"] in ("sea", "calm")]
    sea = [r for r in rows if r["status"] == "sea"]
    assert len(sea) == 2
    for r in sea:  # the fake record: 0.8 x the regular optimum of the same spring
        assert _f(r["u_irregular_adjustable_m_s"]) == pytest.approx(
            FAKE_IRREGULAR_RATIO * _f(r["U_adjustable_m_s"]), rel=1e-9)
        assert _f(r["u_irregular_site_m_s"]) == pytest.approx(
            FAKE_IRREGULAR_RATIO * _f(r["U_site_design_m_s"]), rel=1e-9)
        # two records of 1 mm/s each: sqrt(2) / 2 mm/s
        assert _f(r["u_irregular_adjustable_se_m_s"]) == pytest.approx(0.001 / math.sqrt(2),
                                                                       rel=1e-9)
    calm = next(r for r in rows if r["status"] == "calm")
    assert _f(calm["u_irregular_adjustable_m_s"]) == 0.0 == _f(calm["u_irregular_site_m_s"])
    rec = json.loads((out / "design.json").read_text())["irregular"]
    assert rec["realisations_per_bin"] == 2 and rec["duration_s"] == 90.0
    for v, col in (("adjustable", "u_irregular_adjustable_m_s"),
                   ("site_design", "u_irregular_site_m_s")):
        total = sum(_f(r["probability"]) * _f(r[col]) for r in counted)
        fig = rec[v]["irregular"]
        assert fig["site_mean_speed_m_s"] == pytest.approx(total, rel=1e-9)
        assert fig["range_km_per_day"] == pytest.approx(86.4 * fig["site_mean_speed_m_s"],
                                                        rel=1e-12)
        assert fig["missing_bins"] == []
        hours = sum(_f(r["hours"]) for r in sea if _f(r[col]) >= 0.1)
        assert fig["availability_at_0.1_m_s"] == pytest.approx(
            hours / sum(_f(r["hours"]) for r in counted), abs=1e-12)
        # the irregular site mean beside the regular one: 0.8 of it (the fake)
        assert fig["site_mean_speed_m_s"] == pytest.approx(
            FAKE_IRREGULAR_RATIO * rec[v]["regular"]["site_mean_speed_m_s"], rel=1e-9)
    assert rec["site_design"]["c_t_N_m"] == res.site_design.c_t_N_m
    assert sorted(p.name for p in (out / "irregular").iterdir()) == ["bin000.json",
                                                                     "bin001.json"]
    report = (out / "report.md").read_text()
    assert "## Irregular seas (check valves)" in report and "| 0.800 |" in report
    assert (out / "irregular.png").stat().st_size > 1000
    n = len(calls)
    again = run_site_study(table, out, SiteSettings(**FAST, irregular_seeds=2,
                                                    irregular_duration_s=90), progress=False)
    assert len(calls) == n and again.irregular.simulated == 0 and again.irregular.kept == 8
    assert again.irregular.adjustable.site_mean_m_s == pytest.approx(
        res.irregular.adjustable.site_mean_m_s, rel=1e-12)
    more = run_site_study(table, out, SiteSettings(**FAST, irregular_seeds=3,
                                                   irregular_duration_s=90), progress=False)
    assert len(calls) == n + 4 and {c[1] for c in calls[n:]} == {3}  # seed 3 only
    assert more.irregular.redone_bins == ["bin000", "bin001"] and more.irregular.kept == 8


def test_a_failed_record_is_nan_and_its_bin_named(calls, table, tmp_path, monkeypatch,
                                                  capsys):
    """The 0.6 m bin's seed 2 raises: that bin has no irregular figure with either spring
    (empty in bins.csv, named with its status), both irregular site means are missing and
    name it, the other bin keeps its figure; a resumed run keeps the failure (no new record),
    ``--retry-failed`` simulates it again."""
    monkeypatch.setenv("SITE_FAKE_FAIL_SEED", "2")
    out = tmp_path / "out"
    res = site_study(table, out, SiteSettings(**FAST, irregular_seeds=2))
    irr = res.irregular
    for f in (irr.adjustable, irr.site_design):
        assert math.isnan(f.site_mean_m_s) and f.missing == ["bin001"]
        assert f.statuses["bin001"].startswith("seed 2: error: RuntimeError")
        assert f.statuses["bin000"] == "ok" and f.speeds["bin000"] > 0.0
    rows = {r["key"]: r for r in _rows(out / "bins.csv")}
    assert rows["bin001"]["u_irregular_adjustable_m_s"] == ""
    assert rows["bin001"]["u_irregular_site_m_s"] == ""
    assert _f(rows["bin000"]["u_irregular_site_m_s"]) > 0.0
    rec = json.loads((out / "design.json").read_text())["irregular"]
    for v in ("adjustable", "site_design"):
        assert rec[v]["irregular"]["site_mean_speed_m_s"] is None
        assert rec[v]["irregular"]["missing_bins"] == ["bin001"]
        assert "RuntimeError" in rec[v]["statuses"]["bin001"]
    assert "missing (seed 2: error: RuntimeError" in (out / "report.md").read_text()
    n = len(calls)
    run_site_study(table, out, SiteSettings(**FAST, irregular_seeds=2), progress=False)
    assert len(calls) == n
    monkeypatch.delenv("SITE_FAKE_FAIL_SEED")
    capsys.readouterr()
    assert main(["site", str(table), "--out", str(out), "--intervals", "20",
                 "--no-paper-design", "--irregular-seeds", "2", "--retry-failed"]) == 0
    assert len(calls) == n + 2  # bin001's seed 2 with its two springs
    printed = capsys.readouterr().out
    assert "irregular seas, check valves, site design: site mean" in printed


def test_the_standard_error_is_the_realisations_scatter_where_larger(calls, table, tmp_path,
                                                                   monkeypatch):
    """Seed 2 10 % faster than seed 1 (the fake): the bin's figure is their mean and its
    standard error their scatter s / sqrt 2 = 0.05 U_1 (far above the records' own
    1 mm/s / sqrt 2)."""
    monkeypatch.setenv("SITE_FAKE_SEED_SCATTER", "0.1")
    res = run_site_study(table, tmp_path / "o", SiteSettings(**FAST, irregular_seeds=2),
                         progress=False)
    for k, u in res.irregular.adjustable.speeds.items():
        u1 = FAKE_IRREGULAR_RATIO * res.adjustable[k]
        assert u == pytest.approx(1.05 * u1, rel=1e-9)  # U_i* read at 10 digits
        assert res.irregular.adjustable.stderr[k] == pytest.approx(0.05 * u1, rel=1e-9)
        assert 0.05 * u1 > 0.001  # the scatter is the larger here


def test_no_irregular_simulates_nothing(calls, table, tmp_path):
    res = site_study(table, tmp_path / "o", SiteSettings(**FAST, irregular=False))
    assert res.irregular is None and calls == []
    assert not (tmp_path / "o" / "irregular").exists()
    rows = _rows(tmp_path / "o" / "bins.csv")
    assert all(r["u_irregular_site_m_s"] == "" for r in rows)
    assert json.loads((tmp_path / "o" / "design.json").read_text())["irregular"] is None
    assert main(["site", str(tmp_path / "site.csv"), "--out", str(tmp_path / "c"),
                 "--intervals", "20", "--no-paper-design", "--no-irregular"]) == 0
    assert calls == []


@pytest.mark.parametrize("field, value, allowed", [
    ("irregular_duration_s", 59.9, "in [60, 7200]"),
    ("irregular_duration_s", 7200.5, "in [60, 7200]"),
    ("irregular_duration_s", math.inf, "a finite number"),
    ("irregular_duration_s", "600", "a finite number"),
    ("irregular_seeds", 0, "an integer in [1, 20]"),
    ("irregular_seeds", 21, "an integer in [1, 20]"),
    ("irregular_seeds", 2.0, "an integer"), ("irregular_seeds", True, "an integer"),
    ("irregular", "yes", "true or false"), ("irregular", 1, "true or false"),
])
def test_bad_irregular_settings_are_refused(field, value, allowed):
    with pytest.raises(InputError) as e:
        SiteSettings(**{field: value})
    msg = str(e.value)
    assert msg.startswith(f"{field}: must be {allowed}") and "\n" not in msg


def test_a_file_records_what_its_realisations_were_simulated_with(calls, table, tmp_path):
    """Each realisation in a bin's file carries every field of its identity, and a file from
    another record length is redone (not refused): its bins are named."""
    out = tmp_path / "out"
    run_site_study(table, out, SiteSettings(**FAST), progress=False)
    rec = json.loads((out / "irregular" / "bin000.json").read_text())
    assert {r["seed"] for r in rec["realisations"]} == {1}
    for r in rec["realisations"]:
        assert set(IDENTITY_FIELDS) <= set(r) and r["policy"] == "check valves"
    assert rec["variants"]["adjustable"]["c_t_N_m"] == pytest.approx(1e6 * 4.5**2, rel=1e-9)
    n = len(calls)
    res = run_site_study(table, out, SiteSettings(**FAST, irregular_duration_s=120),
                         progress=False)
    assert len(calls) == n + 4 and res.irregular.redone_bins == ["bin000", "bin001"]
    assert {c[3] for c in calls[n:]} == {120.0}
    # fewer seeds than the file holds: nothing simulated, the file rewritten to match
    run_site_study(table, out, SiteSettings(**FAST, irregular_duration_s=120,
                                            irregular_seeds=2), progress=False)
    n = len(calls)
    res = run_site_study(table, out, SiteSettings(**FAST, irregular_duration_s=120),
                         progress=False)
    assert len(calls) == n and res.irregular.simulated == 0
    rec = json.loads((out / "irregular" / "bin000.json").read_text())
    assert rec["variants"]["site_design"]["seeds"] == [1]
    assert {r["seed"] for r in rec["realisations"]} == {1}


def test_real_simulator_on_short_records(monkeypatch, table, tmp_path):
    """The real whole-tank simulator, check valves, 20 s records after its ramp and pilot:
    every bin simulated with both springs, speeds positive and below the regular optimum's
    order (< 1 m/s), the larger sea faster under the same (site) spring, the energy audit
    closed to 1e-6, the site mean sum p_i U_i."""
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", fake_site_solve)
    settings = SiteSettings(**FAST, irregular=False)
    res = run_site_study(table, tmp_path / "o", settings, progress=False)
    irr = run_irregular(res.diagram, tmp_path / "o", bin_study(res.diagram, settings, None, "x"),
                        res.adjustable, res.adjustable_springs, res.adjustable_statuses,
                        res.site_design.c_t_N_m, duration_s=20.0, seeds=1,
                        gamma=settings.gamma, progress=False)
    for f in (irr.adjustable, irr.site_design):
        assert set(f.statuses.values()) == {"ok"}, f.statuses
        assert all(0.0 < u < 1.0 for u in f.speeds.values())
        assert all(0.0 < se < 0.1 * f.speeds[k] for k, se in f.stderr.items())
        p = {f"bin{i:03d}": b.probability for i, b in
             enumerate(b for b in res.diagram.bins if b.status == "sea")}
        assert f.site_mean_m_s == pytest.approx(sum(p[k] * u for k, u in f.speeds.items()),
                                                rel=1e-12)
    # bin000: H_m0 1.2 m; bin001: 0.6 m; the same spring: the larger sea drives it faster
    assert irr.site_design.speeds["bin000"] > irr.site_design.speeds["bin001"]
    assert irr.max_balance_error_rel < 1e-6
    assert irr.simulated == 4
    assert (tmp_path / "o" / "irregular" / "bin001.json").is_file()

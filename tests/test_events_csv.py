"""events.csv: the controller-ready schedule (one row per open interval of one valve).

One cheap optimisation (Case 2, 20 intervals) is written per module; each test copies it when it
damages a file. Every tolerance is the written precision: events.csv, schedule.csv hold 12
significant digits (each instant within 5e-12 of the period of its exact value).
"""
from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.simulation.events import (EVENTS_NAME, NOT_ON_OFF, PERIODIC_COLUMNS,
                                                 TIME_COLUMNS, events_csv_text,
                                                 periodic_events, read_events_csv)
from wave_actuator_ocp.simulation.valves import PhaseSchedule, timing_dicts

#: Two records of one instant written with 12 digits, one re-derived from the other: each is
#: within 5e-12 (of the period, or of 360 deg) of the exact value, a round trip adds one more
#: rounding; 2e-11 bounds the sum with room to spare.
WRITTEN = 2e-11


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("events") / "case2"
    assert main(["optimize", "--case", "2", "--intervals", "20", "--out", str(d)]) == 0
    return d


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _period(d: Path) -> float:
    return float(json.loads((d / "schedule.json").read_text())["period_s"])


def test_events_csv_is_written_listed_and_is_the_timing_of_schedule_json(run_dir):
    data = json.loads((run_dir / "schedule.json").read_text())
    period = data["period_s"]
    with (run_dir / EVENTS_NAME).open(newline="") as fh:
        assert next(csv.reader(fh)) == list(PERIODIC_COLUMNS)
    rows = _rows(run_dir / EVENTS_NAME)
    assert rows, "an on/off optimum opens its valves"
    opens = [float(r["open_s"]) for r in rows]
    assert opens == sorted(opens)
    for r in rows:  # no row wraps: 0 <= open < close <= period
        assert 0.0 <= float(r["open_s"]) < float(r["close_s"]) <= period * (1 + WRITTEN)
    # merged back into arcs, the rows are schedule.json's timing (to the written precision)
    got = timing_dicts(read_events_csv(run_dir / EVENTS_NAME, period), period)
    want = data["timing"]
    assert [t["valve"] for t in got] == [t["valve"] for t in want]
    for g, w in zip(got, want):
        for k in ("open_s", "close_s"):
            assert g[k] == pytest.approx(w[k], abs=WRITTEN * period)
        for k in ("open_deg", "close_deg"):
            assert g[k] == pytest.approx(w[k], abs=WRITTEN * 360.0)
    ev = data["events"]
    assert ev["file"] == EVENTS_NAME and ev["period_s"] == pytest.approx(period, rel=1e-15)
    assert "up-crossing" in ev["phase_reference"] and "crest at 90 deg" in ev["phase_reference"]
    assert EVENTS_NAME in json.loads((run_dir / "run.json").read_text())["files"]


def test_verify_passes_with_events_csv(run_dir, tmp_path):
    d = _copy(run_dir, tmp_path / "ok")
    assert main(["verify", str(d), "--no-surge"]) == 0


def _shift(rows: list[dict], period: float, deg: float, end: str = "close") -> None:
    """The first row opens or (``end``) closes ``deg`` later (time and degrees together)."""
    c = float(rows[0][f"{end}_deg"]) + deg
    rows[0][f"{end}_deg"], rows[0][f"{end}_s"] = f"{c:.12g}", f"{c / 360.0 * period:.12g}"


def _overlap(rows: list[dict], period: float) -> None:
    """A second interval of the first row's valve inside its first one."""
    r = rows[0]
    a = (2 * float(r["open_deg"]) + float(r["close_deg"])) / 3
    b = (float(r["open_deg"]) + 2 * float(r["close_deg"])) / 3
    rows.append({"valve": r["valve"], "open_s": f"{a / 360 * period:.12g}",
                 "close_s": f"{b / 360 * period:.12g}", "open_deg": f"{a:.12g}",
                 "close_deg": f"{b:.12g}"})


def _write_rows(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(PERIODIC_COLUMNS), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


@pytest.mark.parametrize("damage, names", [
    ("shift close by 10 deg", ("events.csv", "schedule.csv")),
    ("overlapping arc", ("events.csv line", "overlap")),
    ("text", ("events.csv line 2 open_s", "finite number")),
    ("third valve", ("events.csv line 2 valve", "outlet, inlet")),
])
def test_a_tampered_events_csv_is_refused_in_one_line(run_dir, tmp_path, capsys, damage, names):
    d = _copy(run_dir, tmp_path / "bad")
    period = _period(d)
    rows = _rows(d / EVENTS_NAME)
    if damage == "shift close by 10 deg":
        _shift(rows, period, 10.0)
    elif damage == "overlapping arc":
        _overlap(rows, period)
    elif damage == "text":
        rows[0]["open_s"] = "soon"
    else:
        rows[0]["valve"] = "bypass"
    _write_rows(d / EVENTS_NAME, rows)
    capsys.readouterr()
    assert main(["verify", str(d), "--no-surge"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(n in err[0] for n in names), err
    assert not (d / "verification.json").exists()  # refused before any simulation


def _speed_and_thrust(d: Path) -> tuple[float, float]:
    """Final speed (m/s) and mean thrust (N) of a simulate run."""
    s = json.loads((d / "summary.json").read_text())
    return float(s["final_speed_m_s"]), float(s["means"]["thrust"])


def test_simulate_from_events_csv_is_simulate_from_schedule_csv(run_dir, tmp_path):
    """Same schedule within the written precision (5e-12 of the period per instant): the
    event-driven simulator's speed after 10 s and mean thrust agree to 1e-8 relative (the
    switching instants' mismatch times an O(1) sensitivity; measured 1e-11);
    an events file that opens the outlet 60 deg later is simulated as it is (its thrust
    differs; moving the outlet's close would not: the plate rests on its stop by then)."""
    got = {}
    for name in ("schedule.csv", EVENTS_NAME):
        out = tmp_path / name
        assert main(["simulate", "--case", "2", "--schedule", str(run_dir / name),
                     "--duration", "10", "--out", str(out)]) == 0
        got[name] = _speed_and_thrust(out)
    assert got[EVENTS_NAME] == pytest.approx(got["schedule.csv"], rel=1e-8)
    d = _copy(run_dir, tmp_path / "edited")
    rows = _rows(d / EVENTS_NAME)
    assert rows[0]["valve"] == "outlet" and float(rows[0]["open_deg"]) == 0.0
    _shift(rows, _period(d), 60.0, "open")
    _write_rows(d / EVENTS_NAME, rows)
    assert main(["simulate", "--case", "2", "--schedule", str(d / EVENTS_NAME),
                 "--duration", "10", "--out", str(tmp_path / "sim_edited")]) == 0
    edited = _speed_and_thrust(tmp_path / "sim_edited")
    assert abs(edited[1] - got[EVENTS_NAME][1]) > 0.1  # N (measured: -2.46 against -1.85)


def _values(text: str) -> list[list]:
    rows = list(csv.reader(text.splitlines()))[1:]
    return [[r[0], *map(float, r[1:])] for r in rows]


def _assert_same_events(a: str, b: str, period: float) -> None:
    va, vb = _values(a), _values(b)
    assert [r[0] for r in va] == [r[0] for r in vb]
    for ra, rb in zip(va, vb):
        assert ra[1:3] == pytest.approx(rb[1:3], abs=WRITTEN * period)
        assert ra[3:] == pytest.approx(rb[3:], abs=WRITTEN * 360.0)


def test_round_trip_of_the_written_events(run_dir):
    period = _period(run_dir)
    text = (run_dir / EVENTS_NAME).read_text()
    again = events_csv_text(periodic_events(read_events_csv(run_dir / EVENTS_NAME, period),
                                            period), periodic=True)
    _assert_same_events(again, text, period)


def test_an_arc_through_theta_zero_is_two_rows_and_reads_back_as_one_arc(tmp_path):
    period = 2.5
    # outlet open from 230 deg through 0 to 57 deg; inlet open from 57 to 230 deg
    sched = PhaseSchedule((0.0, 1.0, 4.0), (1.0, 0.0, 1.0), (0.0, 1.0, 0.0))
    text = events_csv_text(periodic_events(sched, period), periodic=True)
    rows = _values(text)
    assert [r[0] for r in rows] == ["outlet", "inlet", "outlet"]
    assert rows[0][1] == 0.0 and rows[-1][2] == pytest.approx(period, abs=WRITTEN * period)
    assert all(r[2] > r[1] for r in rows)
    p = tmp_path / EVENTS_NAME
    p.write_text(text)
    back = read_events_csv(p, period)
    want = timing_dicts(sched, period)
    got = timing_dicts(back, period)
    assert len(got) == len(want) == 2 and got[0]["close_deg"] < got[0]["open_deg"]
    for g, w in zip(got, want):
        assert [g[k] for k in ("open_s", "close_s")] == pytest.approx(
            [w[k] for k in ("open_s", "close_s")], abs=WRITTEN * period)
    _assert_same_events(events_csv_text(periodic_events(back, period), periodic=True), text,
                        period)


@pytest.mark.parametrize("outlet, rows", [((0.0,), 0), ((1.0,), 1)])
def test_a_valve_shut_or_open_all_period_reads_back(tmp_path, outlet, rows):
    """No row (both valves shut) or one row from 0 to the period (the outlet always open)."""
    sched = PhaseSchedule((0.0,), outlet, (0.0,))
    text = events_csv_text(periodic_events(sched, 2.0), periodic=True)
    assert len(text.splitlines()) == 1 + rows
    (tmp_path / EVENTS_NAME).write_text(text)
    back = read_events_csv(tmp_path / EVENTS_NAME, 2.0)
    assert back.outlet == outlet and back.inlet == (0.0,)


def test_a_periodic_pair_with_a_fractional_opening_says_why_it_has_no_events(run_dir,
                                                                           tmp_path):
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.ocp.schedule_io import read_schedule, write_schedule
    data = json.loads((run_dir / "schedule.json").read_text())
    d = tmp_path / "relaxed"
    d.mkdir()
    (d / EVENTS_NAME).write_text("stale")  # an earlier write's: removed with the new pair
    write_schedule(d, PhaseSchedule((0.0, 3.0), (0.5, 0.0), (0.0, 1.0)), data, samples=24)
    assert not (d / EVENTS_NAME).exists()
    written = json.loads((d / "schedule.json").read_text())
    assert written["events"] is None and written["events_reason"] == NOT_ON_OFF
    read_schedule(d)
    shutil.copy(run_dir / EVENTS_NAME, d / EVENTS_NAME)
    with pytest.raises(InputError, match="events.csv: must be absent"):
        read_schedule(d)


def test_a_schedule_with_fractional_openings_has_no_events(tmp_path):
    sched = PhaseSchedule((0.0, 3.0), (0.5, 0.0), (0.0, 1.0))
    assert periodic_events(sched, 2.0) is None
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    from wave_actuator_ocp.simulation.irregular_io import series_events_record
    text, keys = series_events_record(TimeSchedule([0.0, 1.0], [0.3, 1.0], [1.0, 0.0]), 5.0)
    assert text is None and keys == {"events": None, "events_reason": NOT_ON_OFF}


def test_an_on_off_time_series_gets_events_and_they_are_cross_checked(tmp_path):
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    from wave_actuator_ocp.simulation.irregular_io import check_series_events, \
        series_events_record
    sched = TimeSchedule([0.0, 0.5, 1.25, 2.0], [1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0])
    text, keys = series_events_record(sched, 3.0)
    assert text.splitlines() == [",".join(TIME_COLUMNS), "outlet,0,0.5", "inlet,0.5,1.25",
                                 "outlet,1.25,2", "inlet,2,3"]
    (tmp_path / EVENTS_NAME).write_text(text)
    check_series_events(tmp_path, keys, sched)
    (tmp_path / EVENTS_NAME).write_text(text.replace("outlet,1.25,2", "outlet,1.25,2.1"))
    with pytest.raises(InputError, match="events.csv.*schedule.csv"):
        check_series_events(tmp_path, keys, sched)


def test_the_non_causal_optimum_is_on_off_and_writes_its_events(tmp_path):
    """The window openings are rounded to on/off: every opening of schedule.csv is 0 or 1,
    events.csv holds its open intervals, and verify re-simulates and cross-checks them."""
    out = tmp_path / "nc"
    assert main(["optimize", "--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--seed", "2",
                 "--duration", "10", "--ramp", "5", "--pilot", "5", "--start-policy",
                 "paper-rule", "--tank", "quasi-steady", "--out", str(out)]) == 0
    rows = _rows(out / "schedule.csv")
    openings = np.array([[float(r["outlet_open"]), float(r["inlet_open"])] for r in rows])
    assert set(np.unique(openings)) <= {0.0, 1.0}
    assert (out / EVENTS_NAME).is_file()
    data = json.loads((out / "schedule.json").read_text())
    assert data["events"]["file"] == EVENTS_NAME and "events_reason" not in data
    tries = [t for w in data["solver"]["window_reports"] for t in w["tries"]]
    assert tries and all("relaxed_value_gain_m" in t for t in tries if t["success"])
    assert main(["verify", str(out)]) == 0


def test_the_reference_pages_state_the_columns_and_the_phase_reference():
    docs = Path(__file__).resolve().parents[1] / "docs"
    formats, model = ((docs / n).read_text("utf-8") for n in ("formats.md", "model.md"))
    for text in (formats, model):
        assert ",".join(PERIODIC_COLUMNS) in text and "up-crossing" in text
        assert NOT_ON_OFF in text
    assert ",".join(TIME_COLUMNS) in formats


def test_an_arc_through_zero_written_as_two_rows_is_one_arc_again(tmp_path):
    """An arc through theta = 0 is two rows, the second closing at the period; written to 12
    digits that close lands within 1e-12 of the period, not on it. Read back it is the
    period's end, so the two rows are one arc of schedule.json's timing again (the whole
    tank's Case 2 optimum opens its inlet so), and no sliver of a closed valve is left at the
    end of the period."""
    from wave_actuator_ocp.simulation.events import periodic_events
    period = 3.013282107467859  # not a round number: its close is rounded when written
    sched = PhaseSchedule((0.0, 0.2331, 2.3846, 3.1963), (1.0, 1.0, 1.0, 0.0),
                          (1.0, 0.0, 1.0, 1.0))
    events = periodic_events(sched, period)
    assert [e.valve for e in events].count("inlet") == 2  # the wrapping arc: two rows
    path = tmp_path / EVENTS_NAME
    path.write_text(events_csv_text(events, True))
    back = read_events_csv(path, period)
    assert back.start[-1] < 6.0  # no breakpoint a rounding below 2 pi
    got, want = timing_dicts(back, period), timing_dicts(sched, period)
    assert [t["valve"] for t in got] == [t["valve"] for t in want] == ["outlet", "inlet"]
    for g, w in zip(got, want):
        for k in ("open_s", "close_s"):
            assert g[k] == pytest.approx(w[k], abs=WRITTEN * period)

"""Sweep engine with a fake optimiser: rows, statuses, warm starts, resume after crashes."""
from __future__ import annotations

import io
import json
import math

import pytest

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies.matrix import COLUMNS, read_matrix
from wave_actuator_ocp.studies.store import ResultStore
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep

from sweep_fakes import fake_solve

HEIGHTS = [0.5, 0.75, 1.0, 1.75]
FREQS = [0.2, 0.4]  # H = 1.75 m at 0.4 Hz breaks (lambda = 9.76 m)


def _study():
    return study_from_grid(HEIGHTS, FREQS, name="fake")


def _keys(rows):
    return [r["key"] for r in rows]


def test_rows_statuses_and_folders(tmp_path, monkeypatch) -> None:
    s = _study()
    log = tmp_path.parent / f"{tmp_path.name}-calls.log"
    monkeypatch.setenv("SWEEP_FAKE_LOG", str(log))
    summ = run_sweep(s, tmp_path, fake_solve, progress=False)
    calls = log.read_text().split()
    # every failed solve retried exactly once the other way (cold <-> warm); errors are not
    assert calls.count("H0.750_f0.200") == calls.count("H0.500_f0.200") == 2
    assert calls.count("H1.750_f0.200") == 1 and calls.count("H1.000_f0.200") == 1
    assert not json.loads((tmp_path / "H0.750_f0.200" / "row.json").read_text()).get(
        "retry_pending")
    rows = read_matrix(tmp_path / "matrix.csv")
    assert _keys(rows) == [p.key for p in s.sea_points]  # study order, no duplicates
    by = {r["key"]: r for r in rows}
    assert by["H1.750_f0.400"]["status"] == "breaking"
    assert by["H1.750_f0.200"]["status"] == "error"
    assert "crashed" in by["H1.750_f0.200"]["message"]
    assert by["H0.750_f0.200"]["status"] == "Infeasible_Problem_Detected"
    ok = by["H1.000_f0.400"]
    assert ok["status"] == "optimal" and ok["verified"] is True
    assert ok["cruise_speed_m_s"] == pytest.approx(0.5)
    assert math.isnan(by["H0.750_f0.400"]["cruise_speed_m_s"])
    assert summ.statuses == {"optimal": 4, "Infeasible_Problem_Detected": 2, "error": 1,
                             "breaking": 1}
    assert (tmp_path / "H1.000_f0.400" / "schedule.csv").exists()
    assert json.loads((tmp_path / "H1.750_f0.400" / "row.json").read_text())["status"] \
        == "breaking"
    # continuation: one successful cold start, the rest warm from a neighbour; the cold
    # failure at H = 0.5 m was retried warm and succeeded
    solved = [r for r in rows if r["status"] == "optimal"]
    assert sum(not r["warm_started"] for r in solved) == 1
    assert by["H0.500_f0.200"]["status"] == "optimal" and by["H0.500_f0.200"]["warm_started"]
    assert set(rows[0].keys()) == set(COLUMNS)


def test_rerun_is_a_no_op_and_retry_failed(tmp_path, monkeypatch) -> None:
    s = _study()
    run_sweep(s, tmp_path, fake_solve, progress=False)
    before = (tmp_path / "matrix.csv").read_text()
    log = tmp_path.parent / f"{tmp_path.name}-calls.log"
    monkeypatch.setenv("SWEEP_FAKE_LOG", str(log))
    summ = run_sweep(s, tmp_path, fake_solve, progress=False)
    assert summ.solved == 0 and not log.exists()
    assert (tmp_path / "matrix.csv").read_text() == before
    run_sweep(s, tmp_path, fake_solve, progress=False, retry_failed=True)
    # the failures are redone (H = 0.75 m fails warm, then once more cold); errors once
    assert sorted(log.read_text().split()) == ["H0.750_f0.200"] * 2 + ["H0.750_f0.400"] * 2 \
        + ["H1.750_f0.200"]
    assert _keys(read_matrix(tmp_path / "matrix.csv")) == [p.key for p in s.sea_points]


class _CrashBeforeRename(ResultStore):
    count = 0

    def _before_rename(self, tmp) -> None:
        type(self).count += 1
        if type(self).count == 3:
            raise KeyboardInterrupt("simulated kill between folder write and rename")


class _CrashBeforeMatrix(ResultStore):
    count = 0

    def _before_matrix(self) -> None:
        type(self).count += 1
        if type(self).count == 4:
            raise KeyboardInterrupt("simulated kill between rename and matrix rewrite")


@pytest.mark.parametrize("store_cls", [_CrashBeforeRename, _CrashBeforeMatrix])
def test_resume_after_simulated_crash(tmp_path, monkeypatch, store_cls) -> None:
    s = _study()
    with pytest.raises(KeyboardInterrupt):
        run_sweep(s, tmp_path, fake_solve, progress=False, store_cls=store_cls)
    committed = {p.name for p in tmp_path.iterdir()
                 if (p / "row.json").exists() and not p.name.startswith(".")}
    finished = {k for k in committed
                if not json.loads((tmp_path / k / "row.json").read_text()).get("retry_pending")}
    in_matrix = set(_keys(read_matrix(tmp_path / "matrix.csv")))
    assert in_matrix <= committed
    if store_cls is _CrashBeforeMatrix:
        assert len(committed - in_matrix) == 1  # matrix lags one folder behind
    log = tmp_path.parent / f"{tmp_path.name}-calls.log"
    monkeypatch.setenv("SWEEP_FAKE_LOG", str(log))
    run_sweep(s, tmp_path, fake_solve, progress=False)
    redone = set(log.read_text().split())
    assert not redone & finished  # finished sea states kept (a pending warm retry is redone)
    rows = read_matrix(tmp_path / "matrix.csv")
    assert _keys(rows) == [p.key for p in s.sea_points]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".wave-ocp-")]
    fresh = tmp_path.parent / f"{tmp_path.name}-fresh"
    run_sweep(s, fresh, fake_solve, progress=False)
    ignore = {"wall_time_s", "warm_started", "iterations"}
    strip = [{k: v for k, v in r.items() if k not in ignore} for r in rows]
    ref = [{k: v for k, v in r.items() if k not in ignore}
           for r in read_matrix(fresh / "matrix.csv")]
    assert json.dumps(strip, default=str) == json.dumps(ref, default=str)


def test_changed_settings_rejected(tmp_path) -> None:
    run_sweep(_study(), tmp_path, fake_solve, progress=False)
    other = study_from_grid(HEIGHTS, FREQS, name="fake", intervals=50)
    with pytest.raises(InputError) as ei:
        run_sweep(other, tmp_path, fake_solve, progress=False)
    assert ei.value.field == "out" and "intervals" in str(ei.value)


def test_progress_plain_and_tty(tmp_path) -> None:
    buf = io.StringIO()
    run_sweep(_study(), tmp_path / "a", fake_solve, stream=buf, tty=False)
    lines = buf.getvalue().splitlines()
    assert len(lines) == 8 and lines[-1].startswith("[8/8]") and "ETA" in lines[-1]
    buf = io.StringIO()
    run_sweep(_study(), tmp_path / "b", fake_solve, stream=buf, tty=True)
    out = buf.getvalue()
    assert "\r[" in out and "ETA" in out and "8/8 100%" in out


def test_timeout_row(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("SWEEP_FAKE_SLEEP", "5")
    s = study_from_grid([1.0], [0.2], name="slow")
    summ = run_sweep(s, tmp_path, fake_solve, progress=False, timeout_s=0.2)
    assert summ.wall_time_s < 3
    row = read_matrix(tmp_path / "matrix.csv")[0]
    assert row["status"] == "timeout" and "0.2 s" in row["message"]

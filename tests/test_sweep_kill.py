"""SIGKILL a real sweep process at several moments; rerunning must lose, corrupt or duplicate
nothing, and must not redo committed sea states."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from wave_actuator_ocp.studies.matrix import read_matrix
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep

from sweep_fakes import fake_solve

HEIGHTS = [0.25, 0.5, 0.75, 1.0, 1.25, 1.5]
FREQS = [0.2, 0.3]
ROOT = Path(__file__).resolve().parents[1]
SCRIPT = f"""
import sys
sys.path[:0] = [{str(ROOT / 'tests')!r}]
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep
from sweep_fakes import fake_solve
run_sweep(study_from_grid({HEIGHTS!r}, {FREQS!r}, name="kill"), sys.argv[1], fake_solve,
          progress=False)
"""


def _check_consistent(out: Path) -> set[str]:
    """Every committed folder complete; matrix parses, is duplicate-free and <= folders.
    Returns the finished keys."""
    committed = set()
    for p in out.iterdir():
        if p.is_dir() and not p.name.startswith("."):
            row = json.loads((p / "row.json").read_text())
            assert row["key"] == p.name
            if row["status"] == "optimal":
                assert (p / "schedule.csv").read_bytes().startswith(b"time_s")
                assert json.loads((p / "schedule.json").read_text())["cruise_speed_m_s"] > 0
            if not row.get("retry_pending"):  # a cold failure waiting for its warm retry
                committed.add(p.name)
    if (out / "matrix.csv").exists():
        keys = [r["key"] for r in read_matrix(out / "matrix.csv")]
        folders = {p.name for p in out.iterdir() if p.is_dir() and not p.name.startswith(".")}
        assert len(keys) == len(set(keys)) and set(keys) <= folders
    return committed


def test_sigkill_and_resume(tmp_path) -> None:
    out, log = tmp_path / "out", tmp_path / "calls.log"
    env = {**os.environ, "SWEEP_FAKE_SLEEP": "0.06", "SWEEP_FAKE_LOG": str(log)}
    kills = 0
    for delay in (0.35, 0.55, 0.75):
        proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)], env=env)
        t0 = time.monotonic()
        while not (out / "matrix.csv").exists() and time.monotonic() - t0 < 20:
            time.sleep(0.01)
        time.sleep(delay)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
        _check_consistent(out)
    assert kills >= 2
    committed = _check_consistent(out)
    calls_before = log.read_text().split()
    n_before = len(calls_before)
    os.environ.pop("SWEEP_FAKE_SLEEP", None)
    run_sweep(study_from_grid(HEIGHTS, FREQS, name="kill"), out, fake_solve, progress=False)
    calls = log.read_text().split()
    assert not set(calls[n_before:]) & committed  # committed results are kept, not redone
    # each sea state once, plus the in-flight ones at each kill and the warm retries of
    # cold failures (H = 0.5 and 0.75 m in the fake)
    assert len(calls) <= len(HEIGHTS) * len(FREQS) + kills + 4
    rows = read_matrix(out / "matrix.csv")
    study = study_from_grid(HEIGHTS, FREQS, name="kill")
    assert [r["key"] for r in rows] == [p.key for p in study.sea_points]
    assert not [p for p in out.iterdir() if p.name.startswith(".")]

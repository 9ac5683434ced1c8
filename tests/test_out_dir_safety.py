"""An output directory is the toolkit's only where its files are: foreign files survive every
run, a directory in use is locked (a second run is refused, naming the holder; a dead
holder's lock is taken over), a sweep's folders are refused to other commands, a refused
sweep writes nothing, and every file's mode honours the umask."""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.result_dir import (LOCK_FILE, atomic_write, hold_lock, is_incomplete,
                                          prepare_out, read_manifest, run_scope, staged_run)
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep

from sweep_fakes import fake_solve

ROOT = Path(__file__).resolve().parents[1]
GRID = ([1.0, 1.25], [0.2, 0.3])  # every sea state solves at once in the fake


def _study(name: str = "safety"):
    return study_from_grid(*GRID, name=name, hydrodynamics="paper")  # no BEM data to read


def _no_solve(monkeypatch) -> None:
    import wave_actuator_ocp.ocp.optimize as opt
    monkeypatch.setattr(opt, "optimize", lambda *a, **k: pytest.fail("solved before refusing"))


def _one_line(capsys, field: str = "out") -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {field}: must be"), err
    return err[0]


def _tree(d: Path) -> dict[str, bytes | None]:
    """Every entry under ``d`` with its bytes (None for folders)."""
    return {str(p.relative_to(d)): (None if p.is_dir() else p.read_bytes())
            for p in sorted(d.rglob("*"))}


def _foreign(d: Path) -> dict[str, bytes | None]:
    """Files and folders a user might keep in a directory, some named like our leftovers."""
    d.mkdir(parents=True, exist_ok=True)
    (d / "notes.txt").write_text("mine\n")
    for folder in (".tmp-mine", ".trash-mine", ".wave-ocp-tmp-without-marker"):
        (d / folder).mkdir()
        (d / folder / "x.txt").write_text("mine\n")
    (d / ".notes.123.tmp").write_text("mine\n")
    return _tree(d)


# ------------------------------------------------------------------ 1. foreign files survive
def test_optimize_refuses_files_named_like_its_results_that_are_not_its_own(
        tmp_path, capsys, monkeypatch):
    u = tmp_path / "U"
    u.mkdir()
    (u / "summary.json").write_text("notes\n")
    (u / ".tmp-mine").mkdir()
    before = _tree(u)
    _no_solve(monkeypatch)
    assert main(["optimize", "--case", "2", "--out", str(u)]) == 2
    assert "summary.json" in _one_line(capsys)
    assert _tree(u) == before  # nothing added, nothing removed (no lock file left)


def test_staged_runs_leave_every_file_they_did_not_write(tmp_path):
    d = tmp_path / "D"
    before = _foreign(d)
    for text in ("1", "2"):
        with staged_run(d, "optimize") as tmp:
            (tmp / "schedule.csv").write_text(text)
    with staged_run(d, "optimize") as tmp:
        (tmp / "failed.json").write_text("{}")
    after = _tree(d)
    assert {k: v for k, v in after.items() if k in before} == before
    assert sorted(set(after) - set(before)) == ["failed.json", "run.json"]
    assert read_manifest(d)["files"] == ["failed.json"]


def test_a_sweep_leaves_every_file_it_did_not_write(tmp_path):
    d = tmp_path / "S"
    before = _foreign(d)
    run_sweep(_study(), d, fake_solve, progress=False)
    run_sweep(_study(), d, fake_solve, progress=False, retry_failed=True)  # resumed
    after = _tree(d)
    assert {k: v for k, v in after.items() if k in before} == before
    assert not [k for k in after if k.startswith(".wave-ocp-") and k not in before
                and "/" not in k]


@pytest.mark.parametrize("name", ["report.md", "matrix.csv", "cruise_speed_m_s.png"])
def test_a_sweep_refuses_files_named_like_its_results(tmp_path, name):
    d = tmp_path / "S"
    d.mkdir()
    (d / name).write_text("mine\n")
    with pytest.raises(InputError, match=name.replace(".", r"\.")):
        run_sweep(_study(), d, fake_solve, progress=False)
    assert _tree(d) == {name: b"mine\n"}


def test_a_sweep_does_not_replace_a_foreign_folder_named_like_a_sea_state(tmp_path):
    d = tmp_path / "S"
    key = _study().sea_points[0].key
    (d / key).mkdir(parents=True)
    (d / key / "mine.txt").write_text("mine\n")
    with pytest.raises(InputError, match=key):
        run_sweep(_study(), d, fake_solve, progress=False)
    assert (d / key / "mine.txt").read_text() == "mine\n"


def test_an_interrupted_swap_is_completed_by_the_next_run(tmp_path, monkeypatch):
    d = tmp_path / "D"
    d.mkdir()
    (d / "notes.txt").write_text("mine\n")
    with staged_run(d, "optimize") as tmp:
        (tmp / "schedule.csv").write_text("1")
        (tmp / "schedule.json").write_text("1")
    real, calls = os.rename, []

    def dies_on_third(src, dst):  # the swap: two old files out, then the first new one in
        calls.append(src)
        if len(calls) == 3:
            raise KeyboardInterrupt("killed during the swap")
        real(src, dst)
    monkeypatch.setattr(os, "rename", dies_on_third)
    with pytest.raises(KeyboardInterrupt):
        with staged_run(d, "optimize") as tmp:
            (tmp / "schedule.csv").write_text("2")
            (tmp / "solution.csv").write_text("2")
    monkeypatch.setattr(os, "rename", real)
    assert is_incomplete(d) and not (d / "run.json").exists()
    with run_scope():
        prepare_out(d, command="optimize")  # completes the interrupted run's swap
    assert read_manifest(d)["files"] == ["schedule.csv", "solution.csv"]
    assert sorted(p.name for p in d.iterdir()) == ["notes.txt", "run.json", "schedule.csv",
                                                   "solution.csv"]
    assert (d / "schedule.csv").read_text() == (d / "solution.csv").read_text() == "2"


# ------------------------------------------------------------------ 2. one run at a time
HOLDER = """
import sys
from wave_actuator_ocp.result_dir import prepare_out
prepare_out(sys.argv[1], command="optimize")
print("held", flush=True)
sys.stdin.read()
"""


def test_a_second_run_is_refused_and_a_dead_holders_lock_is_taken_over(
        tmp_path, capsys, monkeypatch):
    d = tmp_path / "D"
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(d)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        _no_solve(monkeypatch)
        assert main(["optimize", "--case", "2", "--out", str(d)]) == 2
        line = _one_line(capsys)
        assert f"pid {proc.pid} on {socket.gethostname()}" in line and "since 20" in line
        with pytest.raises(InputError, match=f"pid {proc.pid}"):
            with staged_run(d, "optimize") as tmp:
                (tmp / "schedule.csv").write_text("x")
        proc.kill()  # SIGKILL: the lock file stays, the OS lock goes with the process
        proc.wait(timeout=10)
        assert json.loads((d / LOCK_FILE).read_text())["pid"] == proc.pid
        with staged_run(d, "optimize") as tmp:
            (tmp / "schedule.csv").write_text("x")
        assert (d / "schedule.csv").read_text() == "x" and not (d / LOCK_FILE).exists()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


SWEEP = f"""
import sys
sys.path[:0] = [{str(ROOT / 'tests')!r}]
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep
from sweep_fakes import fake_solve
run_sweep(study_from_grid(*{GRID!r}, name="safety", hydrodynamics="paper"), sys.argv[1],
          fake_solve, progress=False)
"""


def test_a_second_sweep_into_a_running_sweeps_directory_is_refused(tmp_path):
    d, log, study = tmp_path / "S", tmp_path / "calls.log", _study()
    env = {**os.environ, "SWEEP_FAKE_SLEEP": "0.15", "SWEEP_FAKE_LOG": str(log)}
    proc = subprocess.Popen([sys.executable, "-c", SWEEP, str(d)], env=env)
    try:
        t0 = time.monotonic()
        while not (d / "matrix.csv").exists() and time.monotonic() - t0 < 20:
            time.sleep(0.01)
        with pytest.raises(InputError, match=f"in use by .*pid {proc.pid}"):
            run_sweep(study, d, fake_solve, progress=False)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    calls = log.read_text().split()
    assert sorted(calls) == sorted(p.key for p in study.sea_points)  # each solved once
    assert not (d / LOCK_FILE).exists()


def test_another_thread_of_the_process_is_refused(tmp_path):
    d = tmp_path / "D"
    d.mkdir()
    from lock_helpers import held_by_another_thread
    with held_by_another_thread(d, "optimize"):
        with pytest.raises(InputError, match=f"pid {os.getpid()}"):
            with staged_run(d, "optimize"):
                pass
    with staged_run(d, "optimize") as tmp:  # free again once the thread's scope ended
        (tmp / "schedule.csv").write_text("x")


def test_the_sweep_command_holds_its_directory_until_the_report_is_written(
        tmp_path, monkeypatch):
    import fcntl

    import wave_actuator_ocp.studies.report as report
    import wave_actuator_ocp.studies.solver as solver
    monkeypatch.setattr(solver, "solve_one", fake_solve)
    real, seen = report.write_report, []

    def checked(out_dir, study=None):
        fd = os.open(Path(out_dir) / LOCK_FILE, os.O_RDWR)
        try:
            with pytest.raises(BlockingIOError):
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        finally:
            os.close(fd)
        seen.append(out_dir)
        return real(out_dir, study)
    monkeypatch.setattr(report, "write_report", checked)
    d = tmp_path / "S"
    assert main(["sweep", "--heights", "1,1.25", "--frequencies", "0.2", "--workers", "1",
                 "--out", str(d)]) == 0
    assert seen and (d / "report.md").is_file() and not (d / LOCK_FILE).exists()


# ------------------------------------------------------------------ 3. a sweep's folders
def test_other_commands_refuse_a_sweeps_folders(tmp_path, capsys, monkeypatch):
    s = tmp_path / "S"
    run_sweep(_study(), s, fake_solve, progress=False)
    key, pending = (s / p.key for p in _study().sea_points[:2])
    shutil.rmtree(pending)  # a sea state the sweep has not committed yet
    before = _tree(s)
    _no_solve(monkeypatch)
    for argv in (["optimize", "--case", "2", "--out", str(key)],
                 ["simulate", "--case", "2", "--out", str(key)],
                 ["optimize", "--case", "2", "--out", str(pending)]):
        assert main(argv) == 2
        assert "sweep" in _one_line(capsys)
    for d in (key, pending):
        with pytest.raises(InputError, match="sweep"):
            run_sweep(_study("other"), d, fake_solve, progress=False)
    assert _tree(s) == before


# ------------------------------------------------------------------ 6. a refused sweep
def test_a_refused_dask_sweep_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("wave_actuator_ocp.studies.executors.DASK_TIMEOUT_S", 0.5)
    empty = tmp_path / "E"
    empty.mkdir()
    for out in (tmp_path / "S", empty):
        for extra in (["--heights", "1", "--frequencies", "0.2"],
                      ["--spectrum", "jonswap", "--hs", "1", "--te", "5"]):
            assert main(["sweep", *extra, "--dask", "tcp://127.0.0.1:9", "--out",
                         str(out)]) == 2
            _one_line(capsys, "dask")
            assert not (tmp_path / "S").exists() and list(empty.iterdir()) == []
    with pytest.raises(InputError, match="dask"):
        run_sweep(_study(), tmp_path / "A", fake_solve, progress=False,
                  dask="tcp://127.0.0.1:9")
    monkeypatch.setitem(sys.modules, "distributed", None)  # Dask not installed
    with pytest.raises(InputError, match="dask: must be available"):
        run_sweep(_study(), tmp_path / "A", fake_solve, progress=False, dask="local")
    assert not (tmp_path / "A").exists()


# ------------------------------------------------------------------ 14. the umask
@pytest.mark.parametrize("umask", [0o002, 0o027])
def test_every_writer_honours_the_umask(tmp_path, umask):
    from wave_actuator_ocp.simulation.irregular_io import (write_irregular_outputs,
                                                           write_json, write_text_atomic)
    n = 64
    res = SimpleNamespace(
        summary={"mean_speed_m_s": 0.1}, speed_window=np.full(n, 0.1), dt=0.05,
        t=np.arange(n) * 0.05,
        outputs={k: np.zeros(n) for k in ("zeta", "z", "zt", "Fw", "p", "Q_out", "Q_in",
                                          "thrust", "resistance", "speed", "x", "u_out",
                                          "u_in")})
    comps = SimpleNamespace(frequency_hz=[0.2], amplitude_m=[0.5], phase_rad=[0.0],
                            direction_deg=[180.0])
    old = os.umask(umask)
    try:
        d = tmp_path / "irregular"
        write_irregular_outputs(res, comps, d, plot=False)
        write_text_atomic(d / "schedule.csv", "time_s,phase_deg,outlet_open,inlet_open\n")
        write_json(d / "policy.json", {"a": 1.0})
        atomic_write(d / "other.txt", "x")
        with staged_run(tmp_path / "run", "optimize") as tmp:
            (tmp / "schedule.csv").write_text("x")
        run_sweep(_study(), tmp_path / "sweep", fake_solve, progress=False)
    finally:
        os.umask(old)
    files = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert len(files) > 10 and {p.name for p in (d / "sea.csv", d / "summary.json")} <= \
        {p.name for p in files}
    modes = {str(p.relative_to(tmp_path)): oct(p.stat().st_mode & 0o777) for p in files}
    assert modes == {k: oct(0o666 & ~umask) for k in modes}


@pytest.mark.parametrize("text", ["[" * 100000 + "]" * 100000, "\xff not utf-8", "1" * 5000])
def test_damaged_bookkeeping_files_are_damaged_not_a_crash(tmp_path, text):
    """run.json, a lock's holder file, a study.json and a row.json that are deeply nested,
    not UTF-8 or a 5000-digit number read as missing (None), never as a traceback."""
    from wave_actuator_ocp.result_dir import (LOCK_FILE, MANIFEST, is_sea_state_folder,
                                              read_lock_info, read_manifest)
    raw = text.encode("latin-1")
    (tmp_path / MANIFEST).write_bytes(raw)
    (tmp_path / LOCK_FILE).write_bytes(raw)
    (tmp_path / "study.json").write_bytes(raw)
    (tmp_path / "H1.000_f0.300").mkdir()
    assert read_manifest(tmp_path) is None and read_lock_info(tmp_path) is None
    assert not is_sea_state_folder(tmp_path / "H1.000_f0.300")


@contextlib.contextmanager
def _held_by_another_thread(d, command: str):
    """``d`` locked by another thread (another run, as far as the lock goes) meanwhile."""
    from wave_actuator_ocp.result_dir import release_lock
    held, done = threading.Event(), threading.Event()

    def holder():
        hold_lock(d, command)
        held.set()
        done.wait(30)
        release_lock(d)
    t = threading.Thread(target=holder)
    t.start()
    try:
        assert held.wait(10)
        yield
    finally:
        done.set()
        t.join()


def test_verify_holds_the_directory_from_its_first_read(tmp_path, capsys):
    """verify reads a run, simulates it and adds verification.json: a run that holds the
    directory meanwhile makes it refuse at once (before reading), naming the holder, so a
    verification is never attached to a schedule it did not read."""
    d = tmp_path / "run"
    d.mkdir()
    with _held_by_another_thread(d, "optimize"):
        assert main(["verify", str(d)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "in use" in err[0], err


@pytest.mark.parametrize("spectral", [False, True])
def test_ablate_refuses_what_is_not_its_own(tmp_path, capsys, spectral):
    """ablate writes through the staged, locked run of every command: an existing file as
    --out, a user's report.md and a sweep's directory are refused with one line (exit 2)
    before any solve, and the user's file is unchanged."""
    from wave_actuator_ocp.cli import main
    sea = (["--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--duration", "20"] if spectral
           else ["--case", "2", "--intervals", "20"])
    afile = tmp_path / "afile"
    afile.write_text("mine")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "report.md").write_text("my notes")
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "study.json").write_text("{}")
    for out in (afile, mine, sweep):
        assert main(["ablate", *sea, "--out", str(out)]) == 2, out
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("wave-ocp: error: out"), err
    assert (mine / "report.md").read_text() == "my notes" and afile.read_text() == "mine"


def test_the_main_job_never_removes_a_directory_another_run_holds(tmp_path, capsys):
    """The main job recomputes a stale part by removing its directory: while another run
    (a user's sweep) holds that directory, it is refused with one line (exit 2) and the
    directory is untouched; two main jobs into one --out are refused the same way."""
    from wave_actuator_ocp.studies.main_job import main
    part = tmp_path / "paper_cases"
    part.mkdir()
    (part / "study.json").write_text("{}")  # a sweep's, of another fingerprint
    for locked in (part, tmp_path):
        with _held_by_another_thread(locked, "sweep"):
            assert main(["--out", str(tmp_path), "--no-reproduction"]) == 2
            err = capsys.readouterr().err.strip().splitlines()
            assert len(err) == 1 and "in use" in err[0], err
            assert (part / "study.json").read_text() == "{}"

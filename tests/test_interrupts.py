"""Time limits and interrupts: a passed limit is a ``timeout`` row, Ctrl-C and SIGTERM stop
every command at once with one line and exit 130 / 143, and pool workers die with their
parent. Nothing is ever raised inside a CasADi call (CasADi would swallow it)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from wave_actuator_ocp import limits
from wave_actuator_ocp.limits import TaskTimeout, time_limit
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_task
from wave_actuator_ocp.studies.tasks import Outcome, Task

BIN = Path(sys.executable).with_name("wave-ocp")
ENV = {**os.environ, "MPLBACKEND": "Agg"}
linux_only = pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs /proc")


@pytest.fixture(scope="module")
def relaxed():
    """Paper Case 2's relaxed NLP at 20 intervals, ready to solve (solver created), and the
    wall time (s) and iterations of its solve without a limit."""
    from wave_actuator_ocp.models import PAPER_CASES, regular_wave
    from wave_actuator_ocp.ocp.config import OcpConfig
    from wave_actuator_ocp.ocp.points import point_model
    from wave_actuator_ocp.ocp.solve import (analytic_guess, bounds_and_guess,
                                             fill_running_sum, nlp_parameters,
                                             scalar_decisions)
    from wave_actuator_ocp.ocp.transcription import get_nlp
    from wave_actuator_ocp.simulation.valves import PhaseSchedule
    from dataclasses import replace

    from wave_actuator_ocp.models.hull import bem_hull
    case = PAPER_CASES[2]
    # on the bare hull: an NLP that converges cold from the analytic guess in ~1 s
    boat = replace(case.boat, hull=bem_hull("default"))
    sea, cfg = regular_wave(case.sea), OcpConfig(intervals=20)
    nlp = get_nlp(point_model(boat, "consistent"), ((20, None),), cfg.degree, cfg.scheme,
                  cfg.objective, False)
    p = nlp_parameters(boat, sea, cfg)
    guess = analytic_guess(boat, sea, 0.3, boat.tank.stiffness, boat.tank.nozzle_radius,
                           PhaseSchedule.paper_rule())
    lbx, ubx, x0 = bounds_and_guess(nlp, scalar_decisions(boat, sea, cfg, 0.3, False), guess)
    args = (p, lbx, ubx, fill_running_sum(nlp, x0, p), 0.0)

    def solve():
        return nlp.solve(*args, max_iter=1000, tol=1e-8)
    times = []
    for _ in range(2):  # the shorter: the first solve of a solver is the slower
        t0 = time.perf_counter()
        full = solve()
        times.append(time.perf_counter() - t0)
    assert full.success
    return nlp, solve, min(times), full.iterations


def _stats(nlp) -> dict:
    return nlp.solver(False, 1000, 1e-8).stats()


def test_limit_passing_in_an_ipopt_solve_is_a_timeout_row(relaxed):
    """The limit passes while IPOPT iterates: IPOPT stops itself at its next iteration and
    the task is a ``timeout`` row (it was ``NonIpopt_Exception_Thrown``, the work going on)."""
    nlp, solve, full_s, full_iter = relaxed
    study = study_from_grid([1.25], [0.3], name="limit")
    limit = full_s / 5

    def solve_one(task: Task) -> Outcome:
        sol = solve()
        return Outcome({"status": "optimal" if sol.success else sol.status})
    out = run_task(solve_one, Task(study.sea_points[0], study, timeout_s=limit))
    assert out.row["status"] == "timeout", out.row
    assert f"{limit:g} s" in out.row["message"]
    st = _stats(nlp)
    assert st["return_status"] == "User_Requested_Stop" and st["iter_count"] < full_iter
    # stopped within an IPOPT iteration of the limit; 1 s: a loaded machine's scheduling
    assert out.row["wall_time_s"] < limit + 1.0


def test_limit_in_a_thread_stops_the_solve(relaxed):
    """Outside the main thread (no timer there: Dask threads) the solve stops too."""
    nlp, solve, full_s, full_iter = relaxed
    caught: list[BaseException] = []

    def work() -> None:
        try:
            with time_limit(full_s / 5):
                solve()
        except TaskTimeout as exc:
            caught.append(exc)
    t = threading.Thread(target=work)
    t.start()
    t.join(30)
    assert caught and _stats(nlp)["iter_count"] < full_iter


class _PythonInCasadi(ca.Callback):
    """A CasADi Function whose evaluation runs Python (``event`` meanwhile): the place where
    an exception raised by a signal handler used to be swallowed by CasADi."""

    def __init__(self, event) -> None:
        ca.Callback.__init__(self)
        self.event, self.done = event, False
        self.construct("python_in_casadi", {})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def eval(self, arg):
        self.event()
        self.done = True
        return [2.0 * arg[0]]


def test_a_limit_passing_inside_casadi_is_raised_after_the_call():
    f = _PythonInCasadi(lambda: time.sleep(0.3))  # the timer fires during the sleep
    t0 = time.perf_counter()
    with pytest.raises(TaskTimeout), time_limit(0.05):
        f(3.0)
    assert f.done and time.perf_counter() - t0 < 2.0  # 0.3 s sleep + a loaded machine


def test_ctrl_c_inside_casadi_is_raised_after_the_call():
    f = _PythonInCasadi(lambda: os.kill(os.getpid(), signal.SIGINT) or sum(range(10000)))
    with limits.interrupt_handlers():
        with pytest.raises(KeyboardInterrupt):
            f(3.0)
        assert f.done and limits.received() == signal.SIGINT
    assert limits.received() is None  # the handlers are the caller's again


def test_ctrl_c_during_ipopt_stops_it(relaxed):
    nlp, solve, full_s, full_iter = relaxed
    timer = threading.Timer(full_s / 5, os.kill, (os.getpid(), signal.SIGINT))
    with limits.interrupt_handlers():
        timer.start()
        try:
            with pytest.raises(KeyboardInterrupt):
                solve()
        finally:  # never a signal after the block: it would stop the test session
            timer.cancel()
            try:
                timer.join()
            except KeyboardInterrupt:  # pragma: no cover - the solve was faster
                pass
    assert _stats(nlp)["iter_count"] < full_iter


def test_a_failing_ablation_row_is_a_labelled_row(tmp_path, monkeypatch):
    """Any exception of one row (here the one the timer used to cause inside CasADi) is that
    row's status; the others and the report are written."""
    from types import SimpleNamespace

    import wave_actuator_ocp.ocp.optimize as ocp_optimize
    import wave_actuator_ocp.studies.ablation as ablation
    from wave_actuator_ocp.models import PAPER_CASES
    calls = iter(range(100))

    def fake(boat, sea, cfg, warm_start=None):
        if next(calls) == 2:
            raise SystemError("<function DM.__array__> returned a result with an exception "
                              "set")
        return SimpleNamespace(success=True, schedule=object(), status="Solve_Succeeded",
                               cruise_speed_m_s=0.5, c_t=1e6, absorbed_power_W=100.0,
                               iterations=7, trajectory={"zt": np.array([0.1, 0.3])})
    monkeypatch.setattr(ocp_optimize, "optimize", fake)
    monkeypatch.setattr(ablation, "verdict", lambda res, start_speed=0.0: {"status": "optimal"})
    rows = ablation.run_ablation(PAPER_CASES[2].boat, PAPER_CASES[2].sea, tmp_path,
                                 ablation.AblationSettings(row_time_limit_s=None))
    bad = [r for r in rows if r["status"] != "optimal"]
    assert len(bad) == 1 and bad[0]["status"].startswith("error: SystemError: <function DM")
    assert "`error: SystemError" in (tmp_path / "report.md").read_text()


def test_a_failing_ablation_case_does_not_stop_the_main_job(tmp_path, monkeypatch, capsys):
    import wave_actuator_ocp.studies.main_job as main_job

    def case(n: int, out_dir: str, workers: int = 1) -> int:
        if n == 2:
            raise OSError("disk full")
        return n
    monkeypatch.setattr(main_job, "ablate_case", case)
    notes: list[str] = []
    main_job._ablations(tmp_path, "code", notes, workers=1)
    assert [x for x in notes if "FAILED" in x] == [
        "ablation case 2 FAILED (OSError: disk full); it is recomputed by the next run"]
    assert sum("recomputed (fingerprint" in x for x in notes) == len(main_job.ABLATION_CASES) - 1
    assert "ablation case 2 failed" in capsys.readouterr().out


# -- processes -----------------------------------------------------------------------------
def _maps_ipopt(pid: int) -> bool:
    try:
        return "ipopt" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def _descendants(pid: int) -> list[int]:
    """Every live process below ``pid`` (from /proc)."""
    parent: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            parent[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, todo = [], [pid]
    while todo:
        up = todo.pop()
        kids = [c for c, pp in parent.items() if pp == up]
        out += kids
        todo += kids
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _wait_until(cond, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            return False
        time.sleep(0.02)
    return True


@linux_only
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
def test_signal_while_an_nlp_is_built_or_solved(tmp_path, sig, code, word):
    """The signal arrives as IPOPT is loaded (the first solver being created): the command
    stops within seconds, with one line and the signal's exit code, and writes nothing."""
    out = tmp_path / "out"
    proc = subprocess.Popen([str(BIN), "optimize", "--case", "2", "--intervals", "20",
                             "--out", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=ENV)
    try:
        assert _wait_until(lambda: _maps_ipopt(proc.pid) or proc.poll() is not None, 60)
        t0 = time.monotonic()
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    # measured 0.1-1.5 s: the solver being created (C++, up to ~1 s) finishes first; 5 s
    # leaves room for a loaded machine
    assert proc.returncode == code and time.monotonic() - t0 < 5.0
    assert err == f"wave-ocp: {word}\n"
    assert not (out / "schedule.json").exists()


def _worker_ready(pid: int) -> bool:
    """A pool worker past its initializer: it ignores SIGINT (studies.executors)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    ignored = int(status.split("SigIgn:")[1].split()[0], 16)
    return bool(ignored >> (signal.SIGINT - 1) & 1)


def _start_sweep(out: Path) -> tuple[subprocess.Popen, list[int]]:
    """A real ``sweep --workers 2`` and its child processes once both workers have started
    (their tasks submitted; the resource tracker ignores SIGINT too, hence 3)."""
    proc = subprocess.Popen([str(BIN), "sweep", "--heights", "1.0,1.25", "--frequencies",
                             "0.3", "--intervals", "20", "--workers", "2", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=ENV, start_new_session=True)
    kids: list[int] = []

    def started() -> bool:
        kids[:] = _descendants(proc.pid)
        return proc.poll() is not None or sum(_worker_ready(k) for k in kids) >= 3
    if not _wait_until(started, 30) or proc.poll() is not None:
        proc.kill()
        pytest.fail(f"no workers started (exit {proc.wait()}): {proc.stderr.read()[-600:]}")
    return proc, kids


@linux_only
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_stopped_sweep_leaves_no_workers(tmp_path, sig):
    """Ctrl-C (to the whole process group, as a terminal sends it), SIGTERM and SIGKILL of
    a sweep's parent while both workers have a task: no worker or resource tracker outlives
    it (they ran on under PID 1)."""
    proc, kids = _start_sweep(tmp_path / "out")
    try:
        if sig == signal.SIGINT:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        proc.wait(timeout=30)
        gone = _wait_until(lambda: not any(_alive(k) for k in kids), 5.0)
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        proc.kill()
    assert gone, [k for k in kids if _alive(k)]
    assert proc.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}.get(sig, -sig)
    if sig != signal.SIGKILL:  # one line, no traceback of a worker
        assert proc.stderr.read() == ("wave-ocp: interrupted\n" if sig == signal.SIGINT
                                      else "wave-ocp: terminated\n")


@linux_only
def test_worker_watchdog_without_pdeathsig(tmp_path):
    """The portable fallback alone (no prctl): a worker whose parent is killed exits."""
    code = ("import os, sys, threading\n"
            "from wave_actuator_ocp.studies import executors\n"
            "threading.Thread(target=executors._watch_parent, args=(os.getppid(),)).start()\n"
            "print('ready', flush=True)\n")
    middle = subprocess.Popen([sys.executable, "-c",
                               "import subprocess, sys, time\n"
                               f"subprocess.Popen([sys.executable, '-c', {code!r}])\n"
                               "time.sleep(60)\n"], stdout=subprocess.PIPE, text=True)
    try:
        assert middle.stdout.readline() == "ready\n"
        kids: list[int] = _descendants(middle.pid)
        assert kids
        middle.kill()
        middle.wait(10)
        gone = _wait_until(lambda: not any(_alive(k) for k in kids), 5.0)
    finally:
        middle.kill()
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
    assert gone

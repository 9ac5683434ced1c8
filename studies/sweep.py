"""Sweep engine: every sea state of a study, in continuation order, on any executor.

* **Continuation** - the next task is the pending sea state closest (in grid steps of H and
  f) to one already solved; it is warm-started from that neighbour's solution when it is
  within :data:`WARM_RADIUS` steps. With several slots, the first tasks are seeds spread over
  the grid.
* **Durability** - each result is committed by :class:`studies.store.ResultStore` as soon as
  it arrives (folder renamed into place, ``matrix.csv`` rebuilt atomically). Rerunning resumes:
  finished sea states are kept (failures too, unless ``retry_failed``).
* **Rows, not gaps** - breaking sea states are committed as ``breaking`` rows without a
  solve; a failed solve or an exception in a worker is a row with its status. A failed solve
  is retried once the other way round (cold -> warm from a solved neighbour, warm -> cold).

``solve_one(task) -> Outcome`` does the work (default: :func:`studies.solver.solve_one`); it
must be picklable (a module-level function) for process and Dask executors.
"""
from __future__ import annotations

import heapq
import math
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wave_actuator_ocp import limits
from wave_actuator_ocp.limits import TaskTimeout, time_limit  # noqa: F401 - re-exported
from wave_actuator_ocp.result_dir import run_scope

from .executors import check_executor, open_executor
from .matrix import SOLVED
from .progress import Progress
from .store import ResultStore
from .study import SeaPoint, Study
from .tasks import Outcome, SolveOne, Task, base_row, breaking_row

WARM_RADIUS = 2.5  #: largest grid distance (steps) a warm start is taken from
TASK_TIMEOUT_S = 600.0  #: default wall-time limit per sea state, s


def _timeout_row(task: Task, message: str) -> Outcome:
    return Outcome({**base_row(task.point), "status": "timeout", "verified": False,
                    "message": message})


def run_task(solve_one: SolveOne, task: Task) -> Outcome:
    """Worker entry: run ``solve_one``, turning any exception into an ``error`` row and a
    run past ``task.timeout_s`` without a result into a ``timeout`` row
    (:func:`wave_actuator_ocp.limits.time_limit`: IPOPT stops itself, Python code is
    interrupted outside CasADi calls)."""
    t0 = time.perf_counter()
    try:
        if task.point.breaking:
            out = Outcome(breaking_row(task.point))
        else:
            with time_limit(task.timeout_s):
                out = solve_one(task)
    except TaskTimeout as exc:
        out = _timeout_row(task, str(exc))
    except Exception as exc:  # noqa: BLE001 - a failed sea state is a row, not a crash
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        out = Outcome({**base_row(task.point), "status": "error", "verified": False,
                       "message": tb[:300]})
    wall = time.perf_counter() - t0
    status = out.row.get("status")
    if task.timeout_s and wall >= task.timeout_s and status not in SOLVED + ("breaking",
                                                                            "timeout"):
        # past the limit without a result: whatever stopped it, the limit did
        why = f"{status}: {out.row['message']}" if out.row.get("message") else status
        out.row = {**out.row, "status": "timeout", "verified": False,
                   "message": f"no result within {task.timeout_s:g} s ({why})"[:300]}
    out.row = {**base_row(task.point), **out.row}
    out.row.setdefault("wall_time_s", wall)
    out.row["warm_started"] = bool(task.warm_from)
    return out


class _Grid:
    """Grid coordinates (rank of H, rank of f) for continuation distances, and the frontier
    of :func:`_pick`: each pending sea state's nearest solved one within :data:`WARM_RADIUS`
    steps, updated as sea states are solved (a heap: a pick costs O(log n) instead of a
    pending x solved scan, which made a 10,000-state sweep cubic)."""

    def __init__(self, points: list[SeaPoint]) -> None:
        h_rank = {h: i for i, h in enumerate(sorted({p.height_m for p in points}))}
        f_rank = {f: i for i, f in enumerate(sorted({p.frequency_hz for p in points}))}
        self.pos = {p.key: (h_rank[p.height_m], f_rank[p.frequency_hz]) for p in points}
        self._order = {p.key: i for i, p in enumerate(points)}  # ties: the study's order
        self._point = {p.key: p for p in points}
        self._at: dict[tuple[int, int], list[str]] = {}
        for p in points:
            self._at.setdefault(self.pos[p.key], []).append(p.key)
        r = int(WARM_RADIUS)
        self._box = [(dh, df, math.hypot(dh, df)) for dh in range(-r, r + 1)
                     for df in range(-r, r + 1) if math.hypot(dh, df) <= WARM_RADIUS]
        self._pending: set[str] | None = None
        self._seen = 0  # solved keys taken into the frontier
        self._best: dict[str, tuple[float, str]] = {}
        self._heap: list[tuple[float, int, str, str]] = []

    def dist(self, a: str, b: str) -> float:
        (h1, f1), (h2, f2) = self.pos[a], self.pos[b]
        return math.hypot(h1 - h2, f1 - f2)

    def _add_solved(self, s: str) -> None:
        h, f = self.pos[s]
        for dh, df, d in self._box:
            for k in self._at.get((h + dh, f + df), ()):
                if k in self._pending and (d, s) < self._best.get(k, (math.inf, "")):
                    self._best[k] = (d, s)
                    heapq.heappush(self._heap, (d, self._order[k], k, s))

    def sync(self, pending: list[SeaPoint], solved: list[str]) -> None:
        """Take in the sea states solved since the last call (the engine only appends to
        ``solved`` and only removes from ``pending`` what :func:`_pick` returned; anything
        else rebuilds the frontier)."""
        if self._pending is None or len(self._pending) != len(pending) \
                or len(solved) < self._seen:
            self._pending = {p.key for p in pending}
            self._seen, self._best, self._heap = 0, {}, []
        for s in solved[self._seen:]:
            if s in self.pos:
                self._add_solved(s)
        self._seen = len(solved)

    def nearest(self) -> tuple[SeaPoint, str] | None:
        """The pending sea state nearest a solved one (ties: study order) and that solved
        key, or None when none is within :data:`WARM_RADIUS`."""
        while self._heap:
            _, _, k, s = self._heap[0]
            if k in self._pending:
                return self._point[k], s
            heapq.heappop(self._heap)
        return None

    def take(self, key: str) -> None:
        """``key`` leaves the pending sea states."""
        if self._pending is not None:
            self._pending.discard(key)


def _pick(pending: list[SeaPoint], solved: list[str], busy: list[str], grid: _Grid
          ) -> tuple[SeaPoint, str]:
    """Next sea state and the key to warm-start it from ('' = cold): the pending one nearest
    a solved one (within :data:`WARM_RADIUS`), else a seed far from the running ones."""
    grid.sync(pending, solved)
    hit = grid.nearest()
    if hit is None and busy:  # a seed far from the running ones
        far = max(((min(grid.dist(p.key, b) for b in busy), -i, p)
                   for i, p in enumerate(pending)), key=lambda t: (t[0], t[1]))
        hit = far[2], ""
    p, src = hit if hit is not None else (pending[0], "")
    grid.take(p.key)
    return p, src


@dataclass
class SweepSummary:
    """Counts of a sweep run (this run and in total) and its wall time, s."""

    total: int
    reused: int
    solved: int
    statuses: dict[str, int]
    wall_time_s: float
    out_dir: Path


@run_scope()  # out_dir is locked for the run (studies/store.py)
def run_sweep(study: Study, out_dir: str | Path, solve_one: SolveOne | None = None,
              workers: int | None = 1, dask: str | None = None, executor: Executor | None = None,
              slots: int | None = None, retry_failed: bool = False, progress: bool = True,
              dask_processes: bool = True, stream=None, tty: bool | None = None,
              store_cls: type[ResultStore] = ResultStore,
              timeout_s: float | None = TASK_TIMEOUT_S) -> SweepSummary:
    """Solve every sea state of ``study`` into ``out_dir`` (resuming what is there).

    Give ``executor`` (+ ``slots``) to use one you manage, else ``workers``/``dask`` choose
    one (:func:`studies.executors.open_executor`). ``timeout_s`` limits each solve
    (:func:`run_task`: IPOPT stops itself anywhere; the rest is interrupted in a process's
    main thread - inline and local processes - and between steps elsewhere).
    """
    if solve_one is None:
        from .solver import solve_one as default
        solve_one = default
    t0 = time.perf_counter()
    if executor is None:
        check_executor(workers, dask)  # before anything is written
    store = store_cls(out_dir, study)
    done = store.open()
    if retry_failed:
        done = {k: r for k, r in done.items() if r.get("status") in SOLVED + ("breaking",)}
    retry = [(p, str(done[p.key]["retry_pending"])) for p in study.sea_points
             if done.get(p.key, {}).get("retry_pending")]
    pending = [p for p in study.sea_points if p.key not in done]
    n_reused = len(study.sea_points) - len(pending) - len(retry)
    prog = Progress(len(study.sea_points), n_reused, stream, tty) if progress else None
    for p in [p for p in pending if p.breaking]:
        store.commit(p.key, breaking_row(p))
        pending.remove(p)
        if prog:
            prog.update(p.key, "breaking")
    if pending or retry:
        args = (study, store, solve_one)
        if executor is not None:
            _drive(*args, executor, slots or 1, pending, retry, prog, timeout_s)
        else:
            with open_executor(workers, dask, dask_processes) as (ex, n):
                _drive(*args, ex, n, pending, retry, prog, timeout_s)
    if prog:
        prog.close()
    counts: dict[str, int] = {}
    for r in store.rows.values():
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return SweepSummary(len(study.sea_points), n_reused, len(study.sea_points) - n_reused,
                        counts, time.perf_counter() - t0, Path(out_dir))


def _speed(row: dict, key: str) -> float:
    v = row.get(key)
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else math.nan


def _detail(row: dict) -> str:
    """Progress detail: the cruise speed, or what the boat reaches instead, or the fixed
    speed (thrust/power objectives)."""
    u, per = _speed(row, "cruise_speed_m_s"), _speed(row, "periodic_speed_m_s")
    fixed, reached = _speed(row, "fixed_speed_m_s"), _speed(row, "reached_speed_m_s")
    if math.isfinite(u):
        return f"U={u:.4g} m/s"
    if math.isfinite(per):  # an unverified orbit has no reach figure: none is printed
        return f"periodic U={per:.4g} m/s" + (f", reached from rest {reached:.4g} m/s"
                                              if math.isfinite(reached) else "")
    if math.isfinite(fixed):
        return f"fixed U={fixed:.4g} m/s, T={_speed(row, 'mean_thrust_N'):.4g} N"
    return ""


def _drive(study: Study, store: ResultStore, solve_one: SolveOne, ex: Executor, slots: int,
           pending: list[SeaPoint], retry: list[tuple[SeaPoint, str]],
           prog: Progress | None, timeout_s: float | None) -> None:
    """Keep ``slots`` tasks in flight, commit each result as it arrives.

    A failed solve is committed as failed (marked ``retry_pending`` in its row.json, so a
    resumed run does the same) and retried once the other way: a cold start warm, as soon as
    a neighbour within :data:`WARM_RADIUS` has been solved; a warm start cold.
    """
    grid = _Grid(list(study.sea_points))
    solved = [k for k in store.solved() if k in grid.pos]
    warm: dict[str, Any] = {}
    running: dict[Future, tuple[SeaPoint, bool]] = {}
    pending, retry, retried = list(pending), list(retry), set()

    def submit(p: SeaPoint, src: str) -> None:
        data = (warm[src] if src in warm else store.warm_start(src)) if src else None
        task = Task(p, study, data, src if data is not None else "", timeout_s)
        running[ex.submit(run_task, solve_one, task)] = (p, bool(task.warm_from))

    while pending or running or retry:
        limits.check()  # an interrupt swallowed on the way stops the sweep here
        while len(running) < slots:
            again = [(0.0, p, m) for p, m in retry if m == "cold"]
            if solved:
                again += [(min(grid.dist(p.key, s) for s in solved), p, m)
                          for p, m in retry if m == "warm"]
            again = [t for t in again if t[0] <= WARM_RADIUS]
            if again:
                _, p, mode = min(again, key=lambda t: t[0])
                retry.remove((p, mode))
                retried.add(p.key)
                submit(p, min(solved, key=lambda s: grid.dist(p.key, s))
                       if mode == "warm" else "")
            elif pending:
                p, src = _pick(pending, solved, [q.key for q, _ in running.values()], grid)
                pending.remove(p)
                submit(p, src)
            else:
                break
        if not running:
            break  # only retries without a solved neighbour are left: keep their rows
        finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
        for fut in finished:
            p, was_warm = running.pop(fut)
            try:
                out = fut.result()
            except Exception as exc:  # noqa: BLE001 - worker lost, pickling error, ...
                out = Outcome({**base_row(p), "status": "error", "verified": False,
                               "message": f"{type(exc).__name__}: {exc}"[:300]})
            out.row["key"] = p.key
            status = out.row.get("status")
            again = status not in SOLVED + ("breaking", "error", "timeout") \
                and p.key not in retried
            if again:
                out.row["retry_pending"] = "cold" if was_warm else "warm"
            store.commit(p.key, out.row, out.files, out.warm_start)
            if status in SOLVED and out.warm_start is not None:
                warm[p.key] = out.warm_start
                solved.append(p.key)
            elif again:
                retry.append((p, out.row["retry_pending"]))
            if prog and not again:
                detail = _detail(out.row)
                if p.key in retried:
                    detail = (detail + " (retried)").strip()
                prog.update(p.key, str(status), detail)
    if prog:
        for p, _ in retry:  # failures that found no solved neighbour
            prog.update(p.key, "failed (no neighbour to retry from)")

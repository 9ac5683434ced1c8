"""A site design's per-bin optima by continuation in the spring, each verified by the simulator.

The outer search over the site's spring (:mod:`studies.site`) needs U_i(c), each sea bin's
optimum with the spring fixed at c (N/m), for a dozen searched springs and every bin's own:
about 45 designs of 34 bins for the shipped buoy year. A full solve of a bin (its starts, the
collocated OCP, the polish, the simulator's check) takes 10 s to minutes; here each bin's
polished OCP (its switching-time NLP, :class:`ocp.transcription.PeriodicNlp`) is continued
from the bin's own optimum (the adjustable spring's solve, c_t,i*) to c in steps of at most
:data:`STEP_DECADES` of log10 c, each step warm from the last one converged, a step that does
not converge halved down to :data:`MIN_STEP_DECADES`; every spring reached is kept, so the
next design starts from the nearest one (:class:`SpringContinuation`). A warm step is
0.1-1 s. The schedule at c is then written as a sweep's solve writes it and checked by the
simulator (:func:`ocp.verify.verify`, the sweep's verdict: ``optimal`` when every check
passed and the cruise speed is reached from rest), so that every U_i(c) the study reports is
a verified cruise speed.

What it finds is the optimum on the bin's stage sequence of its own optimum (a stage may
shrink to zero; none is added). A bin whose continuation does not converge, or whose
schedule the simulator does not pass, is solved again in full by a sweep of those bins
(:func:`studies.site.bin_study`, ``fallback-<set>/`` of the design's folder, named by the set
of bins so that a resumed run finds its sweep: :func:`fallback_folder`), and a bin whose own
optimum was not solved has no start and is solved so too.

Each design's figures are ``continuation/c_t_<c>/design.json`` (written once, atomically,
after all its bins), the bins' schedules ``continuation/c_t_<c>/<key>/``: a second run reads
the record and solves nothing again.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

from wave_actuator_ocp.models.errors import InputError

from .site_nlp import BinProblem, bin_result, solve_bin
from .solver import _verdict

#: Largest step of the continuation, decades of c_t (a factor 1.26).
STEP_DECADES = 0.1
#: A step that does not converge is halved down to this, decades of c_t.
MIN_STEP_DECADES = STEP_DECADES / 4.0
#: IPOPT's iteration limit of a step (a converging step of 0.1 decade takes 4-40 on the
#: shipped year; one that does not, more than a full solve of the bin when let run to 100).
STEP_MAX_ITER = 50
#: Most starts a bin's continuation to a design is tried from (:meth:`SpringContinuation.solve`).
MAX_STARTS = 4
#: How often a wait for the simulator's checks looks for a Ctrl-C or SIGTERM, s.
WAIT_SLICE_S = 0.2
#: Folder of the continued designs (under the site study's ``out``).
FOLDER = "continuation"
#: Each continued design's record.
RECORD = "design.json"
#: The sweeps of a design's bins that the continuation did not give (under its folder):
#: ``fallback-<digest of the bins' keys>``.
FALLBACK = "fallback"
#: How a bin the continuation did not give was solved (a record's ``method``).
FULL_SOLVE = "full solve"


def fallback_folder(folder: Path, keys: set[str]) -> Path:
    """The sweep folder of the bins ``keys`` solved in full at the design in ``folder``: one
    per set of bins (a sweep's folder holds one set of sea states), the same on a resumed
    run, which finds the same set."""
    import hashlib  # noqa: PLC0415
    digest = hashlib.sha256(",".join(sorted(keys)).encode()).hexdigest()[:10]
    return Path(folder) / f"{FALLBACK}-{digest}"


def fallback_folders(folder: Path) -> list[Path]:
    """The fallback sweeps of the design in ``folder``."""
    return sorted(p for p in Path(folder).glob(f"{FALLBACK}-*") if p.is_dir())


def design_folder(out: Path, c: float, digits: int) -> Path:
    """The folder of the continued design ``c`` (N/m, rounded to ``digits`` significant
    digits) under ``out``."""
    return Path(out) / FOLDER / f"c_t_{c:.{digits - 1}e}"


@dataclass
class Reached:
    """A bin's solution at one spring of the continuation, on its problem (the stage
    sequence it was solved on)."""

    c_t_N_m: float
    sol: object  #: :class:`ocp.transcription.Solution`
    problem: BinProblem


class SpringContinuation:
    """Each sea bin's polished OCP continued in c_t from its own optimum (module text).

    ``problems`` are the bins' problems (:class:`studies.site_nlp.BinProblem`), each at its
    own converged spring; a bin missing there has no start (its designs fall back to a full
    solve)."""

    def __init__(self, problems: list[BinProblem]) -> None:
        self.problems: dict[str, BinProblem] = {}
        self.reached: dict[str, list[Reached]] = {}
        for pb in problems:
            self.add(pb)

    def add(self, problem: BinProblem) -> None:
        """A start for the bin ``problem.key``: its solution at its spring (the bin's own
        optimum, or a full solve at a design the continuation did not reach; a later design
        starts from the nearest start or spring reached)."""
        self.problems.setdefault(problem.key, problem)
        self.reached.setdefault(problem.key, []).append(
            Reached(problem.design()[1], problem.sol, problem))

    def solve(self, key: str, c_t: float) -> tuple[object | None, dict]:
        """The bin ``key``'s solution at the spring ``c_t`` (N/m) and what it took (``steps``,
        ``iterations``, ``seconds``, ``from_c_t_N_m``; ``problem`` the
        :class:`~studies.site_nlp.BinProblem` it solves): from the nearest spring reached,
        and if a step there does not converge at :data:`MIN_STEP_DECADES`, from the nearest
        on the other side of ``c_t``, then on another stage sequence (:meth:`_starts`). None
        when none gets there (``status`` says where the
        last stopped, ``tried_from_c_t_N_m`` whence) or the bin has no start."""
        if isinstance(c_t, bool) or not (isinstance(c_t, (int, float)) and math.isfinite(c_t)
                                         and c_t > 0):
            raise InputError("c_t", "a spring > 0 N/m", c_t)
        t0 = time.perf_counter()
        if key not in self.reached:
            return None, {"status": "no start (its own optimum was not solved)", "steps": 0,
                          "iterations": 0, "seconds": 0.0}
        target = math.log10(c_t)
        steps = iters = 0
        tried, why = [], ""
        for near in self._starts(key, target):
            sol, n, it, why = self._walk(key, near, c_t, target)
            steps, iters = steps + n, iters + it
            tried.append(near.c_t_N_m)
            if sol is not None:
                return sol, {"status": "optimal", "steps": steps, "iterations": iters,
                             "seconds": round(time.perf_counter() - t0, 3),
                             "from_c_t_N_m": near.c_t_N_m, "problem": near.problem}
        return None, {"status": why, "steps": steps, "iterations": iters,
                      "seconds": round(time.perf_counter() - t0, 3), "tried_from_c_t_N_m": tried}

    def _starts(self, key: str, target: float) -> list[Reached]:
        """Where to continue from, nearest first (at most :data:`MAX_STARTS`): on each of the
        bin's stage sequences (its own optimum's, each full solve's), the nearest spring
        reached at or below ``target`` (log10 c) and the nearest above it. A continuation
        that breaks off (its sequence has no feasible point on the way) is tried from the
        other side, then from another sequence."""
        def dist(r: Reached) -> float:
            return math.log10(max(r.c_t_N_m, 1e-300)) - target
        out = []
        for seq in {id(r.problem) for r in self.reached[key]}:
            known = [r for r in self.reached[key] if id(r.problem) == seq]
            for side in ([r for r in known if dist(r) <= 0.0],
                         [r for r in known if dist(r) > 0.0]):
                if side:
                    out.append(min(side, key=lambda r: abs(dist(r))))
        return sorted(out, key=lambda r: abs(dist(r)))[:MAX_STARTS]

    def _walk(self, key: str, near: Reached, c_t: float, target: float
              ) -> tuple[object | None, int, int, str]:
        """Steps from ``near`` to ``c_t`` (N/m; log10 ``target``): (the solution or None,
        steps converged, iterations, why it stopped)."""
        pb, known = near.problem, self.reached[key]
        at, sol = math.log10(max(near.c_t_N_m, 1e-300)), near.sol
        step, steps, iters = STEP_DECADES, 0, 0
        while abs(target - at) > 1e-12:
            move = max(-step, min(step, target - at))
            nxt = target if abs(target - at - move) <= 1e-12 else at + move
            c = c_t if nxt == target else 10.0 ** nxt
            s = solve_bin(pb, c, warm=sol, cold=False, max_iter=STEP_MAX_ITER)
            iters += int(s.iterations)
            if s.success:
                at, sol, steps = nxt, s, steps + 1
                known.append(Reached(c, s, pb))
                step = min(2.0 * step, STEP_DECADES)
                continue
            step /= 2.0
            if step < MIN_STEP_DECADES * (1.0 - 1e-9):
                return None, steps, iters, (f"continuation stopped at {10.0 ** at:.4g} N/m "
                                            f"({s.status})")
        return sol, steps, iters, ""


def _verify_folder(folder: str, tolerance: float, timeout_s: float | None = None) -> dict:
    """The sweep's verdict on the schedule in ``folder`` (a task of the executor), within
    ``timeout_s`` (s; None: no limit): past it, status ``timeout``, not verified."""
    from wave_actuator_ocp import limits  # noqa: PLC0415
    from wave_actuator_ocp.ocp.verify import verify  # noqa: PLC0415
    try:
        with limits.time_limit(timeout_s):
            return _verdict(verify(Path(folder), tolerance, surge=False, plot=False))
    except limits.TaskTimeout:
        return {"status": "timeout", "verified": False,
                "message": f"the simulator's check took over {timeout_s:g} s"}


def _plain(x):
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    return x


def read_record(folder: Path) -> dict | None:
    """A continued design's record (``bins``: per bin U, status, ...), or None when there
    is none or it is damaged."""
    from wave_actuator_ocp.jsonio import read_json_or_none  # noqa: PLC0415
    rec = read_json_or_none(Path(folder) / RECORD)
    if rec is None or not isinstance(rec.get("bins"), dict):
        return None
    return rec


def continue_design(cont: SpringContinuation, keys: list[str], c_t: float, folder: Path,
                    tolerance: float, executor=None,
                    timeout_s: float | None = None) -> dict[str, dict]:
    """Every bin of ``keys`` at the spring ``c_t`` (N/m) by continuation, its schedule
    written to ``folder/<key>/`` and verified (``executor``: where the simulator's checks
    run, default inline; each within ``timeout_s``, s). Returns per bin ``U_m_s`` (the collocated cruise speed; None unless
    verified ``optimal``), ``status`` and the continuation's and the check's figures; the
    record is not written here (:func:`write_record`)."""
    from wave_actuator_ocp.ocp.optimize import write_outputs  # noqa: PLC0415
    folder = Path(folder)
    out: dict[str, dict] = {}
    todo: dict[str, float] = {}
    for key in keys:
        sol, info = cont.solve(key, c_t)
        pb = info.pop("problem", None)
        out[key] = {"U_m_s": None, **info, "method": "continuation"}
        if sol is None:
            continue
        result = bin_result(pb, sol)
        d = folder / key
        d.mkdir(parents=True, exist_ok=True)
        write_outputs(result, d, plot=False)
        if not result.success:
            out[key]["status"] = str(result.status)
            continue
        todo[key] = float(pb.design(sol.x)[0])
    if executor is None:
        from wave_actuator_ocp import limits  # noqa: PLC0415
        verdicts = {}
        for k in todo:  # a pending Ctrl-C or SIGTERM is raised between the checks
            limits.check()
            verdicts[k] = _verify_folder(str(folder / k), tolerance, timeout_s)
        limits.check()
    else:
        futs = {k: executor.submit(_verify_folder, str(folder / k), tolerance, timeout_s)
                for k in todo}
        _wait(list(futs.values()))
        verdicts = {k: f.result() for k, f in futs.items()}
    for key, u in todo.items():
        v = verdicts[key]
        rec = out[key]
        rec["status"] = v["status"]
        rec["verified"] = bool(v["verified"])
        rec["verify_error"] = _plain(float(v.get("verify_error", math.nan)))
        rec["simulated_speed_m_s"] = _plain(float(v.get("simulated_speed_m_s", math.nan)))
        if v.get("message"):
            rec["message"] = str(v["message"])
        if v["status"] == "optimal" and v["verified"]:
            rec["U_m_s"] = u
    return out


def _wait(futures: list) -> None:
    """Wait for ``futures`` in short slices, raising a pending Ctrl-C or SIGTERM between
    them (:func:`wave_actuator_ocp.limits.check`): a wait on a future alone would hold them
    until the slowest check ends."""
    from concurrent.futures import wait  # noqa: PLC0415

    from wave_actuator_ocp import limits  # noqa: PLC0415
    pending = set(futures)
    while pending:
        limits.check()
        _, pending = wait(pending, timeout=WAIT_SLICE_S)
    limits.check()


def write_record(folder: Path, c_t: float, bins: dict[str, dict], wall_time_s: float,
                 bound: float = math.nan) -> None:
    """``folder/design.json``: the design's bins (atomically, after all of them) and, for a
    design not solved in every bin because it cannot beat the best one, the most its site
    mean could be (``bound``, m/s; NaN: none)."""
    from wave_actuator_ocp.result_dir import atomic_write  # noqa: PLC0415
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rec = {"c_t_N_m": c_t, "method": "continuation in c_t from each bin's own optimum, "
           "verified by the simulator; bins it did not give solved in full (fallback-*/)",
           "step_decades": STEP_DECADES, "min_step_decades": MIN_STEP_DECADES,
           "step_max_iter": STEP_MAX_ITER,
           "bins": bins, "wall_time_s": round(wall_time_s, 3),
           "site_mean_upper_bound_m_s": _plain(float(bound))}
    atomic_write(folder / RECORD, json.dumps(rec, indent=1, allow_nan=False) + "\n")


__all__ = ["SpringContinuation", "continue_design", "write_record", "read_record",
           "design_folder", "STEP_DECADES", "MIN_STEP_DECADES", "STEP_MAX_ITER", "FOLDER",
           "FALLBACK", "FULL_SOLVE", "fallback_folder", "fallback_folders"]

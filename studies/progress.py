"""Progress of a sweep: its plan up front (what it will do, how long that should take), a
one-line bar with ETA on a terminal, plain lines otherwise.

The estimate is the number of solves x a typical wall time per solve
(:data:`TYPICAL_SOLVE_S`, scaled by the transcription's size) / the workers: a guide for the
order of magnitude, not a promise; a ``--time-budget`` below it is refused up front
(:func:`check_budget`).
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from wave_actuator_ocp.models.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from .study import Study

#: Typical wall time of one sea state (baseline, optimise, verify, bound, files) on one
#: unloaded core at 100 intervals and degree 3, s: ``benchmarks/sweep.py`` (ocp/README.md:
#: quasi-steady tank 1.6 s mean, 1.25 s median; water columns 7.1 s median), rounded up.
TYPICAL_SOLVE_S = {"quasi-steady": 2.0, "water columns": 10.0}
#: The transcription size the figures above belong to (intervals x degree); a larger one
#: scales them up, a smaller one does not scale them down (simulations, the bound and the
#: files do not shrink with it).
TYPICAL_SIZE = 100 * 3


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return "--:--"
    s = int(round(s))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 \
        else f"{s // 60:02d}:{s % 60:02d}"


def fmt_duration(s: float) -> str:
    """``s`` seconds as ``45 s``, ``12 min`` or ``3.5 h`` (``2.1 days`` beyond two days)."""
    if not math.isfinite(s):
        return "unbounded"
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    if s < 172800:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.1f} days"


def typical_solve_s(study: "Study") -> float:
    """Typical wall time of one solve of ``study``, s: :data:`TYPICAL_SOLVE_S` (water
    columns when the study's nozzle column length is > 0) x max(1, intervals x degree /
    :data:`TYPICAL_SIZE`)."""
    columns = study.settings()["nozzle_length_m"] > 0.0
    base = TYPICAL_SOLVE_S["water columns" if columns else "quasi-steady"]
    c = study.config
    return base * max(1.0, c.intervals * c.degree / TYPICAL_SIZE)


@dataclass(frozen=True)
class Plan:
    """What a sweep will do: sea states in all, breaking ones (no solve), ones kept from an
    earlier run in the same directory, and the solves left; the workers and the typical
    time per solve (s) give :attr:`estimate_s`."""

    total: int
    breaking: int
    kept: int
    solves: int
    workers: int
    per_solve_s: float
    timeout_s: float | None = None  #: wall-time limit per sea state, s (None: none)

    @property
    def estimate_s(self) -> float:
        """Typical wall time of the solves left, s: solves x time per solve / workers."""
        if self.solves == 0:
            return 0.0
        return self.solves * self.per_solve_s / min(self.workers, self.solves)

    def line(self) -> str:
        """The plan in one line."""
        parts = [f"{self.breaking} breaking (no solve)"] if self.breaking else []
        if self.kept:
            parts.append(f"{self.kept} kept from before")
        head = f"plan: {self.total} sea states" + (f" ({', '.join(parts)})" if parts else "")
        if self.solves == 0:
            return head + ": nothing to solve"
        limit = f"; each limited to {self.timeout_s:g} s" if self.timeout_s else ""
        return (f"{head}: {self.solves} to solve, about {fmt_duration(self.estimate_s)} "
                f"({self.solves} x ~{self.per_solve_s:.2g} s / {min(self.workers, self.solves)}"
                f" worker{'s' if min(self.workers, self.solves) > 1 else ''}{limit})")


def _kept(out_dir: Path, study: "Study", retry_failed: bool) -> set[str]:
    """Keys of ``study`` finished in ``out_dir`` by an earlier run of it (its folder's
    row.json names it; with ``retry_failed`` only solved and breaking ones)."""
    from .matrix import SOLVED  # noqa: PLC0415
    if not (out_dir / "study.json").is_file():
        return set()
    kept = set()
    for p in study.sea_points:
        try:
            row = json.loads((out_dir / p.key / "row.json").read_text())
        except (OSError, ValueError):
            continue
        if not isinstance(row, dict) or row.get("key") != p.key or row.get("retry_pending"):
            continue
        if not retry_failed or row.get("status") in SOLVED + ("breaking",):
            kept.add(p.key)
    return kept


def plan_sweep(study: "Study", out_dir: str | Path, workers: int,
               timeout_s: float | None = None, retry_failed: bool = False) -> Plan:
    """The :class:`Plan` of sweeping ``study`` into ``out_dir`` with ``workers`` workers
    (reads the directory, writes nothing; O(sea states))."""
    kept = _kept(Path(out_dir), study, retry_failed)
    left = [p for p in study.sea_points if p.key not in kept]
    breaking = sum(p.breaking for p in left)
    return Plan(len(study.sea_points), breaking, len(kept), len(left) - breaking,
                max(1, int(workers)), typical_solve_s(study), timeout_s or None)


def check_budget(plan: Plan, budget_s: float | None, field: str = "time-budget") -> None:
    """InputError (one line) when the plan's estimate exceeds ``budget_s`` seconds."""
    if budget_s is None or plan.estimate_s <= budget_s:
        return
    n = min(plan.workers, plan.solves)
    raise InputError(field, f"at least the estimate of {fmt_duration(plan.estimate_s)} "
                     f"({plan.solves} solves x ~{plan.per_solve_s:.2g} s / {n} worker"
                     f"{'s' if n > 1 else ''}; give more time or workers, or fewer sea "
                     "states)", float(budget_s))


class Progress:
    """Counts finished sea states; ``done0`` were already finished before this run."""

    def __init__(self, total: int, done0: int = 0, stream: TextIO | None = None,
                 tty: bool | None = None, width: int = 30) -> None:
        self.total, self.done0, self.done = total, done0, done0
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.width = width
        self.t0 = time.monotonic()
        self.solved_here = 0
        self.skipped = 0  #: finished without a solve (breaking): not in the rate
        self._open = False  #: a bar line is drawn and not yet ended
        if self.tty:  # the bar from the start, before the first result
            self._draw("", "starting")

    def eta(self) -> float:
        """Seconds left, from the mean wall time per sea state solved in this run (sea states
        finished without a solve, such as breaking ones, take no time and are not counted)."""
        n = self.done - self.done0 - self.skipped
        if n <= 0:
            return math.inf
        return (time.monotonic() - self.t0) / n * (self.total - self.done)

    def update(self, key: str, status: str, detail: str = "", solved: bool = True) -> None:
        """Record one finished sea state and redraw (``status`` breaking: no solve)."""
        self.done += 1
        if status == "breaking":
            self.skipped += 1
            self.t0 = time.monotonic() if self.done - self.done0 == self.skipped else self.t0
        if self.tty:
            self._draw(key, status)
            if self.done >= self.total:
                self.stream.write("\n")
                self._open = False
        else:
            self.stream.write(f"[{self.done}/{self.total}] {key}: {status}"
                              f"{' ' + detail if detail else ''} (ETA {_fmt_s(self.eta())})\n")
        self.stream.flush()

    def _draw(self, key: str, status: str) -> None:
        """The terminal bar (``key: status`` after it)."""
        pct = self.done / max(self.total, 1)
        fill = int(round(pct * self.width))
        bar = "#" * fill + "-" * (self.width - fill)
        what = f"{key}: {status:<12.12}" if key else status
        self.stream.write(f"\r[{bar}] {self.done}/{self.total} {pct:4.0%} "
                          f"ETA {_fmt_s(self.eta())}  {what}")
        self.stream.flush()
        self._open = True

    def close(self) -> None:
        """Finish the bar line."""
        if self.tty and self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False

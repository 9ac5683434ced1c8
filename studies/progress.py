"""Progress of a sweep: a one-line bar with ETA on a terminal, plain lines otherwise."""
from __future__ import annotations

import math
import sys
import time
from typing import TextIO


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return "--:--"
    s = int(round(s))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 \
        else f"{s // 60:02d}:{s % 60:02d}"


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
        pct = self.done / max(self.total, 1)
        if self.tty:
            fill = int(round(pct * self.width))
            bar = "#" * fill + "-" * (self.width - fill)
            line = (f"\r[{bar}] {self.done}/{self.total} {pct:4.0%} "
                    f"ETA {_fmt_s(self.eta())}  {key}: {status:<12.12}")
            self.stream.write(line)
            if self.done >= self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"[{self.done}/{self.total}] {key}: {status}"
                              f"{' ' + detail if detail else ''} (ETA {_fmt_s(self.eta())})\n")
        self.stream.flush()

    def close(self) -> None:
        """Finish the bar line."""
        if self.tty and self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()

"""``events.csv``: a valve schedule as the open/close instants a controller runs.

One row per open interval of one valve, ``valve,open_s,close_s`` (s), and for a periodic
schedule ``open_deg,close_deg`` (deg of the wave phase theta) beside them; rows sorted by
``open_s`` (outlet before inlet on a tie). The valve is open while ``open_s <= t < close_s``
and shut otherwise; every row has ``open_s < close_s``. A periodic schedule's times run from
theta = 0 over one encounter period (``t mod period_s``); an interval through the period start
is written as two rows, one from 0 and one ending at ``period_s``, so no row wraps. A
time-series schedule's times are those of the realisation's clock; an interval open at the end
closes at the end of the run.

Only an on/off schedule (every opening 0 or 1) has an events file; a schedule with fractional
(relaxed) openings has none (:data:`NOT_ON_OFF`). Reading validates every cell through the
guarded CSV reader (:func:`wave_actuator_ocp.jsonio.read_csv_table`): an
:class:`~wave_actuator_ocp.models.errors.InputError` names the file, the line and the field.
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wave_actuator_ocp.jsonio import read_csv_table
from wave_actuator_ocp.models.errors import InputError, require_finite

from .valves import TWO_PI, PhaseSchedule, open_arcs

EVENTS_NAME = "events.csv"
VALVES = ("outlet", "inlet")
TIME_COLUMNS = ("valve", "open_s", "close_s")
PERIODIC_COLUMNS = (*TIME_COLUMNS, "open_deg", "close_deg")
#: The phase reference of a periodic events.csv (docs/model.md §1: zeta = A0 sin theta).
PHASE_REFERENCE = ("theta = 0 at the zero up-crossing of the wave elevation at the boat "
                   "(zeta = A0 sin theta): the crest at 90 deg, the trough at 270 deg; "
                   "open_s = period_s open_deg / 360")
#: Why a schedule with fractional openings has no events.csv.
NOT_ON_OFF = "relaxed openings: not an on/off schedule"
DIGITS = 12  #: significant digits written (an error <= 5e-12 relative)
#: Allowed mismatch of two records of one instant, relative to the period (or the run): the
#: written 12 digits with room to spare (as schedule.json's ``timing`` against schedule.csv).
RTOL = 1e-9


@dataclass(frozen=True)
class Event:
    """One open interval of one valve: open from ``open_s`` until ``close_s`` (s)."""

    valve: str
    open_s: float
    close_s: float
    open_deg: float | None = None
    close_deg: float | None = None


def is_on_off(*openings) -> bool:
    """True when every opening is exactly 0 or 1."""
    return all(bool(np.all((np.asarray(v) == 0.0) | (np.asarray(v) == 1.0))) for v in openings)


def _sorted(events: list[Event]) -> list[Event]:
    return sorted(events, key=lambda e: (e.open_s, VALVES.index(e.valve)))


def periodic_events(schedule: PhaseSchedule, period_s: float) -> list[Event] | None:
    """The events of a periodic schedule over one period of ``period_s`` s (an interval
    through theta = 0 split in two); None when an opening is neither 0 nor 1."""
    if not is_on_off(schedule.outlet, schedule.inlet):
        return None
    out = []
    for valve in VALVES:
        for o, c in open_arcs(schedule, valve):
            for a, b in ([(o, TWO_PI), (0.0, c)] if c < o else [(o, c)]):
                if b > a:
                    out.append(Event(valve, a / TWO_PI * period_s, b / TWO_PI * period_s,
                                     math.degrees(a), math.degrees(b)))
    return _sorted(out)


def series_events(time_s, outlet, inlet, end_s: float) -> list[Event] | None:
    """The events of a time series of openings (each row holding until the next, the last
    until ``end_s``, s); None when an opening is neither 0 nor 1."""
    t = np.asarray(time_s, dtype=float)
    if not is_on_off(outlet, inlet):
        return None
    ends = np.append(t[1:], max(float(end_s), float(t[-1])))
    out = []
    for valve, u in zip(VALVES, (outlet, inlet)):
        start = None
        for t0, t1, v in zip(t, ends, np.asarray(u, dtype=float)):
            if v == 1.0 and start is None:
                start = float(t0)
            elif v == 0.0 and start is not None:
                out.append(Event(valve, start, float(t0)))
                start = None
        if start is not None and ends[-1] > start:
            out.append(Event(valve, start, float(ends[-1])))
    return _sorted(out)


def events_csv_text(events: list[Event], periodic: bool) -> str:
    """The rows as CSV text (:data:`PERIODIC_COLUMNS` or :data:`TIME_COLUMNS`)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(PERIODIC_COLUMNS if periodic else TIME_COLUMNS)
    for e in events:
        vals = [e.open_s, e.close_s] + ([e.open_deg, e.close_deg] if periodic else [])
        w.writerow([e.valve] + [f"{float(v):.{DIGITS}g}" for v in vals])
    return buf.getvalue()


def _cell(name: str, line: int, col: str, text: str) -> float:
    return require_finite(f"{name} line {line} {col}", text)


def _in_range(name: str, line: int, col: str, x: float, hi: float, unit: str,
              tol: float) -> float:
    """``x`` in [0, hi] (within ``tol``), clipped into it."""
    if not -tol <= x <= hi + tol:
        raise InputError(f"{name} line {line} {col}", f"in [0, {hi:.{DIGITS}g}] {unit}", x)
    return min(max(x, 0.0), hi)


def read_events_table(path: str | Path, periodic: bool, span_s: float | None
                      ) -> list[tuple[Event, int]]:
    """(event, file line) of each row of an events file (none: both valves stay shut),
    validated: a valve ``outlet`` or
    ``inlet``, finite numbers, ``open_s < close_s``, times in [0, ``span_s``] (when given),
    for a periodic file degrees in [0, 360] agreeing with the times (360 t / ``span_s``),
    and no two intervals of one valve overlapping."""
    p = Path(path)
    name = p.name
    header, rows, lines = read_csv_table(p, name, PERIODIC_COLUMNS if periodic
                                         else TIME_COLUMNS)
    col = {c: header.index(c) for c in header}
    tol_s = RTOL * (span_s or 1.0)
    out = []
    for row, n in zip(rows, lines):
        valve = row[col["valve"]].strip()
        if valve not in VALVES:
            raise InputError(f"{name} line {n} valve", f"one of {', '.join(VALVES)}", valve)
        t = [_cell(name, n, c, row[col[c]]) for c in ("open_s", "close_s")]
        if span_s is not None:
            t = [_in_range(name, n, c, x, span_s, "s", tol_s)
                 for c, x in zip(("open_s", "close_s"), t)]
        elif t[0] < 0.0:
            raise InputError(f"{name} line {n} open_s", ">= 0 s", t[0])
        if not t[1] > t[0]:
            raise InputError(f"{name} line {n} close_s", f"> open_s = {t[0]:.{DIGITS}g} s (an "
                             "interval through the period start is two rows)", t[1])
        deg = [None, None]
        if periodic:
            deg = [_in_range(name, n, c, _cell(name, n, c, row[col[c]]), 360.0, "deg",
                             RTOL * 360.0) for c in ("open_deg", "close_deg")]
            for c, d, x in zip(("open_deg", "close_deg"), deg, t):
                want = 360.0 * x / span_s
                if not abs(d - want) <= RTOL * 360.0:
                    raise InputError(f"{name} line {n} {c}", f"360 * {c[:-4]}_s / period_s = "
                                     f"{want:.{DIGITS}g} deg (to {RTOL * 360.0:.1e} deg)", d)
        out.append((Event(valve, t[0], t[1], *deg), n))
    for valve in VALVES:
        mine = sorted((e for e in out if e[0].valve == valve), key=lambda e: e[0].open_s)
        for (a, _), (b, nb) in zip(mine, mine[1:]):
            if b.open_s < a.close_s - tol_s:
                raise InputError(f"{name} line {nb} open_s", f">= {a.close_s:.{DIGITS}g} s, "
                                 f"where the {valve}'s previous interval closes (intervals of "
                                 "one valve do not overlap)", b.open_s)
    return out


def read_events_csv(path: str | Path, period_s: float) -> PhaseSchedule:
    """A periodic ``events.csv`` (:data:`PERIODIC_COLUMNS`) as the :class:`PhaseSchedule` it
    runs over a period of ``period_s`` s (validated: :func:`read_events_table`)."""
    events = [e for e, _ in read_events_table(path, True, float(period_s))]
    return schedule_of_events(events, float(period_s))


def schedule_of_events(events: list[Event], period_s: float) -> PhaseSchedule:
    """The 0/1 :class:`PhaseSchedule` that opens each valve over its events (times mod
    ``period_s``). An instant within :data:`RTOL` of the period's end (a close written as the
    period to 12 digits) is the end itself, so that an arc through theta = 0, written as two
    rows, is one arc again."""
    def phase(t: float) -> float:
        x = TWO_PI * t / period_s
        return TWO_PI if abs(x - TWO_PI) <= RTOL * TWO_PI else x
    arcs = {v: [(phase(e.open_s), phase(e.close_s)) for e in events if e.valve == v]
            for v in VALVES}
    ph = np.unique([0.0] + [x for a in arcs.values() for arc in a for x in arc
                            if x < TWO_PI])
    ph = ph[np.concatenate([[True], np.diff(ph) > 1e-12])]
    mid = (ph + np.append(ph[1:], TWO_PI)) / 2.0

    def opening(valve: str) -> np.ndarray:
        return np.array([float(any(a <= m < b for a, b in arcs[valve])) for m in mid])
    return PhaseSchedule.from_arrays(ph, opening("outlet"), opening("inlet"))


def compare_events(got: list[Event], want: list[Event], span_s: float, name: str,
                   other: str) -> None:
    """``got`` (read from ``name``) must be ``want`` (the events of ``other``) to
    :data:`RTOL` of ``span_s``; else an InputError naming both files."""
    def shown(ev: list[Event]) -> str:
        return ", ".join(f"{e.valve} {e.open_s:.6g}-{e.close_s:.6g} s" for e in ev) or "none"

    def one(e: Event | None) -> str:
        return "none" if e is None else f"{e.valve} {e.open_s:.9g}-{e.close_s:.9g} s"
    got, want = _sorted(got), _sorted(want)
    tol = RTOL * span_s
    for i in range(max(len(got), len(want))):  # the first interval that differs, named
        a = got[i] if i < len(got) else None
        b = want[i] if i < len(want) else None
        if a is None or b is None or a.valve != b.valve or abs(a.open_s - b.open_s) > tol \
                or abs(a.close_s - b.close_s) > tol:
            if len(got) + len(want) <= 8:  # a short list is shown whole
                raise InputError(name, f"the open intervals of {other} ({shown(want)}; to "
                                 f"{tol:.1e} s)", shown(got))
            raise InputError(f"{name} interval {i + 1} of {len(got)}", f"{one(b)} as in "
                             f"{other} ({len(want)} intervals; to {tol:.1e} s)", one(a))

"""Valve schedules: piecewise-constant openings as a function of the wave phase.

A schedule covers one wave (encounter) period. It is stored against the wave phase
theta mod 2 pi, so it stays tied to the wave when the speed, and with it the encounter period,
changes during a surge simulation. Each breakpoint's openings hold until the next breakpoint.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wave_actuator_ocp.models.errors import InputError

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PhaseSchedule:
    """Openings u_out, u_in in [0, 1] from phase ``start[i]`` (rad, 0 <= start < 2 pi, the
    first 0, strictly increasing) until the next breakpoint."""

    start: tuple[float, ...]
    outlet: tuple[float, ...]
    inlet: tuple[float, ...]

    def __post_init__(self) -> None:
        arrays = {}
        for name, vals in (("start", self.start), ("outlet_open", self.outlet),
                           ("inlet_open", self.inlet)):
            try:
                arrays[name] = np.asarray(vals, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"schedule {name}", "a sequence of numbers",
                                 type(vals).__name__ if not isinstance(vals, str) else vals) \
                    from None
            if arrays[name].ndim != 1:
                raise InputError(f"schedule {name}", "a sequence of numbers (one per row)",
                                 type(vals).__name__)
        n = len(self.start)
        if n == 0 or len(self.outlet) != n or len(self.inlet) != n:
            raise InputError("schedule", "non-empty, with one outlet and inlet opening per row")
        s = arrays["start"]
        if not np.all(np.isfinite(s)) or abs(s[0]) > 1e-12 or np.any(np.diff(s) <= 0) \
                or s[-1] >= TWO_PI:
            raise InputError("schedule phase", "strictly increasing from 0 to below 360 deg")
        for name, vals in (("outlet_open", self.outlet), ("inlet_open", self.inlet)):
            v = np.asarray(vals, dtype=float)
            if not np.all(np.isfinite(v)) or np.any(v < 0.0) or np.any(v > 1.0):
                raise InputError(name, "in [0, 1]")

    @classmethod
    def from_arrays(cls, start_rad, outlet, inlet) -> "PhaseSchedule":
        """Build from arrays, merging consecutive rows with equal openings."""
        rows: list[tuple[float, float, float]] = []
        for s, o, i in zip(start_rad, outlet, inlet):
            if rows and rows[-1][1] == float(o) and rows[-1][2] == float(i):
                continue
            rows.append((float(s), float(o), float(i)))
        return cls(tuple(r[0] for r in rows), tuple(r[1] for r in rows),
                   tuple(r[2] for r in rows))

    @classmethod
    def paper_rule(cls) -> "PhaseSchedule":
        """The paper's rule: outlet open on the crest (zeta > 0), inlet open in the trough."""
        return cls((0.0, math.pi), (1.0, 0.0), (0.0, 1.0))

    def index(self, phase: float) -> int:
        """Row in force at ``phase`` (rad, any real)."""
        ph = phase % TWO_PI
        return int(np.searchsorted(self.start, ph, side="right") - 1)

    def at(self, phase: float) -> tuple[float, float]:
        """(u_out, u_in) at ``phase`` (rad)."""
        i = self.index(phase)
        return self.outlet[i], self.inlet[i]

    def next_break(self, phase: float) -> float:
        """The first breakpoint phase strictly after ``phase``, unwrapped (rad)."""
        base = math.floor(phase / TWO_PI) * TWO_PI
        ph = phase - base
        i = int(np.searchsorted(self.start, ph, side="right"))
        nxt = self.start[i] if i < len(self.start) else TWO_PI + self.start[0]
        return base + nxt

    def sample(self, phase_rad=None, *, phase_deg=None) -> tuple[np.ndarray, np.ndarray]:
        """Openings (outlet, inlet) at wave phases, as arrays of the phases' shape.

        Parameters
        ----------
        phase_rad : array_like, optional
            Wave phases theta, rad (any real; the schedule repeats every 2 pi).
        phase_deg : array_like, optional
            The same in degrees (give one of the two).

        Returns
        -------
        outlet, inlet : numpy.ndarray
            Openings in [0, 1]; a breakpoint's own phase takes the new value.

        Examples
        --------
        >>> rule = PhaseSchedule.paper_rule()
        >>> rule.sample(phase_deg=[0.0, 90.0, 180.0, 270.0, 360.0])
        (array([1., 1., 0., 0., 1.]), array([0., 0., 1., 1., 0.]))
        """
        if (phase_rad is None) == (phase_deg is None):
            raise InputError("phase", "given once: phase_rad or phase_deg")
        phase = np.radians(phase_deg) if phase_rad is None else phase_rad
        idx = np.searchsorted(self.start, np.mod(phase, TWO_PI), side="right") - 1
        return np.asarray(self.outlet)[idx], np.asarray(self.inlet)[idx]

    def to_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The breakpoints as arrays: (phase_deg, outlet, inlet), each opening holding from
        its phase to the next one (the last until 360 deg).

        Examples
        --------
        >>> PhaseSchedule.paper_rule().to_arrays()
        (array([  0., 180.]), array([1., 0.]), array([0., 1.]))
        """
        return (np.degrees(np.asarray(self.start, dtype=float)),
                np.asarray(self.outlet, dtype=float), np.asarray(self.inlet, dtype=float))

    def open_fraction(self) -> tuple[float, float]:
        """Phase-weighted mean opening of outlet and inlet, -."""
        widths = np.diff(np.append(self.start, TWO_PI)) / TWO_PI
        return float(widths @ np.asarray(self.outlet)), float(widths @ np.asarray(self.inlet))


def open_arcs(schedule: PhaseSchedule, valve: str) -> list[tuple[float, float]]:
    """Open arcs (open, close) in rad of one valve; close < open wraps through 0."""
    vals = schedule.outlet if valve == "outlet" else schedule.inlet
    ends = list(schedule.start[1:]) + [TWO_PI]
    segs: list[list[float]] = []
    for s0, e0, v in zip(schedule.start, ends, vals):
        if v > 0.5:
            if segs and abs(segs[-1][1] - s0) < 1e-12:
                segs[-1][1] = e0
            else:
                segs.append([s0, e0])
    if len(segs) > 1 and segs[0][0] == 0.0 and segs[-1][1] == TWO_PI:
        segs[0][0] = segs.pop()[0]
    return [(float(a), float(b)) for a, b in segs]


def timing_dicts(schedule: PhaseSchedule, period_s: float) -> list[dict]:
    """Open/close instants of each valve (deg of wave phase and s from theta = 0)."""
    out = []
    for valve in ("outlet", "inlet"):
        for o, c in open_arcs(schedule, valve):
            out.append({"valve": valve, "open_deg": math.degrees(o),
                        "close_deg": math.degrees(c), "open_s": o / TWO_PI * period_s,
                        "close_s": c / TWO_PI * period_s})
    return out

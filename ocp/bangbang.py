"""From relaxed openings to a bang-bang valve timing, and back to stages for the polish.

A relaxed optimum has openings in [0, 1] per interval. Each valve is read as open where its
opening is >= 0.5; a fractional interval next to a switch moves the switch inside it so that
the open time is kept (opening u over an interval of length h adds u h of open time). The
timing then becomes a sequence of stages with fixed 0/1 openings whose durations the
switching-time polish optimises.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

VALVES = ("outlet", "inlet")
MIN_STAGE = 1e-6  #: stages shorter than this (in tau) are dropped


@dataclass(frozen=True)
class Timing:
    """Switch instants (tau in [0, 1)) of each valve: sorted (tau, new_state) per valve, and
    the state at tau = 0."""

    events: tuple[tuple[tuple[float, int], ...], ...]
    initial: tuple[int, ...]

    def state_at(self, tau: float) -> tuple[int, ...]:
        """Openings (0/1) of every valve at ``tau`` (in [0, 1))."""
        out = []
        for ev, s0 in zip(self.events, self.initial):
            s = s0
            for t, new in ev:
                if t <= tau:
                    s = new
            out.append(s)
        return tuple(out)


def valve_events(u: np.ndarray, threshold: float = 0.5) -> tuple[list[tuple[float, int]], int]:
    """Switches (tau, new_state) of one valve from per-interval openings ``u`` on a uniform
    grid of len(u) intervals, and its state at tau = 0 (cyclic).

    Each run of intervals open >= ``threshold`` becomes one open arc with the run's open time
    (including the fractions of its two neighbours) centred on the run's opening centroid.
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    n = len(u)
    h = 1.0 / n
    on = u >= threshold
    if on.all() or not on.any():
        return [], int(on.all())
    k0 = int(np.argmax(~on))  # an index that is off: runs do not wrap around it
    arcs = []
    k = 0
    while k < n:
        i = (k0 + k) % n
        if not on[i]:
            k += 1
            continue
        j = k
        while j + 1 < n and on[(k0 + j + 1) % n]:
            j += 1
        idx = np.arange(k - 1, j + 2) + k0  # unwrapped, with both neighbours
        mass = u[idx % n] * h
        total = float(mass.sum())
        centre = float(np.sum(mass * (idx + 0.5) * h) / total)
        arcs.append((centre - 0.5 * total, centre + 0.5 * total))
        k = j + 1
    ev: list[tuple[float, int]] = []
    for o, c in arcs:
        ev += [(o % 1.0, 1), (c % 1.0, 0)]
    ev.sort()
    return ev, 1 - ev[0][1]


def timing_from_relaxed(controls: np.ndarray) -> Timing:
    """Timing of every valve from relaxed openings (n_intervals x n_valves)."""
    evs, init = [], []
    for j in range(controls.shape[1]):
        ev, s0 = valve_events(np.asarray(controls[:, j], dtype=float))
        if not ev:
            s0 = int(np.mean(controls[:, j]) >= 0.5)
        evs.append(tuple(ev))
        init.append(s0)
    return Timing(tuple(evs), tuple(init))


def stages_from_timing(timing: Timing, intervals: int, min_intervals: int = 2
                       ) -> tuple[tuple[tuple[int, tuple[float, ...]], ...], np.ndarray]:
    """Stages (intervals, fixed openings) between consecutive switches of any valve, and their
    durations (tau). Intervals are shared out in proportion to the durations."""
    cuts = sorted({0.0, 1.0, *[t for ev in timing.events for t, _ in ev]})
    bounds = [cuts[0]]
    for c in cuts[1:]:
        if c - bounds[-1] > MIN_STAGE:
            bounds.append(c)
    bounds[-1] = 1.0
    durs = np.diff(bounds)
    stages = []
    for a, d in zip(bounds[:-1], durs):
        state = timing.state_at(a + 0.5 * d)
        n = max(min_intervals, int(round(intervals * d)))
        stages.append((n, tuple(float(s) for s in state)))
    return tuple(stages), durs


def timing_from_stages(stages, durations: np.ndarray) -> Timing:
    """The valve timing a polished stage sequence implements."""
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    keep = np.asarray(durations) > MIN_STAGE
    ctrl = np.array([st[1] for st in stages], dtype=int)[keep]
    starts = starts[keep]
    evs, init = [], []
    for j in range(ctrl.shape[1]):
        ev = [(float(starts[i]), int(ctrl[i, j])) for i in range(len(starts))
              if ctrl[i, j] != ctrl[i - 1, j]]
        evs.append(tuple(ev))
        init.append(int(ctrl[0, j]))
    return Timing(tuple(evs), tuple(init))


def open_intervals(timing: Timing, valve: int) -> list[tuple[float, float]]:
    """(open, close) pairs in tau of one valve; close < open means the arc wraps past 1."""
    ev = list(timing.events[valve])
    if not ev:
        return [(0.0, 1.0)] if timing.initial[valve] else []
    opens = [t for t, s in ev if s == 1]
    closes = [t for t, s in ev if s == 0]
    out = []
    for o in opens:
        later = [c for c in closes if c > o]
        out.append((o, later[0] if later else closes[0]))
    return out


def without_vanished_stages(stages, durations: np.ndarray, tol: float):
    """The stage sequence (openings, duration) with every stage shorter than ``tol`` (tau)
    removed and equal neighbours merged, or None if no stage is that short.

    A vanished stage at either end of the period means that a switch wants to cross tau = 0,
    which a sequence starting at tau = 0 cannot express: a zero-length copy of the stage on
    the other side of tau = 0 is put at the opposite end, so that the switch can move on.
    """
    seq = [(tuple(u), float(d)) for (_, u), d in zip(stages, durations)]
    gone = {i for i, (_, d) in enumerate(seq) if d < tol}
    if not gone or len(seq) - len(gone) < 2:
        return None
    keep = [s for i, s in enumerate(seq) if i not in gone]
    if len(seq) - 1 in gone:  # the switch into the last stage has passed tau = 1
        keep.insert(0, (keep[-1][0], 0.0))
    elif 0 in gone:  # the switch out of the first stage has passed tau = 0 backwards
        keep.append((keep[0][0], 0.0))
    out: list[tuple[tuple[float, ...], float]] = []
    for u, d in keep:
        if out and out[-1][0] == u:
            out[-1] = (u, out[-1][1] + d)
        else:
            out.append((u, d))
    return out


def stages_from_sequence(seq, intervals: int, min_intervals: int = 2):
    """Stages (intervals, openings) and durations (tau) of a sequence (openings, duration),
    intervals shared out in proportion to the durations."""
    stages = tuple((max(min_intervals, int(round(intervals * d))), u) for u, d in seq)
    return stages, np.array([d for _, d in seq])

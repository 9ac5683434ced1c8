"""Where the time goes: wall-clock totals of named functions, for the benchmarks only.

:func:`timed_parts` replaces module attributes by timing wrappers for the duration of a
``with`` block (in this process only: a sweep profiled this way must run inline, 1 worker)
and restores them after. A function called inside another timed one is counted in both (the
tables say which part contains which).
"""
from __future__ import annotations

import functools
import importlib
import time
from collections import defaultdict
from contextlib import contextmanager
from typing import Iterator

#: (label, module, attribute) of the parts of one sea state's work, outermost first
SEA_STATE_PARTS = (
    ("sea state (solve_one)", "wave_actuator_ocp.studies.solver", "solve_one"),
    ("  optimize", "wave_actuator_ocp.ocp.optimize", "optimize"),
    ("    paper-rule baseline (simulation)", "wave_actuator_ocp.ocp.optimize",
     "paper_rule_baseline"),
    ("    water-column guess (simulation)", "wave_actuator_ocp.ocp.columns_guess",
     "column_guess_state"),
    ("    closure timing (simulation)", "wave_actuator_ocp.ocp.columns_guess",
     "effective_timing"),
    ("    IPOPT, relaxed", "wave_actuator_ocp.ocp.optimize", "run"),
    ("    IPOPT, polish", "wave_actuator_ocp.ocp.polish", "run"),
    ("    NLP build / cache, polish", "wave_actuator_ocp.ocp.polish", "get_polish_nlp"),
    ("  write files", "wave_actuator_ocp.ocp.optimize", "write_outputs"),
    ("  verify (re-simulation)", "wave_actuator_ocp.studies.solver", "_verify"),
    ("    of which reach", "wave_actuator_ocp.ocp.reach", "assess_reach"),
    ("  bound (LP)", "wave_actuator_ocp.studies.solver", "_bound"),
    ("  read files back", "wave_actuator_ocp.studies.solver", "_read_files"),
)


@contextmanager
def timed_parts(parts=SEA_STATE_PARTS) -> Iterator[dict[str, list[float]]]:
    """Time every ``(label, module, attribute)`` of ``parts`` while the block runs; yields
    {label: [total s, calls]}."""
    totals: dict[str, list[float]] = defaultdict(lambda: [0.0, 0])
    saved = []
    for label, mod_name, attr in parts:
        mod = importlib.import_module(mod_name)
        fn = getattr(mod, attr, None)
        if fn is None:  # a part the code no longer has
            continue

        def wrapper(*a, __fn=fn, __label=label, **k):
            t0 = time.perf_counter()
            try:
                return __fn(*a, **k)
            finally:
                acc = totals[__label]
                acc[0] += time.perf_counter() - t0
                acc[1] += 1
        functools.update_wrapper(wrapper, fn)
        setattr(mod, attr, wrapper)
        saved.append((mod, attr, fn))
    try:
        yield totals
    finally:
        for mod, attr, fn in reversed(saved):
            setattr(mod, attr, fn)


def print_parts(totals: dict[str, list[float]], wall_s: float, per: int,
                parts=SEA_STATE_PARTS) -> None:
    """One line per part: total, per item (``per`` items, e.g. sea states) and share of
    ``wall_s``."""
    for label, _, _ in parts:
        t, n = totals.get(label, (0.0, 0))
        if n:
            print(f"    {label:40s} {t:8.2f} s  {t / max(per, 1) * 1e3:8.1f} ms each  "
                  f"{100.0 * t / wall_s:5.1f} %  ({n} calls)")

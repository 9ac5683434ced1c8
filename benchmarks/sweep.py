"""Benchmark of ``wave-ocp sweep``: 100 regular sea states serially and with 2 workers.

Grid: H = 0.2-0.8 m x f = 0.15-0.5 Hz (10 x 10, none breaking), consistent variant, the
quasi-steady tank, max cruise speed, 100 intervals, degree 3. Prints per run: total wall time,
median warm re-solve time (IPOPT, relaxed + polish, from the matrix's solve_time_s),
iterations (warm and cold), the median wall time per sea state; the serial run (inline, 1
worker) also where the time goes (baseline simulation, IPOPT, verification, bound, files:
:mod:`timers`). Each sea state is limited to 30 s (a hang is a timeout row). ``--columns``
runs the same grid with the water-column states (0.5 m nozzle, tank-water inertia off, plate
mass 0, c_t free) under the paper's hydrodynamics and hull force.

``--whole-tank`` runs the whole tank instead (every hydraulic effect on: :class:`models.Tank`'s
defaults; the BEM default hull with the plate pressure) on H = 0.5-1.5 m x f = 0.2-0.4 Hz
(n x n; H/lambda >= 0.1412 is a breaking row), each sea state limited to 120 s, and prints per
run: wall time, the median wall time per sea state and the median time of the OCP's starts
(``solver.starts`` seconds in schedule.json) of the cold and the warm-started sea states, how
many ended optimal, and how many kept the neighbour's polish (``start_kept == "warm"``; the
check-valve seed is computed all the same, to judge it) or tried it and kept the seed's
polish. Usage:
``python benchmarks/sweep.py [--n 10] [--workers 1,2] [--columns | --whole-tank [--audit]]
[--intervals 100] [--timeout S] [--out DIR]``; ``--audit`` checks every non-breaking sea state
afterwards against the whole tank's acceptance (:func:`audit`).
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

from timers import SEA_STATE_PARTS, print_parts, timed_parts  # noqa: E402
from wave_actuator_ocp.studies.matrix import SOLVED, read_matrix  # noqa: E402
from wave_actuator_ocp.studies.study import study_from_grid  # noqa: E402
from wave_actuator_ocp.studies.sweep import run_sweep  # noqa: E402

#: The water-column configuration of ``--columns`` (the issue's acceptance configuration).
COLUMNS = {"hydraulics": (("nozzle_length_m", 0.5), ("tank_water_inertia", False),
                          ("plate_mass_kg", 0.0)),
           "hydrodynamics": "paper", "plate_force": "hull"}
#: The default run's tank and hull, explicit (the package default may change).
QUASI_STEADY = {"tank_model": "quasi-steady", "hydrodynamics": "bem",
                "plate_force": "pressure"}
#: ``--whole-tank``: every hydraulic effect on (the tank model's defaults), the BEM default
#: hull with the plate pressure.
WHOLE_TANK = {"tank_model": "whole", "hydrodynamics": "bem", "plate_force": "pressure",
              "hull": "default", "hydraulics": ()}
#: Grid of ``--whole-tank``: H (m) and f (Hz) ranges.
WHOLE_TANK_GRID = ((0.5, 1.5), (0.2, 0.4))
#: The whole tank's parts, timed in the serial run besides :data:`timers.SEA_STATE_PARTS`.
WHOLE_TANK_PARTS = (
    ("    check-valve seed (simulation)", "wave_actuator_ocp.ocp.starts", "check_valve_seed"),
    ("    seed polish (build + IPOPT)", "wave_actuator_ocp.ocp.starts", "polish_from_seed"),
    ("    warm polish (neighbour's NLP, IPOPT)", "wave_actuator_ocp.ocp.starts",
     "_warm_polish"),
    ("    relaxed start", "wave_actuator_ocp.ocp.starts", "optimize_relaxed"),
    ("    paper-rule baseline (whole tank)", "wave_actuator_ocp.ocp.starts",
     "paper_rule_baseline"),
    ("    polish NLP build (warm start shim)", "wave_actuator_ocp.studies.solver",
     "_WarmShim"),
)
#: Every timed part, the whole tank's inside ``optimize``.
_AT = [p[0] for p in SEA_STATE_PARTS].index("  optimize") + 1
PARTS = SEA_STATE_PARTS[:_AT] + WHOLE_TANK_PARTS + SEA_STATE_PARTS[_AT:]


def _lin(a: float, b: float, n: int) -> list[float]:
    return [round(a + (b - a) * i / (n - 1), 6) for i in range(n)] if n > 1 else [a]


def _median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def _study(n: int, intervals: int, columns: bool, whole_tank: bool):
    """The benchmark's study (module text)."""
    if whole_tank:
        (h0, h1), (f0, f1) = WHOLE_TANK_GRID
        return study_from_grid(_lin(h0, h1, n), _lin(f0, f1, n), name="bench",
                               intervals=intervals, **WHOLE_TANK)
    return study_from_grid(_lin(0.2, 0.8, n), _lin(0.15, 0.5, n), name="bench",
                           intervals=intervals, **(COLUMNS if columns else QUASI_STEADY))


def _starts(out: Path, key: str) -> dict:
    """The ``solver`` record of a sea state's schedule.json ({} without one)."""
    f = out / key / "schedule.json"
    if not f.is_file():
        return {}
    return json.loads(f.read_text()).get("solver", {})


def _whole_tank_figures(out: Path, rows: list[dict]) -> dict:
    """Cold and warm-started medians and the warm-start counts of a whole-tank sweep."""
    solved = [r for r in rows if r["status"] in SOLVED]
    solver = {r["key"]: _starts(out, r["key"]) for r in solved}
    starts_s = {k: sum(float(s.get("seconds", 0.0)) for s in v.get("starts", []))
                for k, v in solver.items()}
    cold = [r for r in solved if not r["warm_started"]]
    warm = [r for r in solved if r["warm_started"]]
    tried = [k for k, v in solver.items() if v.get("starts", [{}])[0].get("start") == "warm"]
    kept = [k for k in tried if solver[k].get("start_kept") == "warm"]
    return {"optimal": sum(r["status"] == "optimal" for r in rows),
            "warm_tried": len(tried), "warm_kept": len(kept),
            "median_cold_wall_s": _median([r["wall_time_s"] for r in cold]),
            "median_warm_wall_s": _median([r["wall_time_s"] for r in warm]),
            "median_cold_starts_s": _median([starts_s[r["key"]] for r in cold]),
            "median_warm_starts_s": _median([starts_s[r["key"]] for r in warm]),
            "median_kept_warm_starts_s": _median([starts_s[k] for k in kept]),
            "cold_n": len(cold), "warm_n": len(warm)}


#: A cruise speed below the check-valve seed's by more than this (relative; the seed's
#: search tolerance on its orbit's speed) fails the audit (``--audit``).
AUDIT_SEED_RTOL = 1e-4


def audit(study, out: Path, rows: list[dict]) -> dict:
    """The acceptance of every non-breaking sea state of a whole-tank sweep, after the fact
    (not timed): ``optimal``, verified, reached from rest (``reach.reached``), c_t* strictly
    inside the study's bounds, and a cruise speed at least the check-valve seed's, the seed
    computed afresh for the sea state (a warm-started state never computed it). Returns the
    counts and the failing keys with why."""
    from wave_actuator_ocp.models import SeaState
    from wave_actuator_ocp.ocp.seed import check_valve_seed
    from wave_actuator_ocp.studies.solver import boat_for
    by_key = {r["key"]: r for r in rows}
    lo, hi = study.config.c_t_bounds
    fails: dict[str, list[str]] = {}
    gaps: list[float] = []
    checked = 0
    for pt in study.sea_points:
        row = by_key.get(pt.key)
        if pt.breaking or row is None or row["status"] == "breaking":
            continue
        checked += 1
        why = fails.setdefault(pt.key, [])
        if row["status"] != "optimal":
            why.append(f"status {row['status']}")
        if not row["verified"]:
            why.append("not verified")
        f = out / pt.key / "schedule.json"
        data = json.loads(f.read_text()) if f.is_file() else {}
        reach = data.get("metrics", {}).get("reach") or {}
        if not (reach.get("reachable") and reach.get("stable")):
            why.append(f"not reached ({reach.get('status', 'no reach record')})")
        ct = float(data.get("parameters", {}).get("c_t", math.nan))
        if not lo < ct < hi:
            why.append(f"c_t* = {ct:.4g} N/m not strictly inside [{lo:g}, {hi:g}]")
        seed = check_valve_seed(boat_for(pt, study),
                                SeaState(pt.height_m, pt.frequency_hz, pt.heading_deg),
                                (lo, hi))
        u = float(data.get("cruise_speed_m_s", math.nan))
        if seed is None:
            why.append("no check-valve seed")
        else:
            gaps.append(u / seed.speed_m_s - 1.0)
            if not u >= seed.speed_m_s * (1.0 - AUDIT_SEED_RTOL):
                why.append(f"cruise speed {u:.6f} below the seed's {seed.speed_m_s:.6f} m/s")
    fails = {k: v for k, v in fails.items() if v}
    return {"checked": checked, "passed": checked - len(fails), "fails": fails,
            "min_gain_over_seed_pct": 100 * min(gaps) if gaps else math.nan,
            "max_gain_over_seed_pct": 100 * max(gaps) if gaps else math.nan}


def bench(n: int, workers: int, out: Path, columns: bool = False, intervals: int = 100,
          whole_tank: bool = False, timeout_s: float | None = None) -> dict:
    """One sweep of n x n sea states with ``workers`` workers into ``out``; with 1 worker
    (inline) also the time per part."""
    study = _study(n, intervals, columns, whole_tank)
    timeout = timeout_s if timeout_s is not None else (120.0 if whole_tank else 30.0)
    parts: dict = {}
    t0 = time.perf_counter()
    if workers == 1:
        with timed_parts(PARTS) as parts:
            run_sweep(study, out, workers=1, progress=False, timeout_s=timeout)
        parts = dict(parts)
    else:
        run_sweep(study, out, workers=workers, progress=False, timeout_s=timeout)
    total = time.perf_counter() - t0
    rows = read_matrix(out / "matrix.csv")
    ok = [r for r in rows if r["status"] in SOLVED]
    warm = [r for r in ok if r["warm_started"]]
    cold = [r for r in ok if not r["warm_started"]]
    statuses: dict[str, int] = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    return {"workers": workers, "sea_states": len(rows), "solved": len(ok),
            "verified": sum(bool(r["verified"]) for r in ok), "total_s": total,
            "statuses": statuses, "parts": parts,
            "whole_tank": _whole_tank_figures(out, rows) if whole_tank else None,
            "median_warm_solve_s": _median([r["solve_time_s"] for r in warm]),
            "median_cold_solve_s": _median([r["solve_time_s"] for r in cold]),
            "median_warm_iterations": _median([r["iterations"] for r in warm]),
            "median_cold_iterations": _median([r["iterations"] for r in cold]),
            "median_warm_per_iteration_s": _median([r["solve_time_s"] / r["iterations"]
                                                    for r in warm if r["iterations"]]),
            "warm_started": len(warm), "median_wall_per_state_s":
                _median([r["wall_time_s"] for r in ok]),
            "median_gap_pct": _median([r["branch_gap_pct"] for r in ok])}


def _print_whole_tank(r: dict) -> None:
    w = r["whole_tank"]
    print(f"  ended optimal: {w['optimal']} of {r['sea_states']}; the neighbour's polish "
          f"kept in {w['warm_kept']}, tried and the seed's polish kept in "
          f"{w['warm_tried'] - w['warm_kept']}, of {w['warm_n']} warm-started sea states "
          "(each also computes its check-valve seed)")
    print(f"  median wall per sea state (optimize, files, verify): cold "
          f"{w['median_cold_wall_s']:.2f} s over {w['cold_n']}, warm-started "
          f"{w['median_warm_wall_s']:.2f} s over {w['warm_n']}")
    print(f"  median OCP starts (solver.starts seconds): cold {w['median_cold_starts_s']:.2f}"
          f" s, warm-started {w['median_warm_starts_s']:.2f} s (where the warm polish was "
          f"kept: {w['median_kept_warm_starts_s']:.2f} s)")
    print(f"  iterations: median warm-started {r['median_warm_iterations']:.0f}, median cold "
          f"{r['median_cold_iterations']:.0f}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=int, default=10, help="grid size per axis (n x n sea states)")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--columns", action="store_true",
                   help="with the water-column states (0.5 m nozzle, paper hydrodynamics)")
    p.add_argument("--whole-tank", action="store_true",
                   help="the whole tank (every effect, BEM default hull, plate pressure) on "
                   "H 0.5-1.5 m x f 0.2-0.4 Hz")
    p.add_argument("--intervals", type=int, default=100, help="collocation intervals")
    p.add_argument("--timeout", type=float, default=None,
                   help="wall-time limit per sea state, s (default 30; 120 whole tank)")
    p.add_argument("--out", help="keep the sweeps here (default: a temporary directory)")
    p.add_argument("--audit", action="store_true",
                   help="with --whole-tank: check every non-breaking sea state afterwards "
                   "(optimal, verified, reached, c_t* inside its bounds, at least the "
                   "check-valve seed; not timed)")
    a = p.parse_args(argv)
    if a.columns and a.whole_tank:
        p.error("--columns and --whole-tank exclude each other")
    if a.n < 1 or a.intervals < 4:
        p.error("--n must be >= 1 and --intervals >= 4")
    what = ("whole tank (every hydraulic effect, BEM default hull, plate pressure)"
            if a.whole_tank else
            "water columns (0.5 m nozzle, paper hydrodynamics, hull force)" if a.columns
            else "quasi-steady tank (BEM hydrodynamics, plate pressure)")
    print(f"{a.n} x {a.n} sea states, {a.intervals} intervals, {what}")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(a.out or tmp)
        for w in (int(x) for x in a.workers.split(",")):
            r = bench(a.n, w, base / f"workers{w}", a.columns, a.intervals, a.whole_tank,
                      a.timeout)
            print(f"workers={r['workers']}: {r['sea_states']} sea states, {r['solved']} "
                  f"solved, {r['verified']} verified, total {r['total_s']:.1f} s "
                  f"({r['total_s'] / max(r['sea_states'], 1):.2f} s per sea state); "
                  f"statuses {r['statuses']}")
            if r["whole_tank"] is not None:
                _print_whole_tank(r)
                if a.audit:
                    au = audit(_study(a.n, a.intervals, False, True),
                               base / f"workers{w}", read_matrix(base / f"workers{w}"
                                                                 / "matrix.csv"))
                    print(f"  audit: {au['passed']} of {au['checked']} non-breaking sea "
                          f"states optimal, verified, reached, c_t* inside its bounds and "
                          f"at least the check-valve seed (cruise speed over the seed's "
                          f"{au['min_gain_over_seed_pct']:+.2f} ... "
                          f"{au['max_gain_over_seed_pct']:+.2f} %)")
                    for k, why in au["fails"].items():
                        print(f"    {k}: {'; '.join(why)}")
                if r["parts"]:
                    _print_where(r)
                sys.stdout.flush()
                continue
            print(f"  IPOPT solve (relaxed + polish): median warm {r['median_warm_solve_s'] * 1e3:.0f}"
                  f" ms over {r['warm_started']} warm starts, median cold "
                  f"{r['median_cold_solve_s'] * 1e3:.0f} ms; median warm per iteration "
                  f"{r['median_warm_per_iteration_s'] * 1e3:.2f} ms")
            print(f"  iterations: median warm {r['median_warm_iterations']:.0f}, "
                  f"median cold {r['median_cold_iterations']:.0f}")
            print(f"  median wall per sea state (baseline, solve, files, verify, bound): "
                  f"{r['median_wall_per_state_s']:.2f} s; median gap to bound "
                  f"{r['median_gap_pct']:.2f} %")
            if r["parts"]:
                _print_where(r)
            sys.stdout.flush()
    return 0


def _print_where(r: dict) -> None:
    """Where the time of the serial run went."""
    print(f"  where the time goes (totals over {r['sea_states']} sea states, "
          f"share of the {r['total_s']:.1f} s wall time):")
    print_parts(r["parts"], r["total_s"], r["sea_states"], PARTS)
    inside = r["parts"].get("sea state (solve_one)", (0.0, 0))[0]
    print(f"    {'driver (matrix, atomic writes, warm choice)':40s} "
          f"{r['total_s'] - inside:8.2f} s  "
          f"{100.0 * (r['total_s'] - inside) / r['total_s']:5.1f} %")


if __name__ == "__main__":
    raise SystemExit(main())

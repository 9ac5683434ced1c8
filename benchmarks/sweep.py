"""Benchmark of ``wave-ocp sweep``: 100 regular sea states serially and with 2 workers.

Grid: H = 0.2-0.8 m x f = 0.15-0.5 Hz (10 x 10, none breaking), consistent variant, max cruise
speed, 100 intervals, degree 3. Prints per run: total wall time, median warm re-solve time
(IPOPT, relaxed + polish, from the matrix's solve_time_s), iterations (warm and cold), the
median wall time per sea state; the serial run (inline, 1 worker) also where the time goes
(baseline simulation, IPOPT, verification, bound, files: :mod:`timers`). Each sea state is
limited to 30 s (a hang is a timeout row). ``--columns`` runs the same grid with the
water-column states (0.5 m nozzle, tank-water inertia off, plate mass 0, c_t free) under the
paper's hydrodynamics and hull force. Usage:
``python benchmarks/sweep.py [--n 10] [--workers 1,2] [--columns] [--intervals 100] [--out DIR]``.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

from timers import print_parts, timed_parts  # noqa: E402
from wave_actuator_ocp.studies.matrix import SOLVED, read_matrix  # noqa: E402
from wave_actuator_ocp.studies.study import study_from_grid  # noqa: E402
from wave_actuator_ocp.studies.sweep import run_sweep  # noqa: E402

#: The water-column configuration of ``--columns`` (the issue's acceptance configuration).
COLUMNS = {"hydraulics": (("nozzle_length_m", 0.5), ("tank_water_inertia", False),
                          ("plate_mass_kg", 0.0)),
           "hydrodynamics": "paper", "plate_force": "hull"}


def _lin(a: float, b: float, n: int) -> list[float]:
    return [round(a + (b - a) * i / (n - 1), 6) for i in range(n)] if n > 1 else [a]


def _median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def bench(n: int, workers: int, out: Path, columns: bool = False, intervals: int = 100
          ) -> dict:
    """One sweep of n x n sea states with ``workers`` workers into ``out``; with 1 worker
    (inline) also the time per part."""
    study = study_from_grid(_lin(0.2, 0.8, n), _lin(0.15, 0.5, n), name="bench",
                            intervals=intervals)
    if columns:
        study = study.with_overrides(**COLUMNS)
    parts: dict = {}
    t0 = time.perf_counter()
    if workers == 1:
        with timed_parts() as parts:
            run_sweep(study, out, workers=1, progress=False, timeout_s=30.0)
        parts = dict(parts)
    else:
        run_sweep(study, out, workers=workers, progress=False, timeout_s=30.0)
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
            "median_warm_solve_s": _median([r["solve_time_s"] for r in warm]),
            "median_cold_solve_s": _median([r["solve_time_s"] for r in cold]),
            "median_warm_iterations": _median([r["iterations"] for r in warm]),
            "median_cold_iterations": _median([r["iterations"] for r in cold]),
            "median_warm_per_iteration_s": _median([r["solve_time_s"] / r["iterations"]
                                                    for r in warm if r["iterations"]]),
            "warm_started": len(warm), "median_wall_per_state_s":
                _median([r["wall_time_s"] for r in ok]),
            "median_gap_pct": _median([r["branch_gap_pct"] for r in ok])}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=int, default=10, help="grid size per axis (n x n sea states)")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--columns", action="store_true",
                   help="with the water-column states (0.5 m nozzle, paper hydrodynamics)")
    p.add_argument("--intervals", type=int, default=100, help="collocation intervals")
    p.add_argument("--out", help="keep the sweeps here (default: a temporary directory)")
    a = p.parse_args(argv)
    what = "water columns (0.5 m nozzle, paper hydrodynamics, hull force)" if a.columns \
        else "quasi-steady tank (BEM hydrodynamics, plate pressure)"
    print(f"{a.n} x {a.n} sea states, {a.intervals} intervals, {what}")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(a.out or tmp)
        for w in (int(x) for x in a.workers.split(",")):
            r = bench(a.n, w, base / f"workers{w}", a.columns, a.intervals)
            print(f"workers={r['workers']}: {r['sea_states']} sea states, {r['solved']} "
                  f"solved, {r['verified']} verified, total {r['total_s']:.1f} s "
                  f"({r['total_s'] / max(r['sea_states'], 1):.2f} s per sea state); "
                  f"statuses {r['statuses']}")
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
                print(f"  where the time goes (totals over {r['sea_states']} sea states, "
                      f"share of the {r['total_s']:.1f} s wall time):")
                print_parts(r["parts"], r["total_s"], r["sea_states"])
                inside = r["parts"].get("sea state (solve_one)", (0.0, 0))[0]
                print(f"    {'driver (matrix, atomic writes, warm choice)':40s} "
                      f"{r['total_s'] - inside:8.2f} s  "
                      f"{100.0 * (r['total_s'] - inside) / r['total_s']:5.1f} %")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

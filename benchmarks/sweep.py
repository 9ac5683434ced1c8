"""Benchmark of ``wave-ocp sweep``: 100 regular sea states serially and with 2 workers.

Grid: H = 0.2-0.8 m x f = 0.15-0.5 Hz (10 x 10, none breaking), consistent variant, max cruise
speed, 100 intervals, degree 3. Prints per run: total wall time, median warm re-solve time
(IPOPT, relaxed + polish, from the matrix's solve_time_s), iterations (warm and cold), the
median wall time per sea state. Each sea state is limited to 30 s (a hang is a timeout row). Usage:
``python benchmarks/sweep.py [--n 10] [--workers 1,2] [--out DIR]``.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

from wave_actuator_ocp.studies.matrix import SOLVED, read_matrix  # noqa: E402
from wave_actuator_ocp.studies.study import study_from_grid  # noqa: E402
from wave_actuator_ocp.studies.sweep import run_sweep  # noqa: E402


def _lin(a: float, b: float, n: int) -> list[float]:
    return [round(a + (b - a) * i / (n - 1), 6) for i in range(n)] if n > 1 else [a]


def _median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def bench(n: int, workers: int, out: Path) -> dict:
    """One sweep of n x n sea states with ``workers`` workers into ``out``."""
    study = study_from_grid(_lin(0.2, 0.8, n), _lin(0.15, 0.5, n), name="bench")
    t0 = time.perf_counter()
    run_sweep(study, out, workers=workers, progress=False, timeout_s=30.0)
    total = time.perf_counter() - t0
    rows = read_matrix(out / "matrix.csv")
    ok = [r for r in rows if r["status"] in SOLVED]
    warm = [r for r in ok if r["warm_started"]]
    cold = [r for r in ok if not r["warm_started"]]
    return {"workers": workers, "sea_states": len(rows), "solved": len(ok),
            "verified": sum(bool(r["verified"]) for r in ok), "total_s": total,
            "median_warm_solve_s": _median([r["solve_time_s"] for r in warm]),
            "median_cold_solve_s": _median([r["solve_time_s"] for r in cold]),
            "median_warm_iterations": _median([r["iterations"] for r in warm]),
            "median_cold_iterations": _median([r["iterations"] for r in cold]),
            "warm_started": len(warm), "median_wall_per_state_s":
                _median([r["wall_time_s"] for r in ok]),
            "median_gap_pct": _median([r["branch_gap_pct"] for r in ok])}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=int, default=10, help="grid size per axis (n x n sea states)")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--out", help="keep the sweeps here (default: a temporary directory)")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(a.out or tmp)
        for w in (int(x) for x in a.workers.split(",")):
            r = bench(a.n, w, base / f"workers{w}")
            print(f"workers={r['workers']}: {r['sea_states']} sea states, {r['solved']} "
                  f"solved, {r['verified']} verified, total {r['total_s']:.1f} s "
                  f"({r['total_s'] / max(r['sea_states'], 1):.2f} s per sea state)")
            print(f"  IPOPT solve (relaxed + polish): median warm {r['median_warm_solve_s'] * 1e3:.0f}"
                  f" ms over {r['warm_started']} warm starts, median cold "
                  f"{r['median_cold_solve_s'] * 1e3:.0f} ms")
            print(f"  iterations: median warm {r['median_warm_iterations']:.0f}, "
                  f"median cold {r['median_cold_iterations']:.0f}")
            print(f"  median wall per sea state (baseline, solve, files, verify, bound): "
                  f"{r['median_wall_per_state_s']:.2f} s; median gap to bound "
                  f"{r['median_gap_pct']:.2f} %")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
